//! Writing the event records of the bridge events (format: `io::event_log`), and the
//! per-grain bridge adjacency the events walk.
//!
//! A bridge event names its two grains and their pair (edge). Its `before`/`after` sections
//! hold the grains' films and the structures it changes: the rupturing bridge and the bridges
//! that receive its liquid (d3); the new bridge and, for a seeded one, its donors (formation).
//! Pressure is the Young–Laplace ΔP from the exact table when the run uses it (a cheap
//! interpolation); Willett's closed form gives a force only, so its pressure is NaN.

use crate::io::event_log::{hash_f64, Criterion, EventBuffer, Structure};
use crate::step::liquid::laws::bridge_table::{BeyondFold, BridgeTable, DEFAULT_THETA};
use crate::step::liquid::laws::BridgeLaw;
use crate::world::{split_key, Bridge, Liquid, World};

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

/// What every record of one stage call shares.
pub struct Event<'a> {
    pub world: &'a World,
    pub law: BridgeLaw,
    pub theta: f64,
    pub gamma: f64,
    pub step: u64,
}

impl Event<'_> {
    fn structure(&self, b: &Bridge) -> Structure {
        Structure {
            id: b.id,
            volume: b.volume,
            pressure: self.pressure(b),
            bridges: 1,
            menisci: 0,
            filled_pores: 0,
        }
    }

    /// ΔP = P_liquid − P_gas of the exact bridge (γ/R units scaled back), NaN where the law
    /// or the table gives none.
    fn pressure(&self, b: &Bridge) -> f64 {
        if self.law != BridgeLaw::ExactTable {
            return f64::NAN;
        }
        let (i, j) = split_key(b.key);
        let p = &self.world.particles;
        let (ri, rj) = (p.radius[i as usize], p.radius[j as usize]);
        let r1 = ri.max(rj);
        let s = super::bridges::gap(self.world, i as usize, j as usize).max(0.0) / r1;
        let v = b.volume / (r1 * r1 * r1);
        match BridgeTable::default_table()
            .and_then(|t| t.lookup(s, v, ri.min(rj) / r1, BeyondFold::HoldFoldValues))
        {
            Ok(Some(tb)) if (self.theta - DEFAULT_THETA).abs() < 1e-12 => {
                tb.pressure * self.gamma / r1
            }
            _ => f64::NAN,
        }
    }

    fn reads(&self, grains: &[usize], extra: &[f64]) -> blake3::Hasher {
        let mut h = blake3::Hasher::new();
        let p = &self.world.particles;
        for &g in grains {
            let x = &p.pos[g];
            hash_f64(&mut h, &[x.x, x.y, x.z, p.radius[g]]);
        }
        hash_f64(&mut h, extra);
        h
    }

    /// Head, elements, `before` and digest of a bridge event on pair (i, j): the `subject`
    /// bridge (index, when it exists) and, with `neighbours`, the other alive bridges of both
    /// grains.
    #[allow(clippy::too_many_arguments)]
    pub fn before(
        &self,
        log: &mut EventBuffer,
        liq: &Liquid,
        adj: &Adjacency,
        (c, order, i, j, key): (Criterion, u32, usize, usize, u64),
        subject: Option<usize>,
        neighbours: bool,
        reads: &[f64],
    ) {
        log.begin(liq.next_event, self.step, order, c);
        log.u32(2);
        log.u32(i as u32);
        log.u32(j as u32);
        log.u32(1);
        log.u64(key);
        log.u32(0);
        log.u32(0);
        log.mark_before();
        log.f64(liq.film[i]);
        log.f64(liq.film[j]);
        let others = || {
            adj.alive_bridges(i)
                .chain(adj.alive_bridges(j))
                .filter(move |&m| Some(m) != subject && neighbours)
        };
        log.u32(subject.is_some() as u32 + others().count() as u32);
        for m in subject.into_iter().chain(others()) {
            log.structure(&self.structure(&liq.bridges[m]));
        }
        log.digest(self.reads(&[i, j], reads));
    }

    /// `after` and links of the event opened by [`Event::before`]; closes the frame.
    #[allow(clippy::too_many_arguments)]
    pub fn after(
        &self,
        log: &mut EventBuffer,
        liq: &Liquid,
        adj: &Adjacency,
        (i, j): (usize, usize),
        created: Option<&Bridge>,
        neighbours: bool,
        link: (u64, u64),
    ) {
        log.f64(liq.film[i]);
        log.f64(liq.film[j]);
        let others = || {
            adj.alive_bridges(i)
                .chain(adj.alive_bridges(j))
                .filter(move |_| neighbours)
        };
        log.u32(created.is_some() as u32 + others().count() as u32);
        if let Some(b) = created {
            log.structure(&self.structure(b));
        }
        for m in others() {
            log.structure(&self.structure(&liq.bridges[m]));
        }
        log.u32(1);
        log.u64(link.0);
        log.u64(link.1);
        log.end();
    }

    /// The liquid put in: every grain's film and every bridge appear (a source event; the
    /// digest covers the grains and the pairs the wetting read).
    pub fn wetting(&self, log: &mut EventBuffer, liq: &Liquid, order: u32) {
        let n = liq.film.len();
        log.begin(liq.next_event, self.step, order, Criterion::Wetting);
        log.u32(n as u32);
        for g in 0..n as u32 {
            log.u32(g);
        }
        log.u32(liq.bridges.len() as u32);
        for b in &liq.bridges {
            log.u64(b.key);
        }
        log.u32(0);
        log.u32(0);
        log.mark_before();
        for _ in 0..n {
            log.f64(0.0);
        }
        log.u32(0);
        let mut h = blake3::Hasher::new();
        let p = &self.world.particles;
        for g in 0..n {
            let x = &p.pos[g];
            hash_f64(&mut h, &[x.x, x.y, x.z, p.radius[g]]);
        }
        for b in &liq.bridges {
            h.update(&b.key.to_le_bytes());
        }
        log.digest(h);
        for &f in &liq.film {
            log.f64(f);
        }
        log.u32(liq.bridges.len() as u32);
        for b in &liq.bridges {
            log.structure(&self.structure(b));
        }
        log.u32(liq.bridges.len() as u32);
        for b in &liq.bridges {
            log.u64(0);
            log.u64(b.id);
        }
        log.end();
    }
}
