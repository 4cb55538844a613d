//! Reading a run folder for post-processing: columns of `series.csv` by header name, and the
//! `triaxial` block of `summary.json`.
//!
//! Every error is one line that names the file (and for `series.csv` the line and column).
use anyhow::{anyhow, bail, Result};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The q_max averaging window in ε_A used when `summary.json` gives none (contact_dynamics.md §9.6).
pub const DEFAULT_WINDOW: (f64, f64) = (0.015, 0.035);

/// The `triaxial` block of `summary.json`.
#[derive(Debug, Clone, PartialEq)]
pub struct Triaxial {
    pub sigma3: f64,
    pub q_max: f64,
    /// `None` when absent or null.
    pub q_max_stderr: Option<f64>,
    /// The ε_A averaging window of q_max (fractions, not %); `None` when absent.
    pub window: Option<(f64, f64)>,
    pub samples: Option<u64>,
    /// 0 when absent or null.
    pub liquid_content: f64,
}

/// What post-processing needs from a run folder's `summary.json`.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    pub dir: PathBuf,
    pub scenario: Option<String>,
    pub triaxial: Triaxial,
}

/// A short name for a run folder: its last path component (after resolving `.` and `..`).
pub fn run_name(dir: &Path) -> String {
    let name = |p: &Path| p.file_name().map(|s| s.to_string_lossy().into_owned());
    name(dir)
        .or_else(|| name(&dir.canonicalize().ok()?))
        .unwrap_or_else(|| dir.display().to_string())
}

fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|e| anyhow!("{}: cannot read: {e}", path.display()))
}

fn number(block: &Value, key: &str, path: &Path) -> Result<Option<f64>> {
    match block.get(key) {
        None | Some(Value::Null) => Ok(None),
        Some(v) => match v.as_f64() {
            Some(x) if x.is_finite() => Ok(Some(x)),
            _ => bail!(
                "{}: triaxial.{key} must be a finite number, got {v}",
                path.display()
            ),
        },
    }
}

fn required(block: &Value, key: &str, path: &Path) -> Result<f64> {
    number(block, key, path)?.ok_or_else(|| {
        anyhow!(
            "{}: triaxial.{key} is missing or null (the run may not have reached its shear window)",
            path.display()
        )
    })
}

/// Reads `dir/summary.json` and its `triaxial` block.
pub fn read_summary(dir: &Path) -> Result<RunSummary> {
    let path = dir.join("summary.json");
    let text = read_text(&path)?;
    let v: Value = serde_json::from_str(&text)
        .map_err(|e| anyhow!("{}: not valid JSON: {e}", path.display()))?;
    let Some(obj) = v.as_object() else {
        bail!(
            "{}: expected a JSON object at the top level",
            path.display()
        );
    };
    let scenario = obj
        .get("scenario")
        .and_then(|s| s.as_str())
        .map(str::to_owned);
    let block = match obj.get("triaxial") {
        Some(b @ Value::Object(_)) => b,
        Some(Value::Null) | None => bail!(
            "{}: no \"triaxial\" block (not a triaxial run, or it has not finished its shear phase)",
            path.display()
        ),
        Some(other) => bail!(
            "{}: \"triaxial\" must be an object, got {other}",
            path.display()
        ),
    };
    let sigma3 = required(block, "sigma3", &path)?;
    let q_max = required(block, "q_max", &path)?;
    let q_max_stderr = number(block, "q_max_stderr", &path)?;
    if let Some(e) = q_max_stderr {
        if e < 0.0 {
            bail!(
                "{}: triaxial.q_max_stderr is negative ({e})",
                path.display()
            );
        }
    }
    let window = match block.get("window") {
        None | Some(Value::Null) => None,
        Some(w) => {
            let pair = w.as_array().and_then(|a| match a.as_slice() {
                [lo, hi] => Some((lo.as_f64()?, hi.as_f64()?)),
                _ => None,
            });
            match pair {
                Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => Some((lo, hi)),
                _ => bail!(
                    "{}: triaxial.window must be [lo, hi] with finite lo < hi, got {w}",
                    path.display()
                ),
            }
        }
    };
    let samples = match block.get("samples") {
        None | Some(Value::Null) => None,
        Some(s) => Some(s.as_u64().ok_or_else(|| {
            anyhow!(
                "{}: triaxial.samples must be a non-negative integer, got {s}",
                path.display()
            )
        })?),
    };
    let liquid_content = number(block, "liquid_content", &path)?.unwrap_or(0.0);
    Ok(RunSummary {
        dir: dir.to_path_buf(),
        scenario,
        triaxial: Triaxial {
            sigma3,
            q_max,
            q_max_stderr,
            window,
            samples,
            liquid_content,
        },
    })
}

