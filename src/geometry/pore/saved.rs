//! A [`PoreNetwork`] read back from a checkpoint: its saved fields, checked before use.
//!
//! Why a check: the liquid region and the refresh index every table by the ids the others
//! hold. A checkpoint's checksum proves the bytes are as written, not that this version of the
//! code wrote them, so a network that decodes but does not hold together must be an error
//! (naming the table), never a panic in a later step.

use super::{CellArrays, EdgeArrays, FaceArrays, PoreNetwork, RefreshReport};
use crate::geometry::delaunay::{Triangulation, NONE};
use crate::geometry::pore::region::Region;
use serde::Deserialize;

/// The saved fields of a [`PoreNetwork`], in its serialization order.
#[derive(Deserialize)]
pub(super) struct SavedNetwork {
    topo: Triangulation,
    face_far: Vec<u32>,
    cells: CellArrays,
    faces: FaceArrays,
    edges: EdgeArrays,
    vertex_eligible: Vec<bool>,
    last: RefreshReport,
}

impl TryFrom<SavedNetwork> for PoreNetwork {
    type Error = String;

    /// Checks every table length and id ([`Triangulation::check_tables`], then the far
    /// vertices and the geometry arrays), then rebuilds the liquid region.
    fn try_from(s: SavedNetwork) -> Result<Self, String> {
        let t = &s.topo;
        t.check_tables()
            .map_err(|e| format!("pore network topology: {e}"))?;
        let (nv, nc, nf, ne) = (
            t.num_vertices as usize,
            t.num_cells(),
            t.num_faces(),
            t.num_edges(),
        );
        let bad = |what: &str| Err(format!("pore network: {what}"));
        if s.face_far.len() != nf {
            return bad("far vertices: one per face expected");
        }
        // A far vertex exists exactly for the interior faces (the local Delaunay test reads
        // it and skips the hull faces by it).
        let far_ok = s.face_far.iter().zip(&t.face_cells).all(|(&v, fc)| {
            if fc[1] == NONE {
                v == NONE
            } else {
                (v as usize) < nv
            }
        });
        if !far_ok {
            return bad("far vertex out of range or on a hull face");
        }
        if s.vertex_eligible.len() != nv {
            return bad("vertex eligibility: one per vertex expected");
        }
        // Destructured so that a new array cannot be left out of the length check.
        let CellArrays {
            volume,
            grain_volume,
            pore_volume,
            circumcentre,
            circumradius,
            pore_radius,
            flags: cell_flags,
            eligible: cell_eligible,
        } = &s.cells;
        let FaceArrays {
            area,
            void_area,
            throat_radius,
            flags: face_flags,
            eligible: face_eligible,
        } = &s.faces;
        let EdgeArrays {
            length,
            gap,
            eligible: edge_eligible,
        } = &s.edges;
        let lengths = [
            ("cell volume", volume.len(), nc),
            ("cell grain volume", grain_volume.len(), nc),
            ("cell pore volume", pore_volume.len(), nc),
            ("cell circumcentre", circumcentre.len(), nc),
            ("cell circumradius", circumradius.len(), nc),
            ("cell pore radius", pore_radius.len(), nc),
            ("cell flags", cell_flags.len(), nc),
            ("cell eligibility", cell_eligible.len(), nc),
            ("face area", area.len(), nf),
            ("face void area", void_area.len(), nf),
            ("face throat radius", throat_radius.len(), nf),
            ("face flags", face_flags.len(), nf),
            ("face eligibility", face_eligible.len(), nf),
            ("edge length", length.len(), ne),
            ("edge gap", gap.len(), ne),
            ("edge eligibility", edge_eligible.len(), ne),
        ];
        if let Some((name, got, want)) = lengths.iter().find(|(_, a, b)| a != b) {
            return Err(format!(
                "pore network: {name}: {got} entries, {want} expected"
            ));
        }
        let mut net = PoreNetwork {
            topo: s.topo,
            face_far: s.face_far,
            cells: s.cells,
            faces: s.faces,
            edges: s.edges,
            vertex_eligible: s.vertex_eligible,
            last: s.last,
            region: Region::default(),
        };
        // The eligibility flags are recomputed with the region: the same values as saved.
        net.rebuild_region();
        Ok(net)
    }
}
