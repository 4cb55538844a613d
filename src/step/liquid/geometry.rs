//! Stage 5, liquid geometry: the pore network's liquid region refreshed from the new
//! positions (topology kept). A world without a network — every dry scene — does no work here.
//!
//! The world saves the network's topology and vertex eligibility; the geometry is derived,
//! kept here in the workspace, and rebuilt whenever the workspace does not hold the geometry of
//! the world's topology (a fresh workspace, a loaded checkpoint). Rebuilt or kept, the liquid
//! region has the same bits: the region refresh gives each of its elements what a full refresh
//! gives it.

use crate::geometry::pore::{
    PoreError, PoreNetwork, RefreshReport, RefreshScope, WallExclusion, WallPlane,
};
use crate::params::Params;
use crate::world::World;
use std::sync::Arc;

/// The derived pore geometry and the wall planes (scratch; never saved).
#[derive(Default, Debug)]
pub struct PoreScratch {
    network: Option<PoreNetwork>,
    planes: Vec<WallPlane>,
}

impl PoreScratch {
    /// The geometry of the world's network as of the last geometry stage (None before the
    /// first, or without a network).
    pub fn network(&self) -> Option<&PoreNetwork> {
        self.network.as_ref()
    }
}

/// Refreshes the pore network's liquid region for this step's walls: first the eligibility
/// (no liquid structure on a vertex closer than the wall exclusion to any wall, paper §2.3;
/// only the elements around grains that crossed it are updated), then the geometry of the
/// region ([`RefreshScope::Region`]: the elements the liquid model reads, bit for bit
/// what a full refresh gives them). The wall layers outside it, where the flat and
/// poke-through cells are, keep their last values, which nothing reads.
///
/// The exclusion is `liquid.wall_exclusion_radii` (default 2) times the largest grain radius:
/// the network takes one distance for all vertices, and with the largest radius every vertex
/// the per-grain rule of the bridges excludes is excluded here too (the same vertices in a
/// monodisperse sample). Allocation-free once the geometry is built.
pub fn refresh(
    world: &mut World,
    params: &Params,
    scratch: &mut PoreScratch,
) -> Result<Option<RefreshReport>, PoreError> {
    let Some(saved) = world.liquid.as_mut().and_then(|l| l.network.as_mut()) else {
        scratch.network = None;
        return Ok(None);
    };
    let (pos, radius) = (&world.particles.pos, &world.particles.radius);
    let current = scratch
        .network
        .as_ref()
        .is_some_and(|n| Arc::ptr_eq(n.shared_topology(), saved.topology()));
    if !current {
        scratch.network = None;
    }
    let net = match &mut scratch.network {
        Some(net) => net,
        slot @ None => slot.insert(PoreNetwork::on_shared(
            saved.topology().clone(),
            Some(saved.vertex_eligible()),
            pos,
            radius,
        )?),
    };
    let planes = &mut scratch.planes;
    planes.clear();
    for (i, w) in world.walls.iter().enumerate() {
        let normal = [w.normal.x, w.normal.y, w.normal.z];
        let plane = WallPlane::new(normal, w.offset).ok_or(PoreError::BadPlane {
            index: i as u32,
            normal,
        })?;
        planes.push(plane);
    }
    let radii = params
        .liquid
        .as_ref()
        .map_or(WallExclusion::DEFAULT_RADII, |l| l.wall_exclusion_radii);
    let r_max = radius.iter().fold(0.0, |m: f64, &r| m.max(r));
    let excl = WallExclusion {
        distance: radii * r_max,
    };
    net.update_eligibility(pos, planes, excl)?;
    saved.set_vertex_eligible(net.vertex_eligible());
    net.refresh(pos, radius, RefreshScope::Region).map(Some)
}
