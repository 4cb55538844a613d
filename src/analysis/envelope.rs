//! The Mohr–Coulomb envelope of triaxial runs, as the paper does it (contact_dynamics.md §9.6).
//!
//! Each run folder's `summary.json` gives one point (σ₃, q_max, q_max_stderr) from its
//! `triaxial` block. Runs are grouped by `liquid_content` (absent = 0) and each group is fitted
//! by q_max = a σ₃ + c:
//!
//! * **weighted** least squares with weights 1/stderr² when every point has a stderr > 0; the
//!   standard errors of a and c come from the covariance matrix (Σ w xxᵀ)⁻¹, i.e. from the
//!   given stderrs alone (`error_method: "covariance"`); `chi2_per_dof` = χ²/(n − 2) tells
//!   whether the scatter agrees with them (null with 2 points, which leave no degree of freedom);
//! * **unweighted** otherwise (a stderr that is 0 or missing, said in `fit_note`); the standard
//!   errors use the residual variance s² = RSS/(n − 2) (`error_method: "residuals"`). With two
//!   points and no stderrs nothing is left to estimate them from: the errors are null and
//!   `error_method` is `"none"`.
//!
//! Derived, with errors propagated to first order (including cov(a, c)):
//!
//! * `psi_deg` = atan(a), the paper's angle (its 35.9° is a = 0.724);
//! * `phi_mc_deg` = asin(a/(a + 2)), the proper Mohr–Coulomb friction angle: q = (N_φ − 1) σ₃ +
//!   2 c_MC √N_φ with N_φ = (1 + sin φ)/(1 − sin φ) = a + 1; null when a ≤ −1;
//! * `mohr_coulomb_cohesion` = c/(2√N_φ) = c/(2√(a + 1)).
//!
//! Runs of one group at the same σ₃ are replicates (other seeds or packings): by default they are
//! pooled into one point whose error includes the between-run spread (see
//! [`super::replicates`]); with `separate` every run is its own point with its block error.
use super::replicates::{self, Point};
use super::run_dir::{read_summary, RunSummary};
use crate::math;
use anyhow::{anyhow, bail, Result};
use std::path::PathBuf;

/// How the line was fitted.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FitKind {
    /// Weights 1/stderr².
    Weighted,
    /// Equal weights (some stderr was 0 or missing).
    Unweighted,
}

/// Where the standard errors of a and c come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorMethod {
    /// From the covariance matrix of the weighted fit, i.e. from the given stderrs.
    Covariance,
    /// From the residual variance RSS/(n − 2) of an unweighted fit.
    Residuals,
    /// Not estimable (two points, no stderrs).
    None,
}

impl FitKind {
    pub fn as_str(self) -> &'static str {
        match self {
            FitKind::Weighted => "weighted",
            FitKind::Unweighted => "unweighted",
        }
    }
}

impl ErrorMethod {
    pub fn as_str(self) -> &'static str {
        match self {
            ErrorMethod::Covariance => "covariance",
            ErrorMethod::Residuals => "residuals",
            ErrorMethod::None => "none",
        }
    }
}

/// The fitted envelope q_max = a σ₃ + c and the angles derived from it. Errors are one standard
/// error; `None` where they cannot be estimated (see [`ErrorMethod::None`]) or the quantity is
/// undefined.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope {
    pub kind: FitKind,
    pub error_method: ErrorMethod,
    pub n_points: usize,
    pub dof: usize,
    pub a: f64,
    pub c: f64,
    pub a_err: Option<f64>,
    pub c_err: Option<f64>,
    pub cov_ac: Option<f64>,
    /// χ²/(n − 2) of a weighted fit; `None` for unweighted fits or n = 2.
    pub chi2_per_dof: Option<f64>,
    /// Root mean square of the residuals q_max − (a σ₃ + c).
    pub residual_rms: f64,
    pub psi_deg: f64,
    pub psi_err_deg: Option<f64>,
    /// `None` when a ≤ −1 (no real angle).
    pub phi_mc_deg: Option<f64>,
    pub phi_mc_err_deg: Option<f64>,
    pub mohr_coulomb_cohesion: Option<f64>,
    pub mohr_coulomb_cohesion_err: Option<f64>,
}

