//! Describing the bridge events in their records, and the per-grain bridge adjacency the
//! events walk.
//!
//! A bridge event names its two grains and their pair (edge). Its `before`/`after` sections
//! hold the grains' films and the structures it changes: the rupturing bridge and the bridges
//! that receive its liquid (d3); the new bridge and, for a seeded one, its donors (formation).
//! Pressure is the Young–Laplace ΔP from the exact table when the run uses it (a cheap
//! interpolation); Willett's closed form gives a force only, so its pressure is NaN.

use super::{hash_f64, Context, Event, State, Structure};
use crate::geometry::delaunay::Triangulation;
use crate::step::liquid::laws::bridge_table::{BeyondFold, BridgeTable, DEFAULT_THETA};
use crate::step::liquid::laws::BridgeLaw;
use crate::world::{split_key, Bridge, Cluster, Liquid};

/// Bridges on each grain (CSR over the bridge list at the stage start) and which are alive.
#[derive(Default, Debug)]
pub struct Adjacency {
    off: Vec<u32>,
    list: Vec<u32>,
    alive: Vec<bool>,
    deg: Vec<u32>,
}

impl Adjacency {
    pub fn build(&mut self, bridges: &[Bridge], n: usize) {
        self.deg.clear();
        self.deg.resize(n, 0);
        for b in bridges {
            let (i, j) = split_key(b.key);
            self.deg[i as usize] += 1;
            self.deg[j as usize] += 1;
        }
        self.off.clear();
        self.off.push(0);
        let mut at = 0;
        for d in &self.deg {
            at += d;
            self.off.push(at);
        }
        self.list.clear();
        self.list.resize(at as usize, 0);
        // Fill in bridge order, so each grain's list is in key order; `deg` counts back up.
        self.deg.fill(0);
        for (m, b) in bridges.iter().enumerate() {
            let (i, j) = split_key(b.key);
            for g in [i as usize, j as usize] {
                self.list[(self.off[g] + self.deg[g]) as usize] = m as u32;
                self.deg[g] += 1;
            }
        }
        self.alive.clear();
        self.alive.resize(bridges.len(), true);
    }
    pub fn kill(&mut self, m: usize, i: usize, j: usize) {
        self.alive[m] = false;
        self.deg[i] -= 1;
        self.deg[j] -= 1;
    }
    /// Whether bridge `m` is alive (not ruptured or absorbed this sweep).
    pub fn is_alive(&self, m: usize) -> bool {
        self.alive.get(m).copied().unwrap_or(true)
    }
    /// Alive bridges on grain `g`.
    pub fn alive_on(&self, g: usize) -> u32 {
        self.deg[g]
    }
    pub fn alive_bridges(&self, g: usize) -> impl Iterator<Item = usize> + '_ {
        self.list[self.off[g] as usize..self.off[g + 1] as usize]
            .iter()
            .map(|&m| m as usize)
            .filter(|&m| self.alive[m])
    }
    pub fn has_alive(&self, bridges: &[Bridge], key: u64) -> bool {
        bridges
            .binary_search_by_key(&key, |b| b.key)
            .is_ok_and(|m| self.alive[m])
    }
    /// Drops the dead bridges (once: the flags are cleared after).
    pub fn compact(&mut self, bridges: &mut Vec<Bridge>) {
        if self.alive.len() == bridges.len() && self.alive.iter().any(|a| !a) {
            let mut k = 0;
            bridges.retain(|_| {
                k += 1;
                self.alive[k - 1]
            });
        }
        self.alive.clear();
    }
}

/// A bridge as a structure of the record.
pub fn bridge_structure(cx: &Context, b: &Bridge) -> Structure {
    Structure {
        id: b.id,
        volume: b.volume,
        pressure: pressure(cx, b),
        bridges: 1,
        menisci: 0,
        filled_pores: 0,
    }
}

/// ΔP = P_liquid − P_gas of the exact bridge (γ/R units scaled back), NaN where the law or the
/// table gives none.
fn pressure(cx: &Context, b: &Bridge) -> f64 {
    if cx.law != BridgeLaw::ExactTable {
        return f64::NAN;
    }
    let (i, j) = split_key(b.key);
    let p = &cx.world.particles;
    let (ri, rj) = (p.radius[i as usize], p.radius[j as usize]);
    let r1 = ri.max(rj);
    let s = crate::step::liquid::gap(cx.world, i as usize, j as usize).max(0.0) / r1;
    let v = b.volume / (r1 * r1 * r1);
    match BridgeTable::default_table()
        .and_then(|t| t.lookup(s, v, ri.min(rj) / r1, BeyondFold::HoldFoldValues))
    {
        Ok(Some(tb)) if (cx.liquid.contact_angle - DEFAULT_THETA).abs() < 1e-12 => {
            tb.pressure * cx.liquid.surface_tension / r1
        }
        _ => f64::NAN,
    }
}

