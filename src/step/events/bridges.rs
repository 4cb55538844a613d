//! Pendular bridges (paper §2.2.1; liquid_model.md §6 d3, §7): formation at contact (a pair that
//! carried a contact impulse this step, or whose gap is below the formation gap) from the
//! grains' films, rupture when the gap reaches Willett's S_c (criterion d3) with the volume
//! returned half to each grain and shared equally over that grain's other bridges (or kept as
//! film when it has none), and the capillary forces the bridges exert in the next step.
//!
//! Choices (brief [PROPOSED], named here): a new bridge takes V = V_f,i/n_i + V_f,j/n_j with n
//! the number of bridges forming on that grain in this step; with both films empty it is seeded
//! with 1e-5 R³ taken equally from the two grains' other bridges, and does not form if they
//! have none; no bridge forms on a grain closer than `wall_exclusion_radii` radii to a wall.

use crate::scenario::LiquidSpec;
use crate::step::liquid::laws::BridgeError;
use crate::world::{split_key, Bridge, Liquid, PairForce, World};

/// Seed volume of a bridge formed between two grains without film (in R³ of the smaller grain).
const SEED_VOLUME: f64 = 1e-5;

/// Scratch of the bridge events; never saved.
#[derive(Default, Debug)]
pub struct BridgeScratch {
    ruptured: Vec<bool>,
    survivors: Vec<u32>,
    gain: Vec<f64>,
    forming: Vec<u32>,
    forming_keys: Vec<u64>,
    film0: Vec<f64>,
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
}

/// The liquid put in when its phase starts: every grain gets the film volume, or, for a target
/// liquid content W_c, W_c·V_void is condensed into equal bridges at every force-carrying
/// contact between eligible grains (films empty).
pub fn wet(world: &World, l: &LiquidSpec) -> Liquid {
    let n = world.particles.len();
    let Some(wc) = l.liquid_content else {
        let film = vec![l.film_volume; n];
        let total = film.iter().sum();
        return Liquid {
            film,
            bridges: Vec::new(),
            total,
        };
    };
    let ext = crate::step::solid::detect::box_extents(world);
    let box_volume: f64 = ext.iter().map(|e| e.unwrap_or(0.0)).product();
    let v_void = box_volume - world.particles.volume();
    let keys: Vec<u64> = world
        .contacts
        .keys
        .iter()
        .copied()
        .filter(|&k| {
            let (i, j) = split_key(k);
            (j as usize) < n && eligible(world, l, i as usize) && eligible(world, l, j as usize)
        })
        .collect();
    let each = if keys.is_empty() {
        0.0
    } else {
        wc * v_void / keys.len() as f64
    };
    let bridges: Vec<Bridge> = keys
        .iter()
        .map(|&key| Bridge { key, volume: each })
        .collect();
    // With no contact to hold it, the liquid stays on the grains as film.
    let film = if keys.is_empty() {
        vec![wc * v_void / n as f64; n]
    } else {
        vec![0.0; n]
    };
    let mut liq = Liquid {
        film,
        bridges,
        total: 0.0,
    };
    liq.total = liq.volume();
    liq
}

fn eligible(world: &World, l: &LiquidSpec, i: usize) -> bool {
    let x = &world.particles.pos[i];
    let r = world.particles.radius[i];
    world
        .walls
        .iter()
        .all(|w| w.distance(x) >= l.wall_exclusion_radii * r)
}

fn gap(world: &World, i: usize, j: usize) -> f64 {
    let p = &world.particles;
    (p.pos[j] - p.pos[i]).norm() - p.radius[i] - p.radius[j]
}

fn theta(l: &LiquidSpec) -> f64 {
    l.contact_angle_deg * (std::f64::consts::PI / 180.0)
}

