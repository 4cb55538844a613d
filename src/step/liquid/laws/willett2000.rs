//! Willett et al. 2000: closed-form capillary force and rupture distance of a pendular liquid
//! bridge between two spheres.
//!
//! **Source.** C. D. Willett, M. J. Adams, S. A. Johnson, J. P. K. Seville, "Capillary bridges
//! between two spherical bodies", Langmuir 16, 9396 (2000): the simple closed form, their eq. (12),
//! `F* = cos θ / (1 + 2.1 S⁺ + 10 S⁺²)` with `S⁺ = (S/2)·√(R/V)`, and the rupture distance.
//! The seed (Melnikov, Wittel, Herrmann 2016, Eq. 1 and criterion d3) uses both; see
//! `shared/physics/liquid_model.md` §1.1 and §3.1.
//!
//! **Equations** (S = full surface separation, V = bridge volume, θ = contact angle):
//!
//! ```text
//! F   = 2π R γ cos θ / (1 + c·S·√(R/V) + 2.5·S²·R/V)        attractive, along the centre line
//! S_c = (1 + θ/2)·(V*^(1/3) + V*^(2/3)/10)·R,   V* = V/R³   (θ in rad)
//! ```
//!
//! * `c = 1.05` ([`WillettCoefficient::Willett2000`], default): eq. (12) written in the full
//!   separation S; the quadratic coefficient 2.5 only matches that form, which forces 1.05.
//!   YADE, MercuryDPM and `dirt_granular` use it. The brief tags this default \[PROPOSED\].
//! * `c = 0.5` ([`WillettCoefficient::PaperPrinted`]): the seed's printed Eq. 1 (a typo, kept
//!   as a named option to reproduce the paper literally).
//!
//! **Units.** Any consistent set; the simulator uses R1 = 1 (larger grain), γ = 1, so forces are in
//! γR1, volumes in R1³, lengths in R1. θ in radians.
//!
//! **Validity.** Pendular bridges, small contact angles, V* ≲ 0.1 (Willett fitted 1e-4 … 0.1),
//! S from 0 to S_c. The force is finite at S = 0 (2πRγ cos θ, independent of V). Compared with
//! the exact Young–Laplace bridge (liquid_model.md §10.2) it is 2–15 % off, worst at contact
//! (+13 % at V = 0.1) and near rupture. The function returns the formula value for any S ≥ 0;
//! whether the bridge still exists (S < S_c) is the caller's decision (criterion d3).
//!
//! **Choice where the source is silent: unequal radii.** Willett's closed forms for unequal spheres
//! were not available to us. Both the force and S_c use the equal-sphere formulas with an
//! effective radius R* ([`RadiusRule`]): the harmonic mean `R* = 2 R1 R2 / (R1 + R2)` (Derjaguin
//! radius, as YADE and MercuryDPM do) by default \[PROPOSED\], the geometric mean `√(R1 R2)` as an
//! alternative. For S_c that means `S_c = (1 + θ/2)(V^(1/3) + V^(2/3)/(10 R*))`. For equal spheres
//! every rule gives R* = R. The seed's packings are monodisperse.
use super::{check_gap, check_theta, check_volume, BridgeError};
use crate::math::{cbrt, cos};
use std::f64::consts::PI;

/// The linear coefficient `c` of the force denominator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WillettCoefficient {
    /// c = 1.05: Willett et al. 2000 eq. (12) in the full separation (default).
    #[default]
    Willett2000,
    /// c = 0.5: the coefficient printed in the seed paper's Eq. 1 (seed-literal).
    PaperPrinted,
}

impl WillettCoefficient {
    pub fn value(self) -> f64 {
        match self {
            WillettCoefficient::Willett2000 => 1.05,
            WillettCoefficient::PaperPrinted => 0.5,
        }
    }
}

/// How two radii are combined into the single radius of the equal-sphere formulas.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum RadiusRule {
    /// R* = 2 R1 R2 / (R1 + R2) [PROPOSED default].
    #[default]
    HarmonicMean,
    /// R* = √(R1 R2).
    GeometricMean,
}

impl RadiusRule {
    /// The effective radius of two spheres (both > 0, finite).
    pub fn effective(self, r1: f64, r2: f64) -> Result<f64, BridgeError> {
        for x in [r1, r2] {
            if !(x.is_finite() && x > 0.0) {
                return Err(BridgeError::InvalidRadius(x));
            }
        }
        Ok(match self {
            RadiusRule::HarmonicMean => 2.0 * r1 * r2 / (r1 + r2),
            RadiusRule::GeometricMean => (r1 * r2).sqrt(),
        })
    }
}

/// Willett-law settings.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct WillettParams {
    pub coefficient: WillettCoefficient,
    pub radius_rule: RadiusRule,
}

/// Capillary force magnitude (attractive, ≥ 0) between spheres of radii `r1`, `r2` at surface gap
/// `s` ≥ 0 holding volume `v` > 0, contact angle `theta` in [0, π/2) rad, surface tension `gamma`.
/// In units of γ·length.
pub fn force(
    s: f64,
    v: f64,
    r1: f64,
    r2: f64,
    theta: f64,
    gamma: f64,
    params: WillettParams,
) -> Result<f64, BridgeError> {
    check_gap(s)?;
    check_volume(v)?;
    check_theta(theta)?;
    let rs = params.radius_rule.effective(r1, r2)?;
    let c = params.coefficient.value();
    let q = rs / v; // R/V
    let denom = 1.0 + c * s * q.sqrt() + 2.5 * s * s * q;
    Ok(2.0 * PI * rs * gamma * cos(theta) / denom)
}

/// Willett's rupture distance S_c (full surface separation, same length unit as the radii).
pub fn rupture_gap(
    v: f64,
    r1: f64,
    r2: f64,
    theta: f64,
    radius_rule: RadiusRule,
) -> Result<f64, BridgeError> {
    check_volume(v)?;
    check_theta(theta)?;
    let rs = radius_rule.effective(r1, r2)?;
    let vs13 = cbrt(v / (rs * rs * rs)); // V*^(1/3)
    Ok((1.0 + 0.5 * theta) * (vs13 + vs13 * vs13 / 10.0) * rs)
}
