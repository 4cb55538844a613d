//! Splitting a cluster after a drainage (d1, d2; liquid_model.md §6 \[PROPOSED\]): the faces
//! and cells left fall into connected components (faces sharing an edge; a cell goes with its
//! faces), and the edges that no remaining face holds become isolated bridges. The cluster's
//! volume is shared among all of them at one common pressure: the ΔP where
//! Σ components V_c(ΔP) + Σ freed V_b(ΔP, S) = V_K, each part then holding its own V(ΔP) (the
//! largest part takes the round-off remainder, so the volume is conserved exactly). The
//! component with the most faces keeps the cluster's id; every other part gets a new one, each
//! linked to the parent. A freed edge with no stable bridge at that pressure (volume 0) holds
//! no bridge.

use super::owners::{face_edges, NONE};
use super::{Context, Event, State};
use crate::geometry::delaunay::Triangulation;
use crate::step::liquid::laws::BridgeError;
use crate::step::liquid::pressure::{Body, Laws};
use crate::world::{contact_key, Bridge, Clamp, Cluster};

/// The parts of one cluster without some face and cell (reused scratch).
#[derive(Default, Debug)]
pub struct Split {
    /// Remaining faces and cells, the component of each face, the freed edges.
    rest: Vec<u32>,
    cells: Vec<u32>,
    comp: Vec<u32>,
    freed: Vec<u32>,
    pairs: Vec<(u32, u32)>,
    extra: Vec<(usize, usize)>,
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

impl Split {
    /// Cluster `c` without face `face` and, when given, cell `cell`.
    pub fn prepare(&mut self, topo: &Triangulation, c: &Cluster, face: u32, cell: Option<u32>) {
        self.rest.clear();
        self.rest
            .extend(c.faces.iter().copied().filter(|&t| t != face));
        self.cells.clear();
        self.cells
            .extend(c.cells.iter().copied().filter(|&x| Some(x) != cell));
        self.components = self.components(topo);
        self.freed.clear();
        for e in face_edges(topo, face) {
            let held = self.rest.iter().any(|&t| face_edges(topo, t).contains(&e));
            if !held {
                self.freed.push(e);
            }
        }
        self.extra.clear();
        for &e in &self.freed {
            let [a, b] = topo.edges[e as usize];
            self.extra.push((a as usize, b as usize));
        }
    }

    /// The common pressure of the parts holding `volume`.
    pub fn solve(
        &self,
        cx: &Context,
        laws: &Laws,
        volume: f64,
    ) -> Result<(f64, Clamp), BridgeError> {
        let body = Body {
            faces: &self.rest,
            cells: &self.cells,
        };
        laws.solve(cx.world, body, &self.extra, volume)
    }

    /// Components of `self.rest` (faces sharing an edge), labelled 0.. in order of each
    /// component's first face; returns their number.
    fn components(&mut self, topo: &Triangulation) -> u32 {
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

    /// Replaces cluster `k` by the parts at `pressure` (the solve's result); returns the ids of
    /// the children (clusters, then freed bridges), and records them as `after` with links
    /// from the parent when `rec` is given.
    #[allow(clippy::too_many_arguments)]
    pub fn apply(
        &mut self,
        cx: &Context,
        laws: &Laws,
        st: &mut State,
        k: u32,
        pressure: f64,
        clamp: Clamp,
        rec: Option<&mut Event>,
    ) {
        let topo = laws.pores.topology();
        let parent = std::mem::take(&mut st.liq.clusters[k as usize]);
        st.owners.unmark(&parent.faces, &parent.cells);
        let nc = self.components as usize;
        let mut comp_faces: Vec<Vec<u32>> = vec![Vec::new(); nc];
        for (&t, &l) in self.rest.iter().zip(&self.comp) {
            comp_faces[l as usize].push(t);
        }
        // Each remaining cell goes with the component of its first face (all its faces remain).
        let mut comp_cells: Vec<Vec<u32>> = vec![Vec::new(); nc];
        for &c in &self.cells {
            let f = topo.cell_faces[c as usize][0];
            if let Ok(i) = self.rest.binary_search(&f) {
                comp_cells[self.comp[i] as usize].push(c);
            }
        }
        let mut volumes: Vec<f64> = Vec::with_capacity(nc + self.freed.len());
        for (faces, cells) in comp_faces.iter().zip(&comp_cells) {
            // Errors were ruled out by the same evaluation in the solve.
            let body = Body { faces, cells };
            volumes.push(laws.cluster_volume(cx.world, body, pressure).unwrap_or(0.0));
        }
        for &(a, b) in &self.extra {
            volumes.push(
                laws.bridge(cx.world, a, b, pressure)
                    .map_or(0.0, |x| x.volume),
            );
        }
        // A clamped solve does not hold V_K exactly: the parts are scaled to it first.
        let sum: f64 = volumes.iter().sum();
        if clamp != Clamp::Solved && sum > 0.0 {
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
        }
        // The component with the most faces keeps the id (ties: the first).
        let keeper = (0..nc).fold(None, |best: Option<usize>, i| match best {
            Some(b) if comp_faces[b].len() >= comp_faces[i].len() => Some(b),
            _ => Some(i),
        });
        let mut children: Vec<u64> = Vec::new();
        for (i, (faces, cells)) in comp_faces.into_iter().zip(comp_cells).enumerate() {
            let child = Cluster {
                id: if Some(i) == keeper {
                    parent.id
                } else {
                    st.liq.new_structure_id()
                },
                volume: volumes[i],
                faces,
                cells,
                pressure,
                clamp,
            };
            let idx = if Some(i) == keeper {
                k
            } else {
                st.liq.clusters.push(Cluster::default());
                st.liq.clusters.len() as u32 - 1
            };
            st.owners.mark(&child.faces, &child.cells, idx);
            children.push(child.id);
            st.liq.clusters[idx as usize] = child;
        }
        for (n, &(a, b)) in self.extra.iter().enumerate() {
            let v = volumes[nc + n];
            if v <= 0.0 {
                continue;
            }
            let id = st.liq.new_structure_id();
            st.new.push(Bridge {
                key: contact_key(a as u32, b as u32),
                volume: v,
                id,
            });
            children.push(id);
        }
        if let Some(e) = rec {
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
