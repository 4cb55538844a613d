//! Stages 5–6: liquid geometry, pressures and transport. A world carries no liquid state
//! yet, so a dry scene does no work here.
pub mod laws;

use crate::params::Params;
use crate::world::World;

pub fn update(_world: &mut World, _params: &Params) {}
