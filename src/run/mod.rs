//! Running a scenario: the step loop with its observers (series, checkpoints, progress,
//! summary). Observers only read the state between steps.

use crate::analysis::columns::{self, EPS_A, I1_PAIRS, NATURAL_RESIDUAL, PHASE, Q, STEP};
use crate::analysis::{diagnostics, run_dir, triaxial};
use crate::diag::{hex, section_digests, world_digest};
use crate::io::archive::{self, Keyframe};
use crate::io::checkpoint::{self, CheckpointError};
use crate::io::event_log;
use crate::params::Params;
use crate::scenario::Scenario;
use crate::step::phase;
use crate::step::{self, StepError, Workspace};
use crate::world::World;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error(transparent)]
    Scenario(#[from] crate::scenario::ScenarioError),
    #[error(transparent)]
    Archive(#[from] archive::ArchiveError),
    #[error("{error}; last good state saved to {saved}")]
    Step { error: StepError, saved: String },
    #[error("--start-phase {name}: the scenario has no phase of that name (phases: {known})")]
    NoSuchPhase { name: String, known: String },
    #[error("--threads {threads} needs solver.order = \"coloured\" (the scenario has {order:?}): only the coloured sweep is bit-identical for every thread count")]
    ThreadsNeedColoured { threads: u32, order: String },
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> RunError + '_ {
    move |source| RunError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// Options of one invocation.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Stop after this step even if phases remain.
    pub until_step: Option<u64>,
    /// Show progress on stderr.
    pub progress: bool,
}

/// What a run did.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    pub final_step: u64,
    pub final_digest: String,
    pub finished: bool,
    pub checkpoints: Vec<PathBuf>,
}

pub struct Runner {
    pub scenario: Scenario,
    pub params: Params,
    pub world: World,
    pub ws: Workspace,
    out: PathBuf,
    scenario_toml: String,
    scenario_hash: String,
    series: std::fs::File,
    wall_names: Vec<String>,
    phase_log: Vec<(String, u64, Option<u64>)>,
    checkpoints: Vec<PathBuf>,
    started_at_step: u64,
    /// The event log, appended after every step (unbuffered: a crash loses at most the
    /// record being written, which the reader then drops with a warning).
    events: std::fs::File,
    keyframes: archive::Index,
    last_keyframe: Instant,
    /// This step's records, encoded (the sink the step writes to).
    records: event_log::EventBuffer,
    /// Wall time spent writing the event log (the encoding is in the events stage timer).
    log_time: Duration,
    events_written: u64,
}

impl Runner {
    /// A new run of `scenario` from step 0 into `out`.
    pub fn new(scenario: Scenario, out: &Path) -> Result<Runner, RunError> {
        let world = crate::scenario::build_world(&scenario)?;
        Self::with_world(scenario, world, out)
    }

    /// Continues from a checkpoint into `out` (which may be the original run folder: the
    /// series is cut back to the checkpoint's step and continued).
    pub fn resume(ckpt: &Path, out: &Path) -> Result<Runner, RunError> {
        let ck = checkpoint::load(ckpt)?;
        let scenario = embedded_scenario(ckpt, &ck.scenario_toml, &ck.header.scenario_hash)?;
        Self::with_world(scenario, ck.world, out)
    }

