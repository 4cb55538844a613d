//! Stage 5, liquid geometry: the pore network's region refreshed from the new positions
//! (topology kept). A world without a network — every dry scene — does no work here.

use crate::geometry::pore::{PoreError, RefreshReport, WallExclusion, WallPlane};
use crate::params::Params;
use crate::world::World;

/// Refreshes the pore network's liquid region for this step's walls: first the eligibility
/// (no liquid structure on a vertex closer than the wall exclusion to any wall, paper §2.3;
/// only the elements around grains that crossed it are updated), then the geometry of the
/// region ([`crate::geometry::pore::PoreNetwork::refresh_region`]: the elements the liquid
/// model reads, bit for bit what a full refresh gives them). The wall layers outside it, where
/// the flat and poke-through cells are, keep their last values.
///
/// The exclusion is `liquid.wall_exclusion_radii` (default 2) times the largest grain radius:
/// the network takes one distance for all vertices, and with the largest radius every vertex
/// the per-grain rule of the bridges excludes is excluded here too (the same vertices in a
/// monodisperse sample). `planes` is scratch space (allocation-free once it has room for the
/// walls).
pub fn refresh(
    world: &mut World,
    params: &Params,
    planes: &mut Vec<WallPlane>,
) -> Result<Option<RefreshReport>, PoreError> {
    let Some(net) = world.pores.as_mut() else {
        return Ok(None);
    };
    planes.clear();
    for (i, w) in world.walls.iter().enumerate() {
        let normal = [w.normal.x, w.normal.y, w.normal.z];
        let plane = WallPlane::new(normal, w.offset).ok_or(PoreError::BadPlane {
            index: i as u32,
            normal,
        })?;
        planes.push(plane);
    }
    let (pos, radius) = (&world.particles.pos, &world.particles.radius);
    let radii = params
        .liquid
        .as_ref()
        .map_or(WallExclusion::DEFAULT_RADII, |l| l.wall_exclusion_radii);
    let r_max = radius.iter().fold(0.0, |m: f64, &r| m.max(r));
    let excl = WallExclusion {
        distance: radii * r_max,
    };
    net.update_eligibility(pos, planes, excl)?;
    net.refresh_region(pos, radius).map(Some)
}
