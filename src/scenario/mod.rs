//! Scenario files: TOML → validated [`Scenario`] → `World` + `Params`.
//!
//! Unknown keys are rejected and every value is range-checked before step 0; errors name the
//! file, the key and its line. A scenario is material, solver, box and generation settings
//! plus a list of phases, each with its own settings and stop criterion.

mod build;
mod file;
mod overrides;
pub mod phases;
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

    pub fn params(&self) -> crate::params::Params {
        crate::params::Params {
            solver: self.solver.clone(),
            phases: self.phases.clone(),
            average_every: self.output.series_every,
            liquid: self.liquid.clone(),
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