fn deg(rad: f64) -> f64 {
    rad * (180.0 / std::f64::consts::PI)
}

/// The error of f(a, c) from its gradient (ga, gc) and the covariance of (a, c).
fn propagate(ga: f64, gc: f64, var_a: f64, var_c: f64, cov: f64) -> f64 {
    let v = ga * ga * var_a + gc * gc * var_c + 2.0 * ga * gc * cov;
    v.max(0.0).sqrt()
}

/// Fits q_max = a σ₃ + c to `points` = (σ₃, q_max, stderr of q_max). A stderr that is 0 or not
/// finite (use NaN for "missing") makes the fit unweighted. Errors: fewer than 2 distinct σ₃,
/// non-finite σ₃ or q_max, or a negative stderr.
pub fn fit(points: &[(f64, f64, f64)]) -> Result<Envelope> {
    for (k, &(s, q, e)) in points.iter().enumerate() {
        if !(s.is_finite() && q.is_finite()) {
            bail!(
                "point {}: sigma3 = {s} and q_max = {q} must be finite",
                k + 1
            );
        }
        if e < 0.0 {
            bail!("point {}: negative stderr {e}", k + 1);
        }
    }
    let mut distinct: Vec<f64> = points.iter().map(|p| p.0).collect();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    if distinct.len() < 2 {
        bail!(
            "a straight-line fit needs at least 2 distinct sigma3 values, got {} point(s) at {} distinct value(s)",
            points.len(),
            distinct.len()
        );
    }
    let n = points.len();
    let weighted = points.iter().all(|p| p.2.is_finite() && p.2 > 0.0);
    let w = |e: f64| if weighted { 1.0 / (e * e) } else { 1.0 };
    // Centred sums (numerically stable): x̄ and ȳ are weighted means.
    let sw: f64 = points.iter().map(|p| w(p.2)).sum();
    let xm = points.iter().map(|p| w(p.2) * p.0).sum::<f64>() / sw;
    let ym = points.iter().map(|p| w(p.2) * p.1).sum::<f64>() / sw;
    let sxx: f64 = points
        .iter()
        .map(|p| w(p.2) * (p.0 - xm) * (p.0 - xm))
        .sum();
    let sxy: f64 = points
        .iter()
        .map(|p| w(p.2) * (p.0 - xm) * (p.1 - ym))
        .sum();
    if !(sxx > 0.0 && sxx.is_finite() && sw.is_finite()) {
        bail!("the sigma3 values are too close together (or the weights too extreme) for a fit");
    }
    let a = sxy / sxx;
    let c = ym - a * xm;
    let resid: Vec<f64> = points.iter().map(|p| p.1 - (a * p.0 + c)).collect();
    let rss: f64 = resid.iter().map(|r| r * r).sum();
    let chi2: f64 = points.iter().zip(&resid).map(|(p, r)| w(p.2) * r * r).sum();
    let dof = n - 2;
    // Covariance of (a, c) for unit-variance-scaled weights: var a = 1/Sxx, var c = 1/Sw + x̄²/Sxx,
    // cov = −x̄/Sxx; multiplied by s² for the residual estimate.
    let (kind, method, scale) = if weighted {
        (FitKind::Weighted, ErrorMethod::Covariance, Some(1.0))
    } else if dof > 0 {
        (
            FitKind::Unweighted,
            ErrorMethod::Residuals,
            Some(rss / dof as f64),
        )
    } else {
        (FitKind::Unweighted, ErrorMethod::None, None)
    };
    let cov = scale.map(|s2| (s2 / sxx, s2 * (1.0 / sw + xm * xm / sxx), -s2 * xm / sxx));
    let chi2_per_dof = (weighted && dof > 0).then(|| chi2 / dof as f64);

    let psi_deg = deg(math::atan(a));
    // dψ/da = 1/(1 + a²)
    let psi_err_deg = cov.map(|(va, _, _)| deg(va.sqrt() / (1.0 + a * a)));
    let (phi_mc_deg, phi_mc_err_deg, coh, coh_err) = if a > -1.0 {
        let n_phi = a + 1.0;
        let phi = deg(math::asin(a / (a + 2.0)));
        // dφ/da = 1/((a + 2)√(a + 1))
        let phi_err = cov.map(|(va, _, _)| deg(va.sqrt() / ((a + 2.0) * n_phi.sqrt())));
        let coh = c / (2.0 * n_phi.sqrt());
        // ∂/∂c = 1/(2√N), ∂/∂a = −c/(4 N^{3/2})
        let gc = 1.0 / (2.0 * n_phi.sqrt());
        let ga = -c / (4.0 * n_phi * n_phi.sqrt());
        let coh_err = cov.map(|(va, vc, cv)| propagate(ga, gc, va, vc, cv));
        (Some(phi), phi_err, Some(coh), coh_err)
    } else {
        (None, None, None, None)
    };
    Ok(Envelope {
        kind,
        error_method: method,
        n_points: n,
        dof,
        a,
        c,
        a_err: cov.map(|v| v.0.sqrt()),
        c_err: cov.map(|v| v.1.sqrt()),
        cov_ac: cov.map(|v| v.2),
        chi2_per_dof,
        residual_rms: (rss / n as f64).sqrt(),
        psi_deg,
        psi_err_deg,
        phi_mc_deg,
        phi_mc_err_deg,
        mohr_coulomb_cohesion: coh,
        mohr_coulomb_cohesion_err: coh_err,
    })
}

