//! The time step: one function that spells out the stage order (DESIGN.md §3).
//!
//! ```text
//! 0 phase → 1 detect → 2 external forces → 3 NLGS → 4 integrate + walls
//!   → 5 liquid geometry → 6 cluster pressures → 7 events → 7b capillary forces → 8 end of step
//! ```
//! Film transport (the rest of stage 6) comes with its own model. Nothing else advances time. Stages with nothing to do return at once: a dry
//! scene pays for no liquid work.

pub mod events;
pub mod liquid;
pub mod phase;
pub mod solid;

use crate::params::Params;
use crate::world::World;
use solid::integrate::SolidStats;
use solid::nlgs::SolveReport;
use std::time::{Duration, Instant};

/// Wall time spent in each stage (never feeds the physics).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageTimers {
    pub phase: Duration,
    pub detect: Duration,
    pub external: Duration,
    pub nlgs: Duration,
    pub integrate: Duration,
    pub geometry: Duration,
    pub pressures: Duration,
    pub events: Duration,
    pub forces: Duration,
    pub end: Duration,
}

impl StageTimers {
    /// The timers in stage order, by name (the names are the keys of summary.json's
    /// `stage_seconds`).
    pub fn named(&self) -> [(&'static str, Duration); 10] {
        [
            ("phase", self.phase),
            ("detect", self.detect),
            ("external", self.external),
            ("nlgs", self.nlgs),
            ("integrate", self.integrate),
            ("geometry", self.geometry),
            ("pressures", self.pressures),
            ("events", self.events),
            ("forces", self.forces),
            ("end", self.end),
        ]
    }

    /// The liquid's share: geometry, pressures, events and forces.
    pub fn liquid(&self) -> Duration {
        self.geometry + self.pressures + self.events + self.forces
    }
}

/// What the last step did, for outputs and diagnostics.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StepStats {
    pub solve: SolveReport,
    pub solid: SolidStats,
    /// Bridge events of this step (None when dry).
    pub bridges: Option<events::BridgeStats>,
    /// Pore-network refresh of this step (None without a network).
    pub network: Option<crate::geometry::pore::RefreshReport>,
}

/// Scratch space, rebuilt from `World` at any step; never saved.
#[derive(Default, Debug)]
pub struct Workspace {
    pub solid: solid::SolidWorkspace,
    pub events: events::EventScratch,
    pub stats: StepStats,
    /// The pore network's geometry, derived from the world's topology (stage 5).
    pub pores: liquid::geometry::PoreScratch,
    /// The exact bridge table at the run's contact angle (the cluster model's laws).
    pub tables: liquid::TableCache,
    pub timers: StageTimers,
    /// Solver totals over the run (for summaries).
    pub total_sweeps: u64,
    pub unconverged_steps: u64,
}

#[derive(Debug, thiserror::Error, PartialEq)]
pub enum StepError {
    #[error("at step {step} the liquid content puts {pairs} pairs of touching bridges on grains (criterion i1): beyond the pendular regime, which is all the model has so far — lower liquid_content")]
    BeyondPendular { step: u64, pairs: u32 },
    #[error("at step {step} criterion {criterion} fires at throat {face}{reached}: it fills a pore body, which the liquid model does not hold yet (menisci and clusters only) — lower liquid_content")]
    FilledPoreNeeded {
        step: u64,
        criterion: &'static str,
        face: u32,
        /// ", with W_c = … reached" when it happened while the liquid was put in.
        reached: String,
    },
    #[error("bridge law failed in step {step}: {message}")]
    Liquid { step: u64, message: String },
    #[error("liquid volume not conserved in step {step}: relative error {relative_error:e}")]
    LiquidNotConserved { step: u64, relative_error: f64 },
    #[error("pore network refresh failed in step {step}: {message}")]
    Network { step: u64, message: String },
    #[error("the run has finished its last phase at step {step}")]
    Finished { step: u64 },
    #[error(
        "non-finite velocity of body {body} in step {step} (the state before the step is kept)"
    )]
    NonFinite { step: u64, body: usize },
}

