//! Criterion i1 (paper §2.2.2; liquid_model.md §6 i1): two bridges on a grain touch, and the
//! throat between three wet edges fills — a trimer forms, or the clusters of its bridges merge.
//!
//! **Test.** An unfilled, liquid-eligible interior face whose three edges all carry liquid
//! (isolated bridges or cluster members) fires when at one of its grains v, with neighbours
//! w₁, w₂, the wetted caps meet: δ_vw₁ + δ_vw₂ ≥ ∠(P_w₁ − P_v, P_w₂ − P_v) (the seed's
//! ½(β + β) > 2α with β = 2δ, brief §1.3). Each δ is the bridge's own filling half-angle on v:
//! an isolated bridge's from its volume and gap, a member bridge's at its cluster's pressure.
//!
//! **Volume condition** (the seed's, and the brief's anti-oscillation rule): the merged liquid
//! (the face's isolated bridges and every cluster of its edges) must hold the new cluster at a
//! pressure where none of its throats drains (H_men ≥ κR, d1). Otherwise the face stays
//! unfilled (the meniscus is pinned).
//!
//! **Action.** The face is filled: one cluster holds the face, the faces of the merged
//! clusters, and the merged volume; its pressure is solved. A single merged cluster keeps its
//! id (it grows); a trimer born of three isolated bridges, or a merger of several clusters,
//! gets a new id, with a link from every parent.

use super::owners::{face_edges, NONE};
use super::{Context, Criterion, Event, Rule, State};
use crate::step::liquid::laws::BridgeError;
use crate::step::liquid::pressure::Body;
use crate::world::{Clamp, Cluster};

#[derive(Default, Debug)]
pub struct Scratch {
    faces: Vec<u32>,
    /// The plan of the last validated face: merged clusters, absorbed bridges, the new faces.
    merge: Vec<u32>,
    absorb: Vec<u32>,
    union: Vec<u32>,
    cells: Vec<u32>,
}

/// The validated merge: volume and solved pressure of the new cluster.
#[derive(Clone, Copy, Debug)]
pub struct Plan {
    volume: f64,
    pressure: f64,
    clamp: Clamp,
    /// The vertex (0..3 of the face) where the caps met, and the angles read.
    vertex: u32,
    read: [f64; 3],
}

impl Scratch {
    /// Filling half-angle on grain `v` of the liquid on edge `e` (its other grain `w`).
    fn delta(cx: &Context, st: &State, e: u32, v: usize, w: usize) -> Result<f64, BridgeError> {
        let laws = cx.laws.as_ref().expect("i1 runs with the cluster model");
        let k = st.owners.edge_cluster[e as usize];
        if k != NONE {
            let dp = st.liq.clusters[k as usize].pressure;
            let b = laws.bridge(cx.world, v, w, dp)?;
            return Ok(b.delta[0]);
        }
        let m = st.owners.edge_bridge[e as usize] as usize;
        let vol = st.liq.bridges[m].volume;
        crate::step::liquid::bridge_delta(cx.world, laws.table, v, w, vol)
    }
}

impl Rule for Scratch {
    type Candidate = u32;
    type Plan = Plan;
    const CRITERION: Criterion = Criterion::I1;

    fn candidates(&mut self, cx: &Context, st: &State) {
        self.faces.clear();
        let Some(laws) = &cx.laws else {
            return;
        };
        let topo = laws.pores.topology();
        let elig = &laws.pores.faces().eligible;
        for f in 0..topo.num_faces() as u32 {
            if !elig[f as usize]
                || topo.face_on_hull(f)
                || st.owners.face_cluster[f as usize] != NONE
            {
                continue;
            }
            if st.owners.edges_of(f).iter().all(|&e| st.owners.wet(e)) {
                self.faces.push(f);
            }
        }
    }

    fn candidate(&self, k: usize) -> Option<u32> {
        self.faces.get(k).copied()
    }