/// Selected numeric columns of a `series.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    pub path: PathBuf,
    pub names: Vec<String>,
    /// `columns[k]` holds the values of `names[k]`, one per data row. Empty fields read as NaN.
    pub columns: Vec<Vec<f64>>,
}

impl Series {
    /// The values of column `name` (one of those asked for when reading).
    pub fn column(&self, name: &str) -> Result<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|k| self.columns[k].as_slice())
            .ok_or_else(|| anyhow!("{}: column \"{name}\" was not read", self.path.display()))
    }

    /// The rows where both `x` and `y` are finite, as (x·scale_x, y·scale_y).
    pub fn finite_pairs(
        &self,
        x: &str,
        y: &str,
        scale_x: f64,
        scale_y: f64,
    ) -> Result<Vec<(f64, f64)>> {
        let xs = self.column(x)?;
        let ys = self.column(y)?;
        Ok(xs
            .iter()
            .zip(ys)
            .filter(|(a, b)| a.is_finite() && b.is_finite())
            .map(|(a, b)| (a * scale_x, b * scale_y))
            .collect())
    }
}

/// Reads the columns `wanted` (by header name) of the comma-separated file `path`: a header
/// line, then one row per line with as many fields as the header. Blank lines are skipped, an
/// empty field reads as NaN (no value), and any other field in a wanted column must parse as a
/// number (`nan` and `inf` included). Other columns are not parsed.
pub fn read_series(path: &Path, wanted: &[&str]) -> Result<Series> {
    let text = read_text(path)?;
    let mut lines = text.lines().enumerate();
    let header = loop {
        match lines.next() {
            Some((_, l)) if l.trim().is_empty() => continue,
            Some((_, l)) => break l,
            None => bail!("{}: empty file, no header line", path.display()),
        }
    };
    let header: Vec<&str> = header
        .trim_start_matches('\u{feff}')
        .split(',')
        .map(str::trim)
        .collect();
    let mut index = Vec::with_capacity(wanted.len());
    let mut missing = Vec::new();
    for &w in wanted {
        let hits: Vec<usize> = (0..header.len()).filter(|&k| header[k] == w).collect();
        match hits.as_slice() {
            [k] => index.push(*k),
            [] => missing.push(w),
            _ => bail!(
                "{}: column \"{w}\" appears {} times in the header",
                path.display(),
                hits.len()
            ),
        }
    }
    if !missing.is_empty() {
        bail!(
            "{}: missing column(s) {} (the header has: {})",
            path.display(),
            missing.join(", "),
            header.join(",")
        );
    }
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); wanted.len()];
    for (n, line) in lines {
        let line = line.trim_end_matches('\r');
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != header.len() {
            bail!(
                "{}: line {}: {} fields, but the header has {}",
                path.display(),
                n + 1,
                fields.len(),
                header.len()
            );
        }
        for (slot, &k) in index.iter().enumerate() {
            let f = fields[k].trim();
            let v = if f.is_empty() {
                f64::NAN
            } else {
                f.parse::<f64>().map_err(|_| {
                    anyhow!(
                        "{}: line {}, column \"{}\": {f:?} is not a number",
                        path.display(),
                        n + 1,
                        wanted[slot]
                    )
                })?
            };
            columns[slot].push(v);
        }
    }
    Ok(Series {
        path: path.to_path_buf(),
        names: wanted.iter().map(|s| s.to_string()).collect(),
        columns,
    })
}
