//! The state: everything that shapes the future, and nothing else.
//!
//! `World` is the checkpoint. Scratch data (contact geometry, solver buffers, timers) lives in
//! `step::Workspace` and is rebuilt from `World` at any step. Saved integers are `u32`/`u64`,
//! never `usize`, so a checkpoint reads the same on any platform.

mod contacts;
mod liquid;
mod particles;
mod rng;
mod walls;

pub use contacts::{key as contact_key, split as split_key, ContactKey, Contacts};
pub use liquid::{Bridge, Clamp, Cluster, Liquid, Morphology, Network};
pub use particles::Particles;
pub use rng::Rngs;
pub use walls::{AreaMode, Wall, WallControl};

use crate::math::Vec3;
use serde::{Deserialize, Serialize};

/// Integer clock: time is `step × dt`, never accumulated.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    pub step: u64,
    pub dt: f64,
}

impl Clock {
    pub fn time(&self) -> f64 {
        self.step as f64 * self.dt
    }
}

/// An explicit force applied along the centre line of a particle pair for one step
/// (positive = attractive). The hook through which the liquid stage (computed at the end of
/// step n) acts on the grains in step n+1; kept in `World` so that a resumed run applies the
/// same forces as the uninterrupted one.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PairForce {
    pub i: u32,
    pub j: u32,
    pub attraction: f64,
}

/// A constant external force on one particle (tests, pulling experiments).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BodyForce {
    pub particle: u32,
    pub force: Vec3,
}

/// Forces acting on the grains from outside the contact problem.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Coupling {
    /// Sorted by (i, j), i < j.
    pub pair_forces: Vec<PairForce>,
    /// Forces from outside the simulation (a test, a driver); the liquid never changes them.
    pub body_forces: Vec<BodyForce>,
    /// The menisci's forces on the grains (the liquid's own, rewritten every step), sorted by
    /// particle.
    pub meniscus_forces: Vec<BodyForce>,
}

/// Material and contact-law state that may change during a run (a phase switches friction on).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactLaw {
    /// Coulomb coefficient for particle–particle contacts (static = dynamic).
    pub friction: f64,
    /// Constant cohesive force of the shifted-Signorini law (0 = none).
    pub cohesion_force: f64,
    /// Gap up to which cohesion acts (tested on the gap at the start of the step).
    pub cohesion_range: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct World {
    pub clock: Clock,
    pub gravity: Vec3,
    pub law: ContactLaw,
    pub particles: Particles,
    pub walls: Vec<Wall>,
    /// The previous step's contact impulses (warm start), sorted by key.
    pub contacts: Contacts,
    pub coupling: Coupling,
    pub rng: Rngs,
    pub phase: PhaseState,
    /// Running sums behind the averaged outputs (kept in the state so that a resumed run
    /// writes the same averages as an uninterrupted one).
    #[serde(default)]
    pub averages: Averages,
    /// The liquid (films, bridges, the pore network's topology), from the phase that puts it
    /// in; None when dry.
    #[serde(default)]
    pub liquid: Option<Liquid>,
}

/// Sums over the steps since the last output row (stage 8 restarts them after a row step).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Averages {
    /// Σ over steps of each wall's normal reaction impulse Σ P·n.
    pub wall_impulse: Vec<f64>,
    /// Σ over steps of dt.
    pub time: f64,
    pub steps: u32,
}

/// Where the run is in its list of phases (DESIGN.md §6).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PhaseState {
    /// Index of the current phase.
    pub index: u32,
    /// Whether the current phase's settings have been applied (stage 0 does it).
    pub started: bool,
    /// Set at the end of a step whose phase met its stop criterion; the next step's stage 0
    /// moves on. Between steps, a driver sees it and writes the phase-end checkpoint.
    pub ended: bool,
    /// Step at which the current phase started.
    pub start_step: u64,
    /// Box extents (L_x, L_y, L_z) when the current phase started (0 without a box).
    pub extents_at_start: [f64; 3],
}

impl World {
    pub fn n_particles(&self) -> usize {
        self.particles.len()
    }
}

/// Uniform [0, 1) draw (re-exported for tests and generators).
pub fn rng_uniform(rng: &mut rand_chacha::ChaCha8Rng) -> f64 {
    rng::uniform(rng)
}
pub use rng::{below as rng_below, shuffle as rng_shuffle};
