//! Observables of the state for outputs: box extents, wall stresses, solid fraction.

use crate::step::StepStats;
use crate::world::World;

/// One row of `series.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Observables {
    pub step: u64,
    pub time: f64,
    pub kinetic_energy: f64,
    pub extents: [f64; 3],
    pub volume: f64,
    pub solid_fraction: f64,
    /// Stress on each wall: mean normal reaction since the last output row / current area
    /// (NaN where the area is 0).
    pub wall_stress: Vec<f64>,
    /// Triaxial measures relative to the start of the current phase (NaN without a box):
    /// σ1 from the top wall (z_max), σ3 the mean of the four side walls, q = σ1 − σ3,
    /// ε_A = |L_z − L_z0|/L_z0, ε_V = (V − V0)/V0.
    pub sigma1: f64,
    pub sigma3: f64,
    pub q: f64,
    pub eps_a: f64,
    pub eps_v: f64,
    /// Mean number of force-carrying contacts (walls included) of the grains that have at
    /// least 4 (brief §10: rattlers excluded).
    pub coordination: f64,
    pub non_rattlers: u32,
}

pub fn observe(world: &World, stats: &StepStats) -> Observables {
    let ext = world.box_extents();
    let extents = [
        ext[0].unwrap_or(f64::NAN),
        ext[1].unwrap_or(f64::NAN),
        ext[2].unwrap_or(f64::NAN),
    ];
    let volume = extents[0] * extents[1] * extents[2];
    let wall_stress: Vec<f64> = (0..world.walls.len())
        .map(|w| {
            let a = world.wall_area(w);
            // Mean force since the last row (the instantaneous one fluctuates with the walls'
            // inertia and the solver's residual); the last step's force before any average.
            let av = &world.averages;
            let f = if av.steps > 0 && av.time > 0.0 {
                av.wall_impulse.get(w).copied().unwrap_or(0.0) / av.time
            } else {
                stats.solid.wall_force.get(w).copied().unwrap_or(0.0)
            };
            if a > 0.0 {
                f / a
            } else {
                f64::NAN
            }
        })
        .collect();
    let named = |n: &str| {
        world
            .walls
            .iter()
            .position(|w| w.name == n)
            .map(|w| wall_stress[w])
            .unwrap_or(f64::NAN)
    };
    let sigma1 = named("z_max");
    let sigma3 = (named("x_min") + named("x_max") + named("y_min") + named("y_max")) / 4.0;
    let e0 = world.phase.extents_at_start;
    let v0 = e0[0] * e0[1] * e0[2];
    let (coordination, non_rattlers) = coordination(world);

    Observables {
        sigma1,
        sigma3,
        q: sigma1 - sigma3,
        eps_a: if e0[2] > 0.0 {
            (extents[2] - e0[2]).abs() / e0[2]
        } else {
            f64::NAN
        },
        eps_v: if v0 > 0.0 {
            (volume - v0) / v0
        } else {
            f64::NAN
        },
        coordination,
        non_rattlers,
        step: world.clock.step,
        time: world.clock.time(),
        kinetic_energy: world.particles.kinetic_energy(),
        extents,
        volume,
        solid_fraction: world.particles.volume() / volume,
        wall_stress,
    }
}

/// Force-carrying contacts (|P| > 1e-8 ⟨|P|⟩ over the saved impulses) per grain, wall
/// contacts included; the mean over grains with ≥ 4 of them, and their number.
pub fn coordination(world: &World) -> (f64, u32) {
    let n = world.particles.len();
    let mut count = vec![0u32; n];
    for (i, j) in carrying(world) {
        count[i] += 1;
        if let Some(j) = j {
            count[j] += 1;
        }
    }
    let kept: Vec<u32> = count.into_iter().filter(|&c| c >= 4).collect();
    if kept.is_empty() {
        return (0.0, 0);
    }
    let total: u64 = kept.iter().map(|&c| c as u64).sum();
    (total as f64 / kept.len() as f64, kept.len() as u32)
}

