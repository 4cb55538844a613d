//! Capillary forces of the bridges on the grains, for the next step's solid stages (explicit
//! coupling, as in the paper): the scenario's law along each bridge's centre line.

use super::gap;
use super::laws::BridgeError;
use crate::params::LiquidParams;
use crate::world::{split_key, PairForce, World};

/// The capillary force of every bridge for the next step (the scenario's law, along the centre
/// line; explicit coupling as in the paper).
pub fn capillary_forces(world: &mut World, l: &LiquidParams) -> Result<(), BridgeError> {
    let Some(liq) = &world.liquid else {
        return Ok(());
    };
    let th = l.contact_angle;
    let law = super::law_for(l.law);
    let mut forces = std::mem::take(&mut world.coupling.pair_forces);
    forces.clear();
    for b in &liq.bridges {
        let (i, j) = split_key(b.key);
        let p = &world.particles;
        let s = gap(world, i as usize, j as usize).max(0.0);
        let f = law.force_between(
            s,
            b.volume,
            p.radius[i as usize],
            p.radius[j as usize],
            th,
            l.surface_tension,
        )?;
        forces.push(PairForce {
            i,
            j,
            attraction: f,
        });
    }
    world.coupling.pair_forces = forces;
    Ok(())
}
