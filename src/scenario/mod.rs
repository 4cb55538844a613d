//! Scenario files: TOML → validated [`Scenario`] → `World` + `Params`.
//!
//! Unknown keys are rejected and every value is range-checked before step 0; errors name the
//! file, the key and its line. A scenario is material, solver, box and generation settings
//! plus a list of phases, each with its own settings and stop criterion.

mod build;
mod file;
mod overrides;
mod validate;

pub use build::build_world;
pub use file::*;
pub use validate::ScenarioError;

use std::path::Path;

impl Scenario {
    /// Parses and validates scenario text. `origin` names the file in error messages.
    pub fn parse(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
        let sc: Scenario = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            file: origin.to_string(),
            message: one_line(&e.to_string()),
        })?;
        validate::validate(&sc, text, origin)?;
        Ok(sc)
    }

    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        Self::load_with_overrides(path, &[])
    }

    /// [`Scenario::load`] with `--set KEY=VALUE` overrides (see [`Scenario::parse_with_overrides`]).
    pub fn load_with_overrides(
        path: &Path,
        overrides: &[String],
    ) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            file: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::parse_with_overrides(&text, &path.display().to_string(), overrides)
    }

    /// The resolved scenario (every default filled in), as TOML: written to each run folder
    /// and into each checkpoint, so a run can always be repeated.
    pub fn resolved_toml(&self) -> String {
        toml::to_string(self).expect("a validated scenario serialises")
    }

    /// Identity of the scenario for checkpoint checks: blake3 of the resolved TOML.
    pub fn hash_hex(&self) -> String {
        crate::diag::hex(blake3::hash(self.resolved_toml().as_bytes()).as_bytes())
    }

    /// The run parameters, resolved once from the (validated) scenario: phases with their
    /// walls in name order, the liquid's start phase as an index and its angle in radians.
    pub fn params(&self) -> crate::params::Params {
        use crate::params::{LiquidParams, Params, PhaseParams};
        let phases = self
            .phases
            .iter()
            .map(|p| PhaseParams {
                name: p.name.clone(),
                friction: p.friction,
                walls: p
                    .walls
                    .iter()
                    .map(|(n, d)| (n.clone(), d.clone()))
                    .collect(),
                stop: p.stop.clone(),
            })
            .collect();
        let liquid = self.liquid.as_ref().map(|l| LiquidParams {
            // Validated: a named start phase exists; the first of that name starts it.
            start_phase: l
                .start_phase
                .as_ref()
                .and_then(|name| self.phases.iter().position(|p| &p.name == name))
                .unwrap_or(0) as u32,
            film_volume: l.film_volume,
            liquid_content: l.liquid_content,
            law: l.law,
            contact_angle: l.contact_angle_deg * (std::f64::consts::PI / 180.0),
            surface_tension: l.surface_tension,
            wall_exclusion_radii: l.wall_exclusion_radii,
            formation_gap: l.formation_gap,
            clusters: crate::params::ClusterParams {
                enabled: l.clusters,
                curvature: l.meniscus_curvature,
                excess: l.meniscus_excess,
                drainage_height: l.drainage_height,
                cylinder: l.cylinder_radius,
                max_sweeps: l.event_sweeps,
                seed_volume: l.condense_seed,
                condense_increment: l.condense_increment,
                pore_filling: l.pore_filling,
                i3_tolerance: l.i3_tolerance_deg * (std::f64::consts::PI / 180.0),
                anti_oscillation: l.anti_oscillation,
            },
        });
        Params {
            solver: self.solver.clone(),
            phases,
            average_every: self.output.series_every,
            liquid,
            threads: 1,
        }
    }
}

/// toml's messages span several lines with a source excerpt; keep them but on one line.
fn one_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && *l != "|")
        .collect::<Vec<_>>()
        .join(" ")
}
