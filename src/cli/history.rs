//! `wetgran history RUN_DIR --structure ID [--json]`: the morphogenesis of a liquid structure
//! through its lineage (the structure, its ancestors and descendants by the events' parent →
//! child links): one row per event and structure, with volume, pressure, bridges, menisci and
//! filled pores after the event, against step and axial strain (ε_A of the last `series.csv`
//! row at or before the end of the event's step; empty without a series).
use crate::analysis::run_dir::read_series;
use crate::io::event_log::EventLog;
use anyhow::{bail, Result};
use std::collections::BTreeSet;
use std::path::PathBuf;

#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct Args {
    pub run: PathBuf,
    #[arg(long)]
    pub structure: u64,
    /// JSON instead of CSV.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Row {
    pub event: u64,
    pub step: u64,
    pub eps_a: Option<f64>,
    pub criterion: &'static str,
    pub structure: u64,
    /// False in the row of the event the structure disappears in (values are then 0).
    pub alive: bool,
    pub volume: f64,
    pub pressure: Option<f64>,
    pub bridges: u32,
    pub menisci: u32,
    pub filled_pores: u32,
}

/// The structure and every structure linked to it through parent → child links, both ways.
pub fn lineage(log: &EventLog, id: u64) -> BTreeSet<u64> {
    let mut set = BTreeSet::from([id]);
    loop {
        let before = set.len();
        for r in &log.records {
            for &(p, c) in &r.links {
                if p != 0 && c != 0 && (set.contains(&p) || set.contains(&c)) {
                    set.insert(p);
                    set.insert(c);
                }
            }
        }
        if set.len() == before {
            return set;
        }
    }
}

/// The rows of a structure's history (`strain`: (step, ε_A) rows of the series, sorted).
pub fn history(log: &EventLog, id: u64, strain: &[(u64, f64)]) -> Result<Vec<Row>> {
    let set = lineage(log, id);
    let mut rows = Vec::new();
    for r in &log.records {
        // The first series row after the event's step: ε_A is measured from the start of the
        // current phase, and the last row before a phase's first step belongs to the previous
        // phase (its strain, not this one's).
        let eps_a = strain
            .iter()
            .find(|(s, _)| *s > r.step)
            .or(strain.last())
            .map(|x| x.1);
        for &sid in &set {
            let row = |alive, volume, pressure: f64, b, m, f| Row {
                event: r.id,
                step: r.step,
                eps_a,
                criterion: r.criterion.name(),
                structure: sid,
                alive,
                volume,
                pressure: pressure.is_finite().then_some(pressure),
                bridges: b,
                menisci: m,
                filled_pores: f,
            };
            if let Some(s) = r.after.iter().find(|s| s.id == sid) {
                rows.push(row(
                    true,
                    s.volume,
                    s.pressure,
                    s.bridges,
                    s.menisci,
                    s.filled_pores,
                ));
            } else if r.before.iter().any(|s| s.id == sid) {
                rows.push(row(false, 0.0, f64::NAN, 0, 0, 0));
            }
        }
    }
    if rows.is_empty() {
        bail!("structure {id} appears in no event of the log");
    }
    Ok(rows)
}

pub fn run(args: &Args) -> Result<()> {
    let log = super::events::load_log(&args.run)?;
    let series = args.run.join("series.csv");
    let strain: Vec<(u64, f64)> = match read_series(&series, &["step", "eps_a"]) {
        Ok(s) => {
            let (st, e) = (s.column("step")?, s.column("eps_a")?);
            st.iter().zip(e).map(|(s, e)| (*s as u64, *e)).collect()
        }
        Err(_) => Vec::new(),
    };
    let rows = history(&log, args.structure, &strain)?;
    if args.json {
        crate::outln!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    let head =
        "event,step,eps_a,criterion,structure,alive,volume,pressure,bridges,menisci,filled_pores";
    let opt = |x: Option<f64>| x.map(|v| v.to_string()).unwrap_or_default();
    let lines = rows.into_iter().map(|r| {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{}",
            r.event,
            r.step,
            opt(r.eps_a),
            r.criterion,
            r.structure,
            r.alive as u8,
            r.volume,
            opt(r.pressure),
            r.bridges,
            r.menisci,
            r.filled_pores
        )
    });
    super::events::print_lines(std::iter::once(head.to_string()).chain(lines))
}
