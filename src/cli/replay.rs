//! `wetgran replay RUN_DIR --event ID [--out DIR]`: forensic replay of one event.
//!
//! Loads the nearest keyframe at or before the event's step (its world digest checked against
//! the archive index), steps deterministically to the event's step, then runs that step twice
//! through the ordinary step function: once stopped just before the event (the state before)
//! and once stopped just after it (the state after, and the replayed record). The replayed
//! record must equal the stored one byte for byte — a mismatch is an error. Writes
//! `event.json` (the record, the keyframe, the structures involved before and after) and
//! `before.vtu` / `after.vtu` (the grains involved and their neighbours within 2 R, with
//! the bridges among them, and the clusters' filled throats and member bridges coloured by
//! `structure_id`) into `--out` (default `RUN_DIR/replay/event_ID`).
use crate::io::archive::{self, Keyframe};
use crate::io::event_log;
use crate::io::vtk::{DataValues, UnstructuredGrid, VTK_LINE, VTK_VERTEX};
use crate::params::Params;
use crate::scenario::Scenario;
use crate::step::events::{Collect, Discard, Event};
use crate::step::{step, step_until, Workspace};
use crate::world::{split_key, World};
use anyhow::{anyhow, bail, Result};
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, PartialEq, clap::Args)]
pub struct Args {
    pub run: PathBuf,
    #[arg(long)]
    pub event: u64,
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// A replayed event.
pub struct Replay {
    pub record: Event,
    pub keyframe: Keyframe,
    /// Steps run from the keyframe to the event's step.
    pub steps: u64,
    pub before: World,
    pub after: World,
}

fn params_of(ck: &crate::io::checkpoint::Checkpoint) -> Result<Params> {
    let sc = Scenario::parse(&ck.scenario_toml, "keyframe (embedded scenario)")?;
    if sc.hash_hex() != ck.header.scenario_hash {
        bail!("keyframe's embedded scenario does not match its scenario hash");
    }
    Ok(sc.params())
}

/// Restores the states just before and just after event `id` and verifies the record.
pub fn replay(run: &Path, id: u64) -> Result<Replay> {
    let log = super::events::load_log(run)?;
    let k = log.find(id).ok_or_else(|| {
        anyhow!(
            "event {id} is not in {} ({} events)",
            run.join(event_log::FILE_NAME).display(),
            log.records.len()
        )
    })?;
    let rec = log.records[k].clone();
    let (keyframe, ck) = archive::load_nearest(run, rec.step)?;
    let params = params_of(&ck)?;
    let mut world = ck.world;
    let mut ws = Workspace::default();
    while world.clock.step < rec.step {
        step(&mut world, &params, &mut ws)?;
    }
    let mut before = world.clone();
    let mut ws_a = Workspace::default();
    if !step_until(
        &mut before,
        &params,
        &mut ws_a,
        Some(rec.order),
        &mut Discard,
    )? {
        bail!(
            "replay of step {} did not reach event order {} (event {id}): the run and this \
             binary differ",
            rec.step,
            rec.order
        );
    }
    let mut after = world;
    let mut ws_b = Workspace::default();
    let mut replayed = Collect::default();
    step_until(
        &mut after,
        &params,
        &mut ws_b,
        Some(rec.order + 1),
        &mut replayed,
    )?;
    let r = replayed
        .0
        .iter()
        .find(|r| r.order == rec.order)
        .ok_or_else(|| anyhow!("replay produced no event of order {}", rec.order))?;
    // Compared in the log's canonical encoding: every bit, NaN pressures included.
    let (mut want, mut got) = (Vec::new(), Vec::new());
    event_log::encode_into(&mut want, &rec);
    event_log::encode_into(&mut got, r);
    if got != want {
        bail!(
            "replayed record of event {id} differs from the stored one (stored: id {} {} digest \
             {}; replayed: id {} {} digest {})",
            rec.id,
            rec.criterion.name(),
            crate::diag::hex(&rec.digest),
            r.id,
            r.criterion.name(),
            crate::diag::hex(&r.digest)
        );
    }
    Ok(Replay {
        steps: rec.step - keyframe.step,
        record: rec,
        keyframe,
        before,
        after,
    })
}

/// The event's grains and every grain whose surface is within 2 R (R = the larger radius) of
/// one of them, sorted.
pub fn neighbourhood(world: &World, grains: &[u32]) -> Vec<u32> {
    let p = &world.particles;
    (0..p.len() as u32)
        .filter(|&o| {
            grains.iter().any(|&g| {
                let (g, o) = (g as usize, o as usize);
                let reach = p.radius[g] + p.radius[o] + 2.0 * p.radius[g].max(p.radius[o]);
                (p.pos[o] - p.pos[g]).norm() <= reach
            })
        })
        .collect()
}

fn local(world: &World, near: &[u32], rec: &Event) -> serde_json::Value {
    let liq = world.liquid.as_ref();
    let films: Vec<_> = near
        .iter()
        .map(|&g| {
            let film = liq.map(|l| l.film[g as usize]).unwrap_or(0.0);
            serde_json::json!({"grain": g, "film": film, "involved": rec.grains.contains(&g)})
        })
        .collect();
    let bridges: Vec<_> = liq
        .map(|l| l.bridges.as_slice())
        .unwrap_or_default()
        .iter()
        .filter(|b| {
            let (i, j) = split_key(b.key);
            near.binary_search(&i).is_ok() && near.binary_search(&j).is_ok()
        })
        .map(|b| {
            let (i, j) = split_key(b.key);
            let p = &world.particles;
            let gap = (p.pos[j as usize] - p.pos[i as usize]).norm()
                - p.radius[i as usize]
                - p.radius[j as usize];
            serde_json::json!({"id": b.id, "i": i, "j": j, "volume": b.volume, "gap": gap,
                "involved": rec.touches_structure(b.id)})
        })
        .collect();
    let clusters: Vec<_> = liq
        .and_then(|l| l.network.as_ref().map(|n| (l, n)))
        .map(|(l, n)| {
            l.clusters
                .iter()
                .filter(|c| {
                    c.faces.iter().any(|&f| {
                        n.topology().faces[f as usize]
                            .iter()
                            .any(|v| near.binary_search(v).is_ok())
                    })
                })
                .map(|c| {
                    serde_json::json!({"id": c.id, "volume": c.volume, "pressure": c.pressure,
                        "faces": c.faces, "member_bridges": c.member_bridges(n.topology()),
                        "involved": rec.touches_structure(c.id)})
                })
                .collect()
        })
        .unwrap_or_default();
    serde_json::json!({"step": world.clock.step, "grains": films, "bridges": bridges,
        "clusters": clusters})
}

fn vtu(world: &World, near: &[u32], rec: &Event, path: &Path) -> Result<()> {
    let p = &world.particles;
    let points = near
        .iter()
        .map(|&g| {
            let x = p.pos[g as usize];
            [x.x, x.y, x.z]
        })
        .collect();
    let mut grid = UnstructuredGrid::new(points);
    let (mut sid, mut vol, mut inv) = (Vec::new(), Vec::new(), Vec::new());
    let liq = world.liquid.as_ref();
    for (k, &g) in near.iter().enumerate() {
        grid.push_cell(VTK_VERTEX, &[k as u32]);
        sid.push(0.0);
        vol.push(liq.map(|l| l.film[g as usize]).unwrap_or(0.0));
        inv.push(rec.grains.contains(&g) as u8);
    }
    for b in liq.map(|l| l.bridges.as_slice()).unwrap_or_default() {
        let (i, j) = split_key(b.key);
        if let (Ok(a), Ok(c)) = (near.binary_search(&i), near.binary_search(&j)) {
            grid.push_cell(VTK_LINE, &[a as u32, c as u32]);
            sid.push(b.id as f64);
            vol.push(b.volume);
            inv.push(rec.touches_structure(b.id) as u8);
        }
    }
    // Clusters: each filled throat a triangle and each member bridge a line, both with the
    // cluster's id (colour by structure_id) and volume.
    if let Some(l) = liq {
        let point = |v: u32| near.binary_search(&v).ok().map(|k| k as u32);
        for (ty, ids, k) in crate::io::vtk::cluster_cells(l, point) {
            let c = &l.clusters[k];
            grid.push_cell(ty, &ids);
            sid.push(c.id as f64);
            vol.push(c.volume);
            inv.push(rec.touches_structure(c.id) as u8);
        }
    }
    let radius: Vec<f64> = near.iter().map(|&g| p.radius[g as usize]).collect();
    grid.add_point_data_f64("radius", radius)?;
    grid.add_point_data("grain", 1, DataValues::U32(near.to_vec()))?;
    grid.add_cell_data_f64("structure_id", sid)?;
    grid.add_cell_data_f64("volume", vol)?;
    grid.add_cell_data("involved", 1, DataValues::U8(inv))?;
    grid.write_file(path)?;
    Ok(())
}

pub fn run(args: &Args) -> Result<()> {
    let t = std::time::Instant::now();
    let r = replay(&args.run, args.event)?;
    let out = args.out.clone().unwrap_or_else(|| {
        args.run
            .join("replay")
            .join(format!("event_{}", args.event))
    });
    std::fs::create_dir_all(&out).map_err(|e| anyhow!("{}: {e}", out.display()))?;
    let near = neighbourhood(&r.before, &r.record.grains);
    let json = serde_json::json!({
        "event": r.record,
        "verified": "the replayed record equals the stored one byte for byte",
        "keyframe": r.keyframe,
        "steps_replayed": r.steps,
        "before": local(&r.before, &near, &r.record),
        "after": local(&r.after, &near, &r.record),
    });
    let path = out.join("event.json");
    std::fs::write(&path, serde_json::to_string_pretty(&json)?)
        .map_err(|e| anyhow!("{}: {e}", path.display()))?;
    vtu(&r.before, &near, &r.record, &out.join("before.vtu"))?;
    vtu(&r.after, &near, &r.record, &out.join("after.vtu"))?;
    crate::outln!(
        "event {} ({}) at step {} order {}: replayed {} steps from keyframe {} (step {}); the \
         record matches bit for bit ({:.1} s); wrote {}/{{event.json,before.vtu,after.vtu}}",
        r.record.id,
        r.record.criterion.name(),
        r.record.step,
        r.record.order,
        r.steps,
        r.keyframe.file,
        r.keyframe.step,
        t.elapsed().as_secs_f64(),
        out.display()
    );
    Ok(())
}
