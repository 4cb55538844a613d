//! The initial `World` of a scenario. Everything random comes from the world's generation
//! stream, so the same scenario and seed give the same bytes.

use super::file::*;
use super::validate::ScenarioError;
use crate::math::Vec3;
use crate::world::*;

pub fn build_world(sc: &Scenario) -> Result<World, ScenarioError> {
    let mut rng = Rngs::from_seed(sc.seed);
    let particles = generate(sc, &mut rng)?;
    let mut walls = Vec::new();
    if let Some(b) = &sc.walls.box_ {
        for a in 0..3 {
            let axis = ["x", "y", "z"][a];
            let mut n = Vec3::zeros();
            n[a] = 1.0;
            walls.push(box_wall(format!("{axis}_min"), n, b.min[a], b.friction));
            walls.push(box_wall(format!("{axis}_max"), -n, -b.max[a], b.friction));
        }
    }
    for p in &sc.walls.planes {
        let n = Vec3::new(p.normal[0], p.normal[1], p.normal[2]);
        let len = n.norm();
        walls.push(Wall {
            name: p.name.clone(),
            normal: n / len,
            offset: p.offset / len,
            velocity: 0.0,
            control: WallControl::Fixed,
            area: p.area.map(AreaMode::Fixed).unwrap_or(AreaMode::Fixed(0.0)),
            friction: p.friction,
        });
    }
    Ok(World {
        clock: Clock { step: 0, dt: sc.dt },
        gravity: Vec3::new(sc.gravity[0], sc.gravity[1], sc.gravity[2]),
        law: ContactLaw {
            friction: sc.material.friction,
            cohesion_force: sc.material.cohesion_force,
            cohesion_range: sc.material.cohesion_range,
        },
        particles,
        walls,
        contacts: Contacts::default(),
        coupling: Coupling::default(),
        rng,
        phase: PhaseState::default(),
        averages: Averages::default(),
        liquid: None,
    })
}

fn box_wall(name: String, normal: Vec3, offset: f64, friction: f64) -> Wall {
    Wall {
        name,
        normal,
        offset,
        velocity: 0.0,
        control: WallControl::Fixed,
        area: AreaMode::BoxFace,
        friction,
    }
}

fn generate(sc: &Scenario, rng: &mut Rngs) -> Result<Particles, ScenarioError> {
    let rho = sc.material.density;
    let mut p = Particles::default();
    let g = &mut rng.generate;
    let mut u = move || rng_uniform(g);
    match sc.particles.view() {
        ParticlesView::List(grains) => {
            for gr in grains {
                p.push_sphere(v3(gr.pos), v3(gr.vel), gr.radius, rho);
                let i = p.len() - 1;
                p.omega[i] = v3(gr.omega);
                if gr.fixed {
                    p.inv_mass[i] = 0.0;
                    p.inv_inertia[i] = 0.0;
                }
                if gr.no_rotation {
                    p.inv_inertia[i] = 0.0;
                }
            }
        }
        ParticlesView::Lattice(l) => {
            for k in 0..l.n[2] {
                for j in 0..l.n[1] {
                    for i in 0..l.n[0] {
                        let mut x = Vec3::new(
                            l.origin[0] + i as f64 * l.spacing,
                            l.origin[1] + j as f64 * l.spacing,
                            l.origin[2] + k as f64 * l.spacing,
                        );
                        if l.jitter > 0.0 {
                            for a in 0..3 {
                                x[a] += l.jitter * (2.0 * u() - 1.0);
                            }
                        }
                        p.push_sphere(x, Vec3::zeros(), l.radius, rho);
                    }
                }
            }
        }
        ParticlesView::Region(region, fill) => {
            let (lo, hi) = (v3(region.min), v3(region.max));
            if (hi - lo).iter().any(|&s| s <= 2.0 * region.max_radius()) {
                return Err(invalid(
                    sc,
                    "particles.max",
                    "region is smaller than one grain",
                ));
            }
            match fill {
                RegionFill::Dense {
                    overlap_tolerance,
                    max_iterations,
                } => dense_packing(
                    sc,
                    &region,
                    overlap_tolerance,
                    max_iterations,
                    rho,
                    &mut u,
                    &mut p,
                )?,
                RegionFill::Random { max_speed } => {
                    random_sequential(sc, &region, max_speed, rho, &mut u, &mut p)?
                }
            }
        }
    }
    Ok(p)
}

