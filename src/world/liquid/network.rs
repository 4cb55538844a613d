//! The saved part of the pore network: the Delaunay topology of the grain centres (kept while
//! the grains move, as the paper does up to a few % of strain, so it cannot be rebuilt from
//! later positions) and the liquid eligibility of every vertex.
//!
//! The topology is shared (`Arc`) with the geometry the step computes on it in its workspace
//! ([`crate::geometry::pore::PoreNetwork`]): one copy in memory, and the workspace knows from
//! the pointer whether it holds the geometry of this topology or must rebuild it (a fresh
//! workspace, a loaded checkpoint). The pointer decides only whether to recompute, never a
//! value: the liquid region's geometry has the same bits either way.
//!
//! A network read back from a checkpoint is checked table by table before use: a checkpoint's
//! checksum proves the bytes are as written, not that this version of the code wrote them, so
//! a network that decodes but does not hold together is an error naming the table, never a
//! panic in a later step.

use crate::geometry::delaunay::Triangulation;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(try_from = "Saved")]
pub struct Network {
    topology: Arc<Triangulation>,
    /// Whether each vertex (grain) may carry liquid structures: at least the wall exclusion
    /// from every wall (paper §2.3), as of the last liquid geometry stage.
    vertex_eligible: Vec<bool>,
}

impl PartialEq for Network {
    fn eq(&self, o: &Self) -> bool {
        (Arc::ptr_eq(&self.topology, &o.topology) || self.topology == o.topology)
            && self.vertex_eligible == o.vertex_eligible
    }
}

impl Network {
    /// A network on `topology` with every vertex eligible (until the next geometry stage sets
    /// the eligibility for the walls).
    pub fn new(topology: Triangulation) -> Network {
        let n = topology.num_vertices as usize;
        Network {
            topology: Arc::new(topology),
            vertex_eligible: vec![true; n],
        }
    }

    pub fn topology(&self) -> &Arc<Triangulation> {
        &self.topology
    }

    pub fn vertex_eligible(&self) -> &[bool] {
        &self.vertex_eligible
    }

    /// Records the eligibility the geometry stage computed (one entry per vertex).
    pub fn set_vertex_eligible(&mut self, eligible: &[bool]) {
        self.vertex_eligible.copy_from_slice(eligible);
    }
}

/// The saved fields, in serialization order, before their check.
#[derive(Deserialize)]
struct Saved {
    topology: Triangulation,
    vertex_eligible: Vec<bool>,
}

impl TryFrom<Saved> for Network {
    type Error = String;

    /// Checks every table length and id ([`Triangulation::check_tables`]) and the eligibility.
    fn try_from(s: Saved) -> Result<Self, String> {
        s.topology
            .check_tables()
            .map_err(|e| format!("pore network topology: {e}"))?;
        if s.vertex_eligible.len() != s.topology.num_vertices as usize {
            return Err("pore network: vertex eligibility: one per vertex expected".into());
        }
        Ok(Network {
            topology: Arc::new(s.topology),
            vertex_eligible: s.vertex_eligible,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A network whose ids do not hold together decodes to an error, not a panic, through the
    /// checkpoints' bincode (`tests/checkpoint_errors.rs` tampers every table, through JSON).
    #[test]
    fn inconsistent_saved_network_is_an_error() {
        // 60 points at pseudo-random places (a fixed LCG: no ties).
        let mut x = 99u64;
        let mut next = || {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 11) as f64 / (1u64 << 53) as f64 * 10.0
        };
        let pts: Vec<[f64; 3]> = (0..60).map(|_| [next(), next(), next()]).collect();
        let net = Network::new(Triangulation::build(&pts).unwrap());
        let cfg = bincode::config::standard();
        let decode = |n: &Network| {
            let bytes = bincode::serde::encode_to_vec(n, cfg).unwrap();
            bincode::serde::decode_from_slice::<Network, _>(&bytes, cfg).map(|r| r.0)
        };
        assert_eq!(decode(&net).unwrap(), net);
        let mut bad = [net.clone(), net.clone(), net.clone(), net.clone()];
        Arc::make_mut(&mut bad[0].topology).cells[3][1] = 1_000;
        Arc::make_mut(&mut bad[1].topology).face_cells[2][0] = 1_000_000;
        let t = Arc::make_mut(&mut bad[2].topology);
        t.edge_ring.push(0);
        t.edge_ring_offsets.pop();
        bad[3].vertex_eligible.pop();
        for (k, b) in bad.iter().enumerate() {
            let e = decode(b).expect_err("inconsistent network decoded");
            assert!(e.to_string().contains("pore network"), "case {k}: {e}");
        }
    }
}
