//! Contact Dynamics (Moreau–Jean, θ = 1) for rigid spheres and planar walls.
//!
//! One solid step: detect contacts (sorted by key, warm-start impulses merged in) → free
//! velocities from external forces → nonlinear Gauss–Seidel over the contacts with the exact
//! closed-form local solve → positions from the new velocities. See
//! `shared/physics/contact_dynamics.md` §3–§8.

pub mod detect;
pub mod integrate;
pub mod local;
pub mod nlgs;
pub mod parallel;
pub mod residual;

use crate::geometry::broad_phase::{CellGrid, Pair};

/// Velocity state of one body during the solve. `s = R ω` (a velocity), `irot = R²/I`, so the
/// lever-arm algebra is two cross products; walls are bodies with `s = 0`, `irot = 0` and
/// velocity `V_w n_w`. One cache line per body.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub struct Body {
    pub v: [f64; 3],
    pub s: [f64; 3],
    pub im: f64,
    pub irot: f64,
}

/// One contact as the sweep sees it, laid out in sweep order.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
pub struct Row {
    /// Body a (particle or wall; the normal points from a to b) and body b (a particle).
    pub a: u32,
    pub b: u32,
    pub n: [f64; 3],
    /// g₀/dt (clamped by the overlap-correction cap): the normal law is u_n ≥ −bias.
    pub bias: f64,
    pub inv_wn: f64,
    pub inv_wt: f64,
    pub mu: f64,
    /// Cohesive impulse budget F_coh·dt (0 when out of range or no cohesion).
    pub coh: f64,
    /// Current impulse on b (world frame).
    pub p: [f64; 3],
}

/// Scratch of the solid step; never saved.
#[derive(Default, Debug)]
pub struct SolidWorkspace {
    pub grid: CellGrid,
    pub pairs: Vec<Pair>,
    /// Contact keys and start-of-step gaps in canonical (sorted) order.
    pub keys: Vec<u64>,
    pub gap: Vec<f64>,
    pub normal: Vec<[f64; 3]>,
    /// Sweep order: `order[k]` is the sorted index of the k-th row.
    pub order: Vec<u32>,
    pub rows: Vec<Row>,
    /// The same rows in sorted order (scratch for the warm-start merge and write-back).
    pub rows_sorted: Vec<Row>,
    pub bodies: Vec<Body>,
    /// Grain permutation of the random-grains order; colour offsets of the coloured order.
    pub grain_perm: Vec<u32>,
    /// Colouring scratch (per particle bit masks; per-grain offsets for the grain order).
    pub colour_mask: Vec<u64>,
    pub colour_of: Vec<u16>,
    /// Group boundaries of the coloured order (see `nlgs::colour_order`); empty otherwise.
    pub colour_start: Vec<u32>,
    /// Per-row (|ΔP|, |P|) of a measured parallel sweep, reduced in row order afterwards.
    pub measure: Vec<[f64; 2]>,
    /// The previous sweep's impulses, in row order (Nesterov acceleration).
    pub prev_p: Vec<[f64; 3]>,
    /// The previous sweep's body velocities (Nesterov acceleration).
    pub prev_bodies: Vec<Body>,
    /// Diagnostic: when `Some`, every convergence check of the next solves appends
    /// (sweep, relative L1 change, max-norm change) here (tools/ convergence traces).
    pub trace: Option<Vec<(u32, f64, f64)>>,
}
