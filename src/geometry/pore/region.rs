//! The liquid region of a pore network: which elements a refresh with
//! [`RefreshScope::Region`](super::RefreshScope::Region) recomputes.
//!
//! Liquid lives only on eligible elements (all vertices at least d ≈ 2R from every wall, paper
//! §2.3). The region holds what their geometry and their local Delaunay test read:
//! - cells with at least three eligible vertices: the eligible cells and both cells of every
//!   eligible face (whose Delaunay test reads the lower cell's circumsphere);
//! - the faces of those cells (each cell reads its four face areas);
//! - the edges of those cells (six lengths per cell) and every eligible edge;
//! - for the Delaunay test, the faces whose two cells are both region cells.
//!
//! The sets are bitmaps, a function of the topology and the vertex eligibility. When a few
//! vertices change eligibility (a grain crossing the exclusion distance as a wall moves: about
//! one every other step in a triaxial shear) only the elements around them are updated, at a
//! cost of some hundred element tests instead of a pass over the network.

use super::passes::Ids;
use crate::geometry::delaunay::{Triangulation, NONE};

/// Bit sets over cell, face and edge ids (bit `i % 64` of word `i / 64`).
#[derive(Debug, Clone, PartialEq, Default)]
pub(super) struct Region {
    pub cells: Vec<u64>,
    pub faces: Vec<u64>,
    pub edges: Vec<u64>,
    pub delaunay: Vec<u64>,
    /// Scratch of `update_eligibility`: the vertices that changed (empty between calls).
    pub changed: Vec<u32>,
}

#[inline(always)]
fn get(bits: &[u64], i: usize) -> bool {
    bits[i / 64] >> (i % 64) & 1 != 0
}

#[inline(always)]
fn set(bits: &mut [u64], i: usize, on: bool) {
    let m = 1u64 << (i % 64);
    let w = &mut bits[i / 64];
    *w = (*w & !m) | (m * u64::from(on));
}

/// Number of eligible vertices of cell `c` (0 for `NONE`).
#[inline(always)]
fn eligible_vertices(t: &Triangulation, ve: &[bool], c: u32) -> u32 {
    if c == NONE {
        return 0;
    }
    t.cells[c as usize]
        .iter()
        .map(|&v| u32::from(ve[v as usize]))
        .sum()
}

/// The per-element eligibility flags (an element is eligible when all its vertices are),
/// kept by the same walks that keep the region.
pub(super) struct Eligible<'a> {
    pub cells: &'a mut [bool],
    pub faces: &'a mut [bool],
    pub edges: &'a mut [bool],
}

impl Region {
    /// All sets and flags recomputed from scratch (the buffers keep their capacity).
    pub fn rebuild(&mut self, t: &Triangulation, ve: &[bool], el: Eligible<'_>) {
        let words = |n: usize| n.div_ceil(64);
        for (bits, n) in [
            (&mut self.cells, t.num_cells()),
            (&mut self.faces, t.num_faces()),
            (&mut self.edges, t.num_edges()),
            (&mut self.delaunay, t.num_faces()),
        ] {
            bits.clear();
            bits.resize(words(n), 0);
        }
        for c in 0..t.num_cells() {
            self.update_cell(t, ve, el.cells, c);
        }
        for f in 0..t.num_faces() {
            self.update_face(t, ve, el.faces, f);
        }
        for e in 0..t.num_edges() {
            self.update_edge(t, ve, el.edges, e);
        }
    }

    /// Updates the sets and flags after the vertices in `changed` switched eligibility (`ve`
    /// is the new eligibility): the cells around them, then those cells' faces and edges,
    /// which are all the elements that hold a changed vertex or whose membership can depend
    /// on one (every face and edge belongs to a cell). Same result as [`Region::rebuild`].
    pub fn update(&mut self, t: &Triangulation, ve: &[bool], el: Eligible<'_>, changed: &[u32]) {
        for &v in changed {
            for &c in t.vertex_cells(v) {
                self.update_cell(t, ve, el.cells, c as usize);
            }
        }
        for &v in changed {
            for &c in t.vertex_cells(v) {
                for &f in &t.cell_faces[c as usize] {
                    self.update_face(t, ve, el.faces, f as usize);
                }
                for &e in &t.cell_edges[c as usize] {
                    self.update_edge(t, ve, el.edges, e as usize);
                }
            }
        }
    }

