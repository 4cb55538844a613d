//! Stage 0 (phase start: apply its settings, put the liquid in) and the end of stage 8
//! (phase stop criteria), with what drivers ask of the phases between steps.

use crate::params::{Params, PhaseParams, WallDrive};
use crate::world::{WallControl, World};

/// Stage 0. Moves to the next phase if the last one ended, and applies the settings of a
/// phase that has not started yet.
pub fn begin_step(world: &mut World, params: &Params) {
    let ph = &mut world.phase;
    if ph.ended && (ph.index as usize) + 1 < params.phases.len() {
        ph.index += 1;
        ph.ended = false;
        ph.started = false;
    }
    if world.phase.started {
        return;
    }
    let Some(spec) = params.phases.get(world.phase.index as usize) else {
        return;
    };
    apply(world, spec, params);
}

/// Makes phase `k` the next to start: the settings of phases 0..k are applied in order, as
/// their starts would have applied them, without running any step of them.
pub fn skip_to(world: &mut World, params: &Params, k: u32) {
    for j in 0..k.min(params.phases.len() as u32) {
        world.phase.index = j;
        apply(world, &params.phases[j as usize], params);
    }
    let ph = &mut world.phase;
    ph.index = k;
    ph.started = false;
    ph.ended = false;
}

fn apply(world: &mut World, spec: &PhaseParams, params: &Params) {
    // Put the liquid in at the start of its phase.
    if let Some(l) = &params.liquid {
        if l.start_phase == world.phase.index && world.liquid.is_none() {
            world.liquid = Some(super::liquid::wetting::wet(world, l));
        }
    }
    let ext = world.box_extents();
    let extents = [
        ext[0].unwrap_or(0.0),
        ext[1].unwrap_or(0.0),
        ext[2].unwrap_or(0.0),
    ];
    if let Some(f) = spec.friction {
        world.law.friction = f;
    }
    for (name, ctl) in &spec.walls {
        let Some(wall) = world.walls.iter_mut().find(|w| &w.name == name) else {
            continue; // validated: cannot happen for a scenario that passed validation
        };
        wall.control = match *ctl {
            WallDrive::Fixed => WallControl::Fixed,
            WallDrive::Velocity { speed } => WallControl::Velocity { speed },
            WallDrive::StrainRate { rate } => {
                let a = wall.axis().unwrap_or(2);
                WallControl::Velocity {
                    speed: rate * extents[a],
                }
            }
            WallDrive::Stress { stress, mass } => WallControl::Stress { stress, mass },
        };
        wall.velocity = match wall.control {
            WallControl::Fixed => 0.0,
            WallControl::Velocity { speed } => speed,
            WallControl::Stress { .. } => wall.velocity,
        };
    }
    let ph = &mut world.phase;
    ph.started = true;
    ph.start_step = world.clock.step;
    ph.extents_at_start = extents;
}

/// Stage 8 (after the clock advanced): marks the phase ended when its stop criterion holds.
pub fn end_step(world: &mut World, params: &Params) {
    let Some(spec) = params.phases.get(world.phase.index as usize) else {
        return;
    };
    if world.phase.ended {
        return;
    }
    let stop = &spec.stop;
    let steps_in = world.clock.step - world.phase.start_step;
    let mut done = steps_in >= stop.max_steps;
    if !done && stop.has_criteria() && steps_in >= stop.min_steps {
        let mut all = true;
        if let Some(e) = stop.kinetic_energy_per_grain {
            let n = world.particles.len().max(1) as f64;
            all &= world.particles.kinetic_energy() / n < e;
        }
        if let Some(v) = stop.wall_speed {
            all &= world.walls.iter().all(|w| w.velocity.abs() < v);
        }
        if let Some(r) = stop.solid_fraction_rate {
            all &= solid_fraction_rate(world).is_some_and(|x| x.abs() < r);
        }
        if let Some(e) = stop.axial_strain {
            let lz0 = world.phase.extents_at_start[2];
            let lz = world.box_extents()[2].unwrap_or(lz0);
            all &= lz0 > 0.0 && (lz - lz0).abs() / lz0 >= e;
        }
        done = all;
    }
    world.phase.ended = done;
}

/// dφ/dt of the box from its walls' velocities: φ̇/φ = −V̇/V = Σ_a (v_a,min + v_a,max)/L_a
/// (velocities positive into the sample). None without a complete box.
pub fn solid_fraction_rate(world: &World) -> Option<f64> {
    let (mut rate, mut vol) = (0.0, 1.0);
    for (a, l) in world.box_extents().into_iter().enumerate() {
        let l = l.filter(|&l| l > 0.0)?;
        let v: f64 = world
            .walls
            .iter()
            .filter(|w| w.axis() == Some(a) && w.normal[a].abs() == 1.0)
            .map(|w| w.velocity)
            .sum();
        rate += v / l;
        vol *= l;
    }
    Some(world.particles.volume() / vol * rate)
}

/// True once the last phase has ended: the run is complete.
pub fn finished(world: &World, params: &Params) -> bool {
    world.phase.ended && world.phase.index as usize + 1 >= params.phases.len()
}

/// Name of the current phase.
pub fn current_name<'a>(world: &World, params: &'a Params) -> &'a str {
    params
        .phases
        .get(world.phase.index as usize)
        .map(|p| p.name.as_str())
        .unwrap_or("")
}
