//! The run's diagnostics in `summary.json` that come from the rows of `series.csv` (so that a
//! resumed run reports the same as an uninterrupted one): the natural-map residual per phase
//! and criterion i1; and the liquid at the end of the run.

use super::columns::{EPS_A, I1_PAIRS, NATURAL_RESIDUAL, PHASE, STEP};
use super::run_dir::Series;
use crate::world::World;
use serde_json::{json, Value};

/// Criterion i1 over the rows: the largest number of touching bridge pairs on one grain and the
/// first step at which any appeared — the run's statement of where the pendular model stopped
/// holding. Rows without a value (empty field) are not counted; `None` without the columns.
pub fn i1_summary(series: &Series) -> Option<Value> {
    let steps = series.column(STEP).ok()?;
    let pairs = series.column(I1_PAIRS).ok()?;
    let (mut max, mut first, mut rows) = (0u64, None, 0u64);
    for (&step, &n) in steps.iter().zip(pairs) {
        if !(step.is_finite() && n.is_finite()) {
            continue;
        }
        let (step, n) = (step as u64, n as u64);
        rows += 1;
        max = max.max(n);
        if n > 0 && first.is_none() {
            first = Some(step);
        }
    }
    Some(json!({"rows": rows, "pairs_max": max, "first_step_with_pairs": first}))
}

/// The natural-map residual (Σ|F|/Σ|P|, see `step::solid::residual`) over the rows: mean,
/// median and max, per phase of `phases` (the scenario's phase names) that has rows; null
/// without the columns.
pub fn residual_summary(series: &Series, phases: &[&str]) -> Value {
    let (Ok(cp), Ok(cr)) = (series.column(PHASE), series.column(NATURAL_RESIDUAL)) else {
        return Value::Null;
    };
    let mut per_phase: Vec<Vec<f64>> = vec![Vec::new(); phases.len()];
    for (&p, &r) in cp.iter().zip(cr) {
        if let Some(v) = per_phase.get_mut(p as usize) {
            v.push(r);
        }
    }
    let phases: Vec<Value> = per_phase
        .iter_mut()
        .zip(phases)
        .filter(|(v, _)| !v.is_empty())
        .map(|(v, name)| {
            v.sort_by(f64::total_cmp);
            let mean = v.iter().sum::<f64>() / v.len() as f64;
            json!({
                "phase": name,
                "rows": v.len(),
                "mean": mean,
                "median": v[v.len() / 2],
                "max": v[v.len() - 1],
            })
        })
        .collect();
    json!({
        "norm": "natural map F = r - P_K(r - u/w_n) with De Saxce's velocity: sum|F| / sum|P|, on the steps that write series.csv",
        "phases": phases,
    })
}

/// The liquid at the end of the run: the pore network it lives on, its structures, the
/// isolated bridges between grains that are not an edge of the network, and how far the run
/// strained the sample past the 5 % to which the network's fixed topology is held valid
/// (paper §2.2: "valid up to 4–5 % strain"). Null when dry.
pub fn liquid_summary(world: &World, series: Option<&Series>, start_phase: u32) -> Value {
    let Some(liq) = &world.liquid else {
        return Value::Null;
    };
    // ε_A of the rows from the phase the liquid (and its network) came in.
    let max_strain = series
        .and_then(|s| Some((s.column(EPS_A).ok()?, s.column(PHASE).ok()?)))
        .map(|(e, ph)| {
            e.iter()
                .zip(ph)
                .filter(|(x, &p)| x.is_finite() && p >= start_phase as f64)
                .fold(0.0f64, |m, (x, _)| m.max(x.abs()))
        });
    let network = liq.network.as_ref().map(|n| {
        let t = n.topology();
        let off = liq
            .bridges
            .iter()
            .filter(|b| {
                let (i, j) = crate::world::split_key(b.key);
                t.find_edge(i, j).is_none()
            })
            .count();
        json!({
            "cells": t.num_cells(),
            "faces": t.num_faces(),
            "edges": t.num_edges(),
            "isolated_bridges_off_network": off,
        })
    });
    let counts = crate::analysis::observe::liquid_counts(world);
    json!({
        "network": network,
        "isolated_bridges": liq.bridges.len(),
        "clusters": liq.clusters.len(),
        "trimers": counts.trimers,
        "pentamers": counts.pentamers,
        "heptamers": counts.heptamers,
        "larger_clusters": counts.larger,
        "tetrahedral_clusters": counts.tetrahedral,
        "pore_clusters": counts.pore_clusters,
        "filled_cells": counts.filled_cells,
        "trapped_cells": counts.trapped_cells,
        "cluster_liquid_fraction": counts.cluster_fraction,
        "largest_cluster_volume": counts.largest,
        "max_axial_strain": max_strain,
        "axial_strain_past_topology_validity": max_strain.map(|e| (e - 0.05).max(0.0)),
    })
}