/// When the liquid is put in, the pendular model must hold: a liquid content at which two
/// bridges on one grain already touch (criterion i1, the onset of clusters) is refused until the
/// cluster model exists.
fn check_pendular(world: &World, params: &Params) -> Result<(), StepError> {
    let Some(l) = &params.liquid else {
        return Ok(());
    };
    match liquid::wetting::i1_pairs(world, l) {
        None | Some(Ok(0)) => Ok(()),
        Some(Ok(pairs)) => Err(StepError::BeyondPendular {
            step: world.clock.step,
            pairs,
        }),
        Some(Err(e)) => Err(StepError::Liquid {
            step: world.clock.step,
            message: format!("filling angles for the i1 check: {e}"),
        }),
    }
}

/// Stage 8: adds this step's wall impulses to the output averages, restarting them after a
/// step that wrote a row.
fn accumulate(world: &mut World, params: &Params, stats: &StepStats) {
    let a = &mut world.averages;
    let every = params.average_every.max(1);
    if (world.clock.step - 1).is_multiple_of(every) || a.wall_impulse.len() != world.walls.len() {
        a.wall_impulse.clear();
        a.wall_impulse.resize(world.walls.len(), 0.0);
        a.time = 0.0;
        a.steps = 0;
    }
    let dt = world.clock.dt;
    for (s, f) in a.wall_impulse.iter_mut().zip(&stats.solid.wall_force) {
        *s += f * dt;
    }
    a.time += dt;
    a.steps += 1;
}

/// Advances the world by one time step, keeping no event records (ids still advance: the
/// state is the same as with any sink). On error the world is left in a valid state before
/// the step's solid stages (at most the phase settings of stage 0 applied).
pub fn step(world: &mut World, params: &Params, ws: &mut Workspace) -> Result<(), StepError> {
    step_until(world, params, ws, None, &mut events::Discard).map(|_| ())
}

/// [`step`] with this step's events handed to `sink` (the run's event log, a collector).
pub fn step_recorded(
    world: &mut World,
    params: &Params,
    ws: &mut Workspace,
    sink: &mut dyn events::EventSink,
) -> Result<(), StepError> {
    step_until(world, params, ws, None, sink).map(|_| ())
}

