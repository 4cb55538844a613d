//! `--set KEY=VALUE` on the command line: one scenario file, many runs (seeds, tolerances, time
//! steps) without copies of the file.
//!
//! KEY is a dotted path into the TOML document: `seed`, `solver.tolerance`, `walls.box.max`.
//! Inside an array of tables a component is an index (`phases.1.friction`) or the `name` of an
//! element (`phases.shear.stop.axial_strain`). VALUE is a TOML value (`1e-4`, `true`,
//! `[0.0, 0.0, 1.0]`, `{ control = "fixed" }`); text that is not one is taken as a string, so
//! `--set name=probe` works. Missing tables on the way are created. The merged document then goes
//! through the same deserialisation and range checks as a file, so an unknown key or a bad value
//! is refused as it would be in the file; errors in an overridden value name `--set` instead of a
//! line of the file. The resolved scenario (written to the run folder and every checkpoint) holds
//! the overridden values, so a run made with `--set` is repeated or resumed like any other.

use super::validate::{self, ScenarioError};
use super::Scenario;
use toml::{Table, Value};

/// One parsed override: the path as given, its canonical key (`phases[1].friction`, as the
/// range checks name keys) and the value.
struct Override {
    given: String,
    canonical: String,
}

fn set_error(given: &str, message: String) -> ScenarioError {
    ScenarioError::Parse {
        file: format!("--set {given}"),
        message,
    }
}

/// A TOML value, or the text as a string when it is not one.
fn parse_value(raw: &str) -> Value {
    match toml::from_str::<Table>(&format!("v = {raw}")) {
        Ok(mut t) => t
            .remove("v")
            .unwrap_or_else(|| Value::String(raw.to_string())),
        Err(_) => Value::String(raw.to_string()),
    }
}

/// Puts `value` at `path` in `doc`; returns the canonical key.
fn apply(doc: &mut Value, given: &str, path: &str, value: Value) -> Result<String, ScenarioError> {
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.trim().is_empty()) {
        return Err(set_error(given, "empty component in the key".into()));
    }
    let mut canonical = String::new();
    let mut here: &mut Value = doc;
    for (i, part) in parts.iter().enumerate() {
        let last = i + 1 == parts.len();
        here = match here {
            Value::Table(t) => {
                if !canonical.is_empty() {
                    canonical.push('.');
                }
                canonical.push_str(part);
                if last {
                    t.insert((*part).to_string(), value);
                    return Ok(canonical);
                }
                t.entry((*part).to_string())
                    .or_insert_with(|| Value::Table(Table::new()))
            }
            Value::Array(a) => {
                let k = match part.parse::<usize>() {
                    Ok(k) => k,
                    Err(_) => a
                        .iter()
                        .position(|e| e.get("name").and_then(Value::as_str) == Some(part))
                        .ok_or_else(|| {
                            set_error(
                                given,
                                format!("`{canonical}` has no element named `{part}`"),
                            )
                        })?,
                };
                if k >= a.len() {
                    return Err(set_error(
                        given,
                        format!("`{canonical}` has {} element(s), no index {k}", a.len()),
                    ));
                }
                canonical.push_str(&format!("[{k}]"));
                if last {
                    a[k] = value;
                    return Ok(canonical);
                }
                &mut a[k]
            }
            other => {
                return Err(set_error(
                    given,
                    format!(
                    "`{canonical}` is a {}, not a table or array, so `{part}` cannot go inside it",
                    other.type_str()
                ),
                ))
            }
        };
    }
    unreachable!("the loop returns at the last component")
}

impl Scenario {
    /// [`Scenario::parse`] with `overrides` (`KEY=VALUE`, in order, later ones win) applied to
    /// the document first. With no overrides this is `parse`.
    pub fn parse_with_overrides(
        text: &str,
        origin: &str,
        overrides: &[String],
    ) -> Result<Scenario, ScenarioError> {
        if overrides.is_empty() {
            return Scenario::parse(text, origin);
        }
        let doc: Table = toml::from_str(text).map_err(|e| ScenarioError::Parse {
            file: origin.to_string(),
            message: super::one_line(&e.to_string()),
        })?;
        let mut doc = Value::Table(doc);
        let mut applied = Vec::new();
        for o in overrides {
            let Some((path, raw)) = o.split_once('=') else {
                return Err(set_error(o, "expected KEY=VALUE".into()));
            };
            let path = path.trim();
            let canonical = apply(&mut doc, o, path, parse_value(raw.trim()))?;
            applied.push(Override {
                given: o.clone(),
                canonical,
            });
        }
        let with = format!(
            "{origin} with {}",
            applied
                .iter()
                .map(|o| format!("--set {}", o.given))
                .collect::<Vec<_>>()
                .join(" ")
        );
        let sc: Scenario = doc
            .try_into()
            .map_err(|e: toml::de::Error| ScenarioError::Parse {
                file: with.clone(),
                message: super::one_line(&e.to_string()),
            })?;
        // Range checks against the file's text (its line numbers), then errors in overridden
        // values re-labelled with the `--set` that gave them.
        validate::validate(&sc, text, origin).map_err(|e| relabel(e, &applied))?;
        Ok(sc)
    }
}

fn relabel(e: ScenarioError, applied: &[Override]) -> ScenarioError {
    match e {
        ScenarioError::Invalid {
            file,
            key,
            line,
            message,
        } => {
            let hit = applied.iter().rev().find(|o| {
                key == o.canonical
                    || key.starts_with(&format!("{}.", o.canonical))
                    || key.starts_with(&format!("{}[", o.canonical))
                    || o.canonical.starts_with(&format!("{key}."))
            });
            match hit {
                Some(o) => ScenarioError::Invalid {
                    file: format!("--set {}", o.given),
                    key,
                    line: None,
                    message,
                },
                None => ScenarioError::Invalid {
                    file,
                    key,
                    line,
                    message,
                },
            }
        }
        other => other,
    }
}
