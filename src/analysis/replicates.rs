//! Replicate runs in the envelope ([`super::envelope`]): runs of one liquid content at the same σ₃ (other solver
//! seeds or packings) pooled into one point of the fit.
//!
//! Why: a run's `q_max_stderr` is the standard error of its block means, i.e. the noise *within*
//! one realization. At N = 5000 the spread *between* realizations that differ only in the solver's
//! random sweep order was about twice that (three seeds at σ₃ = 60: standard deviation 0.41
//! against block errors 0.15–0.25; README "Convergence"), so fitting replicates as separate
//! points with their block errors overstates the confidence and inflates χ².
//!
//! A pooled point of n ≥ 2 runs has
//! * q̄ = the plain mean of the runs' q_max (each run is one realization of equal standing);
//! * s = their sample standard deviation (n − 1 in the denominator);
//! * the block error of the mean √(Σ e_i²)/n (when every run has one);
//! * as its standard error the larger of s/√n and the block error: s/√n already contains the
//!   within-run noise, but from few runs it can come out small by chance, and the block error
//!   is a floor the mean cannot beat (`stderr_source` says which one was used).
//!
//! A single run keeps its block error (`stderr_source: "block"`), which is then a lower bound.

use super::run_dir::RunSummary;

/// Where a point's standard error came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StderrSource {
    /// The block standard error of one run, or the combined block error of the mean where it
    /// exceeds the between-run estimate.
    Block,
    /// The between-run standard deviation over √n.
    BetweenRuns,
    /// None available (a run without `q_max_stderr`, alone or in a pool of runs that agree
    /// exactly).
    Missing,
}

impl StderrSource {
    pub fn as_str(self) -> &'static str {
        match self {
            StderrSource::Block => "block",
            StderrSource::BetweenRuns => "between-runs",
            StderrSource::Missing => "missing",
        }
    }
}

/// One point of the fit: the runs at one σ₃ (one run unless pooled).
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub sigma3: f64,
    pub q_max: f64,
    /// The standard error used in the fit.
    pub stderr: Option<f64>,
    pub source: StderrSource,
    /// The block error of the mean, √(Σ e_i²)/n; `None` if a run has none.
    pub block_stderr: Option<f64>,
    /// Sample standard deviation of the runs' q_max; `None` for a single run.
    pub between_sd: Option<f64>,
    pub runs: Vec<RunSummary>,
}

/// One point per run (`pool = false`), or the runs grouped by exactly equal σ₃ (`pool = true`),
/// in the order of each σ₃'s first run.
pub fn points(runs: &[RunSummary], pool: bool) -> Vec<Point> {
    let mut groups: Vec<Vec<RunSummary>> = Vec::new();
    for r in runs {
        let at = groups
            .iter()
            .position(|g| pool && g[0].triaxial.sigma3 == r.triaxial.sigma3);
        match at {
            Some(k) => groups[k].push(r.clone()),
            None => groups.push(vec![r.clone()]),
        }
    }
    groups.into_iter().map(pooled).collect()
}

fn pooled(runs: Vec<RunSummary>) -> Point {
    let n = runs.len() as f64;
    let sigma3 = runs[0].triaxial.sigma3;
    let q: Vec<f64> = runs.iter().map(|r| r.triaxial.q_max).collect();
    let errs: Option<Vec<f64>> = runs.iter().map(|r| r.triaxial.q_max_stderr).collect();
    if runs.len() == 1 {
        let e = errs.map(|e| e[0]);
        return Point {
            sigma3,
            q_max: q[0],
            stderr: e,
            source: if e.is_some() {
                StderrSource::Block
            } else {
                StderrSource::Missing
            },
            block_stderr: e,
            between_sd: None,
            runs,
        };
    }
    let mean = q.iter().sum::<f64>() / n;
    let sd = (q.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0)).sqrt();
    let block = errs.map(|e| e.iter().map(|x| x * x).sum::<f64>().sqrt() / n);
    let between = sd / n.sqrt();
    let (stderr, source) = match block {
        Some(b) if b >= between => (Some(b), StderrSource::Block),
        _ if between > 0.0 => (Some(between), StderrSource::BetweenRuns),
        _ => (None, StderrSource::Missing),
    };
    Point {
        sigma3,
        q_max: mean,
        stderr,
        source,
        block_stderr: block,
        between_sd: Some(sd),
        runs,
    }
}

/// The relative between-run spread pooled over the points with replicates:
/// √(Σ (n_k − 1) (s_k/q̄_k)² / Σ (n_k − 1)), with its degrees of freedom Σ (n_k − 1);
/// `None` when no point has two runs.
pub fn relative_spread(points: &[Point]) -> Option<(f64, usize)> {
    let mut num = 0.0;
    let mut dof = 0usize;
    for p in points {
        if let Some(sd) = p.between_sd {
            let k = p.runs.len() - 1;
            let rel = sd / p.q_max.abs();
            if rel.is_finite() {
                num += k as f64 * rel * rel;
                dof += k;
            }
        }
    }
    (dof > 0).then(|| ((num / dof as f64).sqrt(), dof))
}