/// A cluster as a structure of the record: its member bridges (distinct edges of its
/// faces) and its menisci (two per filled throat: gas on both sides).
pub fn cluster_structure(c: &Cluster, topo: &Triangulation) -> Structure {
    let body = crate::step::liquid::pressure::Body::of(c);
    let menisci = c
        .faces
        .iter()
        .map(|&f| 2 - crate::step::liquid::pressure::filled_sides(topo, &body, f))
        .sum();
    Structure {
        id: c.id,
        volume: c.volume,
        pressure: c.pressure,
        bridges: c.member_bridges(topo) as u32,
        menisci,
        filled_pores: c.cells.len() as u32,
    }
}

/// Hashes the positions and radii of `grains`, then `extra` (what an event read).
pub fn reads(cx: &Context, grains: &[usize], extra: &[f64]) -> blake3::Hasher {
    let mut h = blake3::Hasher::new();
    let p = &cx.world.particles;
    for &g in grains {
        let x = &p.pos[g];
        hash_f64(&mut h, &[x.x, x.y, x.z, p.radius[g]]);
    }
    hash_f64(&mut h, extra);
    h
}

/// Elements, `before` and digest of a bridge event on pair (i, j) = `key`: the `subject`
/// bridge (index, when it exists) and, with `neighbours`, the other alive bridges of both
/// grains; `extra` are the values the criterion read besides the grains (gap, S_c, …).
pub fn bridge_before(
    e: &mut Event,
    cx: &Context,
    st: &State,
    (i, j, key): (usize, usize, u64),
    subject: Option<usize>,
    neighbours: bool,
    extra: &[f64],
) {
    let (liq, adj) = (&*st.liq, &*st.adj);
    e.grains.extend([i as u32, j as u32]);
    e.edges.push(key);
    e.film_before.extend([liq.film[i], liq.film[j]]);
    let others = adj
        .alive_bridges(i)
        .chain(adj.alive_bridges(j))
        .filter(|&m| Some(m) != subject && neighbours);
    for m in subject.into_iter().chain(others) {
        e.before.push(bridge_structure(cx, &liq.bridges[m]));
    }
    e.seal_digest(reads(cx, &[i, j], extra));
}

/// `after` and links of a bridge event opened by [`bridge_before`]: the `created` bridge and,
/// with `neighbours`, the alive bridges of both grains; one (parent, child) link.
pub fn bridge_after(
    e: &mut Event,
    cx: &Context,
    st: &State,
    (i, j): (usize, usize),
    created: Option<&Bridge>,
    neighbours: bool,
    link: (u64, u64),
) {
    let (liq, adj) = (&*st.liq, &*st.adj);
    e.film_after.extend([liq.film[i], liq.film[j]]);
    if let Some(b) = created {
        e.after.push(bridge_structure(cx, b));
    }
    let others = adj
        .alive_bridges(i)
        .chain(adj.alive_bridges(j))
        .filter(|_| neighbours);
    for m in others {
        e.after.push(bridge_structure(cx, &liq.bridges[m]));
    }
    e.links.push(link);
}

/// The liquid put in: every grain's film, every bridge and every cluster (when a liquid
/// content was condensed) appear (a source event; the digest covers the grains and the pairs
/// and faces the wetting read).
pub fn wetting(cx: &Context, liq: &Liquid, e: &mut Event) {
    let n = liq.film.len();
    e.grains.extend(0..n as u32);
    e.edges.extend(liq.bridges.iter().map(|b| b.key));
    for c in &liq.clusters {
        e.faces.extend_from_slice(&c.faces);
        e.cells.extend_from_slice(&c.cells);
    }
    e.film_before.resize(n, 0.0);
    let mut h = blake3::Hasher::new();
    let p = &cx.world.particles;
    for g in 0..n {
        let x = &p.pos[g];
        hash_f64(&mut h, &[x.x, x.y, x.z, p.radius[g]]);
    }
    for b in &liq.bridges {
        h.update(&b.key.to_le_bytes());
    }
    for f in &e.faces {
        h.update(&f.to_le_bytes());
    }
    for c in &e.cells {
        h.update(&c.to_le_bytes());
    }
    e.seal_digest(h);
    e.film_after.extend_from_slice(&liq.film);
    for b in &liq.bridges {
        e.after.push(bridge_structure(cx, b));
        e.links.push((0, b.id));
    }
    if let Some(laws) = &cx.laws {
        for c in &liq.clusters {
            e.after.push(cluster_structure(c, laws.pores.topology()));
            e.links.push((0, c.id));
        }
    }
}
