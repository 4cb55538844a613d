//! `wetgran plot RUN_DIR... [--out DIR]`: stress–strain figures of triaxial runs.
//!
//! Writes two 1200×800 PNGs into the output folder (default: the run folder when one run is
//! given; `--out` is required for several, and is created if missing):
//!
//! * `q_eps.png`: deviatoric stress q = σ₁ − σ₃ against axial strain ε_A (in %), one curve per
//!   run, the q_max averaging window shaded and each run's q_max drawn as a dashed level over it;
//! * `epsv_eps.png`: volumetric strain ε_V (in %) against ε_A (in %);
//! * `clusters_eps.png` (wet runs whose series has the morphology columns): the number of
//!   isolated bridges, trimers, pentamers, heptamers and larger clusters against ε_A (in %).
//!
//! Every row of `series.csv` with finite `eps_a` and `q` (resp. `eps_v`) is plotted; σ₃ in the
//! legend and the window come from `summary.json`'s `triaxial` block. The written paths are
//! printed one per line.
use crate::analysis::columns::{EPS_A, EPS_V, PHASE, Q};
use crate::analysis::run_dir::{read_series, read_summary, run_name, Series, DEFAULT_WINDOW};
use crate::io::plot::{fmt_num, line_chart, Curve, LineChart};
use anyhow::{anyhow, bail, Result};
use std::path::PathBuf;

#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct Args {
    /// Run folders of triaxial runs (each with series.csv and summary.json).
    #[arg(required = true)]
    pub runs: Vec<PathBuf>,
    /// Output folder for q_eps.png and epsv_eps.png (default: the run folder; required with
    /// several runs).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// File names written into the output folder.
pub const Q_PLOT: &str = "q_eps.png";
pub const EPSV_PLOT: &str = "epsv_eps.png";
pub const CLUSTERS_PLOT: &str = "clusters_eps.png";

/// The morphology columns and their legend names.
const MORPHOLOGY: [(&str, &str); 5] = [
    ("bridges", "isolated bridges"),
    ("trimers", "trimers"),
    ("pentamers", "pentamers"),
    ("heptamers", "heptamers"),
    ("larger_clusters", "larger clusters"),
];

