//! `wetgran bridge --volume V --gap S [--ratio r] [--theta DEG]`: one two-sphere liquid bridge,
//! exact (Young–Laplace) and by Willett's closed form, printed as one JSON object.
//!
//! Units: lengths in the larger radius R1 = 1, r = R2/R1 ≤ 1, γ = 1, so V is in R1³, forces in
//! γR1 and pressures in γ/R1. Output keys:
//!
//! * `exists`: S ≤ the Young–Laplace fold (the rupture gap of a volume-controlled bridge).
//! * `pressure`: ΔP = P_liquid − P_gas (γ/R1), direct Young–Laplace solve; null if `!exists`.
//! * `half_angles_deg`: [δ1, δ2], filling half-angles on sphere 1 (R1) and 2 (r), direct solve;
//!   null if `!exists`.
//! * `force`: attractive force of the same direct solve (contact-line method on sphere 1); null
//!   if `!exists`. No table is built: the command is a calculator for one bridge. (The run-time
//!   law `ExactTable` interpolates the same solutions; its error is in `bridge_table`'s docs.)
//! * `force_willett`: Willett 2000 (c = 1.05, harmonic radius); null when S ≥ Willett's S_c.
//! * `rupture_gap`: the Young–Laplace fold; `rupture_gap_willett`: Willett's S_c.
use crate::step::liquid::laws::lian1993::{self, Options};
use crate::step::liquid::laws::willett2000::{self, RadiusRule, WillettParams};
use anyhow::{bail, Result};
use serde_json::{json, Value};
use std::f64::consts::PI;

#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct Args {
    /// Liquid volume V of the bridge, in R1³ (R1 = larger radius = 1); > 0.
    #[arg(long, allow_hyphen_values = true)]
    pub volume: f64,
    /// Surface gap S between the spheres, in R1; ≥ 0.
    #[arg(long, allow_hyphen_values = true)]
    pub gap: f64,
    /// Radius ratio r = R2/R1, in (0, 1].
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub ratio: f64,
    /// Contact angle θ in degrees, in [0, 90).
    #[arg(long, default_value_t = 5.0, allow_hyphen_values = true)]
    pub theta: f64,
}

fn validate(a: &Args) -> Result<()> {
    if !(a.volume.is_finite() && a.volume > 0.0) {
        bail!(
            "--volume must be a finite number > 0 (in R1^3), got {}",
            a.volume
        );
    }
    if !(a.gap.is_finite() && a.gap >= 0.0) {
        bail!("--gap must be a finite number >= 0 (in R1), got {}", a.gap);
    }
    if !(a.ratio.is_finite() && a.ratio > 0.0 && a.ratio <= 1.0) {
        bail!("--ratio r = R2/R1 must be in (0, 1], got {}", a.ratio);
    }
    if !(a.theta.is_finite() && a.theta >= 0.0 && a.theta < 90.0) {
        bail!("--theta must be in [0, 90) degrees, got {}", a.theta);
    }
    Ok(())
}

/// Computes the JSON object `run` prints.
pub fn compute(a: &Args) -> Result<Value> {
    validate(a)?;
    let theta = a.theta * PI / 180.0;
    let (v, s, r) = (a.volume, a.gap, a.ratio);
    let opts = Options::default();
    let branch = lian1993::stable_branch(v, r, theta, &opts)?;
    let fold = branch.fold.gap;
    let sc_w = willett2000::rupture_gap(v, 1.0, r, theta, RadiusRule::HarmonicMean)?;
    let f_w = if s < sc_w {
        Some(willett2000::force(
            s,
            v,
            1.0,
            r,
            theta,
            1.0,
            WillettParams::default(),
        )?)
    } else {
        None
    };
    let exact = lian1993::solve_on_branch(s, &branch, &opts)?;
    let out = match exact {
        Some(b) => json!({
            "exists": true,
            "pressure": b.pressure,
            "half_angles_deg": [b.delta1 * 180.0 / PI, b.delta2 * 180.0 / PI],
            "force": b.force,
            "force_willett": f_w,
            "rupture_gap": fold,
            "rupture_gap_willett": sc_w,
        }),
        None => json!({
            "exists": false,
            "pressure": null,
            "half_angles_deg": null,
            "force": null,
            "force_willett": f_w,
            "rupture_gap": fold,
            "rupture_gap_willett": sc_w,
        }),
    };
    Ok(out)
}

/// `wetgran bridge`: prints one JSON object on stdout.
pub fn run(args: &Args) -> Result<()> {
    let v = compute(args)?;
    crate::outln!("{v}");
    Ok(())
}
