//! The scenario schema. Every struct rejects unknown keys; every field has a documented
//! default or is required. See `scenarios/README.md`.

use crate::params::{
    CylinderRadius, LawChoice, PoreFilling, SolverParams, StopCriteria, WallDrive,
};
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    /// Seed of every random stream of the run.
    #[serde(default)]
    pub seed: u64,
    /// Time step.
    pub dt: f64,
    /// Gravity vector (default none).
    #[serde(default)]
    pub gravity: [f64; 3],
    #[serde(default)]
    pub material: Material,
    #[serde(default)]
    pub solver: SolverParams,
    /// Walls: an axis-aligned box and/or free planes.
    #[serde(default)]
    pub walls: WallsSpec,
    pub particles: ParticlesSpec,
    pub phases: Vec<PhaseSpec>,
    #[serde(default)]
    pub output: OutputSpec,
    /// Pendular liquid (films, bridges at contacts, Willett forces, rupture d3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub liquid: Option<LiquidSpec>,
    /// Triaxial measurement (q_max over an axial-strain window of the shear phase).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub triaxial: Option<TriaxialSpec>,
}

/// The triaxial test read-out (paper §2.4, Fig. 8): q_max is the mean of q = σ1 − σ3 over
/// `window` (axial strain ε_A) in the phase named `shear_phase`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TriaxialSpec {
    pub shear_phase: String,
    /// The confining stress applied to the side walls (reported with q_max).
    pub sigma3: f64,
    #[serde(default = "default_window")]
    pub window: [f64; 2],
    /// Obsolete: the read-out reports the liquid put in ([`Scenario::triaxial_liquid_content`]).
    /// Still read, so that older scenario files and the scenarios embedded in older
    /// checkpoints parse (and hash) as they did; validation refuses a value that disagrees
    /// with the liquid.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub liquid_content: Option<f64>,
}

impl Scenario {
    /// The liquid content W_c that the triaxial read-out reports, from the liquid actually put
    /// in: `liquid.liquid_content`, and 0 without liquid or with a liquid that puts none in.
    /// `None` for a film-volume liquid, which has no W_c of its own: the W_c its films amount
    /// to depends on each packing's void volume at wetting, so runs of one film volume would
    /// not share a label (validation refuses a triaxial read-out of such a run).
    pub fn triaxial_liquid_content(&self) -> Option<f64> {
        match &self.liquid {
            None => Some(0.0),
            Some(l) => match l.liquid_content {
                Some(w) => Some(w),
                None if l.film_volume == 0.0 => Some(0.0),
                None => None,
            },
        }
    }
}

/// Pendular liquid settings (paper §2.2.1, brief liquid_model.md §3.1, §6 d3, §7).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiquidSpec {
    /// The phase at whose start every grain gets its film (default: the first phase).
    #[serde(default)]
    pub start_phase: Option<String>,
    /// Film volume put on each grain (bridges then form from films at contacts).
    #[serde(default)]
    pub film_volume: f64,
    /// Target liquid content W_c = V_liquid / V_void (paper §2.3): when given, the liquid is
    /// condensed into bridges at every force-carrying contact of eligible grains when the
    /// liquid phase starts, equal volumes, summing to W_c · V_void (V_void = box volume −
    /// grain volume); films start empty.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub liquid_content: Option<f64>,
    /// Bridge law: `willett` (Willett 2000, c = 1.05; default), `paper_printed` (the paper's
    /// printed c = 0.5), `exact_table` (tabulated Young–Laplace, rupture at the fold; θ = 5°).
    #[serde(default)]
    pub law: LawChoice,
    #[serde(default = "default_theta")]
    pub contact_angle_deg: f64,
    #[serde(default = "default_gamma")]
    pub surface_tension: f64,
    /// No structure on a grain whose centre is closer than this × its radius to a wall.
    #[serde(default = "default_exclusion")]
    pub wall_exclusion_radii: f64,
    /// A bridge forms when the surface gap is at most this × the smaller radius (CD keeps
    /// contacts at zero gap).
    #[serde(default = "default_formation_gap")]
    pub formation_gap: f64,
    /// The cluster model on the pore network (default on): trimers and larger clusters form by
    /// criterion i1 and drain by d1. Off: the pendular model, bridges only.
    #[serde(default = "default_true")]
    pub clusters: bool,
    /// c_men in ΔP = −c_men γ / R_men of a meniscus: 2 (a spherical cap, default) or 1 (the
    /// seed as printed).
    #[serde(default = "default_curvature")]
    pub meniscus_curvature: f64,
    /// ε in a meniscus volume V_cyl + (0.5 + ε) Σ V_bridge (seed: 0.07).
    #[serde(default = "default_excess")]
    pub meniscus_excess: f64,
    /// κ: a filled throat drains (d1) when its meniscus height falls below κ R (seed: 0.15).
    #[serde(default = "default_drainage_height")]
    pub drainage_height: f64,
    /// R_cyl of a throat's cylinder volume: `inscribed_throat` (default) or `void_area_equivalent`.
    #[serde(default)]
    pub cylinder_radius: CylinderRadius,
    /// Cap on the instability loop's sweeps per step (default 100; reaching it is reported).
    #[serde(default = "default_event_sweeps")]
    pub event_sweeps: u32,
    /// Putting in a liquid content with the cluster model: every bridge starts at this volume
    /// (in mean grain radii cubed; default 1e-3) …
    #[serde(default = "default_condense_seed")]
    pub condense_seed: f64,
    /// … and gains this much per round (default 2e-4), the instability loop after each.
    #[serde(default = "default_condense_increment")]
    pub condense_increment: f64,
    /// Where a pore-filling criterion (i2, i3, i4) holds: `fill` the pore body (default),
    /// `stop` with an error, or `pin` the meniscus and count it (pores kept empty).
    #[serde(default)]
    pub pore_filling: PoreFilling,
    /// τ of criterion i3, in degrees (default 0.5).
    #[serde(default = "default_i3_tolerance")]
    pub i3_tolerance_deg: f64,
    /// The anti-oscillation rule: a pore fills only where the new cluster holds its liquid
    /// without draining (default true).
    #[serde(default = "default_true")]
    pub anti_oscillation: bool,
}

