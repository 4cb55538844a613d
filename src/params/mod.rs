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
    pub phases: Vec<PhaseParams>,
    /// Output interval: averaged observables restart after each multiple of it.
    pub average_every: u64,
    /// Pendular liquid settings (None = dry).
    pub liquid: Option<LiquidParams>,
    /// Threads of the NLGS sweep (0 or 1 = sequential). Not a scenario parameter: results
    /// are bit-identical for every thread count (the parallel sweep needs the coloured order,
    /// whose colours share no body), so it is a property of the run, set by `--threads`.
    pub threads: u32,
}

/// How a phase drives one wall (scenario key `phases[k].walls.NAME`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case", tag = "control")]
pub enum WallDrive {
    /// Held in place.
    Fixed,
    /// Constant normal speed (positive = into the sample).
    Velocity { speed: f64 },
    /// Constant speed = rate × the box extent along the wall's axis when the phase starts.
    StrainRate { rate: f64 },
    /// Stress-controlled with a finite mass.
    Stress { stress: f64, mass: f64 },
}

/// When a phase ends (scenario key `phases[k].stop`): after `max_steps`, or once every given
/// criterion holds, but not before `min_steps`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StopCriteria {
    pub max_steps: u64,
    #[serde(default)]
    pub min_steps: u64,
    /// Kinetic energy per grain below this.
    #[serde(default)]
    pub kinetic_energy_per_grain: Option<f64>,
    /// Every wall slower than this.
    #[serde(default)]
    pub wall_speed: Option<f64>,
    /// |dφ/dt| of the box below this.
    #[serde(default)]
    pub solid_fraction_rate: Option<f64>,
    /// |L_z − L_z,0| / L_z,0 at least this (L_z,0: when the phase started).
    #[serde(default)]
    pub axial_strain: Option<f64>,
}

impl StopCriteria {
    /// Whether any criterion besides `max_steps` is given.
    pub fn has_criteria(&self) -> bool {
        self.kinetic_energy_per_grain.is_some()
            || self.wall_speed.is_some()
            || self.solid_fraction_rate.is_some()
            || self.axial_strain.is_some()
    }
}

/// One phase, as the step applies it.
#[derive(Clone, Debug, PartialEq)]
pub struct PhaseParams {
    pub name: String,
    /// Particle–particle friction from this phase on (None = unchanged).
    pub friction: Option<f64>,
    /// Walls by name (validated to exist), in name order.
    pub walls: Vec<(String, WallDrive)>,
    pub stop: StopCriteria,
}

/// Which capillary bridge law gives the forces and the rupture distance (scenario key
/// `liquid.law`); `step::liquid::law_for` turns it into the law itself.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LawChoice {
    /// Willett et al. (2000), closed form, with their rupture distance.
    #[default]
    Willett,
    /// Willett's closed form with the coefficient as printed in the seed paper.
    PaperPrinted,
    /// The exact Young–Laplace bridge, interpolated from its table (θ = 5° only).
    ExactTable,
}

/// The liquid, resolved from the scenario's `[liquid]` once: what the physics reads.
#[derive(Clone, Debug, PartialEq)]
pub struct LiquidParams {
    /// Index of the phase at whose start the liquid is put in.
    pub start_phase: u32,
    /// Film volume put on every grain (with `liquid_content` None).
    pub film_volume: f64,
    /// W_c = V_liquid / V_void condensed into bridges at the contacts, if given.
    pub liquid_content: Option<f64>,
    pub law: LawChoice,
    /// Contact angle θ in radians.
    pub contact_angle: f64,
    /// Surface tension γ.
    pub surface_tension: f64,
    /// No liquid structure on a grain closer than this many radii to a wall.
    pub wall_exclusion_radii: f64,
    /// Pairs closer than this (in R of the smaller grain) form a bridge.
    pub formation_gap: f64,
    /// The cluster model (menisci, clusters, i1 and d1) on the pore network.
    pub clusters: ClusterParams,
}

/// Cylinder radius R_cyl of a filled throat's volume V_cyl = π R_cyl² H_men (the seed leaves it
/// open; liquid_model.md §3.2 \[PROPOSED\]: the inscribed throat radius).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CylinderRadius {
    /// r_t, the largest in-plane circle that holds only void (default).
    #[default]
    InscribedThroat,
    /// √(A_t/π): the disc of the same area as the throat's void area A_t (more liquid per
    /// throat).
    VoidAreaEquivalent,
}

/// What the step does where a pore-filling criterion (i2, i3, i4) holds for a cluster.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PoreFilling {
    /// The pore body fills (or its gas is trapped) and drains again by d2 (default).
    #[default]
    Fill,
    /// Pores stay empty: stop with an error naming the criterion, the step and the liquid
    /// content (the pendular-and-funicular model without pore bodies).
    Stop,
    /// Keep the meniscus pinned (the pore stays empty) and count it: cluster statistics beyond
    /// the first pore-filling point, with that approximation.
    Pin,
}

/// The cluster model's parameters (liquid_model.md §3.2, §6, §9), resolved from `[liquid]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClusterParams {
    /// Clusters form (criterion i1) where a network exists; false: bridges only, and touching
    /// bridges stay isolated (the pendular model).
    pub enabled: bool,
    /// c_men in ΔP = −c_men γ/R_men: 2 for a spherical cap (default), 1 as the seed prints it.
    pub curvature: f64,
    /// ε in V_men = V_cyl + (0.5 + ε) Σ V_lb (seed: 0.07).
    pub excess: f64,
    /// κ: a throat drains (d1) when its meniscus apex height H_men falls below κR (seed: 0.15).
    pub drainage_height: f64,
    pub cylinder: CylinderRadius,
    /// Cap on the sweeps of the instability loop per step (reported when reached).
    pub max_sweeps: u32,
    /// Condensation of a liquid content: the seed volume of every bridge and the increment
    /// added to every bridge per round, in R̄³ (mean grain radius; brief §7: 1e-3 and 2e-4).
    pub seed_volume: f64,
    pub condense_increment: f64,
    pub pore_filling: PoreFilling,
    /// τ of i3: two menisci of one pore body meet when their contact circles on a shared grain
    /// are within this angle (rad; brief §6: 0.5°).
    pub i3_tolerance: f64,
    /// The anti-oscillation rule of brief §6: a pore fills only if the new cluster holds its
    /// liquid at a pressure where no drainage criterion fires (default on).
    pub anti_oscillation: bool,
}

impl Default for ClusterParams {
    fn default() -> Self {
        ClusterParams {
            enabled: true,
            curvature: 2.0,
            excess: 0.07,
            drainage_height: 0.15,
            cylinder: CylinderRadius::InscribedThroat,
            max_sweeps: 100,
            seed_volume: 1e-3,
            condense_increment: 2e-4,
            pore_filling: PoreFilling::Fill,
            i3_tolerance: 0.5 * std::f64::consts::PI / 180.0,
            anti_oscillation: true,
        }
    }
}