/// Rupture (d3), then formation at the contacts of this step (`candidates`, sorted keys).
pub fn resolve(
    world: &mut World,
    l: &LiquidSpec,
    candidates: &[u64],
    s: &mut BridgeScratch,
) -> Result<BridgeStats, BridgeError> {
    let Some(mut liq) = world.liquid.take() else {
        return Ok(BridgeStats::default());
    };
    let law = l.law.law();
    let n = world.particles.len();
    let th = theta(l);
    let mut stats = BridgeStats::default();

    // d3: decide every rupture on the start-of-stage volumes, then redistribute.
    s.ruptured.clear();
    s.survivors.clear();
    s.survivors.resize(n, 0);
    s.gain.clear();
    s.gain.resize(n, 0.0);
    for b in &liq.bridges {
        let (i, j) = split_key(b.key);
        let (i, j) = (i as usize, j as usize);
        let p = &world.particles;
        let sc = match law.rupture_gap_between(b.volume, p.radius[i], p.radius[j], th) {
            Ok(sc) => sc,
            Err(e) => {
                world.liquid = Some(liq);
                return Err(e);
            }
        };
        let broken = gap(world, i, j) >= sc;
        s.ruptured.push(broken);
        if !broken {
            s.survivors[i] += 1;
            s.survivors[j] += 1;
        }
    }
    for (b, &broken) in liq.bridges.iter().zip(&s.ruptured) {
        if broken {
            let (i, j) = split_key(b.key);
            for g in [i as usize, j as usize] {
                if s.survivors[g] > 0 {
                    s.gain[g] += 0.5 * b.volume;
                } else {
                    liq.film[g] += 0.5 * b.volume;
                }
            }
            stats.ruptured += 1;
        }
    }
    let mut k = 0;
    liq.bridges.retain(|_| {
        k += 1;
        !s.ruptured[k - 1]
    });
    for b in &mut liq.bridges {
        let (i, j) = split_key(b.key);
        let (i, j) = (i as usize, j as usize);
        b.volume += s.gain[i] / s.survivors[i] as f64 + s.gain[j] / s.survivors[j] as f64;
    }

    // Formation at contact: count the bridges forming on each grain first.
    s.forming.clear();
    s.forming.resize(n, 0);
    s.new.clear();
    let has = |liq: &Liquid, key: u64| liq.bridges.binary_search_by_key(&key, |b| b.key).is_ok();
    s.forming_keys.clear();
    for &key in candidates {
        let (i, j) = split_key(key);
        let (i, j) = (i as usize, j as usize);
        if j >= n || has(&liq, key) {
            continue;
        }
        // "At contact": the pair carried a contact impulse in this step (CD closes contacts to
        // first order only, so the geometric gap of a moving contact can be slightly positive),
        // or its gap is at most the formation gap.
        let rmin = world.particles.radius[i].min(world.particles.radius[j]);
        let touching = world.contacts.keys.binary_search(&key).is_ok()
            || gap(world, i, j) <= l.formation_gap * rmin;
        if touching && eligible(world, l, i) && eligible(world, l, j) {
            s.forming[i] += 1;
            s.forming[j] += 1;
            s.forming_keys.push(key);
        }
    }
    s.film0.clear();
    s.film0.extend_from_slice(&liq.film);
    for &key in &s.forming_keys {
        let (i, j) = split_key(key);
        let (i, j) = (i as usize, j as usize);
        let mut v = s.film0[i] / s.forming[i] as f64 + s.film0[j] / s.forming[j] as f64;
        if v > 0.0 {
            liq.film[i] = 0.0;
            liq.film[j] = 0.0;
        } else {
            // Seed from the other bridges of both grains, equally.
            let rmin = world.particles.radius[i].min(world.particles.radius[j]);
            let seed = SEED_VOLUME * rmin * rmin * rmin;
            let donors: Vec<usize> = liq
                .bridges
                .iter()
                .enumerate()
                .filter(|(_, b)| {
                    let (a, c) = split_key(b.key);
                    [a as usize, c as usize].iter().any(|&g| g == i || g == j)
                })
                .map(|(m, _)| m)
                .collect();
            if donors.is_empty() {
                continue;
            }
            let share = seed / donors.len() as f64;
            if donors.iter().any(|&m| liq.bridges[m].volume <= share) {
                continue;
            }
            for &m in &donors {
                liq.bridges[m].volume -= share;
            }
            v = share * donors.len() as f64;
        }
        s.new.push(Bridge { key, volume: v });
        stats.formed += 1;
    }
    if !s.new.is_empty() {
        liq.bridges.append(&mut s.new);
        liq.bridges.sort_unstable_by_key(|b| b.key);
    }
    stats.bridges = liq.bridges.len() as u32;
    stats.volume_error = if liq.total > 0.0 {
        (liq.volume() - liq.total) / liq.total
    } else {
        0.0
    };
    world.liquid = Some(liq);
    Ok(stats)
}

/// The capillary force of every bridge for the next step (the scenario's law, along the centre
/// line; explicit coupling as in the paper).
pub fn capillary_forces(world: &mut World, l: &LiquidSpec) -> Result<(), BridgeError> {
    let Some(liq) = &world.liquid else {
        return Ok(());
    };
    let th = theta(l);
    let law = l.law.law();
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

/// Criterion i1 as a diagnostic of the pendular model: the number of pairs of bridges on one
/// grain whose wetted caps touch (angle between the two contact directions ≤ the sum of their
/// filling half-angles on that grain). Filling angles come from the exact Young–Laplace table
/// (θ = 5° only: None for another contact angle). Not on the hot path: called when the liquid
/// is put in.
pub fn i1_pairs(world: &World, l: &LiquidSpec) -> Option<Result<u32, BridgeError>> {
    use crate::step::liquid::laws::bridge_table::{BeyondFold, BridgeTable, DEFAULT_THETA};
    let liq = world.liquid.as_ref()?;
    if (theta(l) - DEFAULT_THETA).abs() > 1e-12 {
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
        let tb = match table.lookup(
            s,
            b.volume / (r1 * r1 * r1),
            p.radius[small] / r1,
            BeyondFold::HoldFoldValues,
        ) {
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