    /// A new run of `scenario` that starts from the grains and walls of a prepared packing
    /// (e.g. the `phase_*_compact.wgc` of a compaction run): positions, velocities, wall
    /// positions and warm-start impulses come from the checkpoint; clock, phases, contact law,
    /// gravity and random streams start afresh from the scenario. With rigid grains and no
    /// cohesion the problem is scale-free in stress, so one packing serves every σ3.
    ///
    /// With `start_phase`, the run begins at that phase: the settings of the phases before it
    /// (wall controls, friction, the liquid's arrival) are applied in order without running
    /// them — a packing prepared once then serves every shear run of a two-phase scenario.
    pub fn from_packing(
        scenario: Scenario,
        ckpt: &Path,
        out: &Path,
        start_phase: Option<&str>,
    ) -> Result<Runner, RunError> {
        let mut world = packing_world(&scenario, ckpt)?;
        if let Some(name) = start_phase {
            let params = scenario.params();
            let Some(k) = params.phases.iter().position(|p| p.name == name) else {
                return Err(RunError::NoSuchPhase {
                    name: name.to_string(),
                    known: params
                        .phases
                        .iter()
                        .map(|p| p.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                });
            };
            phase::skip_to(&mut world, &params, k as u32);
        }
        Self::with_world(scenario, world, out)
    }

    /// Sweep threads for the rest of the run (results do not depend on it; see
    /// `step::solid::parallel`). More than one needs the coloured order.
    pub fn set_threads(&mut self, threads: u32) -> Result<(), RunError> {
        let order = self.params.solver.order;
        if threads > 1 && order != crate::params::SweepOrder::Coloured {
            return Err(RunError::ThreadsNeedColoured {
                threads,
                order: format!("{order:?}").to_lowercase(),
            });
        }
        self.params.threads = threads.max(1);
        Ok(())
    }

    fn with_world(scenario: Scenario, world: World, out: &Path) -> Result<Runner, RunError> {
        std::fs::create_dir_all(out.join("checkpoints")).map_err(io_err(out))?;
        let scenario_toml = scenario.resolved_toml();
        let scenario_hash = scenario.hash_hex();
        let resolved = out.join("scenario.resolved.toml");
        std::fs::write(&resolved, &scenario_toml).map_err(io_err(&resolved))?;
        let wall_names: Vec<String> = world.walls.iter().map(|w| w.name.clone()).collect();
        let series_path = out.join("series.csv");
        let header = columns::header(&wall_names);
        // Keep rows up to the starting step (resume into the same folder), drop the rest.
        let mut kept = String::new();
        if let Ok(old) = std::fs::read_to_string(&series_path) {
            let mut lines = old.lines();
            if lines.next() == Some(header.as_str()) {
                for l in lines {
                    let step: Option<u64> = l.split(',').next().and_then(|s| s.parse().ok());
                    if step.is_some_and(|s| s <= world.clock.step) {
                        kept.push_str(l);
                        kept.push('\n');
                    }
                }
            }
        }
        let mut series = std::fs::File::create(&series_path).map_err(io_err(&series_path))?;
        writeln!(series, "{header}").map_err(io_err(&series_path))?;
        series
            .write_all(kept.as_bytes())
            .map_err(io_err(&series_path))?;
        let events = open_event_log(&out.join(event_log::FILE_NAME), world.clock.step)?;
        let mut keyframes = archive::read_index(out).unwrap_or_default();
        keyframes.cut(world.clock.step);
        let params = scenario.params();
        let started_at_step = world.clock.step;
        let phase_name = phase::current_name(&world, &params).to_string();
        Ok(Runner {
            scenario,
            params,
            world,
            ws: Workspace::default(),
            out: out.to_path_buf(),
            scenario_toml,
            scenario_hash,
            series,
            wall_names,
            phase_log: vec![(phase_name, started_at_step, None)],
            checkpoints: Vec::new(),
            started_at_step,
            events,
            keyframes,
            last_keyframe: Instant::now(),
            records: event_log::EventBuffer::default(),
            log_time: Duration::ZERO,
            events_written: 0,
        })
    }

    /// Writes a checkpoint; with a `reason` it is a keyframe and goes into the archive index.
    fn save(&mut self, name: &str, reason: Option<&str>) -> Result<PathBuf, RunError> {
        let path = self.out.join("checkpoints").join(name);
        let phase = phase::current_name(&self.world, &self.params).to_string();
        let header = checkpoint::save(
            &path,
            &self.world,
            &self.scenario.name,
            &self.scenario_toml,
            &self.scenario_hash,
            &phase,
        )?;
        if let Some(reason) = reason {
            self.keyframes.add(Keyframe {
                step: header.step,
                file: name.to_string(),
                world_digest: header.world_digest,
                reason: reason.to_string(),
                bytes: std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0),
            });
            archive::write_index(&self.out, &self.keyframes)?;
            self.last_keyframe = Instant::now();
        }
        self.checkpoints.push(path.clone());
        Ok(path)
    }

    /// Appends this step's event records to the log.
    fn write_events(&mut self) -> Result<(), RunError> {
        let ev = &self.records;
        if ev.count == 0 {
            return Ok(());
        }
        let t = Instant::now();
        let path = self.out.join(event_log::FILE_NAME);
        self.events.write_all(&ev.bytes).map_err(io_err(&path))?;
        self.events_written += ev.count as u64;
        self.log_time += t.elapsed();
        Ok(())
    }

