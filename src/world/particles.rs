use crate::math::Vec3;
use serde::{Deserialize, Serialize};

/// Spheres as a structure of arrays. Inverse mass and inverse moment of inertia are stored
/// (0 = infinite), so a fixed grain or one with locked rotation is just data.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Particles {
    pub pos: Vec<Vec3>,
    pub vel: Vec<Vec3>,
    pub omega: Vec<Vec3>,
    pub radius: Vec<f64>,
    pub inv_mass: Vec<f64>,
    pub inv_inertia: Vec<f64>,
}

impl Particles {
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// A solid sphere of density `rho` (m = 4/3 π ρ R³, I = 2/5 m R²).
    pub fn push_sphere(&mut self, pos: Vec3, vel: Vec3, radius: f64, rho: f64) {
        let m = 4.0 / 3.0 * std::f64::consts::PI * rho * radius * radius * radius;
        let inertia = 0.4 * m * radius * radius;
        self.pos.push(pos);
        self.vel.push(vel);
        self.omega.push(Vec3::zeros());
        self.radius.push(radius);
        self.inv_mass.push(1.0 / m);
        self.inv_inertia.push(1.0 / inertia);
    }

    pub fn mass(&self, i: usize) -> f64 {
        1.0 / self.inv_mass[i]
    }

    pub fn kinetic_energy(&self) -> f64 {
        let mut e = 0.0;
        for i in 0..self.len() {
            if self.inv_mass[i] > 0.0 {
                e += 0.5 * self.vel[i].norm_squared() / self.inv_mass[i];
            }
            if self.inv_inertia[i] > 0.0 {
                e += 0.5 * self.omega[i].norm_squared() / self.inv_inertia[i];
            }
        }
        e
    }

    pub fn volume(&self) -> f64 {
        self.radius
            .iter()
            .map(|r| 4.0 / 3.0 * std::f64::consts::PI * r * r * r)
            .sum()
    }
}
