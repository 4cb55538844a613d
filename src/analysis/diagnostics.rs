//! The run's diagnostics in `summary.json` that come from the rows of `series.csv` (so that a
//! resumed run reports the same as an uninterrupted one): the natural-map residual per phase
//! and criterion i1.

use super::columns::{I1_PAIRS, NATURAL_RESIDUAL, PHASE, STEP};
use super::run_dir::Series;
use serde_json::{json, Value};

/// Criterion i1 over the rows: the largest number of touching bridge pairs on one grain and the
/// first step at which any appeared — the run's statement of where the pendular model stopped
/// holding. Rows without a value (empty field) are not counted; `None` without the columns.
pub fn i1_summary(series: &Series) -> Option<Value> {
    let steps = series.column(STEP).ok()?;
    let pairs = series.column(I1_PAIRS).ok()?;
    let (mut max, mut first, mut rows) = (0u64, None, 0u64);
    for (&step, &n) in steps.iter().zip(pairs) {
        if !(step.is_finite() && n.is_finite()) {
            continue;
        }
        let (step, n) = (step as u64, n as u64);
        rows += 1;
        max = max.max(n);
        if n > 0 && first.is_none() {
            first = Some(step);
        }
    }
    Some(json!({"rows": rows, "pairs_max": max, "first_step_with_pairs": first}))
}

/// The natural-map residual (Σ|F|/Σ|P|, see `step::solid::residual`) over the rows: mean,
/// median and max, per phase of `phases` (the scenario's phase names) that has rows; null
/// without the columns.
pub fn residual_summary(series: &Series, phases: &[&str]) -> Value {
    let (Ok(cp), Ok(cr)) = (series.column(PHASE), series.column(NATURAL_RESIDUAL)) else {
        return Value::Null;
    };
    let mut per_phase: Vec<Vec<f64>> = vec![Vec::new(); phases.len()];
    for (&p, &r) in cp.iter().zip(cr) {
        if let Some(v) = per_phase.get_mut(p as usize) {
            v.push(r);
        }
    }
    let phases: Vec<Value> = per_phase
        .iter_mut()
        .zip(phases)
        .filter(|(v, _)| !v.is_empty())
        .map(|(v, name)| {
            v.sort_by(f64::total_cmp);
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            json!({
                "phase": name,
                "rows": v.len(),
                "mean": mean,
                "median": v[v.len() / 2],
                "max": v[v.len() - 1],
            })
        })
        .collect();
    json!({
        "norm": "natural map F = r - P_K(r - u/w_n) with De Saxce's velocity: sum|F| / sum|P|, on the steps that write series.csv",
        "phases": phases,
    })
}