/// The step, optionally stopped inside stage 7 just before the event of order `stop` (replay:
/// the same code path as every step, not a copy), its events handed to `sink`. Returns true
/// when it stopped there; the world is then the state just before that event, with the clock
/// not advanced.
pub fn step_until(
    world: &mut World,
    params: &Params,
    ws: &mut Workspace,
    stop: Option<u32>,
    sink: &mut dyn events::EventSink,
) -> Result<bool, StepError> {
    let sp = &params.solver;
    if phase::finished(world, params) {
        return Err(StepError::Finished {
            step: world.clock.step,
        });
    }

    // Stage 0 leaves a valid between-steps state (applying a phase's settings is idempotent and
    // the uninterrupted run applies them too), so on a failed step only the solver stream
    // needs restoring — and nothing is allocated per step for it.
    let t = Instant::now();
    let was_dry = world.liquid.is_none();
    phase::begin_step(world, params);
    let wetted = was_dry && world.liquid.is_some();
    if wetted && !params.liquid.as_ref().is_some_and(|l| l.clusters.enabled) {
        check_pendular(world, params)?;
    }
    let rng_before = world.rng.solver.clone();
    ws.timers.phase += t.elapsed();

    let t = Instant::now();
    solid::detect::detect(world, sp, &mut ws.solid);
    ws.timers.detect += t.elapsed();

    let t = Instant::now();
    solid::detect::free_velocities(world, &mut ws.solid);
    ws.timers.external += t.elapsed();

    let t = Instant::now();
    solid::nlgs::prepare(world, sp, &mut ws.solid);
    ws.stats.solve = if params.threads > 1 && sp.order == crate::params::SweepOrder::Coloured {
        solid::parallel::solve_contacts(sp, &mut ws.solid, params.threads)
    } else {
        solid::nlgs::solve_contacts(sp, &mut ws.solid)
    };
    ws.timers.nlgs += t.elapsed();

    let t = Instant::now();
    if let Some(body) = solid::integrate::first_non_finite(&ws.solid) {
        world.rng.solver = rng_before;
        return Err(StepError::NonFinite {
            step: world.clock.step,
            body,
        });
    }
    solid::integrate::commit(world, &mut ws.solid, &mut ws.stats.solid);
    ws.timers.integrate += t.elapsed();

    let t = Instant::now();
    ws.stats.network = liquid::geometry::refresh(world, params, &mut ws.pores).map_err(|e| {
        StepError::Network {
            step: world.clock.step,
            message: e.to_string(),
        }
    })?;
    ws.timers.geometry += t.elapsed();

    // The cluster model reads the pore geometry and the exact table at the run's angle.
    let table = match &params.liquid {
        Some(l) if l.clusters.enabled && ws.pores.network().is_some() => Some(
            ws.tables
                .get(l.contact_angle)
                .map_err(|e| StepError::Liquid {
                    step: world.clock.step,
                    message: format!("bridge table: {e}"),
                })?,
        ),
        _ => None,
    };
    let model = ws.pores.network().zip(table);

    let t = Instant::now();
    if let Some((pores, table)) = model {
        let l = params.liquid.as_ref().expect("a model implies a liquid");
        let laws = liquid::pressure::Laws::new(l, pores, table);
        liquid::pressure::resolve_all(world, &laws).map_err(|e| StepError::Liquid {
            step: world.clock.step,
            message: format!("cluster pressure: {e}"),
        })?;
    }
    ws.timers.pressures += t.elapsed();

    let t = Instant::now();
    let how = events::Resolve { wetted, stop };
    ws.stats.bridges = events::resolve(
        world,
        params,
        &ws.solid.keys,
        model,
        &mut ws.events,
        sink,
        how,
    )
    .map_err(|e| StepError::Liquid {
        step: world.clock.step,
        message: e.to_string(),
    })?;
    ws.timers.events += t.elapsed();
    if let Some(b) = ws.stats.bridges {
        if b.stopped {
            // Replay: the state just before the event asked for; the step stays incomplete.
            return Ok(true);
        }
        if let Some(hit) = b.imbibition {
            return Err(StepError::FilledPoreNeeded {
                step: world.clock.step,
                criterion: hit.criterion.name(),
                face: hit.face,
                reached: hit
                    .liquid_content
                    .map(|w| format!(", with W_c = {w:.4} put in so far"))
                    .unwrap_or_default(),
            });
        }
        // Liquid volume is an invariant: Σ film + Σ bridges + Σ clusters = total, to round-off.
        if b.volume_error.abs() > 1e-12 {
            return Err(StepError::LiquidNotConserved {
                step: world.clock.step,
                relative_error: b.volume_error,
            });
        }
    }

    let t = Instant::now();
    if let Some(l) = &params.liquid {
        let laws = model.map(|(pores, table)| liquid::pressure::Laws::new(l, pores, table));
        liquid::forces::capillary_forces(world, l, laws.as_ref()).map_err(|e| {
            StepError::Liquid {
                step: world.clock.step,
                message: e.to_string(),
            }
        })?;
    }
    ws.timers.forces += t.elapsed();

    let t = Instant::now();
    ws.total_sweeps += ws.stats.solve.sweeps as u64;
    if !ws.stats.solve.converged {
        ws.unconverged_steps += 1;
    }
    world.clock.step += 1;
    accumulate(world, params, &ws.stats);
    phase::end_step(world, params);
    ws.timers.end += t.elapsed();
    Ok(false)
}
