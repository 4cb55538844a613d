//! Physical laws of the liquid phase, one file per source.
//!
//! The two-sphere capillary bridge has two laws, picked by [`BridgeLaw`]: Willett et al. 2000's
//! closed form ([`willett2000`]) and the exact axisymmetric Young–Laplace bridge after Lian,
//! Thornton & Adams 1993 ([`lian1993`]), tabulated for runs ([`bridge_table`]). [`BridgeError`]
//! is their common error type, so that bad input is a typed error and never a panic. The
//! root and minimum finders the exact law solves with are general numerics
//! ([`crate::math::roots`]).
pub mod bridge_table;
pub mod gladkikh2005;
pub mod lian1993;
pub mod willett2000;

use crate::math::roots::RootError;
use bridge_table::{BeyondFold, BridgeTable};
use willett2000::{RadiusRule, WillettCoefficient, WillettParams};

/// Why a bridge quantity could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BridgeError {
    #[error("liquid volume must be finite and > 0 (in R1^3), got {0}")]
    InvalidVolume(f64),
    #[error("surface gap must be finite and >= 0 (in R1), got {0}")]
    InvalidGap(f64),
    #[error("radius ratio r = R2/R1 must be finite and in (0, 1], got {0}")]
    InvalidRatio(f64),
    #[error("contact angle must be finite and in [0, 90) degrees, got {0} rad")]
    InvalidContactAngle(f64),
    #[error("suction u = -dP must be finite (in gamma/R1), got {0}")]
    InvalidSuction(f64),
    #[error("sphere radius must be finite and > 0, got {0}")]
    InvalidRadius(f64),
    /// The Young–Laplace profile cannot be shot for these parameters (outside the solver's
    /// domain, e.g. a filling angle beyond 90° − θ or a profile that turns back on itself).
    #[error("Young-Laplace profile outside the solver domain: {0}")]
    OutOfDomain(&'static str),
    #[error("Young-Laplace solve did not converge: {0}")]
    NoConvergence(&'static str),
    /// A meniscus quantity could not be computed (a degenerate throat, bad input).
    #[error("meniscus: {0}")]
    Meniscus(#[from] gladkikh2005::MeniscusError),
    /// A table lookup outside the tabulated range.
    #[error("{what} = {value} outside the table range [{lo}, {hi}]")]
    OutsideTable {
        what: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
    },
}

impl From<RootError> for BridgeError {
    fn from(e: RootError) -> Self {
        BridgeError::NoConvergence(e.message())
    }
}

/// Which capillary-bridge law a scenario uses.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum BridgeLaw {
    /// Willett et al. 2000 closed form (harmonic-mean radius for unequal spheres) with Willett's
    /// rupture distance S_c.
    Willett { coefficient: WillettCoefficient },
    /// Exact Young–Laplace bridge from the tabulated solution, rupture at the fold.
    ExactTable,
}

impl Default for BridgeLaw {
    fn default() -> Self {
        BridgeLaw::Willett {
            coefficient: WillettCoefficient::Willett2000,
        }
    }
}

impl BridgeLaw {
    /// Attractive force (γR1) at gap `s`, volume `v`, ratio r = R2/R1 ≤ 1, contact angle θ (rad),
    /// in units R1 = γ = 1. No rupture test here: compare `s` with [`BridgeLaw::rupture_gap`].
    /// `ExactTable` uses the process-wide default table (θ = 5°) and holds fold values beyond
    /// the fold; other θ need [`BridgeLaw::force_with_table`].
    pub fn force(&self, s: f64, v: f64, r: f64, theta: f64) -> Result<f64, BridgeError> {
        match self {
            BridgeLaw::Willett { .. } => self.force_with_table(None, s, v, r, theta),
            BridgeLaw::ExactTable => {
                self.force_with_table(Some(BridgeTable::default_table()?), s, v, r, theta)
            }
        }
    }

    /// As [`BridgeLaw::force`] with an explicit table (its θ must equal `theta`).
    pub fn force_with_table(
        &self,
        table: Option<&BridgeTable>,
        s: f64,
        v: f64,
        r: f64,
        theta: f64,
    ) -> Result<f64, BridgeError> {
        check_ratio(r)?;
        match *self {
            BridgeLaw::Willett { coefficient } => willett2000::force(
                s,
                v,
                1.0,
                r,
                theta,
                1.0,
                WillettParams {
                    coefficient,
                    radius_rule: RadiusRule::HarmonicMean,
                },
            ),
            BridgeLaw::ExactTable => {
                let t = table_for(table, theta)?;
                Ok(t.lookup(s, v, r, BeyondFold::HoldFoldValues)?
                    .map(|b| b.force)
                    .unwrap_or(0.0))
            }
        }
    }

    /// Rupture gap (R1): Willett's S_c, or the (interpolated) Young–Laplace fold.
    pub fn rupture_gap(&self, v: f64, r: f64, theta: f64) -> Result<f64, BridgeError> {
        match self {
            BridgeLaw::Willett { .. } => {
                check_ratio(r)?;
                willett2000::rupture_gap(v, 1.0, r, theta, RadiusRule::HarmonicMean)
            }
            BridgeLaw::ExactTable => {
                table_for(Some(BridgeTable::default_table()?), theta)?.rupture_gap(v, r)
            }
        }
    }

    /// Force between spheres of any radii `ra`, `rb` (same length unit as `s`, volume in that
    /// unit cubed), surface tension `gamma`: scales to R1 = max(ra, rb) = 1 and back.
    pub fn force_between(
        &self,
        s: f64,
        v: f64,
        ra: f64,
        rb: f64,
        theta: f64,
        gamma: f64,
    ) -> Result<f64, BridgeError> {
        for x in [ra, rb] {
            if !(x.is_finite() && x > 0.0) {
                return Err(BridgeError::InvalidRadius(x));
            }
        }
        let r1 = ra.max(rb);
        let f = self.force(s / r1, v / (r1 * r1 * r1), ra.min(rb) / r1, theta)?;
        Ok(f * gamma * r1)
    }

    /// Rupture gap between spheres of radii `ra`, `rb` (their length unit).
    pub fn rupture_gap_between(
        &self,
        v: f64,
        ra: f64,
        rb: f64,
        theta: f64,
    ) -> Result<f64, BridgeError> {
        for x in [ra, rb] {
            if !(x.is_finite() && x > 0.0) {
                return Err(BridgeError::InvalidRadius(x));
            }
        }
        let r1 = ra.max(rb);
        Ok(r1 * self.rupture_gap(v / (r1 * r1 * r1), ra.min(rb) / r1, theta)?)
    }
}

fn table_for(table: Option<&BridgeTable>, theta: f64) -> Result<&BridgeTable, BridgeError> {
    check_theta(theta)?;
    let t = table.ok_or(BridgeError::OutOfDomain("no table given"))?;
    let tt = t.grid().theta;
    if (theta - tt).abs() > 1e-12 {
        return Err(BridgeError::OutsideTable {
            what: "contact angle (rad)",
            value: theta,
            lo: tt,
            hi: tt,
        });
    }
    Ok(t)
}

/// Checks the common arguments of every bridge law (lengths in units of R1, angles in rad).
pub(crate) fn check_volume(v: f64) -> Result<(), BridgeError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(BridgeError::InvalidVolume(v))
    }
}

pub(crate) fn check_gap(s: f64) -> Result<(), BridgeError> {
    // `s >= 0.0` accepts -0.0 too, which is the same geometric state as +0.0.
    if s.is_finite() && s >= 0.0 {
        Ok(())
    } else {
        Err(BridgeError::InvalidGap(s))
    }
}

pub(crate) fn check_ratio(r: f64) -> Result<(), BridgeError> {
    if r.is_finite() && r > 0.0 && r <= 1.0 {
        Ok(())
    } else {
        Err(BridgeError::InvalidRatio(r))
    }
}

pub(crate) fn check_theta(theta: f64) -> Result<(), BridgeError> {
    if (0.0..0.5 * std::f64::consts::PI).contains(&theta) {
        Ok(())
    } else {
        Err(BridgeError::InvalidContactAngle(theta))
    }
}
