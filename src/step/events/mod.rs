//! Stage 7: instability events. So far the pendular ones: bridge formation at contact and
//! rupture d3 (with redistribution), then the capillary forces for the next step. A dry
//! world does nothing here.

pub mod bridges;

use crate::params::Params;
use crate::world::World;

/// Returns the bridge statistics of this step (None when dry).
pub fn resolve(
    world: &mut World,
    params: &Params,
    candidates: &[u64],
    scratch: &mut bridges::BridgeScratch,
) -> Option<bridges::BridgeStats> {
    let l = params.liquid.as_ref()?;
    world.liquid.as_ref()?;
    let stats = bridges::resolve(world, l, candidates, scratch);
    bridges::capillary_forces(world, l);
    Some(stats)
}
