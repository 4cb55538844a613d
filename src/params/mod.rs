//! Immutable run parameters (from the scenario), with their defaults.

use serde::{Deserialize, Serialize};

/// Order in which the Gauss–Seidel sweep visits the contacts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepOrder {
    /// One random permutation per step, drawn from the world's solver stream (the paper's
    /// "random order"; avoids a directional bias of a fixed order).
    Random,
    /// The grains in a random order (one permutation per step), each grain's contacts with
    /// higher-numbered bodies in key order — the paper's wording, "iterating on all particles in
    /// a random order"; consecutive updates share a grain, which keeps it in cache.
    RandomGrains,
    /// Greedy colouring of the sphere–sphere contacts, colours in order, contacts of a colour
    /// in key order (no two share a grain, so a colour may be swept in parallel), then the
    /// wall contacts in key order, sequentially (they share their wall).
    Coloured,
    /// Canonical (i, j) key order.
    Sorted,
}

/// Acceleration of the NLGS fixed-point iteration (applied between sweeps).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Acceleration {
    /// Plain (projected, optionally over-relaxed) Gauss–Seidel.
    None,
    /// Nesterov momentum on the impulses between sweeps, y = x_k + β_k (x_k − x_{k−1}) with
    /// β_k = (k − 1)/(k + 2), projected onto each contact's admissible set (true Coulomb, the
    /// sweep itself unchanged) and restarted (k = 1) whenever a sweep's L1 change grows.
    Nesterov,
}

/// Contact Dynamics solver settings. The convergence norm and tolerance are explicit and are
/// reported with every result (LMGC90 style).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SolverParams {
    /// Stop when Σ|ΔP| / Σ|P| over one sweep is below this (relative L1 impulse change) ...
    pub tolerance: f64,
    /// ... and max|ΔP| / mean|P| (over loaded contacts) is below this.
    pub max_norm_tolerance: f64,
    /// Convergence is evaluated every this many sweeps.
    pub check_interval: u32,
    pub min_sweeps: u32,
    pub max_sweeps: u32,
    pub order: SweepOrder,
    /// Relaxation ω of each local step before its projection, in (0, 2); 1 = plain NLGS,
    /// > 1 projected over-relaxation (PSOR), < 1 under-relaxation.
    pub relaxation: f64,
    /// Momentum between sweeps (default none).
    pub acceleration: Acceleration,
    /// Pairs with gap below this (plus the velocity term) enter the contact list.
    pub alert_distance: f64,
    /// Added to the alert distance: factor × (largest relative speed bound) × dt.
    pub alert_velocity_factor: f64,
    /// Largest separating speed by which an existing overlap is corrected in one step
    /// (None = correct it fully within the step).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_correction_speed: Option<f64>,
}

impl Default for SolverParams {
    fn default() -> Self {
        SolverParams {
            tolerance: 1e-5,
            max_norm_tolerance: 1e-3,
            check_interval: 10,
            min_sweeps: 10,
            max_sweeps: 2000,
            order: SweepOrder::Random,
            relaxation: 1.0,
            acceleration: Acceleration::None,
            alert_distance: 0.02,
            alert_velocity_factor: 3.0,
            max_correction_speed: None,
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params {
    pub solver: SolverParams,
    /// The scenario's phases (settings and stop criteria), applied by stage 0.
    pub phases: Vec<crate::scenario::PhaseSpec>,
    /// Output interval: averaged observables restart after each multiple of it.
    pub average_every: u64,
    /// Pendular liquid settings (None = dry).
    pub liquid: Option<crate::scenario::LiquidSpec>,
    /// Threads of the NLGS sweep (0 or 1 = sequential). Not a scenario parameter: results
    /// are bit-identical for every thread count (the parallel sweep needs the coloured order,
    /// whose colours share no body), so it is a property of the run, set by `--threads`.
    pub threads: u32,
}
