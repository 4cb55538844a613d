//! Criterion d1 (paper §2.2.2; liquid_model.md §6 d1): a filled throat with gas on both sides
//! drains (snap-off) when its meniscus apex height falls below κR at the cluster's pressure.
//!
//! **Action** \[PROPOSED in the brief\]: the face leaves its cluster; the remaining faces fall
//! into connected components (faces sharing an edge), and the face's edges that no remaining
//! face holds become isolated bridges. The cluster's volume is shared among all of them at one
//! common pressure: the ΔP where Σ components V_c(ΔP) + Σ freed V_b(ΔP, S) = V_K, each part
//! then holding its own V(ΔP) (the largest part takes the round-off remainder, so the volume
//! is conserved exactly). An isolated trimer thus becomes three bridges at equal pressure. The
//! component with the most faces keeps the cluster's id; every other part gets a new one, each
//! linked to the parent. A freed edge with no stable bridge at that pressure (volume 0) holds
//! no bridge.

use super::owners::{face_edges, NONE};
use super::{Context, Criterion, Event, Rule, State};
use crate::step::liquid::laws::BridgeError;
use crate::world::{contact_key, Bridge, Clamp, Cluster};

#[derive(Default, Debug)]
pub struct Scratch {
    found: Vec<(u32, u32)>,
    /// The split of the last validated candidate: remaining faces, the component of each, the
    /// freed edges.
    rest: Vec<u32>,
    comp: Vec<u32>,
    freed: Vec<u32>,
    pairs: Vec<(u32, u32)>,
}

#[derive(Clone, Copy, Debug)]
pub struct Plan {
    pressure: f64,
    clamp: Clamp,
    h_men: f64,
    components: u32,
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[x as usize];
        parent[x as usize] = parent[p as usize];
        x = p;
    }
    x
}

impl Scratch {
    /// Components of `self.rest` (faces sharing an edge), labelled 0.. in order of each
    /// component's first face; returns their number.
    fn components(&mut self, topo: &crate::geometry::delaunay::Triangulation) -> u32 {
        let n = self.rest.len();
        self.pairs.clear();
        for (k, &f) in self.rest.iter().enumerate() {
            for e in face_edges(topo, f) {
                self.pairs.push((e, k as u32));
            }
        }
        self.pairs.sort_unstable();
        let mut parent: Vec<u32> = (0..n as u32).collect();
        for w in self.pairs.windows(2) {
            if w[0].0 == w[1].0 {
                let (a, b) = (find(&mut parent, w[0].1), find(&mut parent, w[1].1));
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        }
        self.comp.clear();
        let mut label = vec![NONE; n];
        let mut count = 0;
        for k in 0..n as u32 {
            let r = find(&mut parent, k) as usize;
            if label[r] == NONE {
                label[r] = count;
                count += 1;
            }
            self.comp.push(label[r]);
        }
        count
    }
}

impl Rule for Scratch {
    /// (cluster index, face).
    type Candidate = (u32, u32);
    type Plan = Plan;
    const CRITERION: Criterion = Criterion::D1;

    fn candidates(&mut self, cx: &Context, st: &State) {
        self.found.clear();
        let Some(laws) = &cx.laws else {
            return;
        };
        for (k, c) in st.liq.clusters.iter().enumerate() {
            if c.faces.is_empty() {
                continue;
            }
            let r_men = laws.r_men(c.pressure);
            for &f in &c.faces {
                if laws.drains(cx.world, f, r_men) {
                    self.found.push((k as u32, f));
                }
            }
        }
    }

    fn candidate(&self, k: usize) -> Option<(u32, u32)> {
        self.found.get(k).copied()
    }

    fn validate(
        &mut self,
        cx: &Context,
        st: &State,
        (k, f): (u32, u32),
    ) -> Result<Option<Plan>, BridgeError> {
        let laws = cx.laws.as_ref().expect("d1 runs with the cluster model");
        let c = &st.liq.clusters[k as usize];
        if c.faces.binary_search(&f).is_err() {
            return Ok(None);
        }
        let r_men = laws.r_men(c.pressure);
        if !laws.drains(cx.world, f, r_men) {
            return Ok(None);
        }
        let h_men = laws.side(cx.world, f, r_men).h_men;
        let topo = laws.pores.topology();
        self.rest.clear();
        self.rest
            .extend(c.faces.iter().copied().filter(|&t| t != f));
        let components = self.components(topo);
        self.freed.clear();
        for e in face_edges(topo, f) {
            let held = self.rest.iter().any(|&t| face_edges(topo, t).contains(&e));
            if !held {
                self.freed.push(e);
            }
        }
        let extra: Vec<(usize, usize)> = self
            .freed
            .iter()
            .map(|&e| {
                let [a, b] = topo.edges[e as usize];
                (a as usize, b as usize)
            })
            .collect();
        let (pressure, clamp) = laws.solve(cx.world, &self.rest, &extra, c.volume)?;
        Ok(Some(Plan {
            pressure,
            clamp,
            h_men,
            components,
        }))
    }

