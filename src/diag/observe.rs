//! Observables of the state for outputs: box extents, wall stresses, solid fraction.

use crate::step::solid::detect::{box_extents, wall_area};
use crate::step::StepStats;
use crate::world::World;

/// One row of `series.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Observables {
    pub step: u64,
    pub time: f64,
    pub kinetic_energy: f64,
    pub extents: [f64; 3],
    pub volume: f64,
    pub solid_fraction: f64,
    /// Stress on each wall: normal reaction / current area (NaN where the area is 0).
    pub wall_stress: Vec<f64>,
}

pub fn observe(world: &World, stats: &StepStats) -> Observables {
    let ext = box_extents(world);
    let extents = [
        ext[0].unwrap_or(f64::NAN),
        ext[1].unwrap_or(f64::NAN),
        ext[2].unwrap_or(f64::NAN),
    ];
    let volume = extents[0] * extents[1] * extents[2];
    let wall_stress = (0..world.walls.len())
        .map(|w| {
            let a = wall_area(world, w);
            let f = stats.solid.wall_force.get(w).copied().unwrap_or(0.0);
            if a > 0.0 {
                f / a
            } else {
                f64::NAN
            }
        })
        .collect();
    Observables {
        step: world.clock.step,
        time: world.clock.time(),
        kinetic_energy: world.particles.kinetic_energy(),
        extents,
        volume,
        solid_fraction: world.particles.volume() / volume,
        wall_stress,
    }
}