fn default_i3_tolerance() -> f64 {
    0.5
}

fn default_condense_seed() -> f64 {
    1e-3
}
fn default_condense_increment() -> f64 {
    2e-4
}

fn default_true() -> bool {
    true
}
fn default_curvature() -> f64 {
    2.0
}
fn default_excess() -> f64 {
    0.07
}
fn default_drainage_height() -> f64 {
    0.15
}
fn default_event_sweeps() -> u32 {
    100
}

fn default_theta() -> f64 {
    5.0
}
fn default_gamma() -> f64 {
    1.0
}
fn default_exclusion() -> f64 {
    2.0
}
fn default_formation_gap() -> f64 {
    1e-9
}

fn default_window() -> [f64; 2] {
    [0.015, 0.035]
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Material {
    /// Grain density ρ (mass = 4/3 π ρ R³).
    pub density: f64,
    /// Particle–particle Coulomb coefficient at the start (phases may change it).
    pub friction: f64,
    /// Constant cohesive force of the contact law and its range (0 = none).
    pub cohesion_force: f64,
    pub cohesion_range: f64,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            density: 1.0,
            friction: 0.0,
            cohesion_force: 0.0,
            cohesion_range: 0.0,
        }
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WallsSpec {
    /// Six walls bounding `min..max`, named x_min, x_max, y_min, y_max, z_min, z_max.
    #[serde(rename = "box")]
    pub box_: Option<BoxSpec>,
    /// Free planes n·x = offset (sample on the side n points to).
    pub planes: Vec<PlaneSpec>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    pub min: [f64; 3],
    pub max: [f64; 3],
    /// Wall friction coefficient (default frictionless, the usual triaxial choice).
    #[serde(default)]
    pub friction: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlaneSpec {
    pub name: String,
    pub normal: [f64; 3],
    pub offset: f64,
    #[serde(default)]
    pub friction: f64,
    /// Area for a stress-controlled plane.
    #[serde(default)]
    pub area: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case", tag = "kind")]
pub enum ParticlesSpec {
    /// Random sequential addition of non-overlapping spheres in a region, with random
    /// velocities, from the scenario's generation stream.
    Random {
        count: u32,
        radius: f64,
        /// Radii uniform in [radius (1 − spread), radius (1 + spread)].
        #[serde(default)]
        radius_spread: f64,
        min: [f64; 3],
        max: [f64; 3],
        /// Velocity components uniform in [−max_speed, max_speed].
        #[serde(default)]
        max_speed: f64,
    },
    /// A dense random packing made without dynamics: random centres in the region, then
    /// overlaps removed by repeated pairwise push-apart until the largest overlap is below
    /// `overlap_tolerance` × radius. Reaches solid fractions near 0.6 in seconds; a fast
    /// alternative to compaction from a gas (the grains start at rest, with no contact forces).
    Dense {
        count: u32,
        radius: f64,
        #[serde(default)]
        radius_spread: f64,
        min: [f64; 3],
        max: [f64; 3],
        #[serde(default = "default_overlap_tolerance")]
        overlap_tolerance: f64,
        #[serde(default = "default_relax_iterations")]
        max_iterations: u32,
    },
    /// Simple-cubic lattice of `n` spheres with the given spacing from `origin`.
    Lattice {
        n: [u32; 3],
        radius: f64,
        spacing: f64,
        origin: [f64; 3],
        /// Random displacement of each centre, uniform in [−jitter, jitter] per axis.
        #[serde(default)]
        jitter: f64,
    },
    /// Explicit grains.
    List { grains: Vec<GrainSpec> },
}

/// `count` grains with radii uniform in radius·(1 ± radius_spread) and centres in the box
/// [min, max]: what the random kinds (`random`, `dense`) share.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GrainRegion {
    pub count: u32,
    pub radius: f64,
    pub radius_spread: f64,
    pub min: [f64; 3],
    pub max: [f64; 3],
}

impl GrainRegion {
    /// The largest radius a grain can draw.
    pub fn max_radius(&self) -> f64 {
        self.radius * (1.0 + self.radius_spread)
    }
    /// A radius from one uniform number `u` in [0, 1).
    pub fn radius_at(&self, u: f64) -> f64 {
        self.radius * (1.0 + self.radius_spread * (2.0 * u - 1.0))
    }
}

/// How a random kind fills its [`GrainRegion`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RegionFill {
    Random {
        max_speed: f64,
    },
    Dense {
        overlap_tolerance: f64,
        max_iterations: u32,
    },
}

/// A [`ParticlesSpec`] taken apart once, with the random kinds' shared fields in one
/// [`GrainRegion`]: building and validation both read this view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParticlesView<'a> {
    Region(GrainRegion, RegionFill),
    Lattice(LatticeGrains),
    List(&'a [GrainSpec]),
}

/// The fields of the `lattice` kind (see [`ParticlesSpec::Lattice`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeGrains {
    pub n: [u32; 3],
    pub radius: f64,
    pub spacing: f64,
    pub origin: [f64; 3],
    pub jitter: f64,
}

