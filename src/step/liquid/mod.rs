//! Stages 5–6: liquid geometry, pressures and transport. Only the pore-network geometry is
//! refreshed so far (from the new positions, topology kept); a world without a network — every
//! dry scene — does no work here.
pub mod laws;

use crate::geometry::pore::{PoreError, RefreshReport};
use crate::params::Params;
use crate::world::World;

pub fn update(world: &mut World, _params: &Params) -> Result<Option<RefreshReport>, PoreError> {
    let Some(net) = world.pores.as_mut() else {
        return Ok(None);
    };
    net.refresh(&world.particles.pos, &world.particles.radius)
        .map(Some)
}
