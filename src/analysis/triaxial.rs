//! The triaxial read-out of `summary.json` (paper §2.4, Fig. 8): q_max is the mean of
//! q = σ1 − σ3 over the rows of the shear phase with ε_A in the window, with its standard error
//! from block means.
//!
//! It is computed from the rows of `series.csv`, so that a resumed run reports the same as an
//! uninterrupted one.

use super::columns::{EPS_A, PHASE, Q};
use super::run_dir::Series;
use serde_json::{json, Value};

/// Block means of q_max's standard error: neighbouring rows are correlated.
pub const BLOCKS: usize = 10;

/// What the read-out is about (the scenario's `[triaxial]` block and the liquid put in).
#[derive(Clone, Debug, PartialEq)]
pub struct Readout {
    pub shear_phase: String,
    /// Index of the shear phase in the scenario's phases (the `phase` column counts them).
    pub shear_index: Option<usize>,
    pub sigma3: f64,
    pub window: [f64; 2],
    /// The liquid content W_c of the run (0 when dry; None when the liquid gives none, which
    /// validation refuses).
    pub liquid_content: Option<f64>,
}

/// The values of q on the rows of the shear phase with ε_A in the window (finite only);
/// `None` when the series lacks a column.
pub fn q_samples(series: &Series, r: &Readout) -> Option<Vec<f64>> {
    let (p, e, q) = (
        series.column(PHASE).ok()?,
        series.column(EPS_A).ok()?,
        series.column(Q).ok()?,
    );
    let [lo, hi] = r.window;
    Some(
        (0..p.len())
            .filter(|&k| Some(p[k] as usize) == r.shear_index)
            .filter(|&k| e[k] >= lo && e[k] <= hi && q[k].is_finite())
            .map(|k| q[k])
            .collect(),
    )
}

/// The `triaxial` block of `summary.json` (null when the series cannot be read).
pub fn summary(series: Option<&Series>, r: &Readout) -> Value {
    let Some(q) = series.and_then(|s| q_samples(s, r)) else {
        return Value::Null;
    };
    let (mean, se) = block_mean(&q, BLOCKS);
    json!({
        "sigma3": r.sigma3,
        "q_max": mean,
        "q_max_stderr": se,
        "stderr_method": format!("standard error of {BLOCKS} consecutive block means"),
        "window": r.window,
        "samples": q.len(),
        "liquid_content": r.liquid_content,
        "shear_phase": r.shear_phase,
    })
}

/// Mean and its standard error from `blocks` consecutive block means (None without data;
/// the error is None with fewer samples than blocks).
pub fn block_mean(x: &[f64], blocks: usize) -> (Option<f64>, Option<f64>) {
    if x.is_empty() {
        return (None, None);
    }
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    if x.len() < blocks || blocks < 2 {
        return (Some(mean), None);
    }
    let size = x.len() / blocks;
    let means: Vec<f64> = (0..blocks)
        .map(|b| x[b * size..(b + 1) * size].iter().sum::<f64>() / size as f64)
        .collect();
    let m = means.iter().sum::<f64>() / blocks as f64;
    let var = means.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (blocks - 1) as f64;
    (Some(mean), Some((var / blocks as f64).sqrt()))
}
