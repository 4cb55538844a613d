//! Pendular bridges (paper §2.2.1; liquid_model.md §6 d3, §7): formation at contact (a pair that
//! carried a contact impulse this step, or whose gap is below the formation gap) from the
//! grains' films, rupture when the gap reaches Willett's S_c (criterion d3) with the volume
//! returned half to each grain and shared equally over that grain's other bridges (or kept as
//! film when it has none), and the capillary forces the bridges exert in the next step.
//!
//! Choices (brief \[PROPOSED\], named here): a new bridge takes V = V_f,i/n_i + V_f,j/n_j with n
//! the number of bridges still to form on that grain in this step; with both films empty it is
//! seeded with 1e-5 R³ taken equally from the two grains' other bridges, and does not form if
//! they have none; no bridge forms on a grain closer than `wall_exclusion_radii` radii to a wall.
//!
//! Events are applied one at a time, ruptures first, each stage in key order, and each reads
//! the state the previous one left (a bridge that gained liquid from a neighbour's rupture is
//! tested with its new volume). So "the state just before event k" exists, and replay can stop
//! there (`stop`). Each event writes its record into the step's [`EventBuffer`].

use super::record::{self, Adjacency};
use crate::io::event_log::{Criterion, EventBuffer};
use crate::params::LiquidParams;
use crate::step::liquid::laws::BridgeError;
use crate::step::liquid::{gap, grain_eligible, law_for};
use crate::world::{split_key, Bridge, Liquid, World};

/// Seed volume of a bridge formed between two grains without film (in R³ of the smaller grain).
const SEED_VOLUME: f64 = 1e-5;

/// Scratch of the bridge events; never saved.
#[derive(Default, Debug)]
pub struct BridgeScratch {
    adj: Adjacency,
    forming: Vec<u32>,
    forming_keys: Vec<u64>,
    new: Vec<Bridge>,
}

/// What the bridge events did in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BridgeStats {
    pub bridges: u32,
    pub formed: u32,
    pub ruptured: u32,
    /// (Σ film + Σ bridges − total) / total after the step.
    pub volume_error: f64,
    /// The stage stopped before the event it was asked to stop at (replay).
    pub stopped: bool,
}

/// How one call of the stage is asked to run.
#[derive(Clone, Copy, Debug, Default)]
pub struct Resolve {
    /// The liquid was put in at this step's start: its wetting record comes first.
    pub wetted: bool,
    /// Stop before applying the event of this order (replay); None = resolve everything.
    pub stop: Option<u32>,
}

/// Wetting record, ruptures (d3), then formation at the contacts of this step (`candidates`,
/// sorted keys). With `how.stop` = Some(k) it returns, `stopped` set, in the state just before
/// event k of the step (the bridge list is valid; the step is then incomplete).
pub fn resolve(
    world: &mut World,
    l: &LiquidParams,
    candidates: &[u64],
    s: &mut BridgeScratch,
    log: &mut EventBuffer,
    how: Resolve,
) -> Result<BridgeStats, BridgeError> {
    let Some(mut liq) = world.liquid.take() else {
        return Ok(BridgeStats::default());
    };
    let r = stages(world, l, candidates, s, log, how, &mut liq);
    s.adj.compact(&mut liq.bridges);
    if !s.new.is_empty() {
        liq.bridges.append(&mut s.new);
        liq.bridges.sort_unstable_by_key(|b| b.key);
    }
    let bridges = liq.bridges.len() as u32;
    let volume_error = if liq.total > 0.0 {
        (liq.volume() - liq.total) / liq.total
    } else {
        0.0
    };
    // Back in the world before any error leaves: a failed step keeps a valid liquid.
    world.liquid = Some(liq);
    Ok(BridgeStats {
        bridges,
        volume_error,
        ..r?
    })
}