    fn write_row(&mut self) -> Result<(), RunError> {
        let mut row = String::new();
        let values = columns::Row::new(&self.world, &self.params, &self.ws);
        columns::write_row(&values, &mut row);
        row.push('\n');
        let path = self.out.join("series.csv");
        self.series.write_all(row.as_bytes()).map_err(io_err(&path))
    }

    /// Steps until the last phase ends (or `until_step`), with the observers.
    pub fn run(&mut self, opts: &RunOptions) -> Result<RunOutcome, RunError> {
        let t0 = Instant::now();
        let total = self.expected_steps(opts);
        let bar = progress_bar(opts.progress, total);
        let mut last_line = Instant::now();
        let out = &self.out.clone();
        let every = self.scenario.output.series_every;
        let ck_every = self.scenario.output.checkpoint_every;
        let ck_seconds = self.scenario.output.keyframe_seconds;
        if self.world.clock.step == 0 && !phase::finished(&self.world, &self.params) {
            self.save(&format!("ckpt_{:010}.wgc", 0), Some("start"))?;
        }
        self.last_keyframe = Instant::now();
        loop {
            if phase::finished(&self.world, &self.params)
                || opts.until_step.is_some_and(|u| self.world.clock.step >= u)
            {
                break;
            }
            self.records.clear();
            if let Err(error) = step::step_recorded(
                &mut self.world,
                &self.params,
                &mut self.ws,
                &mut self.records,
            ) {
                let saved = self.save("last_good.wgc", None)?;
                self.write_summary(t0, false, Some(&error.to_string()))?;
                return Err(RunError::Step {
                    error,
                    saved: saved.display().to_string(),
                });
            }
            self.write_events()?;
            let step = self.world.clock.step;
            let phase_end = self.world.phase.ended;
            if step.is_multiple_of(every) || phase_end {
                self.write_row()?;
            }
            if phase_end {
                let idx = self.world.phase.index;
                let name = phase::current_name(&self.world, &self.params).to_string();
                self.save(&format!("phase_{idx}_{name}.wgc"), Some("phase_end"))?;
                if let Some(last) = self.phase_log.last_mut() {
                    last.2 = Some(step);
                }
                if let Some(next) = self.params.phases.get(idx as usize + 1) {
                    self.phase_log.push((next.name.clone(), step, None));
                }
            }
            if ck_every > 0 && step.is_multiple_of(ck_every) {
                self.save(&format!("ckpt_{step:010}.wgc"), Some("every"))?;
            } else if ck_seconds > 0.0 && self.last_keyframe.elapsed().as_secs_f64() >= ck_seconds {
                self.save(&format!("ckpt_{step:010}.wgc"), Some("wall_clock"))?;
            }
            let done = step - self.started_at_step;
            if let Some(b) = &bar {
                b.set_position(done);
                b.set_message(phase::current_name(&self.world, &self.params).to_string());
            } else if opts.progress && last_line.elapsed().as_secs_f64() > 10.0 {
                eprintln!(
                    "progress: step {step} ({done}/{total} at most), phase {}, {:.0} s",
                    phase::current_name(&self.world, &self.params),
                    t0.elapsed().as_secs_f64()
                );
                last_line = Instant::now();
            }
        }
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        self.series.flush().map_err(io_err(out))?;
        let finished = phase::finished(&self.world, &self.params);
        let final_name = if finished {
            "final.wgc".to_string()
        } else {
            format!("ckpt_{:010}.wgc", self.world.clock.step)
        };
        if !self.checkpoints.iter().any(|p| p.ends_with(&final_name)) {
            self.save(&final_name, Some("end"))?;
        }
        self.write_summary(t0, finished, None)?;
        Ok(RunOutcome {
            final_step: self.world.clock.step,
            final_digest: hex(&world_digest(&self.world)),
            finished,
            checkpoints: self.checkpoints.clone(),
        })
    }

    fn expected_steps(&self, opts: &RunOptions) -> u64 {
        let idx = self.world.phase.index as usize;
        let mut n: u64 = self.params.phases[idx..]
            .iter()
            .map(|p| p.stop.max_steps)
            .sum();
        if let Some(u) = opts.until_step {
            n = n.min(u.saturating_sub(self.world.clock.step));
        }
        n
    }

