//! Stage 7: instability events. So far the pendular ones: the liquid put in (wetting), bridge
//! rupture d3 (with redistribution) and formation at contact. Every event writes a record into
//! the step's event buffer (`io::event_log`). A dry world does nothing here.

pub mod bridges;
pub mod record;

use crate::io::event_log::EventBuffer;
use crate::params::Params;
use crate::world::World;

pub use bridges::Resolve;

/// Returns the bridge statistics of this step (None when dry).
pub fn resolve(
    world: &mut World,
    params: &Params,
    candidates: &[u64],
    scratch: &mut bridges::BridgeScratch,
    log: &mut EventBuffer,
    how: Resolve,
) -> Result<Option<bridges::BridgeStats>, crate::step::liquid::laws::BridgeError> {
    let (Some(l), Some(_)) = (params.liquid.as_ref(), world.liquid.as_ref()) else {
        return Ok(None);
    };
    bridges::resolve(world, l, candidates, scratch, log, how).map(Some)
}