impl ParticlesSpec {
    pub fn view(&self) -> ParticlesView<'_> {
        match *self {
            ParticlesSpec::Random {
                count,
                radius,
                radius_spread,
                min,
                max,
                max_speed,
            } => ParticlesView::Region(
                GrainRegion {
                    count,
                    radius,
                    radius_spread,
                    min,
                    max,
                },
                RegionFill::Random { max_speed },
            ),
            ParticlesSpec::Dense {
                count,
                radius,
                radius_spread,
                min,
                max,
                overlap_tolerance,
                max_iterations,
            } => ParticlesView::Region(
                GrainRegion {
                    count,
                    radius,
                    radius_spread,
                    min,
                    max,
                },
                RegionFill::Dense {
                    overlap_tolerance,
                    max_iterations,
                },
            ),
            ParticlesSpec::Lattice {
                n,
                radius,
                spacing,
                origin,
                jitter,
            } => ParticlesView::Lattice(LatticeGrains {
                n,
                radius,
                spacing,
                origin,
                jitter,
            }),
            ParticlesSpec::List { ref grains } => ParticlesView::List(grains),
        }
    }
}

fn default_overlap_tolerance() -> f64 {
    1e-6
}
fn default_relax_iterations() -> u32 {
    100_000
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GrainSpec {
    pub pos: [f64; 3],
    pub radius: f64,
    #[serde(default)]
    pub vel: [f64; 3],
    #[serde(default)]
    pub omega: [f64; 3],
    /// Infinite mass and inertia: the grain never moves.
    #[serde(default)]
    pub fixed: bool,
    /// Infinite moment of inertia: the grain translates but never rotates.
    #[serde(default)]
    pub no_rotation: bool,
}

/// One phase: settings applied when it starts, and when it ends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseSpec {
    pub name: String,
    /// Particle–particle friction from this phase on (default: unchanged).
    #[serde(default)]
    pub friction: Option<f64>,
    /// Wall controls from this phase on, by wall name (others unchanged).
    #[serde(default)]
    pub walls: std::collections::BTreeMap<String, WallDrive>,
    pub stop: StopCriteria,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// A `series.csv` row every this many steps.
    pub series_every: u64,
    /// A checkpoint (keyframe) every this many steps (0 = only phase ends and the end).
    pub checkpoint_every: u64,
    /// Also a keyframe once this much wall time (s) has passed since the last one (0 = off).
    /// Decides only when a keyframe is written, never the physics; the set of keyframe files
    /// then differs from run to run. The default 20 s bounds the stepping of a replay to about
    /// 20 s at any N; at N = 5000 it costs ≈ 20 MB of keyframes per 1000 steps (benches/events.rs).
    pub keyframe_seconds: f64,
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            series_every: 100,
            checkpoint_every: 0,
            keyframe_seconds: 20.0,
        }
    }
}