    fn write_summary(
        &self,
        t0: Instant,
        finished: bool,
        error: Option<&str>,
    ) -> Result<(), RunError> {
        let steps = self.world.clock.step - self.started_at_step;
        let timers: serde_json::Map<String, serde_json::Value> = self
            .ws
            .timers
            .named()
            .iter()
            .map(|(n, d)| (n.to_string(), serde_json::json!(d.as_secs_f64())))
            .collect();
        let sections: serde_json::Map<String, serde_json::Value> = section_digests(&self.world)
            .into_iter()
            .map(|(n, d)| (n.to_string(), serde_json::json!(hex(&d))))
            .collect();
        let sp = &self.params.solver;
        // Read back rather than accumulated, so that a resumed run reports the same as an
        // uninterrupted one; a summary is written even when the run failed before any row.
        let series = run_dir::read_series(
            &self.out.join("series.csv"),
            &[STEP, PHASE, EPS_A, Q, NATURAL_RESIDUAL, I1_PAIRS],
        )
        .ok();
        let phase_names: Vec<&str> = self.params.phases.iter().map(|p| p.name.as_str()).collect();
        let residual = series.as_ref().map_or(serde_json::Value::Null, |s| {
            diagnostics::residual_summary(s, &phase_names)
        });
        let i1 = (self.params.liquid.as_ref())
            .and(series.as_ref())
            .and_then(diagnostics::i1_summary);
        let triaxial = self
            .triaxial_readout()
            .map_or(serde_json::Value::Null, |r| {
                triaxial::summary(series.as_ref(), &r)
            });
        let summary = serde_json::json!({
            "scenario": self.scenario.name,
            "scenario_hash": self.scenario_hash,
            "seed": self.scenario.seed,
            "grains": self.world.particles.len(),
            "steps": steps,
            "first_step": self.started_at_step,
            "final_step": self.world.clock.step,
            "finished": finished,
            "error": error,
            "final_digest": hex(&world_digest(&self.world)),
            "section_digests": sections,
            "wall_seconds": {
                "total": t0.elapsed().as_secs_f64(),
                "stages": timers,
                "event_log_write": self.log_time.as_secs_f64(),
            },
            "events_written": self.events_written,
            "solver": {
                "norm": "relative L1 impulse change per sweep, and max|dP|/mean|P|",
                "tolerance": sp.tolerance,
                "max_norm_tolerance": sp.max_norm_tolerance,
                "check_interval": sp.check_interval,
                "max_sweeps": sp.max_sweeps,
                "order": sp.order,
                "relaxation": sp.relaxation,
                "acceleration": sp.acceleration,
                "total_sweeps": self.ws.total_sweeps,
                "mean_sweeps_per_step": if steps > 0 { self.ws.total_sweeps as f64 / steps as f64 } else { 0.0 },
                "unconverged_steps": self.ws.unconverged_steps,
                "natural_residual": residual,
            },
            "phases": self.phase_log.iter().map(|(n, s, e)| serde_json::json!({"name": n, "start_step": s, "end_step": e})).collect::<Vec<_>>(),
            "walls": self.wall_names,
            "triaxial": triaxial,
            "i1": i1,
            "liquid": diagnostics::liquid_summary(
                &self.world,
                series.as_ref(),
                self.params.liquid.as_ref().map_or(0, |l| l.start_phase),
            ),
        });
        let path = self.out.join("summary.json");
        let text = serde_json::to_string_pretty(&summary).expect("json");
        checkpoint::write_atomic(&path, text.as_bytes())?;
        Ok(())
    }
}

impl Runner {
    /// The scenario's triaxial read-out, labelled with the liquid actually put in.
    fn triaxial_readout(&self) -> Option<triaxial::Readout> {
        let t = self.scenario.triaxial.as_ref()?;
        Some(triaxial::Readout {
            shear_phase: t.shear_phase.clone(),
            shear_index: self
                .params
                .phases
                .iter()
                .position(|p| p.name == t.shear_phase),
            sigma3: t.sigma3,
            window: t.window,
            liquid_content: self.scenario.triaxial_liquid_content(),
        })
    }
}