/// The runs of one liquid content, as fitted points, and their fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Group {
    pub liquid_content: f64,
    /// One per σ₃ when pooled, one per run otherwise (in the order given).
    pub points: Vec<Point>,
    pub pooled: bool,
    pub envelope: Envelope,
    /// Why the fit is unweighted, if it is.
    pub note: String,
}

/// Reads the runs' summaries, groups them by liquid content (ascending), pools replicates at one
/// σ₃ unless `separate`, and fits each group.
pub fn evaluate(runs: &[PathBuf], separate: bool) -> Result<Vec<Group>> {
    if runs.is_empty() {
        bail!("no run folders given");
    }
    let mut all = runs
        .iter()
        .map(|d| read_summary(d))
        .collect::<Result<Vec<_>>>()?;
    // Stable sort: within a group the runs keep the order given.
    all.sort_by(|x, y| {
        x.triaxial
            .liquid_content
            .total_cmp(&y.triaxial.liquid_content)
    });
    let mut groups: Vec<Vec<RunSummary>> = Vec::new();
    for r in all {
        match groups.last_mut() {
            Some(g) if g[0].triaxial.liquid_content == r.triaxial.liquid_content => g.push(r),
            _ => groups.push(vec![r]),
        }
    }
    groups
        .into_iter()
        .map(|runs| {
            let lc = runs[0].triaxial.liquid_content;
            let points = replicates::points(&runs, !separate);
            let pts: Vec<(f64, f64, f64)> = points
                .iter()
                .map(|p| (p.sigma3, p.q_max, p.stderr.unwrap_or(f64::NAN)))
                .collect();
            let envelope = fit(&pts).map_err(|e| {
                let names: Vec<String> = runs.iter().map(|r| r.dir.display().to_string()).collect();
                anyhow!("liquid content {lc}: {e} (runs: {})", names.join(" "))
            })?;
            let note = match envelope.kind {
                FitKind::Weighted => "weights 1/q_max_stderr^2".to_string(),
                FitKind::Unweighted => {
                    let bad: Vec<String> = points
                        .iter()
                        .filter(|p| !p.stderr.is_some_and(|e| e > 0.0))
                        .flat_map(|p| &p.runs)
                        .map(|r| {
                            let why = match r.triaxial.q_max_stderr {
                                Some(_) => "0",
                                None => "missing",
                            };
                            format!("{} (q_max_stderr {why})", r.dir.display())
                        })
                        .collect();
                    format!("unweighted: no usable q_max_stderr in {}", bad.join(", "))
                }
            };
            Ok(Group {
                liquid_content: lc,
                points,
                pooled: !separate,
                envelope,
                note,
            })
        })
        .collect()
}
