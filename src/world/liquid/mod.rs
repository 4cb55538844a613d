//! Everything the liquid model saves: films, bridges, the ids it hands out, and the pore
//! network's topology and eligibility ([`network`]). The network's geometry is not here: it is
//! a function of the positions, recomputed in the step's workspace (and after a load).

mod cluster;
mod network;

pub use cluster::{Clamp, Cluster, Morphology};
pub use network::Network;

use serde::{Deserialize, Serialize};

/// The liquid: films on the grains, isolated two-grain bridges (paper §2.2.1) and clusters of
/// filled throats (§2.2.2). Every volume is here, so `Σ film + Σ bridges + Σ clusters = total`
/// is an invariant checked every step.
///
/// The liquid structures are the bridges; a grain's film is the grain's own liquid, not a
/// structure (it has no id and no lineage: the event log records it per grain).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Liquid {
    /// Film volume carried by each grain (liquid not in any structure).
    pub film: Vec<f64>,
    /// Isolated bridges, sorted by contact key (i, j), i < j, both grains.
    pub bridges: Vec<Bridge>,
    /// Liquid clusters (filled throats with their member bridges), in id order.
    pub clusters: Vec<Cluster>,
    /// Trapped pore bodies (cell ids, sorted): gas enclosed by menisci on all four faces
    /// (liquid_model.md §3.3). They stay gas and never fill; their menisci follow their
    /// clusters' pressures. A cell stays trapped while all four of its faces are filled.
    pub trapped: Vec<u32>,
    /// Total liquid volume when the liquid was put in (the conservation reference).
    pub total: f64,
    /// Liquid put in but not yet condensed into the bridges (nonzero only between the start
    /// of the wetting step and its event stage, which condenses it).
    pub pending: f64,
    /// The id the next liquid structure gets (ids start at 1; 0 means "no structure" in the
    /// event log's lineage links). Saved, so a resumed run hands out the same ids.
    pub next_structure: u64,
    /// The id the next instability event gets (monotone over the run, from 0).
    pub next_event: u64,
    /// The pore network of the grain centres (topology and eligibility; None: the liquid lives
    /// per contact only, as in every scenario so far).
    pub network: Option<Network>,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bridge {
    pub key: u64,
    pub volume: f64,
    /// Stable structure id: kept while the bridge lives, never reused.
    pub id: u64,
}

impl Liquid {
    /// No liquid yet on `n` grains (films empty, nothing to conserve), ids from the start.
    pub fn empty(n: usize) -> Liquid {
        Liquid {
            film: vec![0.0; n],
            bridges: Vec::new(),
            clusters: Vec::new(),
            trapped: Vec::new(),
            total: 0.0,
            pending: 0.0,
            next_structure: 1,
            next_event: 0,
            network: None,
        }
    }

    /// Σ film + Σ isolated bridges + Σ clusters, summed in a fixed order.
    pub fn volume(&self) -> f64 {
        self.film.iter().sum::<f64>()
            + self.bridges.iter().map(|b| b.volume).sum::<f64>()
            + self.clusters.iter().map(|c| c.volume).sum::<f64>()
    }

    /// A fresh structure id.
    pub fn new_structure_id(&mut self) -> u64 {
        let id = self.next_structure;
        self.next_structure += 1;
        id
    }
}