    /// Cell `c`: in the region with at least three eligible vertices, eligible with four.
    #[inline(always)]
    fn update_cell(&mut self, t: &Triangulation, ve: &[bool], el: &mut [bool], c: usize) {
        let n = eligible_vertices(t, ve, c as u32);
        set(&mut self.cells, c, n >= 3);
        el[c] = n == 4;
    }

    /// Face `f` from its vertices and the (already updated) cell set.
    #[inline(always)]
    fn update_face(&mut self, t: &Triangulation, ve: &[bool], el: &mut [bool], f: usize) {
        let [c0, c1] = t.face_cells[f];
        let r0 = get(&self.cells, c0 as usize);
        let r1 = c1 != NONE && get(&self.cells, c1 as usize);
        set(&mut self.faces, f, r0 | r1);
        set(&mut self.delaunay, f, r0 & r1);
        el[f] = t.faces[f].iter().all(|&v| ve[v as usize]);
    }

    /// Edge `e` from its endpoints and the (already updated) cell set.
    #[inline(always)]
    fn update_edge(&mut self, t: &Triangulation, ve: &[bool], el: &mut [bool], e: usize) {
        let [a, b] = t.edges[e];
        let eligible = ve[a as usize] && ve[b as usize];
        let on = eligible
            || t.edge_cells(e as u32)
                .iter()
                .any(|&c| get(&self.cells, c as usize));
        set(&mut self.edges, e, on);
        el[e] = eligible;
    }
}

/// The ids of a bit set, in increasing order.
#[derive(Clone, Copy)]
pub(super) struct Marked<'a>(pub &'a [u64]);

pub(super) struct BitIter<'a> {
    words: &'a [u64],
    /// Index of the word after `cur`'s.
    next: usize,
    cur: u64,
}

impl Iterator for BitIter<'_> {
    type Item = usize;
    #[inline(always)]
    fn next(&mut self) -> Option<usize> {
        while self.cur == 0 {
            self.cur = *self.words.get(self.next)?;
            self.next += 1;
        }
        let b = self.cur.trailing_zeros() as usize;
        self.cur &= self.cur - 1;
        Some((self.next - 1) * 64 + b)
    }
}

impl<'a> Ids for Marked<'a> {
    type Iter = BitIter<'a>;
    #[inline(always)]
    fn iter(self) -> BitIter<'a> {
        BitIter {
            words: self.0,
            next: 0,
            cur: 0,
        }
    }
}

impl Region {
    /// Number of members of a set.
    pub fn count(bits: &[u64]) -> u32 {
        bits.iter().map(|w| w.count_ones()).sum()
    }

    #[cfg(test)]
    fn ids(bits: &[u64]) -> impl Iterator<Item = usize> + '_ {
        Marked(bits).iter()
    }
}

#[cfg(test)]
mod tests {
    use super::super::{PoreNetwork, WallExclusion, WallPlane};
    use super::*;
    use crate::math::test_uniform;

    /// Jittered simple-cubic centres (spacing 2.2, R = 1) in an m³ box.
    fn grains(m: usize, seed: u64) -> Vec<[f64; 3]> {
        let mut u = test_uniform(seed);
        let mut pts = Vec::new();
        for i in 0..m {
            for j in 0..m {
                for k in 0..m {
                    let mut c = |a: usize| 2.2 * a as f64 + 0.6 * (u() - 0.5);
                    pts.push([c(i), c(j), c(k)]);
                }
            }
        }
        pts
    }

    /// Six planes around the box [0, hi]³, 2.5 outside it, but the first at `x = inset`.
    fn walls(hi: f64, inset: f64) -> Vec<WallPlane> {
        (0..3)
            .flat_map(|k| {
                let mut n = [0.0; 3];
                n[k] = 1.0;
                [
                    WallPlane::new(n, if k == 0 { inset } else { -2.5 }).unwrap(),
                    WallPlane::new(n.map(|x| -x), -(hi + 2.5)).unwrap(),
                ]
            })
            .collect()
    }

