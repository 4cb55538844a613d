//! Physical laws of the liquid phase, one file per source.
//!
//! The two-sphere capillary bridge has two laws, picked by [`bridge_table::BridgeLaw`]:
//! Willett et al. 2000's closed form ([`willett2000`]) and the exact axisymmetric Young–Laplace
//! bridge ([`young_laplace`]), tabulated for runs ([`bridge_table`]). [`BridgeError`] is their
//! common error type, so that bad input is a typed error and never a panic.
pub mod bridge_table;
pub mod willett2000;
pub mod young_laplace;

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
    #[error("sphere radius must be finite and > 0, got {0}")]
    InvalidRadius(f64),
    /// The Young–Laplace profile cannot be shot for these parameters (outside the solver's
    /// domain, e.g. a filling angle beyond 90° − θ or a profile that turns back on itself).
    #[error("Young-Laplace profile outside the solver domain: {0}")]
    OutOfDomain(&'static str),
    #[error("Young-Laplace solve did not converge: {0}")]
    NoConvergence(&'static str),
    /// A table lookup outside the tabulated range.
    #[error("{what} = {value} outside the table range [{lo}, {hi}]")]
    OutsideTable {
        what: &'static str,
        value: f64,
        lo: f64,
        hi: f64,
    },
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
