use crate::math::Vec3;
use serde::{Deserialize, Serialize};

/// How a wall moves along its normal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum WallControl {
    /// Does not move.
    Fixed,
    /// Moves at a prescribed speed along its normal (positive = into the sample).
    Velocity { speed: f64 },
    /// A body of finite mass pushed into the sample by `stress × area`.
    Stress { stress: f64, mass: f64 },
}

/// The area that a stress-controlled wall's stress acts on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum AreaMode {
    Fixed(f64),
    /// Face of an axis-aligned box: the product of the current box extents along the two other
    /// axes, measured between the opposing walls (the true, current area).
    BoxFace,
}

/// A plane `normal · x = offset`; the sample lies on the side the normal points to.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Wall {
    pub name: String,
    pub normal: Vec3,
    pub offset: f64,
    /// Velocity along the normal (positive = into the sample).
    pub velocity: f64,
    pub control: WallControl,
    pub area: AreaMode,
    pub friction: f64,
}

impl Wall {
    pub fn inv_mass(&self) -> f64 {
        match self.control {
            WallControl::Stress { mass, .. } => 1.0 / mass,
            _ => 0.0,
        }
    }

    /// Signed distance of a point from the plane (positive on the sample side).
    pub fn distance(&self, x: &Vec3) -> f64 {
        self.normal.dot(x) - self.offset
    }

    /// The axis (0, 1, 2) this wall is normal to, if it is axis-aligned.
    pub fn axis(&self) -> Option<usize> {
        (0..3).find(|&a| self.normal[a].abs() == 1.0)
    }
}
