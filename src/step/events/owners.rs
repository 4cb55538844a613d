//! Which liquid structure holds each edge and face of the pore network: the isolated bridge on
//! an edge, the cluster an edge or a filled face belongs to. Rebuilt from the liquid state at
//! the start of every sweep of the instability loop and kept current by the rules that change
//! it, so a criterion finds its candidates' neighbours without searching.

use crate::geometry::delaunay::Triangulation;
use crate::world::Liquid;
use std::sync::Arc;

pub const NONE: u32 = u32::MAX;

#[derive(Default, Debug)]
pub struct Owners {
    /// Per edge: index of the isolated bridge on it (NONE: none).
    pub edge_bridge: Vec<u32>,
    /// Per edge: index of the cluster it is a member bridge of (NONE: none).
    pub edge_cluster: Vec<u32>,
    /// Per face: index of the cluster that filled it (NONE: not filled).
    pub face_cluster: Vec<u32>,
    /// Per cell: index of the cluster that filled it (NONE: not filled).
    pub cell_cluster: Vec<u32>,
    /// Per cell: trapped gas.
    pub trapped: Vec<bool>,
    /// The three edge ids of every face of `cached` (their binary searches were a fifth of a
    /// wet step's profile). The pointer decides only whether to recompute, never a value.
    cached: Option<Arc<Triangulation>>,
    face_edge: Vec<[u32; 3]>,
}

/// The three edges of face `f` (ids), in the order (v0v1, v0v2, v1v2) of its sorted vertices.
pub fn face_edges(topo: &Triangulation, f: u32) -> [u32; 3] {
    topo.face_edges(f)
}

impl Owners {
    /// From the liquid's bridges (alive ones, `alive[m]`) and clusters (empty face lists are
    /// dead clusters).
    pub fn build(&mut self, shared: &Arc<Triangulation>, liq: &Liquid, alive: &[bool]) {
        if !self.cached.as_ref().is_some_and(|c| Arc::ptr_eq(c, shared)) {
            self.face_edge = (0..shared.num_faces() as u32)
                .map(|f| face_edges(shared, f))
                .collect();
            self.cached = Some(shared.clone());
        }
        let topo: &Triangulation = shared;
        self.edge_bridge.clear();
        self.edge_bridge.resize(topo.num_edges(), NONE);
        self.edge_cluster.clear();
        self.edge_cluster.resize(topo.num_edges(), NONE);
        self.face_cluster.clear();
        self.face_cluster.resize(topo.num_faces(), NONE);
        self.cell_cluster.clear();
        self.cell_cluster.resize(topo.cells.len(), NONE);
        self.trapped.clear();
        self.trapped.resize(topo.cells.len(), false);
        for &c in &liq.trapped {
            self.trapped[c as usize] = true;
        }
        for (m, b) in liq.bridges.iter().enumerate() {
            if !alive.get(m).copied().unwrap_or(true) {
                continue;
            }
            let (i, j) = crate::world::split_key(b.key);
            // A bridge off the network (polydisperse packings) has no edge to own.
            if let Some(e) = topo.find_edge(i, j) {
                self.edge_bridge[e as usize] = m as u32;
            }
        }
        for (k, c) in liq.clusters.iter().enumerate() {
            self.mark(&c.faces, &c.cells, k as u32);
        }
    }

    /// The edges of face `f` (after [`Owners::build`]).
    pub fn edges_of(&self, f: u32) -> [u32; 3] {
        self.face_edge[f as usize]
    }

    /// Marks `faces` with their edges, and `cells`, as cluster `k`'s.
    pub fn mark(&mut self, faces: &[u32], cells: &[u32], k: u32) {
        for &c in cells {
            self.cell_cluster[c as usize] = k;
        }
        for &f in faces {
            self.face_cluster[f as usize] = k;
            for e in self.face_edge[f as usize] {
                self.edge_cluster[e as usize] = k;
            }
        }
    }

    /// Clears `faces` with their edges, and `cells` (a cluster that is being rebuilt).
    pub fn unmark(&mut self, faces: &[u32], cells: &[u32]) {
        for &c in cells {
            self.cell_cluster[c as usize] = NONE;
        }
        for &f in faces {
            self.face_cluster[f as usize] = NONE;
            for e in self.face_edge[f as usize] {
                self.edge_cluster[e as usize] = NONE;
            }
        }
    }

    /// Whether edge `e` carries liquid (an isolated bridge or a cluster's member bridge).
    pub fn wet(&self, e: u32) -> bool {
        e != NONE && (self.edge_bridge[e as usize] != NONE || self.edge_cluster[e as usize] != NONE)
    }
}
