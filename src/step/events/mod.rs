//! Stage 7: instability events (bridge formation and rupture, i1–i4, d1–d3) and their log.
//! No liquid model is attached to a world yet, so there is nothing to resolve.

use crate::params::Params;
use crate::world::World;

pub fn resolve(_world: &mut World, _params: &Params) {}