fn carrying(world: &World) -> Vec<(usize, Option<usize>)> {
    let c = &world.contacts;
    let n = world.particles.len();
    if c.is_empty() {
        return Vec::new();
    }
    let mean = c.impulse.iter().map(|p| p.norm()).sum::<f64>() / c.len() as f64;
    c.keys
        .iter()
        .zip(&c.impulse)
        .filter(|(_, p)| p.norm() > 1e-8 * mean)
        .map(|(&k, _)| {
            let (i, j) = crate::world::split_key(k);
            (i as usize, ((j as usize) < n).then_some(j as usize))
        })
        .collect()
}

/// Constraint counting for isostaticity: rattlers (< 4 force-carrying contacts, a wall
/// contact counting one) are removed iteratively; returns (2 N_c / N_nr, N_nr) with N_c the
/// contacts among the remaining grains, wall contacts included (a wall is a grain of infinite
/// size). A frictionless isostatic packing between six mobile walls has N_c = 3 N_nr + 6,
/// i.e. exactly 6 + 12/N_nr.
pub fn constraint_coordination(world: &World) -> (f64, u32) {
    let n = world.particles.len();
    let carrying = carrying(world);
    if carrying.is_empty() {
        return (0.0, 0);
    }
    let mut alive = vec![true; n];
    loop {
        let mut count = vec![0u32; n];
        for &(i, j) in &carrying {
            match j {
                Some(j) if alive[i] && alive[j] => {
                    count[i] += 1;
                    count[j] += 1;
                }
                None if alive[i] => count[i] += 1,
                _ => {}
            }
        }
        let mut changed = false;
        for i in 0..n {
            if alive[i] && count[i] < 4 {
                alive[i] = false;
                changed = true;
            }
        }
        if !changed {
            let nr = alive.iter().filter(|&&a| a).count();
            let n_c = carrying
                .iter()
                .filter(|&&(i, j)| alive[i] && j.is_none_or(|j| alive[j]))
                .count();
            return if nr > 0 {
                (2.0 * n_c as f64 / nr as f64, nr as u32)
            } else {
                (0.0, 0)
            };
        }
    }
}

/// The liquid's structures by morphology (liquid_model.md §3.4, after Scheel et al.), with the
/// share of the liquid the clusters hold and the largest cluster's volume.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LiquidCounts {
    pub trimers: u32,
    pub pentamers: u32,
    pub heptamers: u32,
    pub larger: u32,
    pub tetrahedral: u32,
    pub pore_clusters: u32,
    pub filled_cells: u32,
    pub trapped_cells: u32,
    pub cluster_fraction: f64,
    pub largest: f64,
}

pub fn liquid_counts(world: &World) -> LiquidCounts {
    use crate::world::Morphology;
    let mut out = LiquidCounts::default();
    let Some(liq) = &world.liquid else {
        return out;
    };
    let Some(net) = &liq.network else {
        return out;
    };
    let mut v = 0.0;
    out.trapped_cells = liq.trapped.len() as u32;
    for c in &liq.clusters {
        match Morphology::of(c, net.topology()) {
            Morphology::Trimer => out.trimers += 1,
            Morphology::Pentamer => out.pentamers += 1,
            Morphology::Heptamer => out.heptamers += 1,
            Morphology::Tetrahedral => out.tetrahedral += 1,
            Morphology::PoreCluster => out.pore_clusters += 1,
            Morphology::IsolatedBridge | Morphology::Larger => out.larger += 1,
        }
        out.filled_cells += c.cells.len() as u32;
        v += c.volume;
        out.largest = out.largest.max(c.volume);
    }
    // Of the liquid put in so far (a condensation stopped part-way has some still pending).
    let put_in = liq.total - liq.pending;
    if put_in > 0.0 {
        out.cluster_fraction = v / put_in;
    }
    out
}
