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

impl super::World {
    /// Current extents of an axis-aligned box formed by walls with normals ±e_a, per axis.
    pub fn box_extents(&self) -> [Option<f64>; 3] {
        let mut out = [None; 3];
        for (a, slot) in out.iter_mut().enumerate() {
            let lo = self
                .walls
                .iter()
                .find(|w| w.normal[a] == 1.0 && w.axis() == Some(a));
            let hi = self
                .walls
                .iter()
                .find(|w| w.normal[a] == -1.0 && w.axis() == Some(a));
            if let (Some(lo), Some(hi)) = (lo, hi) {
                *slot = Some(-hi.offset - lo.offset);
            }
        }
        out
    }

    /// The area a wall's stress acts on, now.
    pub fn wall_area(&self, w: usize) -> f64 {
        let wall = &self.walls[w];
        match wall.area {
            AreaMode::Fixed(a) => a,
            AreaMode::BoxFace => {
                let ext = self.box_extents();
                let a = wall
                    .axis()
                    .expect("BoxFace walls are axis-aligned (validated)");
                let (b, c) = ((a + 1) % 3, (a + 2) % 3);
                ext[b].unwrap_or(0.0) * ext[c].unwrap_or(0.0)
            }
        }
    }
}
