//! `wetgran envelope RUN_DIR... [--out FILE.json] [--plot FILE.png]`: the Mohr–Coulomb
//! envelope of triaxial runs (the fit, its grouping by liquid content and the pooling of
//! replicates are in [`crate::analysis::envelope`]).
//!
//! Standard output gets one compact JSON object per group (one line each, ascending liquid
//! content); `--out` gets `{"envelopes": [...]}` (pretty-printed); `--plot` a PNG with the
//! points, their error bars and the fitted lines.
use crate::analysis::envelope::{evaluate, ErrorMethod, Group};
use crate::analysis::replicates::{self, Point};
use crate::analysis::run_dir::RunSummary;
use crate::io::plot::{check_png_path, envelope_chart, fmt_num, EnvelopeSeries};
use anyhow::{anyhow, Result};
use serde_json::{json, Value};
use std::path::PathBuf;

#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct Args {
    /// Run folders of finished triaxial runs (each with summary.json holding a "triaxial" block).
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Also write the result as one JSON document to this file.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Draw q_max against σ3 with the fitted line(s) into this PNG file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Fit runs at the same σ3 as separate points with their block errors, instead of pooling
    /// them into one point whose error includes the run-to-run spread.
    #[arg(long)]
    pub separate: bool,
}

fn run_json(r: &RunSummary) -> Value {
    json!({
        "run": r.dir.display().to_string(),
        "scenario": r.scenario,
        "q_max": r.triaxial.q_max,
        "q_max_stderr": r.triaxial.q_max_stderr,
    })
}

/// One fitted point: a single run keeps the keys `run` and `scenario`; a pool lists its runs.
fn point_json(p: &Point) -> Value {
    let mut v = json!({
        "sigma3": p.sigma3,
        "q_max": p.q_max,
        "q_max_stderr": p.stderr,
        "stderr_source": p.source.as_str(),
        "n_runs": p.runs.len(),
    });
    let o = v.as_object_mut().expect("object");
    if let [r] = p.runs.as_slice() {
        o.insert("run".into(), json!(r.dir.display().to_string()));
        o.insert("scenario".into(), json!(r.scenario));
    } else {
        o.insert("between_run_sd".into(), json!(p.between_sd));
        o.insert("block_stderr".into(), json!(p.block_stderr));
        o.insert(
            "runs".into(),
            Value::Array(p.runs.iter().map(run_json).collect()),
        );
    }
    v
}

/// One group as a JSON object (the keys are documented in [`crate::analysis::envelope`]).
pub fn group_json(g: &Group) -> Value {
    let e = &g.envelope;
    let error_note = match e.error_method {
        ErrorMethod::Covariance => "from the covariance of the weighted fit (the given stderrs)",
        ErrorMethod::Residuals => "from the residual variance RSS/(n-2)",
        ErrorMethod::None => "not estimable: 2 points without stderrs leave no degree of freedom",
    };
    let points: Vec<Value> = g.points.iter().map(point_json).collect();
    let spread = replicates::relative_spread(&g.points);
    let singles = g.points.iter().filter(|p| p.runs.len() == 1).count();
    let replicate_note = match (g.pooled, singles) {
        (false, _) => "separate: every run is a point with its block standard error".to_string(),
        (true, 0) => "pooled: every point's error includes the between-run spread".to_string(),
        (true, k) => format!(
            "pooled; {k} point(s) from a single run carry only its block standard error, \
             which understates the run-to-run spread"
        ),
    };
    json!({
        "liquid_content": g.liquid_content,
        "fit": e.kind.as_str(),
        "fit_note": g.note,
        "error_method": e.error_method.as_str(),
        "error_note": error_note,
        "n_points": e.n_points,
        "dof": e.dof,
        "a": e.a,
        "a_err": e.a_err,
        "c": e.c,
        "c_err": e.c_err,
        "cov_ac": e.cov_ac,
        "chi2_per_dof": e.chi2_per_dof,
        "residual_rms": e.residual_rms,
        "psi_deg": e.psi_deg,
        "psi_err_deg": e.psi_err_deg,
        "phi_mc_deg": e.phi_mc_deg,
        "phi_mc_err_deg": e.phi_mc_err_deg,
        "mohr_coulomb_cohesion": e.mohr_coulomb_cohesion,
        "mohr_coulomb_cohesion_err": e.mohr_coulomb_cohesion_err,
        "replicates": if g.pooled { "pooled" } else { "separate" },
        "replicate_note": replicate_note,
        "between_run_relative_sd": spread.map(|s| s.0),
        "between_run_dof": spread.map(|s| s.1),
        "points": points,
    })
}

/// Draws the groups' points and lines into `path`.
pub fn plot(path: &std::path::Path, groups: &[Group]) -> Result<()> {
    let series: Vec<EnvelopeSeries> = groups
        .iter()
        .map(|g| {
            let e = &g.envelope;
            let sign = if e.c < 0.0 { '−' } else { '+' };
            EnvelopeSeries {
                label: format!(
                    "W = {}\nq = {:.3} σ₃ {sign} {:.2}\nψ = {:.1}°, φ_MC = {}",
                    fmt_num(g.liquid_content),
                    e.a,
                    e.c.abs(),
                    e.psi_deg,
                    e.phi_mc_deg
                        .map_or_else(|| "n/a".to_string(), |p| format!("{p:.1}°"))
                ),
                points: g
                    .points
                    .iter()
                    .map(|p| (p.sigma3, p.q_max, p.stderr))
                    .collect(),
                line: (e.a, e.c),
            }
        })
        .collect();
    envelope_chart(path, "Mohr–Coulomb envelope: q_max = a σ₃ + c", &series)
}

pub fn run(args: &Args) -> Result<()> {
    // Check output names before any work.
    if let Some(p) = &args.plot {
        check_png_path(p)?;
    }
    let groups = evaluate(&args.runs, args.separate)?;
    let values: Vec<Value> = groups.iter().map(group_json).collect();
    for v in &values {
        crate::outln!("{v}");
    }
    if let Some(out) = &args.out {
        let doc = json!({ "envelopes": values });
        let text = serde_json::to_string_pretty(&doc)?;
        std::fs::write(out, text + "\n")
            .map_err(|e| anyhow!("{}: cannot write: {e}", out.display()))?;
    }
    if let Some(p) = &args.plot {
        plot(p, &groups)?;
    }
    Ok(())
}
