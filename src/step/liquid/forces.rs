//! Stage 7b: the capillary forces on the grains for the next step's solid stages (explicit
//! coupling, as in the paper): every isolated bridge by the scenario's law along its centre
//! line; every cluster's member bridges by the same law with the volume they hold at the
//! cluster's pressure (liquid_model.md §8.9: "Willett, with V = own or cluster value"); and
//! every meniscus pulling its three grains towards its throat (§3.2).

use super::gap;
use super::laws::BridgeError;
use super::pressure::Laws;
use crate::params::LiquidParams;
use crate::world::{contact_key, split_key, BodyForce, PairForce, World};

/// The capillary forces of the liquid for the next step.
pub fn capillary_forces(
    world: &mut World,
    l: &LiquidParams,
    laws: Option<&Laws>,
) -> Result<(), BridgeError> {
    let Some(liq) = &world.liquid else {
        return Ok(());
    };
    let th = l.contact_angle;
    let law = super::law_for(l.law);
    let mut forces = std::mem::take(&mut world.coupling.pair_forces);
    let mut body = std::mem::take(&mut world.coupling.meniscus_forces);
    forces.clear();
    body.clear();
    let p = &world.particles;
    let pair = |i: u32, j: u32, v: f64| -> Result<PairForce, BridgeError> {
        let s = gap(world, i as usize, j as usize).max(0.0);
        let f = law.force_between(
            s,
            v,
            p.radius[i as usize],
            p.radius[j as usize],
            th,
            l.surface_tension,
        )?;
        Ok(PairForce {
            i,
            j,
            attraction: f,
        })
    };
    for b in &liq.bridges {
        let (i, j) = split_key(b.key);
        forces.push(pair(i, j, b.volume)?);
    }
    if let (Some(laws), false) = (laws, liq.clusters.is_empty()) {
        let topo = laws.pores.topology();
        let mut members: Vec<(u64, f64)> = Vec::new();
        for c in &liq.clusters {
            members.clear();
            for &f in &c.faces {
                let [a, b, cc] = topo.faces[f as usize];
                for (x, y) in [(a, b), (a, cc), (b, cc)] {
                    members.push((contact_key(x, y), 0.0));
                }
            }
            members.sort_unstable_by_key(|m| m.0);
            members.dedup_by_key(|m| m.0);
            for m in &members {
                let (i, j) = split_key(m.0);
                let v = laws
                    .bridge(world, i as usize, j as usize, c.pressure)?
                    .volume;
                if v > 0.0 {
                    forces.push(pair(i, j, v)?);
                }
            }
            for &f in &c.faces {
                if let Some(mf) = laws.meniscus_forces(world, f, c.pressure)? {
                    for (g, force) in mf {
                        body.push(BodyForce { particle: g, force });
                    }
                }
            }
        }
        forces.sort_by_key(|pf| contact_key(pf.i, pf.j));
        body.sort_by_key(|b| b.particle);
    }
    world.coupling.pair_forces = forces;
    world.coupling.meniscus_forces = body;
    Ok(())
}