/// The scenario embedded in checkpoint `path`, checked against the header's hash.
///
/// A scenario written before the triaxial read-out took its liquid content from the liquid may
/// carry a `triaxial.liquid_content` label that disagrees with it (a `--set` of the liquid's):
/// it hashes as written, and resumes without the stale label, with a warning, since the physics
/// never read it.
fn embedded_scenario(path: &Path, text: &str, hash: &str) -> Result<Scenario, RunError> {
    let origin = format!("{} (embedded scenario)", path.display());
    let corrupted = |reason: String| CheckpointError::Corrupted {
        path: path.display().to_string(),
        reason,
    };
    let (scenario, written, warning) = match Scenario::parse(text, &origin) {
        Ok(sc) => {
            let h = sc.hash_hex();
            (sc, h, None)
        }
        Err(crate::scenario::ScenarioError::Invalid { key, .. })
            if key == "triaxial.liquid_content" =>
        {
            let mut raw: Scenario = toml::from_str(text).map_err(|e| corrupted(e.to_string()))?;
            let h = raw.hash_hex();
            let stale = raw.triaxial.as_mut().and_then(|t| t.liquid_content.take());
            let sc = Scenario::parse(&raw.resolved_toml(), &origin)
                .map_err(|e| corrupted(e.to_string()))?;
            let warning = format!(
                "{origin}: `{key}` = {} disagrees with the liquid put in; resuming without it \
                 (the summary reports {})",
                stale.unwrap_or(f64::NAN),
                sc.triaxial_liquid_content().unwrap_or(f64::NAN)
            );
            (sc, h, Some(warning))
        }
        Err(e) => return Err(corrupted(e.to_string()).into()),
    };
    if written != hash {
        return Err(CheckpointError::ScenarioMismatch {
            path: path.display().to_string(),
            expected: written,
            found: hash.to_string(),
        }
        .into());
    }
    if let Some(w) = warning {
        eprintln!("wetgran: warning: {w}");
    }
    Ok(scenario)
}

/// Opens the event log for appending after the records of steps before `step` (a resumed run
/// cuts it back, as the series, so that it continues with the same bytes); anything else in
/// the file (a torn tail, records of later steps, a file that is not a log) is dropped.
fn open_event_log(path: &Path, step: u64) -> Result<std::fs::File, RunError> {
    let keep = match event_log::read(path) {
        Ok(log) => {
            let first_later = log.records.partition_point(|r| r.step < step);
            match log.payloads.get(first_later) {
                Some(p) => p.start as u64 - 4,
                None => log.valid_len,
            }
        }
        Err(_) => 0,
    };
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .write(true)
        .truncate(false)
        .open(path)
        .map_err(io_err(path))?;
    f.set_len(keep).map_err(io_err(path))?;
    if keep < event_log::HEADER_LEN as u64 {
        f.set_len(0).map_err(io_err(path))?;
        f.write_all(&event_log::header_bytes())
            .map_err(io_err(path))?;
    }
    use std::io::Seek;
    f.seek(std::io::SeekFrom::End(0)).map_err(io_err(path))?;
    Ok(f)
}

fn progress_bar(enabled: bool, total: u64) -> Option<indicatif::ProgressBar> {
    if !enabled || !std::io::stderr().is_terminal() {
        return None;
    }
    let b = indicatif::ProgressBar::new(total);
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} steps ({eta}) {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    Some(b)
}

/// The scenario's initial world with the grains, contacts and wall positions of a prepared
/// packing (a checkpoint): what `run --from` starts from.
pub fn packing_world(scenario: &Scenario, ckpt: &Path) -> Result<World, RunError> {
    let ck = checkpoint::load(ckpt)?;
    let mut world = crate::scenario::build_world(scenario)?;
    let names = |w: &World| w.walls.iter().map(|x| x.name.clone()).collect::<Vec<_>>();
    if names(&world) != names(&ck.world) {
        return Err(RunError::Io {
            path: ckpt.display().to_string(),
            source: std::io::Error::other(format!(
                "the packing's walls {:?} differ from the scenario's {:?}",
                names(&ck.world),
                names(&world)
            )),
        });
    }
    world.particles = ck.world.particles;
    world.contacts = ck.world.contacts;
    for (w, old) in world.walls.iter_mut().zip(ck.world.walls) {
        w.offset = old.offset;
        w.normal = old.normal;
    }
    Ok(world)
}
