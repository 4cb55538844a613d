//! The liquid stages of the step: geometry (stage 5, the pore network's region), the
//! capillary forces for the next step (after the events), and the liquid put in at the start of
//! its phase. The laws live in [`laws`], one file per source.

pub mod body;
pub mod forces;
pub mod geometry;
pub mod laws;
pub mod pressure;
pub mod wetting;

use crate::params::LawChoice;
use laws::willett2000::WillettCoefficient;
use laws::BridgeLaw;

/// The bridge law a scenario's `liquid.law` names.
pub fn law_for(choice: LawChoice) -> BridgeLaw {
    match choice {
        LawChoice::Willett => BridgeLaw::Willett {
            coefficient: WillettCoefficient::Willett2000,
        },
        LawChoice::PaperPrinted => BridgeLaw::Willett {
            coefficient: WillettCoefficient::PaperPrinted,
        },
        LawChoice::ExactTable => BridgeLaw::ExactTable,
    }
}

/// Surface gap between grains i and j (negative: overlap).
pub fn gap(world: &crate::world::World, i: usize, j: usize) -> f64 {
    let p = &world.particles;
    (p.pos[j] - p.pos[i]).norm() - p.radius[i] - p.radius[j]
}

/// Whether grain i may carry liquid structures: at least `wall_exclusion_radii` of its radii
/// from every wall (paper §2.3).
pub fn grain_eligible(
    world: &crate::world::World,
    l: &crate::params::LiquidParams,
    i: usize,
) -> bool {
    let x = &world.particles.pos[i];
    let r = world.particles.radius[i];
    world
        .walls
        .iter()
        .all(|w| w.distance(x) >= l.wall_exclusion_radii * r)
}

/// The filling half-angle on grain `v` of an isolated bridge of volume `volume` between `v`
/// and `w`, from the exact table (volume-controlled, at the current gap; fold values held
/// beyond the fold).
pub fn bridge_delta(
    world: &crate::world::World,
    table: &laws::bridge_table::BridgeTable,
    v: usize,
    w: usize,
    volume: f64,
) -> Result<f64, laws::BridgeError> {
    use laws::bridge_table::BeyondFold;
    let p = &world.particles;
    let (rv, rw) = (p.radius[v], p.radius[w]);
    let r1 = rv.max(rw);
    let s = (gap(world, v, w) / r1).max(0.0);
    // Outside the table's volumes its edge rule applies (documented in bridge_table).
    let v = volume / (r1 * r1 * r1);
    let tb = table.lookup(s, v, rv.min(rw) / r1, BeyondFold::HoldFoldValues)?;
    Ok(match tb {
        None => 0.0,
        Some(tb) if rv >= rw => tb.delta1,
        Some(tb) => tb.delta2,
    })
}

/// The exact bridge table at the run's contact angle: the process-wide default at θ = 5°,
/// otherwise one per process for that angle (its columns solved on first use; deterministic, so every
/// workspace of the process may share it) and held by the workspace.
#[derive(Default, Debug)]
pub struct TableCache {
    own: Option<(f64, std::sync::Arc<laws::bridge_table::BridgeTable>)>,
}

impl TableCache {
    pub fn get(
        &mut self,
        theta: f64,
    ) -> Result<&laws::bridge_table::BridgeTable, laws::BridgeError> {
        use laws::bridge_table::{BridgeTable, TableGrid, DEFAULT_THETA};
        use std::sync::{Arc, Mutex, OnceLock};
        type Built = Vec<(u64, Arc<BridgeTable>)>;
        static BUILT: OnceLock<Mutex<Built>> = OnceLock::new();
        if theta == DEFAULT_THETA {
            return BridgeTable::default_table();
        }
        if self.own.as_ref().is_none_or(|(t, _)| *t != theta) {
            let built = BUILT.get_or_init(|| Mutex::new(Vec::new()));
            // A poisoned lock only means another thread panicked while building: rebuild.
            let mut list = built.lock().unwrap_or_else(|e| e.into_inner());
            let table = match list.iter().find(|(t, _)| *t == theta.to_bits()) {
                Some((_, t)) => t.clone(),
                None => {
                    let grid = TableGrid {
                        theta,
                        ..TableGrid::default()
                    };
                    let t = Arc::new(BridgeTable::lazy(&grid)?);
                    list.push((theta.to_bits(), t.clone()));
                    t
                }
            };
            self.own = Some((theta, table));
        }
        Ok(&self.own.as_ref().expect("just set").1)
    }
}
