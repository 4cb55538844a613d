use serde::{Deserialize, Serialize};

/// Pendular liquid: films on the grains and two-grain bridges (paper §2.2.1). Every volume is
/// here, so `Σ film + Σ bridges = total` is an invariant checked every step.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Liquid {
    /// Film volume carried by each grain (liquid not in any structure).
    pub film: Vec<f64>,
    /// Bridges sorted by contact key (i, j), i < j, both grains.
    pub bridges: Vec<Bridge>,
    /// Total liquid volume when the liquid was put in (the conservation reference).
    pub total: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Bridge {
    pub key: u64,
    pub volume: f64,
}

impl Liquid {
    /// Σ film + Σ bridges, summed in a fixed order.
    pub fn volume(&self) -> f64 {
        self.film.iter().sum::<f64>() + self.bridges.iter().map(|b| b.volume).sum::<f64>()
    }
}
