//! Criterion d3 (paper §2.2.1; liquid_model.md §6 d3): a bridge ruptures when the gap of its
//! grains reaches the rupture distance S_c of its law. Its volume returns half to each grain,
//! shared equally over that grain's other liquid contacts — its isolated bridges and the
//! member bridges of clusters at it, a member's share going to its cluster — or kept as film
//! when it has none (the brief's \[PROPOSED\] redistribution).
//!
//! Candidates: every bridge, in key order; each is tested with the volume the earlier
//! ruptures of the step left it.

use super::record::{bridge_after, bridge_before};
use super::{Context, Criterion, Event, Rule, State};
use crate::step::liquid::gap;
use crate::step::liquid::laws::BridgeError;
use crate::world::split_key;

#[derive(Default, Debug)]
pub struct Scratch {
    /// The bridges at the stage start (indices into the liquid's list).
    count: usize,
    /// The clusters of the member bridges at a grain, one entry per member bridge.
    members: Vec<u32>,
    edges: Vec<u32>,
}

impl Scratch {
    /// The cluster (index) of every member bridge at grain `g`, in edge order.
    fn members_at(&mut self, cx: &Context, st: &State, g: usize) {
        self.members.clear();
        let Some(laws) = &cx.laws else {
            return;
        };
        let topo = laws.pores.topology();
        self.edges.clear();
        for &c in topo.vertex_cells(g as u32) {
            let verts = topo.cells[c as usize];
            for (k, [a, b]) in crate::geometry::delaunay::LOCAL_EDGES.iter().enumerate() {
                if verts[*a] as usize == g || verts[*b] as usize == g {
                    self.edges.push(topo.cell_edges[c as usize][k]);
                }
            }
        }
        self.edges.sort_unstable();
        self.edges.dedup();
        for &e in &self.edges {
            let k = st.owners.edge_cluster[e as usize];
            if k != super::owners::NONE {
                self.members.push(k);
            }
        }
    }
}

impl Scratch {
    /// The clusters that share the liquid of a rupture on (i, j), in index order.
    fn receiving(&mut self, cx: &Context, st: &State, i: usize, j: usize) -> Vec<u32> {
        let mut ks = Vec::new();
        for g in [i, j] {
            self.members_at(cx, st, g);
            ks.extend_from_slice(&self.members);
        }
        ks.sort_unstable();
        ks.dedup();
        ks
    }

    fn cluster(&self, cx: &Context, st: &State, k: u32) -> super::Structure {
        let topo = cx
            .laws
            .as_ref()
            .expect("members imply the model")
            .pores
            .topology();
        super::record::cluster_structure(&st.liq.clusters[k as usize], topo)
    }
}

impl Rule for Scratch {
    /// Index of the bridge.
    type Candidate = usize;
    /// The gap and S_c it was found with.
    type Plan = [f64; 2];
    const CRITERION: Criterion = Criterion::D3;

    fn candidates(&mut self, _: &Context, st: &State) {
        self.count = st.liq.bridges.len();
    }

    fn candidate(&self, k: usize) -> Option<usize> {
        (k < self.count).then_some(k)
    }

    fn validate(
        &mut self,
        cx: &Context,
        st: &State,
        m: usize,
    ) -> Result<Option<[f64; 2]>, BridgeError> {
        if !st.adj.is_alive(m) {
            return Ok(None);
        }
        let b = &st.liq.bridges[m];
        let (i, j) = split_key(b.key);
        let (i, j) = (i as usize, j as usize);
        let p = &cx.world.particles;
        let th = cx.liquid.contact_angle;
        let sc = cx
            .law
            .rupture_gap_between(b.volume, p.radius[i], p.radius[j], th)?;
        let g = gap(cx.world, i, j);
        Ok((g >= sc).then_some([g, sc]))
    }

    fn apply(
        &mut self,
        cx: &Context,
        st: &mut State,
        m: usize,
        plan: [f64; 2],
        mut rec: Option<&mut Event>,
    ) {
        let b = st.liq.bridges[m];
        let (i, j) = split_key(b.key);
        let (i, j) = (i as usize, j as usize);
        if let Some(e) = rec.as_deref_mut() {
            bridge_before(e, cx, st, (i, j, b.key), Some(m), true, &plan);
            for k in self.receiving(cx, st, i, j) {
                e.before.push(self.cluster(cx, st, k));
            }
        }
        st.adj.kill(m, i, j);
        for g in [i, j] {
            let half = 0.5 * b.volume;
            self.members_at(cx, st, g);
            let others = st.adj.alive_on(g) + self.members.len() as u32;
            if others > 0 {
                let share = half / others as f64;
                for m2 in st.adj.alive_bridges(g) {
                    st.liq.bridges[m2].volume += share;
                }
                for &k in &self.members {
                    st.liq.clusters[k as usize].volume += share;
                    st.fed.push(st.liq.clusters[k as usize].id);
                }
            } else {
                st.liq.film[g] += half;
            }
        }
        if let Some(e) = rec {
            bridge_after(e, cx, st, (i, j), None, true, (b.id, 0));
            for k in self.receiving(cx, st, i, j) {
                e.after.push(self.cluster(cx, st, k));
            }
        }
        st.stats.ruptured += 1;
    }
}