    fn apply(
        &mut self,
        cx: &Context,
        st: &mut State,
        (k, f): (u32, u32),
        plan: Plan,
        mut rec: Option<&mut Event>,
    ) {
        let laws = cx.laws.as_ref().expect("d1 runs with the cluster model");
        let topo = laws.pores.topology();
        let g = topo.faces[f as usize];
        let parent = st.liq.clusters[k as usize].clone();
        if let Some(e) = rec.as_deref_mut() {
            e.grains.extend(g);
            for &ed in &face_edges(topo, f) {
                let [a, b] = topo.edges[ed as usize];
                e.edges.push(contact_key(a, b));
            }
            e.faces.push(f);
            for &gr in &g {
                e.film_before.push(st.liq.film[gr as usize]);
            }
            e.before
                .push(super::record::cluster_structure(&parent, topo));
            let h = super::record::reads(
                cx,
                &g.map(|x| x as usize),
                &[parent.pressure, plan.h_men, plan.pressure],
            );
            e.seal_digest(h);
        }
        st.owners.unmark(&parent.faces);
        // The parts at the common pressure: components, then freed bridges.
        let nc = plan.components as usize;
        let mut comp_faces: Vec<Vec<u32>> = vec![Vec::new(); nc];
        for (&t, &l) in self.rest.iter().zip(&self.comp) {
            comp_faces[l as usize].push(t);
        }
        let mut volumes: Vec<f64> = Vec::with_capacity(nc + self.freed.len());
        for faces in &comp_faces {
            // Errors were ruled out by the same evaluation in the solve.
            volumes.push(
                laws.cluster_volume(cx.world, faces, plan.pressure)
                    .unwrap_or(0.0),
            );
        }
        for &e in &self.freed {
            let [a, b] = topo.edges[e as usize];
            volumes.push(
                laws.bridge(cx.world, a as usize, b as usize, plan.pressure)
                    .map_or(0.0, |x| x.volume),
            );
        }
        // A clamped solve does not hold V_K exactly: the parts are scaled to it first.
        let sum: f64 = volumes.iter().sum();
        if plan.clamp != Clamp::Solved && sum > 0.0 {
            let scale = parent.volume / sum;
            for v in &mut volumes {
                *v *= scale;
            }
        }
        // The largest part takes the remainder: exact conservation.
        let largest = (0..volumes.len()).fold(
            0,
            |best, i| if volumes[i] > volumes[best] { i } else { best },
        );
        let others: f64 = (0..volumes.len())
            .filter(|&i| i != largest)
            .map(|i| volumes[i])
            .sum();
        if !volumes.is_empty() {
            volumes[largest] = parent.volume - others;
        } else {
            // Nothing to hold the liquid (cannot happen: a face has three edges); films keep it.
            for &gr in &g {
                st.liq.film[gr as usize] += parent.volume / 3.0;
            }
        }
        // The component with the most faces keeps the id (ties: the first).
        let keeper = (0..nc).fold(None, |best: Option<usize>, i| match best {
            Some(b) if comp_faces[b].len() >= comp_faces[i].len() => Some(b),
            _ => Some(i),
        });
        let mut children: Vec<u64> = Vec::new();
        {
            let slot = &mut st.liq.clusters[k as usize];
            slot.faces.clear();
            slot.volume = 0.0;
        }
        for (i, faces) in comp_faces.into_iter().enumerate() {
            if Some(i) == keeper {
                let c = &mut st.liq.clusters[k as usize];
                c.faces = faces;
                c.volume = volumes[i];
                c.pressure = plan.pressure;
                c.clamp = plan.clamp;
                st.owners.mark(&c.faces, k);
                children.push(c.id);
            } else {
                let id = st.liq.new_structure_id();
                let idx = st.liq.clusters.len() as u32;
                st.owners.mark(&faces, idx);
                st.liq.clusters.push(Cluster {
                    id,
                    volume: volumes[i],
                    faces,
                    pressure: plan.pressure,
                    clamp: plan.clamp,
                });
                children.push(id);
            }
        }
        for (n, &e) in self.freed.iter().enumerate() {
            let v = volumes[nc + n];
            if v <= 0.0 {
                continue;
            }
            let [a, b] = topo.edges[e as usize];
            let id = st.liq.new_structure_id();
            st.new.push(Bridge {
                key: contact_key(a, b),
                volume: v,
                id,
            });
            children.push(id);
        }
        st.stats.throats_drained += 1;
        if let Some(e) = rec {
            for &gr in &g {
                e.film_after.push(st.liq.film[gr as usize]);
            }
            for &id in &children {
                if let Some(c) = st.liq.clusters.iter().find(|c| c.id == id) {
                    e.after.push(super::record::cluster_structure(c, topo));
                } else if let Some(b) = st.new.iter().find(|b| b.id == id) {
                    e.after.push(super::record::bridge_structure(cx, b));
                }
                e.links.push((parent.id, id));
            }
        }
    }
}
