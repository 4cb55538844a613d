//! The liquid stages of the step: geometry (stage 5, the pore network's region), the
//! capillary forces for the next step (after the events), and the liquid put in at the start of
//! its phase. The laws live in [`laws`], one file per source.

pub mod forces;
pub mod geometry;
pub mod laws;
pub mod wetting;

use crate::params::LawChoice;
use laws::willett2000::WillettCoefficient;
use laws::BridgeLaw;

/// The bridge law a scenario's `liquid.law` names.
pub fn law_for(choice: LawChoice) -> BridgeLaw {
    match choice {
        LawChoice::Willett => BridgeLaw::Willett {
            coefficient: WillettCoefficient::Willett2000,
        },
        LawChoice::PaperPrinted => BridgeLaw::Willett {
            coefficient: WillettCoefficient::PaperPrinted,
        },
        LawChoice::ExactTable => BridgeLaw::ExactTable,
    }
}

/// Surface gap between grains i and j (negative: overlap).
pub fn gap(world: &crate::world::World, i: usize, j: usize) -> f64 {
    let p = &world.particles;
    (p.pos[j] - p.pos[i]).norm() - p.radius[i] - p.radius[j]
}

/// Whether grain i may carry liquid structures: at least `wall_exclusion_radii` of its radii
/// from every wall (paper §2.3).
pub fn grain_eligible(
    world: &crate::world::World,
    l: &crate::params::LiquidParams,
    i: usize,
) -> bool {
    let x = &world.particles.pos[i];
    let r = world.particles.radius[i];
    world
        .walls
        .iter()
        .all(|w| w.distance(x) >= l.wall_exclusion_radii * r)
}
