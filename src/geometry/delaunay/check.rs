//! Consistency of a [`Triangulation`]'s tables read from outside (a checkpoint): every
//! length and every id in range, so that code indexing by them cannot panic.
//!
//! Why here: [`Triangulation::build`] makes consistent tables by construction, but a saved
//! world is decoded from bytes whose checksum proves only that they were written as they are,
//! not that they were written by this version of the code, or by it at all.

use super::{Triangulation, NONE};

impl Triangulation {
    /// Checks that every table has its length and every id it holds is in range (vertex ids
    /// below `num_vertices`, cell, face and edge ids below their counts, [`NONE`] only where
    /// "no element" is meaningful: a hull face's outer cell, a hull cell's missing neighbour),
    /// and that the CSR offsets are monotone and within their lists. The first failure is
    /// returned, naming the table. It does not check the geometry (that the cells are
    /// Delaunay, or that the adjacency is symmetric): a consistent but wrong network gives
    /// wrong numbers, never a panic.
    pub fn check_tables(&self) -> Result<(), String> {
        let (nv, nc) = (self.num_vertices as usize, self.cells.len());
        let (nf, ne) = (self.faces.len(), self.edges.len());
        let len = |name: &str, got: usize, want: usize| {
            if got == want {
                Ok(())
            } else {
                Err(format!("{name}: {got} entries, {want} expected"))
            }
        };
        let ids = |name: &str, v: &mut dyn Iterator<Item = u32>, n: usize, none_ok: bool| {
            for x in v {
                if !((x as usize) < n || (none_ok && x == NONE)) {
                    return Err(format!("{name}: id {x} out of range (count {n})"));
                }
            }
            Ok(())
        };
        len("cell_neighbors", self.cell_neighbors.len(), nc)?;
        len("cell_faces", self.cell_faces.len(), nc)?;
        len("cell_edges", self.cell_edges.len(), nc)?;
        len("face_cells", self.face_cells.len(), nf)?;
        len("edge_on_hull", self.edge_on_hull.len(), ne)?;
        len("edge_ring_offsets", self.edge_ring_offsets.len(), ne + 1)?;
        len(
            "vertex_cell_offsets",
            self.vertex_cell_offsets.len(),
            nv + 1,
        )?;
        len("vertex_on_hull", self.vertex_on_hull.len(), nv)?;
        ids(
            "cells",
            &mut self.cells.iter().flatten().copied(),
            nv,
            false,
        )?;
        ids(
            "faces",
            &mut self.faces.iter().flatten().copied(),
            nv,
            false,
        )?;
        ids(
            "edges",
            &mut self.edges.iter().flatten().copied(),
            nv,
            false,
        )?;
        let nbs = &mut self.cell_neighbors.iter().flatten().copied();
        ids("cell_neighbors", nbs, nc, true)?;
        ids(
            "cell_faces",
            &mut self.cell_faces.iter().flatten().copied(),
            nf,
            false,
        )?;
        ids(
            "cell_edges",
            &mut self.cell_edges.iter().flatten().copied(),
            ne,
            false,
        )?;
        ids(
            "face_cells (first)",
            &mut self.face_cells.iter().map(|c| c[0]),
            nc,
            false,
        )?;
        ids(
            "face_cells (second)",
            &mut self.face_cells.iter().map(|c| c[1]),
            nc,
            true,
        )?;
        ids("edge_ring", &mut self.edge_ring.iter().copied(), nc, false)?;
        ids(
            "vertex_cell_list",
            &mut self.vertex_cell_list.iter().copied(),
            nc,
            false,
        )?;
        csr(
            "edge_ring_offsets",
            &self.edge_ring_offsets,
            self.edge_ring.len(),
        )?;
        csr(
            "vertex_cell_offsets",
            &self.vertex_cell_offsets,
            self.vertex_cell_list.len(),
        )
    }
}

/// CSR offsets: starting at 0, never decreasing, the last one the list's length.
fn csr(name: &str, offsets: &[u32], list: usize) -> Result<(), String> {
    let ok = offsets.first() == Some(&0)
        && offsets.windows(2).all(|w| w[0] <= w[1])
        && offsets.last().is_some_and(|&o| o as usize == list);
    if ok {
        Ok(())
    } else {
        Err(format!(
            "{name}: not monotone from 0 to the list's length {list}"
        ))
    }
}