/// The events, applied to `liq` (taken out of `world`); bridges that ruptured are only marked
/// dead and new ones wait in `s.new`, so indices stay valid until [`resolve`] compacts.
fn stages(
    world: &World,
    l: &LiquidParams,
    candidates: &[u64],
    s: &mut BridgeScratch,
    log: &mut EventBuffer,
    how: Resolve,
    liq: &mut Liquid,
) -> Result<BridgeStats, BridgeError> {
    let law = law_for(l.law);
    let n = world.particles.len();
    let th = l.contact_angle;
    let mut stats = BridgeStats::default();
    let ev = record::Event {
        world,
        law,
        theta: th,
        gamma: l.surface_tension,
        step: world.clock.step,
    };
    let mut order = 0u32;
    let stop_here = |order: u32, stats: &mut BridgeStats| {
        stats.stopped = how.stop == Some(order);
        stats.stopped
    };
    s.adj.build(&liq.bridges, n);
    if how.wetted {
        if stop_here(order, &mut stats) {
            return Ok(stats);
        }
        if log.enabled {
            ev.wetting(log, liq, order);
        }
        liq.next_event += 1;
        order += 1;
    }

    // d3, one bridge at a time in key order.
    for m in 0..liq.bridges.len() {
        let b = liq.bridges[m];
        let (i, j) = split_key(b.key);
        let (i, j) = (i as usize, j as usize);
        let p = &world.particles;
        let sc = law.rupture_gap_between(b.volume, p.radius[i], p.radius[j], th)?;
        let g = gap(world, i, j);
        if g < sc {
            continue;
        }
        if stop_here(order, &mut stats) {
            return Ok(stats);
        }
        if log.enabled {
            let e = (Criterion::D3, order, i, j, b.key);
            ev.before(log, liq, &s.adj, e, Some(m), true, &[g, sc]);
        }
        s.adj.kill(m, i, j);
        for g in [i, j] {
            let half = 0.5 * b.volume;
            let others = s.adj.alive_on(g);
            if others > 0 {
                let share = half / others as f64;
                for m2 in s.adj.alive_bridges(g) {
                    liq.bridges[m2].volume += share;
                }
            } else {
                liq.film[g] += half;
            }
        }
        if log.enabled {
            ev.after(log, liq, &s.adj, (i, j), None, true, (b.id, 0));
        }
        liq.next_event += 1;
        order += 1;
        stats.ruptured += 1;
    }

    // Formation at contact: count the bridges forming on each grain first.
    s.forming.clear();
    s.forming.resize(n, 0);
    s.forming_keys.clear();
    for &key in candidates {
        let (i, j) = split_key(key);
        let (i, j) = (i as usize, j as usize);
        if j >= n || s.adj.has_alive(&liq.bridges, key) {
            continue;
        }
        // "At contact": the pair carried a contact impulse in this step (CD closes contacts to
        // first order only, so the geometric gap of a moving contact can be slightly positive),
        // or its gap is at most the formation gap.
        let rmin = world.particles.radius[i].min(world.particles.radius[j]);
        let touching = world.contacts.keys.binary_search(&key).is_ok()
            || gap(world, i, j) <= l.formation_gap * rmin;
        if touching && grain_eligible(world, l, i) && grain_eligible(world, l, j) {
            s.forming[i] += 1;
            s.forming[j] += 1;
            s.forming_keys.push(key);
        }
    }
    for k in 0..s.forming_keys.len() {
        let key = s.forming_keys[k];
        let (i, j) = split_key(key);
        let (i, j) = (i as usize, j as usize);
        // Each grain's film is shared over the bridges still to form on it; the last takes
        // what is left, so the film empties exactly.
        let take = |film: f64, left: u32| if left > 1 { film / left as f64 } else { film };
        let (vi, vj) = (
            take(liq.film[i], s.forming[i]),
            take(liq.film[j], s.forming[j]),
        );
        s.forming[i] -= 1;
        s.forming[j] -= 1;
        let seeded = vi + vj <= 0.0;
        let (share, donors) = if seeded {
            // Seed from the other bridges of both grains, equally.
            let rmin = world.particles.radius[i].min(world.particles.radius[j]);
            let seed = SEED_VOLUME * rmin * rmin * rmin;
            let donors = s.adj.alive_on(i) + s.adj.alive_on(j);
            if donors == 0 {
                continue;
            }
            let share = seed / donors as f64;
            let mut all = s.adj.alive_bridges(i).chain(s.adj.alive_bridges(j));
            if all.any(|m| liq.bridges[m].volume <= share) {
                continue;
            }
            (share, donors)
        } else {
            (0.0, 0)
        };
        if stop_here(order, &mut stats) {
            return Ok(stats);
        }
        let g = gap(world, i, j);
        if log.enabled {
            let e = (Criterion::Formation, order, i, j, key);
            let contact = world.contacts.keys.binary_search(&key).is_ok() as u8 as f64;
            ev.before(log, liq, &s.adj, e, None, seeded, &[g, contact]);
        }
        let v = if seeded {
            for m in s.adj.alive_bridges(i).chain(s.adj.alive_bridges(j)) {
                liq.bridges[m].volume -= share;
            }
            share * donors as f64
        } else {
            liq.film[i] -= vi;
            liq.film[j] -= vj;
            vi + vj
        };
        let id = liq.new_structure_id();
        let nb = Bridge { key, volume: v, id };
        s.new.push(nb);
        if log.enabled {
            ev.after(log, liq, &s.adj, (i, j), Some(&nb), seeded, (0, id));
        }
        liq.next_event += 1;
        order += 1;
        stats.formed += 1;
    }
    Ok(stats)
}
