//! `wetgran events RUN_DIR [--criterion C] [--grain G] [--structure S] [--steps A..B]`: lists
//! the run's instability events, one CSV line each (lists inside a field are space-separated).
use crate::io::event_log::{self, EventLog};
use crate::step::events::{Criterion, Event, Structure};
use anyhow::{anyhow, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct Args {
    /// Run folder (with events.wge).
    pub run: PathBuf,
    /// Only this criterion: wetting, formation, d1, d2, d3, i1 … i4.
    #[arg(long)]
    pub criterion: Option<String>,
    /// Only events involving this grain.
    #[arg(long)]
    pub grain: Option<u32>,
    /// Only events involving this liquid structure (before or after).
    #[arg(long)]
    pub structure: Option<u64>,
    /// Only events of steps A..B (inclusive; either end may be left out).
    #[arg(long)]
    pub steps: Option<String>,
}

/// Reads a run's event log; a truncated or damaged tail is a warning on stderr, not an error.
pub fn load_log(run: &Path) -> Result<EventLog> {
    let log = event_log::read(&run.join(event_log::FILE_NAME))?;
    if let Some(t) = &log.truncation {
        eprintln!("wetgran: warning: {}: {t}", run.display());
    }
    Ok(log)
}

fn parse_steps(s: &str) -> Result<(u64, u64)> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| anyhow!("--steps {s:?}: expected A..B"))?;
    let num = |x: &str, d: u64| -> Result<u64> {
        if x.is_empty() {
            Ok(d)
        } else {
            x.parse()
                .map_err(|_| anyhow!("--steps {s:?}: {x:?} is not a step number"))
        }
    };
    Ok((num(a, 0)?, num(b, u64::MAX)?))
}

/// The records that pass the filters.
pub fn select<'a>(log: &'a EventLog, args: &Args) -> Result<Vec<&'a Event>> {
    let criterion = match &args.criterion {
        Some(c) => Some(Criterion::parse(c).ok_or_else(|| {
            anyhow!("--criterion {c:?}: expected wetting, formation, d1, d2, d3, i1, i2, i3 or i4")
        })?),
        None => None,
    };
    let (lo, hi) = match &args.steps {
        Some(s) => parse_steps(s)?,
        None => (0, u64::MAX),
    };
    Ok(log
        .records
        .iter()
        .filter(|r| criterion.is_none_or(|c| r.criterion == c))
        .filter(|r| args.grain.is_none_or(|g| r.grains.contains(&g)))
        .filter(|r| args.structure.is_none_or(|s| r.touches_structure(s)))
        .filter(|r| (lo..=hi).contains(&r.step))
        .collect())
}

fn ids<T: std::fmt::Display>(x: impl Iterator<Item = T>) -> String {
    let mut s = String::new();
    for (k, v) in x.enumerate() {
        let _ = write!(s, "{}{v}", if k > 0 { " " } else { "" });
    }
    s
}

pub const HEADER: &str = "id,step,order,criterion,grains,structures_before,structures_after,volume_before,volume_after,digest";

pub fn line(r: &Event) -> String {
    // `+ 0.0`: an empty sum is -0.0.
    let vol = |s: &[Structure]| s.iter().map(|x| x.volume).sum::<f64>() + 0.0;
    format!(
        "{},{},{},{},{},{},{},{},{},{}",
        r.id,
        r.step,
        r.order,
        r.criterion.name(),
        ids(r.grains.iter()),
        ids(r.before.iter().map(|s| s.id)),
        ids(r.after.iter().map(|s| s.id)),
        vol(&r.before),
        vol(&r.after),
        crate::diag::hex(&r.digest)
    )
}

/// Prints lines to stdout; a closed pipe (`| head`) ends the listing quietly.
pub fn print_lines(lines: impl Iterator<Item = String>) -> Result<()> {
    use std::io::Write;
    let mut out = std::io::BufWriter::new(std::io::stdout().lock());
    for l in lines {
        match writeln!(out, "{l}") {
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => return Ok(()),
            r => r?,
        }
    }
    match out.flush() {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}

pub fn run(args: &Args) -> Result<()> {
    let log = load_log(&args.run)?;
    let rows = select(&log, args)?;
    print_lines(std::iter::once(HEADER.to_string()).chain(rows.into_iter().map(line)))
}
