//! The liquid put in at the start of its phase, and the check that it is pendular.

use super::gap;
use super::laws::BridgeError;
use crate::params::LiquidParams;
use crate::world::{split_key, Bridge, Liquid, World};

/// The liquid put in when its phase starts: every grain gets the film volume, or, for a target
/// liquid content W_c, W_c·V_void is condensed into equal bridges at every force-carrying
/// contact between eligible grains (films empty).
pub fn wet(world: &World, l: &LiquidParams) -> Liquid {
    let mut liq = put_in(world, l);
    liq.network = network(world);
    if liq.network.is_some() && l.clusters.enabled && !liq.bridges.is_empty() {
        seed(world, l, &mut liq);
    }
    liq
}

/// With the cluster model, W_c is reached as the seed does it (paper §2.3; liquid_model.md §7
/// "condensation algorithm" \[PROPOSED\]): every bridge starts at the seed volume V₀ R̄³ (or
/// its equal share, when that is less) and the rest is left `pending`, for the event stage to
/// condense in increments, the instability loop after each.
fn seed(world: &World, l: &LiquidParams, liq: &mut Liquid) {
    let n = liq.bridges.len() as f64;
    let each = liq.bridges[0].volume;
    let r = world.particles.radius.iter().sum::<f64>() / world.particles.len() as f64;
    let v0 = (l.clusters.seed_volume * r * r * r).min(each);
    for b in &mut liq.bridges {
        b.volume = v0;
    }
    liq.pending = liq.total - v0 * n;
    if liq.pending < 0.0 {
        liq.pending = 0.0;
    }
}

/// The Delaunay network of the grain centres, built when the liquid is put in and kept (its
/// topology) while the grains move (paper §2.2; liquid_model.md §2.1). None where the centres
/// span no tetrahedron (fewer than four grains, all coplanar): the liquid then lives per
/// contact only, as isolated bridges.
fn network(world: &World) -> Option<crate::world::Network> {
    let pts: Vec<[f64; 3]> = world
        .particles
        .pos
        .iter()
        .map(|p| [p.x, p.y, p.z])
        .collect();
    crate::geometry::delaunay::Triangulation::build(&pts)
        .ok()
        .map(crate::world::Network::new)
}

fn put_in(world: &World, l: &LiquidParams) -> Liquid {
    let n = world.particles.len();
    let Some(wc) = l.liquid_content else {
        let film = vec![l.film_volume; n];
        let total = film.iter().sum();
        return Liquid {
            film,
            bridges: Vec::new(),
            clusters: Vec::new(),
            trapped: Vec::new(),
            total,
            pending: 0.0,
            next_structure: 1,
            next_event: 0,
            network: None,
        };
    };
    let ext = world.box_extents();
    let box_volume: f64 = ext.iter().map(|e| e.unwrap_or(0.0)).product();
    let v_void = box_volume - world.particles.volume();
    let keys: Vec<u64> = world
        .contacts
        .keys
        .iter()
        .copied()
        .filter(|&k| {
            let (i, j) = split_key(k);
            (j as usize) < n
                && super::grain_eligible(world, l, i as usize)
                && super::grain_eligible(world, l, j as usize)
        })
        .collect();
    let each = if keys.is_empty() {
        0.0
    } else {
        wc * v_void / keys.len() as f64
    };
    // Structure ids start at 1, in key order.
    let bridges: Vec<Bridge> = (1..)
        .zip(&keys)
        .map(|(id, &key)| Bridge {
            key,
            volume: each,
            id,
        })
        .collect();
    // With no contact to hold it, the liquid stays on the grains as film.
    let film = if keys.is_empty() {
        vec![wc * v_void / n as f64; n]
    } else {
        vec![0.0; n]
    };
    let mut liq = Liquid {
        film,
        next_structure: bridges.len() as u64 + 1,
        bridges,
        clusters: Vec::new(),
        trapped: Vec::new(),
        total: 0.0,
        pending: 0.0,
        next_event: 0,
        network: None,
    };
    liq.total = liq.volume();
    liq
}

/// Criterion i1 as a diagnostic of the pendular model: the number of pairs of bridges on one
/// grain whose wetted caps touch (angle between the two contact directions ≤ the sum of their
/// filling half-angles on that grain). Filling angles come from the exact Young–Laplace table
/// (θ = 5° only: None for another contact angle). Not on the hot path: called when the liquid
/// is put in.
pub fn i1_pairs(world: &World, l: &LiquidParams) -> Option<Result<u32, BridgeError>> {
    use super::laws::bridge_table::{BeyondFold, BridgeTable, DEFAULT_THETA};
    let liq = world.liquid.as_ref()?;
    if (l.contact_angle - DEFAULT_THETA).abs() > 1e-12 {
        return None;
    }
    let table = match BridgeTable::default_table() {
        Ok(t) => t,
        Err(e) => return Some(Err(e)),
    };
    let p = &world.particles;
    // Per grain: (unit direction towards the partner, filling half-angle on this grain).
    let mut caps: Vec<Vec<(crate::math::Vec3, f64)>> = vec![Vec::new(); p.len()];
    for b in &liq.bridges {
        let (i, j) = split_key(b.key);
        let (i, j) = (i as usize, j as usize);
        let (big, small) = if p.radius[i] >= p.radius[j] {
            (i, j)
        } else {
            (j, i)
        };
        let r1 = p.radius[big];
        let s = gap(world, i, j).max(0.0) / r1;
        // A bridge smaller than the table's smallest volume gets that volume's caps (an upper
        // bound, a few degrees: such seeds cannot decide i1 either way).
        let v = (b.volume / (r1 * r1 * r1)).max(table.grid().v_min);
        let tb = match table.lookup(s, v, p.radius[small] / r1, BeyondFold::HoldFoldValues) {
            Ok(Some(tb)) => tb,
            Ok(None) => continue,
            Err(e) => return Some(Err(e)),
        };
        let d = (p.pos[j] - p.pos[i]) / (p.pos[j] - p.pos[i]).norm();
        let (di, dj) = if big == i {
            (tb.delta1, tb.delta2)
        } else {
            (tb.delta2, tb.delta1)
        };
        caps[i].push((d, di));
        caps[j].push((-d, dj));
    }
    let mut count = 0;
    for c in &caps {
        for a in 0..c.len() {
            for b in a + 1..c.len() {
                let angle = crate::math::acos(c[a].0.dot(&c[b].0).clamp(-1.0, 1.0));
                if angle <= c[a].1 + c[b].1 {
                    count += 1;
                }
            }
        }
    }
    Some(Ok(count))
}
