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
) -> Result<Option<bridges::BridgeStats>, crate::step::liquid::laws::BridgeError> {
    let (Some(l), Some(_)) = (params.liquid.as_ref(), world.liquid.as_ref()) else {
        return Ok(None);
    };
    let stats = bridges::resolve(world, l, candidates, scratch)?;
    bridges::capillary_forces(world, l)?;
    Ok(Some(stats))
}