/// Random centres in the region, then overlaps removed by [`relax_overlaps`].
fn dense_packing(
    sc: &Scenario,
    region: &GrainRegion,
    overlap_tolerance: f64,
    max_iterations: u32,
    rho: f64,
    u: &mut impl FnMut() -> f64,
    p: &mut Particles,
) -> Result<(), ScenarioError> {
    let count = region.count;
    let (lo, hi) = (v3(region.min), v3(region.max));
    for _ in 0..count {
        let r = region.radius_at(u());
        let x = Vec3::new(
            lo.x + r + (hi.x - lo.x - 2.0 * r) * u(),
            lo.y + r + (hi.y - lo.y - 2.0 * r) * u(),
            lo.z + r + (hi.z - lo.z - 2.0 * r) * u(),
        );
        p.push_sphere(x, Vec3::zeros(), r, rho);
    }
    let phi = p.volume() / (hi - lo).iter().product::<f64>();
    if phi > 0.62 {
        return Err(invalid(
            sc,
            "particles.count",
            &format!(
                "{count} grains fill {phi:.3} of the region; a dense random packing needs ≤ 0.62"
            ),
        ));
    }
    let tol = overlap_tolerance * region.radius;
    if let Err(worst) = relax_overlaps(p, lo, hi, tol, max_iterations) {
        return Err(invalid(
            sc,
            "particles.max_iterations",
            &format!("overlaps not removed after {max_iterations} iterations (largest {worst:.3e}); lower the count or raise max_iterations"),
        ));
    }
    Ok(())
}

/// Random sequential addition of non-overlapping grains (with random velocities) in the region.
fn random_sequential(
    sc: &Scenario,
    region: &GrainRegion,
    max_speed: f64,
    rho: f64,
    u: &mut impl FnMut() -> f64,
    p: &mut Particles,
) -> Result<(), ScenarioError> {
    let (count, radius) = (region.count, region.radius);
    let r_max = region.max_radius();
    let (lo, hi) = (v3(region.min), v3(region.max));
    let size = hi - lo - Vec3::repeat(2.0 * r_max);
    // Random sequential addition jams near a solid fraction of 0.38 (monodisperse
    // spheres): refuse what cannot be placed instead of trying for minutes.
    let grain_volume = count as f64 * 4.0 / 3.0 * std::f64::consts::PI * radius * radius * radius;
    let region_volume = (hi - lo).iter().product::<f64>();
    if grain_volume > 0.35 * region_volume {
        return Err(invalid(
            sc,
            "particles.count",
            &format!(
                "{count} grains fill {:.2} of the region; random placement needs ≤ 0.35: enlarge the region",
                grain_volume / region_volume
            ),
        ));
    }
    // Random sequential addition with a cell grid of side 2 r_max for overlap checks.
    let h = 2.0 * r_max;
    let dims: Vec<usize> = (0..3)
        .map(|a| (((hi[a] - lo[a]) / h).ceil() as usize).max(1))
        .collect();
    let ncell = dims[0] * dims[1] * dims[2];
    if ncell > 50_000_000 {
        return Err(invalid(
            sc,
            "particles.max",
            "region is too large for its grains",
        ));
    }
    let mut cells: Vec<Vec<u32>> = vec![Vec::new(); ncell];
    let cell = |x: &Vec3| -> [usize; 3] {
        let c = |a: usize| (((x[a] - lo[a]) / h) as usize).min(dims[a] - 1);
        [c(0), c(1), c(2)]
    };
    let max_attempts = 1000 * (count as u64) + 10_000;
    let mut attempts = 0u64;
    while p.len() < count as usize {
        attempts += 1;
        if attempts > max_attempts {
            return Err(invalid(
                sc,
                "particles.count",
                &format!(
                    "placed only {} of {count} non-overlapping grains after {max_attempts} random attempts: enlarge the region or lower the count",
                    p.len()
                ),
            ));
        }
        let r = region.radius_at(u());
        let x = Vec3::new(
            lo.x + r_max + size.x * u(),
            lo.y + r_max + size.y * u(),
            lo.z + r_max + size.z * u(),
        );
        let [cx, cy, cz] = cell(&x);
        let mut free = true;
        'scan: for z in cz.saturating_sub(1)..(cz + 2).min(dims[2]) {
            for y in cy.saturating_sub(1)..(cy + 2).min(dims[1]) {
                for xx in cx.saturating_sub(1)..(cx + 2).min(dims[0]) {
                    for &j in &cells[(z * dims[1] + y) * dims[0] + xx] {
                        let j = j as usize;
                        if (p.pos[j] - x).norm() < p.radius[j] + r {
                            free = false;
                            break 'scan;
                        }
                    }
                }
            }
        }
        if !free {
            continue;
        }
        let v = Vec3::new(
            max_speed * (2.0 * u() - 1.0),
            max_speed * (2.0 * u() - 1.0),
            max_speed * (2.0 * u() - 1.0),
        );
        cells[(cz * dims[1] + cy) * dims[0] + cx].push(p.len() as u32);
        p.push_sphere(x, v, r, rho);
    }
    Ok(())
}