struct RunCurves {
    label: String,
    q: Vec<(f64, f64)>,
    epsv: Vec<(f64, f64)>,
    window: (f64, f64),
    q_max: f64,
    /// Counts per morphology against ε_A (%), when the series has them.
    morphology: Vec<(&'static str, Vec<(f64, f64)>)>,
}

/// Index of the triaxial shear phase in the run's resolved scenario (the `phase` column of
/// series.csv counts the scenario's phases).
fn shear_phase_index(dir: &std::path::Path) -> Option<usize> {
    let sc = crate::scenario::Scenario::load(&dir.join("scenario.resolved.toml")).ok()?;
    let name = &sc.triaxial.as_ref()?.shear_phase;
    sc.phases.iter().position(|p| &p.name == name)
}

fn load(dir: &std::path::Path) -> Result<RunCurves> {
    let summary = read_summary(dir)?;
    let path = dir.join("series.csv");
    let s: Series = read_series(&path, &[EPS_A, EPS_V, Q])?;
    // Only the shear phase: ε_A, ε_V are measured from the start of the current phase, so the
    // rows of earlier phases (compaction) would draw meaningless strains.
    let shear = shear_phase_index(dir);
    // Older or hand-made series may lack the phase column: then every row is drawn.
    let phases = read_series(&path, &[PHASE]).ok();
    let phase: Option<&[f64]> = phases.as_ref().and_then(|p| p.column(PHASE).ok());
    let keep = |k: usize| match (shear, phase) {
        (Some(i), Some(ph)) => ph[k] == i as f64,
        _ => true,
    };
    let pairs = |x: &str, y: &str, sx: f64, sy: f64| -> Result<Vec<(f64, f64)>> {
        let (xs, ys) = (s.column(x)?, s.column(y)?);
        Ok((0..xs.len())
            .filter(|&k| keep(k) && xs[k].is_finite() && ys[k].is_finite())
            .map(|k| (sx * xs[k], sy * ys[k]))
            .collect())
    };
    let q = pairs(EPS_A, Q, 100.0, 1.0)?;
    if q.is_empty() {
        bail!(
            "{}: no row has finite eps_a and q values (no shear phase recorded?)",
            path.display()
        );
    }
    let epsv = pairs(EPS_A, EPS_V, 100.0, 100.0)?;
    let names: Vec<&str> = MORPHOLOGY.iter().map(|m| m.0).collect();
    let morphology = match read_series(&path, &names) {
        Ok(m) => {
            let mut out = Vec::new();
            for (col, label) in MORPHOLOGY {
                let (xs, ys) = (s.column(EPS_A)?, m.column(col)?);
                let pts = (0..xs.len().min(ys.len()))
                    .filter(|&k| keep(k) && xs[k].is_finite() && ys[k].is_finite())
                    .map(|k| (100.0 * xs[k], ys[k]))
                    .collect();
                out.push((label, pts));
            }
            out
        }
        Err(_) => Vec::new(),
    };
    let t = &summary.triaxial;
    Ok(RunCurves {
        label: format!("{}\nσ₃ = {}", run_name(dir), fmt_num(t.sigma3)),
        q,
        epsv,
        window: t.window.unwrap_or(DEFAULT_WINDOW),
        q_max: t.q_max,
        morphology,
    })
}

pub fn run(args: &Args) -> Result<()> {
    let out = match (&args.out, args.runs.as_slice()) {
        (Some(o), _) => o.clone(),
        (None, [one]) => one.clone(),
        (None, []) => bail!("no run folders given"),
        (None, _) => bail!("--out DIR is required when plotting several runs"),
    };
    let runs = args
        .runs
        .iter()
        .map(|d| load(d))
        .collect::<Result<Vec<_>>>()?;
    std::fs::create_dir_all(&out)
        .map_err(|e| anyhow!("{}: cannot create the output folder: {e}", out.display()))?;

    let mut bands: Vec<(f64, f64)> = Vec::new();
    for r in &runs {
        let b = (100.0 * r.window.0, 100.0 * r.window.1);
        if !bands.contains(&b) {
            bands.push(b);
        }
    }
    let band_label = match bands.as_slice() {
        [(lo, hi)] => format!("q_max window\nε_A = {}–{} %", fmt_num(*lo), fmt_num(*hi)),
        _ => "q_max windows".to_string(),
    };
    let q_chart = LineChart {
        title: "Deviatoric stress vs axial strain".to_string(),
        x_label: "axial strain ε_A [%]".to_string(),
        y_label: "deviatoric stress q = σ₁ − σ₃ [u_p]".to_string(),
        curves: runs
            .iter()
            .map(|r| Curve {
                label: r.label.clone(),
                points: r.q.clone(),
                level: Some((100.0 * r.window.0, 100.0 * r.window.1, r.q_max)),
            })
            .collect(),
        bands,
        band_label,
        level_label: "q_max (window mean)".to_string(),
        include_zero: true,
    };
    let epsv_chart = LineChart {
        title: "Volumetric strain vs axial strain".to_string(),
        x_label: "axial strain ε_A [%]".to_string(),
        y_label: "volumetric strain ε_V [%]".to_string(),
        curves: runs
            .iter()
            .map(|r| Curve {
                label: r.label.clone(),
                points: r.epsv.clone(),
                level: None,
            })
            .collect(),
        bands: Vec::new(),
        band_label: String::new(),
        level_label: String::new(),
        include_zero: true,
    };
    let q_path = out.join(Q_PLOT);
    line_chart(&q_path, &q_chart)?;
    crate::outln!("{}", q_path.display());
    let v_path = out.join(EPSV_PLOT);
    line_chart(&v_path, &epsv_chart)?;
    crate::outln!("{}", v_path.display());
    if runs.iter().any(|r| !r.morphology.is_empty()) {
        let several = runs.len() > 1;
        let curves = runs
            .iter()
            .flat_map(|r| {
                r.morphology.iter().map(move |(label, pts)| Curve {
                    label: if several {
                        format!("{}: {label}", r.label.lines().next().unwrap_or(""))
                    } else {
                        label.to_string()
                    },
                    points: pts.clone(),
                    level: None,
                })
            })
            .collect();
        let chart = LineChart {
            title: "Liquid structures vs axial strain".to_string(),
            x_label: "axial strain ε_A [%]".to_string(),
            y_label: "number of structures".to_string(),
            curves,
            bands: Vec::new(),
            band_label: String::new(),
            level_label: String::new(),
            include_zero: true,
        };
        let c_path = out.join(CLUSTERS_PLOT);
        line_chart(&c_path, &chart)?;
        crate::outln!("{}", c_path.display());
    }
    Ok(())
}
