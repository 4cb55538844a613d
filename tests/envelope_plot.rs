//! `wetgran envelope` (Mohr–Coulomb fit) and `wetgran plot` on synthetic run folders.
mod common;

use clap::Parser;
use common::temp_dir;
use serde_json::Value;
use std::path::{Path, PathBuf};
use wetgran::analysis::envelope::{evaluate, fit, Envelope, ErrorMethod, FitKind};
use wetgran::cli::envelope;
use wetgran::cli::plot;

// ---------------------------------------------------------------------------------------------
// Independent reference calculations (plain normal equations, no centring, std functions)

/// Weighted least squares by Cramer's rule on the raw sums: (a, c, var a, var c, cov).
fn reference_fit(p: &[(f64, f64, f64)], weighted: bool) -> (f64, f64, f64, f64, f64) {
    let w = |e: f64| if weighted { 1.0 / (e * e) } else { 1.0 };
    let (mut s, mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for &(x, y, e) in p {
        let w = w(e);
        s += w;
        sx += w * x;
        sy += w * y;
        sxx += w * x * x;
        sxy += w * x * y;
    }
    let d = s * sxx - sx * sx;
    let a = (s * sxy - sx * sy) / d;
    let c = (sxx * sy - sx * sxy) / d;
    (a, c, s / d, sxx / d, -sx / d)
}

/// Linear error propagation from the data by central finite differences:
/// var f = Σ_i (∂f/∂y_i)² σ_i², with σ_i the given stderrs (or `sigma` for all points).
fn fd_error(p: &[(f64, f64, f64)], sigma: Option<f64>, f: impl Fn(&Envelope) -> f64) -> f64 {
    let mut var = 0.0;
    for i in 0..p.len() {
        let h = 1e-5 * (1.0 + p[i].1.abs());
        let mut up = p.to_vec();
        let mut dn = p.to_vec();
        up[i].1 += h;
        dn[i].1 -= h;
        let d = (f(&fit(&up).unwrap()) - f(&fit(&dn).unwrap())) / (2.0 * h);
        let s = sigma.unwrap_or(p[i].2);
        var += d * d * s * s;
    }
    var.sqrt()
}

/// Reads one quantity off a fit.
type Getter = fn(&Envelope) -> f64;

fn close(x: f64, y: f64, rel: f64) -> bool {
    (x - y).abs() <= rel * (1.0 + y.abs())
}

// ---------------------------------------------------------------------------------------------
// fit()

#[test]
fn fit_recovers_a_line_exactly() {
    let (a, c) = (0.724, 1.75);
    let pts: Vec<_> = [(20.0, 0.3), (40.0, 0.5), (60.0, 0.4), (30.0, 0.2)]
        .iter()
        .map(|&(s, e)| (s, a * s + c, e))
        .collect();
    let e = fit(&pts).unwrap();
    assert_eq!(e.kind, FitKind::Weighted);
    assert_eq!(e.error_method, ErrorMethod::Covariance);
    assert!(close(e.a, a, 1e-13), "a = {}", e.a);
    assert!(close(e.c, c, 1e-12), "c = {}", e.c);
    assert!(e.chi2_per_dof.unwrap() < 1e-20);
    assert!(e.residual_rms < 1e-12);
    assert_eq!((e.n_points, e.dof), (4, 2));

    // Unweighted: residual-based errors vanish on an exact line.
    let pts: Vec<_> = pts.iter().map(|&(s, q, _)| (s, q, f64::NAN)).collect();
    let e = fit(&pts).unwrap();
    assert_eq!(e.kind, FitKind::Unweighted);
    assert_eq!(e.error_method, ErrorMethod::Residuals);
    assert!(close(e.a, a, 1e-13) && close(e.c, c, 1e-12));
    assert!(e.a_err.unwrap() < 1e-12 && e.c_err.unwrap() < 1e-10);
    assert_eq!(e.chi2_per_dof, None);
}

/// Scattered data with unequal errors: weighted and unweighted fits each match the reference
/// normal equations, and differ from each other.
#[test]
fn weighted_and_unweighted_fits_match_reference() {
    let pts = [
        (20.0, 14.9, 0.2),
        (20.0, 14.1, 0.6),
        (40.0, 28.4, 0.4),
        (60.0, 44.0, 1.5),
        (60.0, 42.9, 0.9),
    ];
    let w = fit(&pts).unwrap();
    let (a, c, va, vc, cv) = reference_fit(&pts, true);
    assert_eq!(w.kind, FitKind::Weighted);
    assert!(close(w.a, a, 1e-12) && close(w.c, c, 1e-11), "{w:?}");
    assert!(close(w.a_err.unwrap(), va.sqrt(), 1e-10));
    assert!(close(w.c_err.unwrap(), vc.sqrt(), 1e-10));
    assert!(close(w.cov_ac.unwrap(), cv, 1e-10));
    let chi2: f64 = pts
        .iter()
        .map(|&(x, y, e)| ((y - a * x - c) / e).powi(2))
        .sum();
    assert!(close(w.chi2_per_dof.unwrap(), chi2 / 3.0, 1e-10));

    // One stderr 0: the whole fit becomes unweighted.
    let mut zero = pts;
    zero[2].2 = 0.0;
    let u = fit(&zero).unwrap();
    let (a, c, va, vc, cv) = reference_fit(&zero, false);
    assert_eq!(u.kind, FitKind::Unweighted);
    assert_eq!(u.error_method, ErrorMethod::Residuals);
    assert!(close(u.a, a, 1e-12) && close(u.c, c, 1e-11));
    let rss: f64 = zero.iter().map(|&(x, y, _)| (y - a * x - c).powi(2)).sum();
    let s2 = rss / 3.0;
    assert!(close(u.a_err.unwrap(), (s2 * va).sqrt(), 1e-10));
    assert!(close(u.c_err.unwrap(), (s2 * vc).sqrt(), 1e-10));
    assert!(close(u.cov_ac.unwrap(), s2 * cv, 1e-10));
    assert!((u.a - w.a).abs() > 1e-3, "weights made no difference");
}

/// Errors of a, c, ψ, φ_MC and the Mohr–Coulomb cohesion against finite-difference propagation
/// of the data errors.
#[test]
fn error_propagation_matches_finite_differences() {
    let pts = [
        (20.0, 16.0, 0.3),
        (40.0, 30.1, 0.5),
        (60.0, 45.2, 0.8),
        (50.0, 37.0, 0.4),
    ];
    let e = fit(&pts).unwrap();
    let checks: [(&str, Option<f64>, Getter); 5] = [
        ("a", e.a_err, |e| e.a),
        ("c", e.c_err, |e| e.c),
        ("psi", e.psi_err_deg, |e| e.psi_deg),
        ("phi", e.phi_mc_err_deg, |e| e.phi_mc_deg.unwrap()),
        ("coh", e.mohr_coulomb_cohesion_err, |e| {
            e.mohr_coulomb_cohesion.unwrap()
        }),
    ];
    for (name, got, f) in checks {
        let want = fd_error(&pts, None, f);
        assert!(close(got.unwrap(), want, 1e-6), "{name}: {got:?} vs {want}");
        assert!(want > 0.0);
    }

    // Unweighted: the same propagation with σ² = RSS/(n − 2) for every point.
    let u_pts: Vec<_> = pts.iter().map(|&(s, q, _)| (s, q, 0.0)).collect();
    let u = fit(&u_pts).unwrap();
    let s = (u.residual_rms.powi(2) * 4.0 / 2.0).sqrt();
    let want = fd_error(&u_pts, Some(s), |e| e.mohr_coulomb_cohesion.unwrap());
    assert!(close(u.mohr_coulomb_cohesion_err.unwrap(), want, 1e-6));
    let want = fd_error(&u_pts, Some(s), |e| e.phi_mc_deg.unwrap());
    assert!(close(u.phi_mc_err_deg.unwrap(), want, 1e-6));
}

#[test]
fn paper_slope_gives_psi_35_9_and_phi_mc_15_4() {
    let a = 0.724;
    let pts: Vec<_> = [20.0, 40.0, 60.0]
        .iter()
        .map(|&s| (s, a * s, 0.3))
        .collect();
    let e = fit(&pts).unwrap();
    assert!((e.psi_deg - 35.9).abs() < 0.01, "psi = {}", e.psi_deg);
    let phi = e.phi_mc_deg.unwrap();
    assert!((phi - 15.4).abs() < 0.02, "phi = {phi}");
    // N_φ = (1 + sin φ)/(1 − sin φ) = a + 1 reproduces the slope.
    let s = phi.to_radians().sin();
    assert!(close((1.0 + s) / (1.0 - s) - 1.0, a, 1e-9));
    assert!(e.mohr_coulomb_cohesion.unwrap().abs() < 1e-12);
    // Against std (a different implementation from the crate's libm).
    assert!(close(e.psi_deg, a.atan().to_degrees(), 1e-12));
    assert!(close(phi, (a / (a + 2.0)).asin().to_degrees(), 1e-12));
    // q = (N_φ − 1)σ₃ + 2c√N_φ: a cohesion c_MC shows up as intercept 2 c_MC √(a + 1).
    let pts: Vec<_> = [20.0, 40.0, 60.0]
        .iter()
        .map(|&s| (s, a * s + 2.0 * 1.5 * (a + 1.0_f64).sqrt(), 0.3))
        .collect();
    assert!(close(
        fit(&pts).unwrap().mohr_coulomb_cohesion.unwrap(),
        1.5,
        1e-12
    ));
}

#[test]
fn two_points_and_degenerate_inputs() {
    // Two points with stderrs: errors from the covariance, no χ².
    let e = fit(&[(20.0, 15.0, 0.5), (60.0, 44.0, 0.5)]).unwrap();
    assert_eq!(e.error_method, ErrorMethod::Covariance);
    assert_eq!(e.dof, 0);
    assert_eq!(e.chi2_per_dof, None);
    assert!(close(
        e.a_err.unwrap(),
        (2.0 * 0.25_f64 / (40.0 * 40.0)).sqrt(),
        1e-12
    ));
    // Without stderrs: nothing to estimate errors from.
    let e = fit(&[(20.0, 15.0, f64::NAN), (60.0, 44.0, f64::NAN)]).unwrap();
    assert_eq!(e.error_method, ErrorMethod::None);
    assert_eq!(
        (e.a_err, e.c_err, e.psi_err_deg, e.phi_mc_err_deg),
        (None, None, None, None)
    );
    assert!(close(e.a, 29.0 / 40.0, 1e-14));

    let msg = fit(&[(20.0, 15.0, 0.1), (20.0, 16.0, 0.1)])
        .unwrap_err()
        .to_string();
    assert!(msg.contains("2 distinct sigma3"), "{msg}");
    assert!(fit(&[])
        .unwrap_err()
        .to_string()
        .contains("2 distinct sigma3"));
    assert!(fit(&[(20.0, f64::NAN, 0.1), (40.0, 1.0, 0.1)]).is_err());
    assert!(fit(&[(20.0, 1.0, -0.1), (40.0, 1.0, 0.1)])
        .unwrap_err()
        .to_string()
        .contains("negative"));
    // a ≤ −1: no Mohr–Coulomb angle, but no panic either.
    let e = fit(&[(1.0, 0.0, 0.1), (2.0, -2.0, 0.1)]).unwrap();
    assert_eq!((e.phi_mc_deg, e.mohr_coulomb_cohesion), (None, None));
    assert!(e.psi_deg < -45.0);
}

// ---------------------------------------------------------------------------------------------
// Synthetic run folders

struct Run {
    sigma3: f64,
    q_max: f64,
    stderr: Option<f64>,
    liquid: Option<f64>,
}

fn write_run(root: &Path, name: &str, r: &Run) -> PathBuf {
    let dir = root.join(name);
    std::fs::create_dir_all(&dir).unwrap();
    // Compaction rows (phase 0) without strain values, then the shear phase up to 4 %.
    // A wet run's series also counts its liquid structures.
    let wet = r.liquid.is_some_and(|w| w > 0.0);
    let morph = if wet {
        ",bridges,trimers,pentamers,heptamers,larger_clusters"
    } else {
        ""
    };
    let mut csv = format!("step,time,phase,phi,eps_a,eps_v,sigma1,sigma3,q,z{morph}\n");
    for k in 0..5 {
        let m = if wet { ",0,0,0,0,0" } else { "" };
        csv.push_str(&format!("{k},{},0,0.58,,,,,,5.9{m}\n", k as f64 * 0.1));
    }
    for k in 0..=400 {
        let ea = k as f64 * 1e-4;
        let wiggle = 0.04 * (k as f64 * 0.7).sin() + 0.03 * (k as f64 * 2.3).cos();
        let q = r.q_max * (1.0 - (-ea / 0.004).exp()) * (1.0 + wiggle);
        let lc = r.liquid.unwrap_or(0.0);
        let ev = -0.4 * ea + (40.0 - 0.3 * r.sigma3 + 50.0 * lc) * ea * ea;
        let m = if wet {
            format!(",{},{},{},{},{}", 200 - k / 4, 10 + k / 40, 5, 2, k / 100)
        } else {
            String::new()
        };
        csv.push_str(&format!(
            "{},{},1,0.6,{ea},{ev},{},{},{q},6.1{m}\n",
            5 + k,
            0.5 + k as f64,
            r.sigma3 + q,
            r.sigma3
        ));
    }
    std::fs::write(dir.join("series.csv"), csv).unwrap();
    let mut tri = serde_json::json!({
        "sigma3": r.sigma3, "q_max": r.q_max, "window": [0.015, 0.035], "samples": 200,
    });
    if let Some(e) = r.stderr {
        tri["q_max_stderr"] = e.into();
    }
    if let Some(w) = r.liquid {
        tri["liquid_content"] = w.into();
    }
    let summary = serde_json::json!({ "scenario": "triaxial-test", "steps": 405, "triaxial": tri });
    std::fs::write(dir.join("summary.json"), summary.to_string()).unwrap();
    dir
}

/// Checks the PNG signature and the IHDR width and height.
fn assert_png(path: &Path, w: u32, h: u32) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(b.len() > 24, "{}: too short", path.display());
    assert_eq!(
        &b[..8],
        b"\x89PNG\r\n\x1a\n",
        "{}: not a PNG",
        path.display()
    );
    assert_eq!(&b[12..16], b"IHDR");
    let width = u32::from_be_bytes(b[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(b[20..24].try_into().unwrap());
    assert_eq!((width, height), (w, h), "{}", path.display());
    // A drawn figure (axes, text, curves) compresses to far more than a blank canvas.
    assert!(
        b.len() > 20_000,
        "{}: only {} bytes",
        path.display(),
        b.len()
    );
}

fn dry_and_wet(root: &Path) -> Vec<PathBuf> {
    let mut dirs = Vec::new();
    for (k, &s) in [20.0, 40.0, 60.0].iter().enumerate() {
        let run = Run {
            sigma3: s,
            q_max: 0.724 * s + [0.2, -0.3, 0.1][k],
            stderr: Some([0.3, 0.5, 0.7][k]),
            liquid: None,
        };
        dirs.push(write_run(root, &format!("dry-s{s}"), &run));
        let run = Run {
            sigma3: s,
            q_max: 0.72 * s + 4.0 + [0.1, 0.2, -0.2][k],
            stderr: Some(0.4),
            liquid: Some(0.06),
        };
        dirs.push(write_run(root, &format!("wet-s{s}"), &run));
    }
    dirs
}

#[derive(Parser)]
struct EnvelopeCli {
    #[command(flatten)]
    args: envelope::Args,
}

#[derive(Parser)]
struct PlotCli {
    #[command(flatten)]
    args: plot::Args,
}

#[test]
fn envelope_cli_end_to_end() {
    let root = temp_dir("envelope-cli");
    let dirs = dry_and_wet(&root);
    let json_path = root.join("env.json");
    let png = root.join("env.png");
    let mut argv: Vec<String> = vec!["envelope".into()];
    argv.extend(dirs.iter().map(|d| d.display().to_string()));
    argv.extend(["--out".into(), json_path.display().to_string()]);
    argv.extend(["--plot".into(), png.display().to_string()]);
    let cli = EnvelopeCli::try_parse_from(&argv).unwrap();
    assert_eq!(cli.args.runs, dirs);
    envelope::run(&cli.args).unwrap();

    let doc: Value = serde_json::from_str(&std::fs::read_to_string(&json_path).unwrap()).unwrap();
    let groups = doc["envelopes"].as_array().unwrap();
    assert_eq!(groups.len(), 2, "one group per liquid content");
    let keys = [
        "liquid_content",
        "fit",
        "fit_note",
        "error_method",
        "n_points",
        "dof",
        "a",
        "a_err",
        "c",
        "c_err",
        "cov_ac",
        "chi2_per_dof",
        "psi_deg",
        "psi_err_deg",
        "phi_mc_deg",
        "phi_mc_err_deg",
        "mohr_coulomb_cohesion",
        "mohr_coulomb_cohesion_err",
        "points",
    ];
    for g in groups {
        for k in keys {
            assert!(g.get(k).is_some(), "missing key {k} in {g}");
        }
        assert_eq!(g["fit"], "weighted");
        assert_eq!(g["n_points"], 3);
        assert_eq!(g["points"].as_array().unwrap().len(), 3);
    }
    assert_eq!(groups[0]["liquid_content"], 0.0);
    assert_eq!(groups[1]["liquid_content"], 0.06);
    // The dry group's numbers are those of fit() on the same points.
    let e = fit(&[(20.0, 14.68, 0.3), (40.0, 28.66, 0.5), (60.0, 43.54, 0.7)]).unwrap();
    assert!(close(groups[0]["a"].as_f64().unwrap(), e.a, 1e-12));
    assert!(close(
        groups[0]["phi_mc_err_deg"].as_f64().unwrap(),
        e.phi_mc_err_deg.unwrap(),
        1e-12
    ));
    assert!(groups[1]["c"].as_f64().unwrap() > 3.0, "wet intercept");
    assert_png(&png, 1200, 800);

    // Missing stderr in one run: unweighted, and the note names the run.
    let root2 = temp_dir("envelope-unweighted");
    let mut dirs = Vec::new();
    for (s, e) in [(20.0, Some(0.3)), (40.0, None), (60.0, Some(0.5))] {
        let run = Run {
            sigma3: s,
            q_max: 0.7 * s,
            stderr: e,
            liquid: Some(0.0),
        };
        dirs.push(write_run(&root2, &format!("r{s}"), &run));
    }
    let args = envelope::Args {
        runs: dirs,
        out: None,
        plot: None,
        separate: false,
    };
    let groups = evaluate(&args.runs, false).unwrap();
    assert_eq!(groups.len(), 1);
    let g = envelope::group_json(&groups[0]);
    assert_eq!(g["fit"], "unweighted");
    assert_eq!(g["error_method"], "residuals");
    assert!(
        g["fit_note"]
            .as_str()
            .unwrap()
            .contains("r40 (q_max_stderr missing)"),
        "{g}"
    );
    envelope::run(&args).unwrap();
    // Folders stay behind only when a test fails, for inspection.
    let _ = std::fs::remove_dir_all(&root);
    let _ = std::fs::remove_dir_all(&root2);
}

#[test]
fn plot_cli_end_to_end() {
    let root = temp_dir("plot-cli");
    let dirs = dry_and_wet(&root);
    // One run: the figures go into the run folder.
    let cli = PlotCli::try_parse_from(["plot", dirs[0].to_str().unwrap()]).unwrap();
    assert_eq!(cli.args.out, None);
    plot::run(&cli.args).unwrap();
    assert_png(&dirs[0].join("q_eps.png"), 1200, 800);
    assert_png(&dirs[0].join("epsv_eps.png"), 1200, 800);
    // A dry run has no liquid structures to draw; a wet one has.
    assert!(!dirs[0].join("clusters_eps.png").exists());
    plot::run(&plot::Args {
        runs: vec![dirs[1].clone()],
        out: None,
    })
    .unwrap();
    assert_png(&dirs[1].join("clusters_eps.png"), 1200, 800);
    // Several: --out (created); a long folder name is shortened in the legend.
    let mut dirs = dirs;
    let long = Run {
        sigma3: 30.0,
        q_max: 21.0,
        stderr: None,
        liquid: None,
    };
    dirs.push(write_run(
        &root,
        "triaxial-dry-seed-0001-sigma3-30-a-very-long-folder-name",
        &long,
    ));
    let out = root.join("figs/all");
    let args = plot::Args {
        runs: dirs.clone(),
        out: Some(out.clone()),
    };
    plot::run(&args).unwrap();
    assert_png(&out.join("q_eps.png"), 1200, 800);
    assert_png(&out.join("epsv_eps.png"), 1200, 800);
    // Several without --out.
    let args = plot::Args {
        runs: dirs,
        out: None,
    };
    let msg = plot::run(&args).unwrap_err().to_string();
    assert!(msg.contains("--out"), "{msg}");
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn axis_ranges_and_labels_are_sane() {
    use wetgran::io::plot::{axis_range, fmt_num};
    assert_eq!(
        axis_range([f64::NAN, f64::INFINITY], 0.05, false),
        (0.0, 1.0)
    );
    assert_eq!(axis_range([], 0.05, false), (0.0, 1.0));
    assert_eq!(axis_range([0.0], 0.05, true), (-1.0, 1.0));
    assert_eq!(axis_range([5.0, 5.0], 0.05, false), (4.5, 5.5));
    assert_eq!(axis_range([0.0, 10.0], 0.1, true), (0.0, 11.0));
    assert_eq!(axis_range([-2.0, 8.0], 0.1, false), (-3.0, 9.0));
    let (a, b) = axis_range([-f64::MAX, f64::MAX], 0.1, false);
    assert!(a.is_finite() && b.is_finite() && a < b);
    assert_eq!(fmt_num(100.0 * 0.035), "3.5");
    assert_eq!(fmt_num(-0.0), "0");
    assert_eq!(fmt_num(20.0), "20");
}

fn err_of(r: anyhow::Result<()>) -> String {
    format!("{:#}", r.expect_err("expected an error"))
}

#[test]
fn bad_run_folders_give_one_clear_error() {
    let root = temp_dir("plot-errors");
    let good = Run {
        sigma3: 20.0,
        q_max: 14.0,
        stderr: Some(0.3),
        liquid: None,
    };
    let plot_one = |d: &Path| {
        plot::run(&plot::Args {
            runs: vec![d.to_path_buf()],
            out: Some(root.join("out")),
        })
    };
    let env = |ds: Vec<PathBuf>| {
        envelope::run(&envelope::Args {
            runs: ds,
            out: None,
            plot: None,
            separate: false,
        })
    };

    // Missing series.csv.
    let d = write_run(&root, "no-series", &good);
    std::fs::remove_file(d.join("series.csv")).unwrap();
    let m = err_of(plot_one(&d));
    assert!(
        m.contains("no-series/series.csv") && m.contains("cannot read"),
        "{m}"
    );

    // Missing column.
    let d = write_run(&root, "no-q", &good);
    std::fs::write(d.join("series.csv"), "step,eps_a,eps_v\n0,0.0,0.0\n").unwrap();
    let m = err_of(plot_one(&d));
    assert!(
        m.contains("no-q/series.csv") && m.contains("missing column(s) q"),
        "{m}"
    );

    // Non-numeric value: line number and column.
    let d = write_run(&root, "text", &good);
    std::fs::write(
        d.join("series.csv"),
        "step,eps_a,eps_v,q\n0,0.0,0.0,1.0\n1,0.001,abc,2.0\n",
    )
    .unwrap();
    let m = err_of(plot_one(&d));
    assert!(
        m.contains("text/series.csv: line 3, column \"eps_v\": \"abc\""),
        "{m}"
    );

    // Ragged row.
    let d = write_run(&root, "ragged", &good);
    std::fs::write(d.join("series.csv"), "eps_a,eps_v,q\n0,0,1\n0.1,0\n").unwrap();
    let m = err_of(plot_one(&d));
    assert!(m.contains("ragged/series.csv: line 3: 2 fields"), "{m}");

    // No finite rows.
    let d = write_run(&root, "empty-shear", &good);
    std::fs::write(d.join("series.csv"), "eps_a,eps_v,q\n,,\nnan,0,1\n").unwrap();
    let m = err_of(plot_one(&d));
    assert!(
        m.contains("empty-shear/series.csv: no row has finite"),
        "{m}"
    );

    // No triaxial block; invalid JSON; missing summary.
    let d = write_run(&root, "no-tri", &good);
    std::fs::write(d.join("summary.json"), r#"{"scenario": "x", "steps": 3}"#).unwrap();
    let m = err_of(env(vec![d.clone()]));
    assert!(
        m.contains("no-tri/summary.json: no \"triaxial\" block"),
        "{m}"
    );
    let m = err_of(plot_one(&d));
    assert!(m.contains("no-tri/summary.json"), "{m}");
    std::fs::write(d.join("summary.json"), "{not json").unwrap();
    let m = err_of(env(vec![d.clone()]));
    assert!(m.contains("no-tri/summary.json: not valid JSON"), "{m}");
    std::fs::remove_file(d.join("summary.json")).unwrap();
    let m = err_of(env(vec![d.clone()]));
    assert!(m.contains("no-tri/summary.json: cannot read"), "{m}");

    // q_max null; wrong window.
    let d = write_run(&root, "null-q", &good);
    std::fs::write(
        d.join("summary.json"),
        r#"{"triaxial": {"sigma3": 20, "q_max": null}}"#,
    )
    .unwrap();
    let m = err_of(env(vec![d.clone()]));
    assert!(
        m.contains("null-q/summary.json: triaxial.q_max is missing or null"),
        "{m}"
    );
    std::fs::write(
        d.join("summary.json"),
        r#"{"triaxial": {"sigma3": 20, "q_max": 14, "window": [0.035, 0.015]}}"#,
    )
    .unwrap();
    let m = err_of(env(vec![d.clone()]));
    assert!(m.contains("triaxial.window"), "{m}");

    // One σ3 only: the group and its runs are named.
    let a = write_run(&root, "same-a", &good);
    let b = write_run(&root, "same-b", &good);
    let m = err_of(env(vec![a, b]));
    assert!(
        m.contains("liquid content 0") && m.contains("2 distinct sigma3") && m.contains("same-b"),
        "{m}"
    );

    // A plot file that is not .png is refused before any work.
    let m = err_of(envelope::run(&envelope::Args {
        runs: vec![root.join("does-not-exist")],
        out: None,
        plot: Some(root.join("env.jpg")),
        separate: false,
    }));
    assert!(
        m.contains("env.jpg: a plot file name must end in .png"),
        "{m}"
    );
    assert!(!root.join("env.jpg").exists());
    // clap refuses no run folders at all.
    assert!(EnvelopeCli::try_parse_from(["envelope"]).is_err());
    assert!(PlotCli::try_parse_from(["plot", "--out", "x"]).is_err());
    let _ = std::fs::remove_dir_all(&root);
}

/// Replicates at one σ3 are pooled: mean, between-run standard deviation, and the larger of
/// s/√n and the block error of the mean; the fit is that of fit() on the pooled points.
#[test]
fn envelope_pools_replicates() {
    let root = temp_dir("envelope-replicates");
    let mut dirs = Vec::new();
    let mut add = |name: &str, sigma3: f64, q_max: f64, stderr: f64| {
        let run = Run {
            sigma3,
            q_max,
            stderr: Some(stderr),
            liquid: None,
        };
        dirs.push(write_run(&root, name, &run));
    };
    // σ3 = 60: three seeds spread wider than their block errors (the N = 5000 situation).
    add("s60a", 60.0, 66.0, 0.2);
    add("s20", 20.0, 22.1, 0.06);
    add("s60b", 60.0, 67.0, 0.2);
    // σ3 = 40: two runs that agree better than their block errors.
    add("s40a", 40.0, 44.30, 0.1);
    add("s40b", 40.0, 44.32, 0.1);
    add("s60c", 60.0, 68.0, 0.2);

    let groups = evaluate(&dirs, false).unwrap();
    assert_eq!(groups.len(), 1);
    let g = &groups[0];
    let sig: Vec<f64> = g.points.iter().map(|p| p.sigma3).collect();
    assert_eq!(sig, [60.0, 20.0, 40.0], "order of first appearance");
    let p60 = &g.points[0];
    assert_eq!(p60.runs.len(), 3);
    assert!(close(p60.q_max, 67.0, 1e-15));
    assert!(close(p60.between_sd.unwrap(), 1.0, 1e-14));
    let block60 = (3.0f64 * 0.04).sqrt() / 3.0;
    assert!(close(p60.block_stderr.unwrap(), block60, 1e-14));
    assert!(close(p60.stderr.unwrap(), 1.0 / 3f64.sqrt(), 1e-14));
    assert_eq!(p60.source.as_str(), "between-runs");
    let p40 = &g.points[2];
    assert!(close(p40.q_max, 44.31, 1e-14));
    // s = 0.01·√2, s/√2 = 0.01 < block √0.02/2 ≈ 0.0707.
    assert!(close(p40.stderr.unwrap(), 0.02f64.sqrt() / 2.0, 1e-14));
    assert_eq!(p40.source.as_str(), "block");
    assert_eq!(g.points[1].source.as_str(), "block");
    assert_eq!(g.points[1].stderr, Some(0.06));

    let pooled = [
        (60.0, 67.0, 1.0 / 3f64.sqrt()),
        (20.0, 22.1, 0.06),
        (40.0, 44.31, 0.02f64.sqrt() / 2.0),
    ];
    let e = fit(&pooled).unwrap();
    assert_eq!(g.envelope.n_points, 3);
    assert_eq!(g.envelope.dof, 1);
    assert!(close(g.envelope.a, e.a, 1e-12));
    assert!(close(g.envelope.a_err.unwrap(), e.a_err.unwrap(), 1e-12));
    assert!(close(
        g.envelope.chi2_per_dof.unwrap(),
        e.chi2_per_dof.unwrap(),
        1e-10
    ));

    let v = envelope::group_json(g);
    assert_eq!(v["replicates"], "pooled");
    assert_eq!(v["points"][0]["n_runs"], 3);
    assert_eq!(v["points"][0]["runs"].as_array().unwrap().len(), 3);
    assert_eq!(v["points"][0]["stderr_source"], "between-runs");
    assert!(v["points"][1]["run"].as_str().unwrap().ends_with("s20"));
    // Pooled relative spread: √((2 (1/67)² + 1 (0.01√2/44.31)²)/3), 3 degrees of freedom
    // (44.32 − 44.30 is 0.02 to ~1e-13 in binary).
    let rel = ((2.0 * (1.0f64 / 67.0).powi(2) + (0.02 / 2f64.sqrt() / 44.31).powi(2)) / 3.0).sqrt();
    assert!(close(
        v["between_run_relative_sd"].as_f64().unwrap(),
        rel,
        1e-9
    ));
    assert_eq!(v["between_run_dof"], 3);
    assert!(v["replicate_note"].as_str().unwrap().contains("1 point(s)"));

    // --separate: the six runs with their block errors, as before pooling existed.
    let sep = evaluate(&dirs, true).unwrap();
    let raw = [
        (60.0, 66.0, 0.2),
        (20.0, 22.1, 0.06),
        (60.0, 67.0, 0.2),
        (40.0, 44.30, 0.1),
        (40.0, 44.32, 0.1),
        (60.0, 68.0, 0.2),
    ];
    let e = fit(&raw).unwrap();
    assert_eq!(sep[0].envelope.n_points, 6);
    assert!(close(sep[0].envelope.a, e.a, 1e-12));
    assert!(
        sep[0].envelope.chi2_per_dof.unwrap() > 5.0 * g.envelope.chi2_per_dof.unwrap(),
        "block errors alone make the replicate scatter look significant"
    );
    assert_eq!(
        envelope::group_json(&sep[0])["between_run_dof"],
        Value::Null
    );
    let _ = std::fs::remove_dir_all(&root);
}