/// Jacobi push-apart: every overlapping pair is moved apart by its overlap (shared in
/// proportion to the other grain's radius³, i.e. inverse mass), centres are kept inside the
/// region, until the largest overlap is below `tol`. Returns the largest overlap on failure.
fn relax_overlaps(
    p: &mut Particles,
    lo: Vec3,
    hi: Vec3,
    tol: f64,
    max_iter: u32,
) -> Result<(), f64> {
    let mut grid = crate::geometry::broad_phase::CellGrid::default();
    let mut pairs = Vec::new();
    let mut shift = vec![Vec3::zeros(); p.len()];
    let mut worst = f64::INFINITY;
    for _ in 0..max_iter {
        grid.pairs(&p.pos, &p.radius, 0.0, &mut pairs);
        worst = pairs.iter().map(|q| -q.gap).fold(0.0, f64::max);
        if worst < tol {
            return Ok(());
        }
        shift.iter_mut().for_each(|s| *s = Vec3::zeros());
        for q in &pairs {
            let (i, j) = (q.i as usize, q.j as usize);
            let d = p.pos[j] - p.pos[i];
            let n = crate::math::normalize_or(d, Vec3::x());
            let (ri, rj) = (p.radius[i], p.radius[j]);
            let (mi, mj) = (ri * ri * ri, rj * rj * rj);
            // Slight over-correction (1.05) so that tangent pairs end just apart.
            let s = n * (-q.gap * 1.05);
            shift[i] -= s * (mj / (mi + mj));
            shift[j] += s * (mi / (mi + mj));
        }
        for ((pos, &r), d) in p.pos.iter_mut().zip(&p.radius).zip(&shift) {
            let x = *pos + d;
            *pos = Vec3::new(
                x.x.clamp(lo.x + r, hi.x - r),
                x.y.clamp(lo.y + r, hi.y - r),
                x.z.clamp(lo.z + r, hi.z - r),
            );
        }
    }
    Err(worst)
}

fn v3(a: [f64; 3]) -> Vec3 {
    Vec3::new(a[0], a[1], a[2])
}

fn invalid(sc: &Scenario, key: &str, message: &str) -> ScenarioError {
    ScenarioError::Invalid {
        file: sc.name.clone(),
        key: key.to_string(),
        line: None,
        message: message.to_string(),
    }
}
