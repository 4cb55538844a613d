//! A liquid cluster (paper §2.2.2; liquid_model.md §3.4): a connected set of filled throats
//! (faces of the pore network) with their member bridges, holding one volume. Its Laplace
//! pressure is derived from that volume (stage 6 solves V_c(ΔP) = V_stored), so the volume is
//! the state and the pressure the solve's output, kept here for the records and forces of the
//! step that solved it.
//!
//! Member bridges are the edges of the filled faces: they have no volume of their own (the
//! cluster's volume holds them), so a bridge is either isolated (in `Liquid::bridges`) or a
//! member of exactly one cluster, never both.

use serde::{Deserialize, Serialize};

/// How the last pressure solve ended.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Clamp {
    /// V_c(ΔP) = V_stored was solved inside the bracket.
    #[default]
    Solved,
    /// More liquid than the cluster holds at the lowest suction of the bracket: the pressure
    /// is held there (imbibition criteria decide).
    OverFull,
    /// Less liquid than the cluster holds where its first throat drains: the pressure is held
    /// there (drainage, d1, decides).
    UnderFull,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Cluster {
    /// Stable structure id (shared id space with the bridges; never reused).
    pub id: u64,
    /// Stored liquid volume: the control variable.
    pub volume: f64,
    /// Filled throats (face ids of the network's topology), sorted, no repeats. Every face of
    /// a filled cell is one of them.
    pub faces: Vec<u32>,
    /// Filled pore bodies (cell ids), sorted, no repeats (liquid_model.md §3.3).
    pub cells: Vec<u32>,
    /// ΔP = P_liquid − P_gas from the last solve (< 0: suction).
    pub pressure: f64,
    pub clamp: Clamp,
}

impl Cluster {
    /// Member bridges: the distinct edges of its faces.
    pub fn member_bridges(&self, topo: &crate::geometry::delaunay::Triangulation) -> usize {
        let mut edges: Vec<[u32; 2]> = Vec::with_capacity(3 * self.faces.len());
        for &f in &self.faces {
            let [a, b, c] = topo.faces[f as usize];
            edges.extend([[a, b], [a, c], [b, c]]);
        }
        edges.sort_unstable();
        edges.dedup();
        edges.len()
    }
}

/// Morphology of a liquid structure for statistics (liquid_model.md §3.4, after Scheel et al.):
/// with no filled pore, by the number of member bridges.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Morphology {
    IsolatedBridge,
    Trimer,
    Pentamer,
    Heptamer,
    /// Any other bridge number (4, 6, more than 7) [PROPOSED: the brief counts 4 and 6 here].
    Larger,
    /// One filled pore, four menisci, six bridges.
    Tetrahedral,
    /// Any other cluster holding filled pores.
    PoreCluster,
}

impl Morphology {
    /// The class of cluster `c` (with its member bridges counted on `topo`).
    pub fn of(c: &Cluster, topo: &crate::geometry::delaunay::Triangulation) -> Morphology {
        match c.cells.len() {
            0 => Morphology::of_bridges(c.member_bridges(topo)),
            1 if c.faces.len() == 4 && c.member_bridges(topo) == 6 => Morphology::Tetrahedral,
            _ => Morphology::PoreCluster,
        }
    }

    /// The class of a cluster with `bridges` member bridges and no filled pore.
    pub fn of_bridges(bridges: usize) -> Morphology {
        match bridges {
            1 => Morphology::IsolatedBridge,
            3 => Morphology::Trimer,
            5 => Morphology::Pentamer,
            7 => Morphology::Heptamer,
            _ => Morphology::Larger,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bridge_numbers_classify() {
        use Morphology::*;
        let got: Vec<_> = (1..=9).map(Morphology::of_bridges).collect();
        assert_eq!(
            got,
            [
                IsolatedBridge,
                Larger,
                Trimer,
                Larger,
                Pentamer,
                Larger,
                Heptamer,
                Larger,
                Larger
            ]
        );
    }
}