    fn validate(&mut self, cx: &Context, st: &State, f: u32) -> Result<Option<Plan>, BridgeError> {
        let laws = cx.laws.as_ref().expect("i1 runs with the cluster model");
        let topo = laws.pores.topology();
        let edges = st.owners.edges_of(f);
        if st.owners.face_cluster[f as usize] != NONE || !edges.iter().all(|&e| st.owners.wet(e)) {
            return Ok(None);
        }
        let g = topo.faces[f as usize].map(|x| x as usize);
        // Edges at each vertex: v0: (e01, e02), v1: (e01, e12), v2: (e02, e12).
        let at = [
            (g[0], [(edges[0], g[1]), (edges[1], g[2])]),
            (g[1], [(edges[0], g[0]), (edges[2], g[2])]),
            (g[2], [(edges[1], g[0]), (edges[2], g[1])]),
        ];
        let mut hit = None;
        for (k, &(v, [(e1, w1), (e2, w2)])) in at.iter().enumerate() {
            let d1 = Self::delta(cx, st, e1, v, w1)?;
            let d2 = Self::delta(cx, st, e2, v, w2)?;
            let u1 = crate::step::liquid::pressure::direction(cx.world, v, w1);
            let u2 = crate::step::liquid::pressure::direction(cx.world, v, w2);
            let angle = crate::math::acos(u1.dot(&u2).clamp(-1.0, 1.0));
            if d1 + d2 >= angle {
                hit = Some((k as u32, [d1, d2, angle]));
                break;
            }
        }
        let Some((vertex, read)) = hit else {
            return Ok(None);
        };
        // The merged liquid.
        self.merge.clear();
        self.absorb.clear();
        let mut volume = 0.0;
        for &e in &edges {
            let k = st.owners.edge_cluster[e as usize];
            if k != NONE {
                if !self.merge.contains(&k) {
                    self.merge.push(k);
                }
            } else {
                self.absorb.push(st.owners.edge_bridge[e as usize]);
            }
        }
        self.merge.sort_unstable();
        self.absorb.sort_unstable();
        self.union.clear();
        self.union.push(f);
        self.cells.clear();
        for &k in &self.merge {
            let c = &st.liq.clusters[k as usize];
            volume += c.volume;
            self.union.extend_from_slice(&c.faces);
            self.cells.extend_from_slice(&c.cells);
        }
        self.cells.sort_unstable();
        for &m in &self.absorb {
            volume += st.liq.bridges[m as usize].volume;
        }
        self.union.sort_unstable();
        let body = Body {
            faces: &self.union,
            cells: &self.cells,
        };
        let Some((pressure, clamp)) =
            super::fill::holding_pressure(cx.world, laws, body, volume, None)?
        else {
            return Ok(None);
        };
        Ok(Some(Plan {
            volume,
            pressure,
            clamp,
            vertex,
            read,
        }))
    }

    fn apply(
        &mut self,
        cx: &Context,
        st: &mut State,
        f: u32,
        plan: Plan,
        mut rec: Option<&mut Event>,
    ) {
        let laws = cx.laws.as_ref().expect("i1 runs with the cluster model");
        let topo = laws.pores.topology();
        if let Some(e) = rec.as_deref_mut() {
            let g = topo.faces[f as usize];
            e.grains.extend(g);
            for &ed in &face_edges(topo, f) {
                let [a, b] = topo.edges[ed as usize];
                e.edges.push(crate::world::contact_key(a, b));
            }
            e.faces.push(f);
            for &gr in &g {
                e.film_before.push(st.liq.film[gr as usize]);
            }
            for &k in &self.merge {
                e.before.push(super::record::cluster_structure(
                    &st.liq.clusters[k as usize],
                    topo,
                ));
            }
            for &m in &self.absorb {
                e.before.push(super::record::bridge_structure(
                    cx,
                    &st.liq.bridges[m as usize],
                ));
            }
            let mut h = super::record::reads(cx, &g.map(|x| x as usize), &plan.read);
            h.update(&plan.vertex.to_le_bytes());
            e.seal_digest(h);
        }
        let grown = Cluster {
            id: 0,
            volume: plan.volume,
            faces: self.union.clone(),
            cells: self.cells.clone(),
            pressure: plan.pressure,
            clamp: plan.clamp,
        };
        let edges = face_edges(topo, f);
        let (slot, parents) = super::merge::merge(st, &self.merge, &self.absorb, &edges, grown);
        st.stats.clusters_formed += 1;
        if let Some(e) = rec {
            let g = topo.faces[f as usize];
            for &gr in &g {
                e.film_after.push(st.liq.film[gr as usize]);
            }
            let c = &st.liq.clusters[slot];
            e.after.push(super::record::cluster_structure(c, topo));
            for p in parents {
                e.links.push((p, c.id));
            }
        }
    }
}