    /// The sets and element eligibility recomputed from scratch (the definitions in the
    /// module docs, written out directly).
    fn check_from_scratch(net: &PoreNetwork) {
        let t = &net.topo;
        let ve = &net.vertex_eligible;
        let n_el = |w: &[u32]| w.iter().filter(|&&v| ve[v as usize]).count();
        let cells: Vec<bool> = t.cells.iter().map(|w| n_el(w) >= 3).collect();
        let r = &net.region;
        for (c, w) in t.cells.iter().enumerate() {
            assert_eq!(get(&r.cells, c), cells[c], "cell {c}");
            assert_eq!(net.cells.eligible[c], n_el(w) == 4, "cell {c}");
        }
        for (f, tri) in t.faces.iter().enumerate() {
            let [c0, c1] = t.face_cells[f];
            let (r0, r1) = (cells[c0 as usize], c1 != NONE && cells[c1 as usize]);
            assert_eq!(get(&r.faces, f), r0 || r1, "face {f}");
            assert_eq!(get(&r.delaunay, f), r0 && r1, "face {f}");
            assert_eq!(net.faces.eligible[f], n_el(tri) == 3, "face {f}");
        }
        for (e, pair) in t.edges.iter().enumerate() {
            let of_cell =
                (0..t.num_cells()).any(|c| cells[c] && t.cell_edges[c].contains(&(e as u32)));
            let eligible = n_el(pair) == 2;
            assert_eq!(get(&r.edges, e), eligible || of_cell, "edge {e}");
            assert_eq!(net.edges.eligible[e], eligible, "edge {e}");
        }
        // Rebuilding gives the same sets, and so does deserialization (which rebuilds them).
        let mut fresh = Region::default();
        let (mut c, mut f, mut e) = (
            net.cells.eligible.clone(),
            net.faces.eligible.clone(),
            net.edges.eligible.clone(),
        );
        let el = Eligible {
            cells: &mut c,
            faces: &mut f,
            edges: &mut e,
        };
        fresh.rebuild(t, ve, el);
        assert_eq!(&fresh, r);
        assert_eq!(
            (&c, &f, &e),
            (
                &net.cells.eligible,
                &net.faces.eligible,
                &net.edges.eligible
            )
        );
    }

    /// A wall moving in by small steps: a few vertices change eligibility per step (the
    /// incremental update), then jumps that change many (the full recompute), then back out
    /// by small steps; every state matches the from-scratch definition.
    #[test]
    fn incremental_updates_match_the_definition() {
        let m = 7;
        let pts = grains(m, 0x5eed);
        let radius = vec![1.0; pts.len()];
        let mut net = PoreNetwork::build(&pts, &radius).unwrap();
        let hi = 2.2 * (m - 1) as f64;
        check_from_scratch(&net);
        let excl = WallExclusion { distance: 2.0 };
        let (mut few, mut many) = (0, 0);
        let mut insets: Vec<f64> = (0..60).map(|k| -2.0 + 0.05 * k as f64).collect();
        insets.extend([9.0, 0.5, 7.0]);
        insets.extend((0..40).map(|k| 7.0 - 0.05 * k as f64));
        for inset in insets {
            let before = net.vertex_eligible.clone();
            net.update_eligibility(&pts, &walls(hi, inset), excl)
                .unwrap();
            let changed = (0..pts.len())
                .filter(|&v| before[v] != net.vertex_eligible[v])
                .count();
            if changed * 16 > pts.len() {
                many += 1;
            } else if changed > 0 {
                few += 1;
            }
            assert!(net.region.changed.is_empty());
            check_from_scratch(&net);
        }
        assert!(few >= 10 && many >= 2, "few {few}, many {many}");
    }

    #[test]
    fn bit_iteration_lists_set_bits_in_order() {
        let mut bits = vec![0u64; 4];
        let on = [0usize, 1, 63, 64, 130, 191, 255];
        for &i in &on {
            set(&mut bits, i, true);
        }
        set(&mut bits, 1, false);
        set(&mut bits, 5, false);
        let got: Vec<usize> = Region::ids(&bits).collect();
        assert_eq!(got, vec![0, 63, 64, 130, 191, 255]);
        assert_eq!(Region::count(&bits), 6);
        assert_eq!(Region::ids(&[0, 0]).count(), 0);
        assert!(get(&bits, 191) && !get(&bits, 192));
    }
}
