//! Stage 3: nonlinear Gauss–Seidel over the contacts (contact_dynamics.md §5–§6).
//!
//! Rows are laid out in sweep order once per step, so a sweep walks memory sequentially;
//! each local solve immediately updates its two bodies. Convergence is checked every
//! `check_interval` sweeps on the relative L1 impulse change Σ|ΔP|/Σ|P| and on the max-norm
//! max|ΔP|/mean|P| (mean over loaded contacts), both over that one sweep.

use super::local::{apply, project, relative_velocity, solve, Projected};
use super::{Row, SolidWorkspace};
use crate::params::{Acceleration, SolverParams, SweepOrder};
use crate::world::{split_key, World};

/// How the solve of one step ended.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SolveReport {
    pub sweeps: u32,
    /// Relative L1 impulse change at the last check.
    pub residual: f64,
    /// Max-norm impulse change at the last check.
    pub residual_max: f64,
    pub converged: bool,
    pub contacts: u32,
}

/// Builds the sweep order (drawing from the world's solver stream when random), the rows
/// with their warm-start impulses, and applies the warm start to the bodies.
pub fn prepare(world: &mut World, sp: &SolverParams, ws: &mut SolidWorkspace) {
    let nc = ws.keys.len();
    ws.order.clear();
    ws.order.extend(0..nc as u32);
    ws.colour_start.clear();
    match sp.order {
        SweepOrder::Sorted => {}
        SweepOrder::Random => crate::world::rng_shuffle(&mut world.rng.solver, &mut ws.order),
        SweepOrder::Coloured => colour_order(&world.particles.pos, ws),
        SweepOrder::RandomGrains => grain_order(world, ws),
    }
    // Warm start: merge-join the previous step's sorted impulses into the sorted contacts.
    let n = world.particles.len() as u32;
    let dt = world.clock.dt;
    let law = &world.law;
    let warm = &world.contacts;
    let mut warm_p = vec_reuse(&mut ws.rows_sorted, nc);
    let mut m = 0;
    for (k, &key) in ws.keys.iter().enumerate() {
        while m < warm.keys.len() && warm.keys[m] < key {
            m += 1;
        }
        let p = if m < warm.keys.len() && warm.keys[m] == key {
            let p = warm.impulse[m];
            [p.x, p.y, p.z]
        } else {
            [0.0; 3]
        };
        let (a, b) = split_key(key);
        // Bodies: a sphere pair is (i, j) with the normal from i to j; a wall contact is
        // (wall, sphere) with the wall's normal.
        let (ba, bb, mu) = if b < n {
            (a, b, law.friction)
        } else {
            (b, a, world.walls[(b - n) as usize].friction)
        };
        let bod_a = &ws.bodies[ba as usize];
        let bod_b = &ws.bodies[bb as usize];
        let wn = bod_a.im + bod_b.im;
        let wt = wn + bod_a.irot + bod_b.irot;
        let g0 = ws.gap[k];
        let mut bias = g0 / dt;
        if let Some(cap) = sp.max_correction_speed {
            bias = bias.max(-cap);
        }
        let coh = if law.cohesion_force > 0.0 && g0 <= law.cohesion_range {
            law.cohesion_force * dt
        } else {
            0.0
        };
        warm_p.push(Row {
            a: ba,
            b: bb,
            n: ws.normal[k],
            bias,
            inv_wn: if wn > 0.0 { 1.0 / wn } else { 0.0 },
            inv_wt: if wt > 0.0 { 1.0 / wt } else { 0.0 },
            mu,
            coh,
            p,
        });
    }
    // Lay the rows out in sweep order.
    ws.rows.clear();
    ws.rows.extend(ws.order.iter().map(|&k| warm_p[k as usize]));
    ws.rows_sorted = warm_p;
    for r in &ws.rows {
        if r.p != [0.0; 3] {
            let (ia, ib) = (r.a as usize, r.b as usize);
            let (ba, bb) = two_mut(&mut ws.bodies, ia, ib);
            apply(ba, bb, r.n, r.p);
        }
    }
}

/// Takes a buffer out of the workspace, cleared (keeps its allocation across steps).
fn vec_reuse(rows: &mut Vec<Row>, cap: usize) -> Vec<Row> {
    let mut v = std::mem::take(rows);
    v.clear();
    v.reserve(cap);
    v
}

#[inline(always)]
fn two_mut<T>(v: &mut [T], i: usize, j: usize) -> (&mut T, &mut T) {
    debug_assert_ne!(i, j);
    if i < j {
        let (lo, hi) = v.split_at_mut(j);
        (&mut lo[i], &mut hi[0])
    } else {
        let (lo, hi) = v.split_at_mut(i);
        (&mut hi[0], &mut lo[j])
    }
}

/// Contacts grouped by their lower body id (contiguous in key order), the groups visited in a
/// random permutation of the grains drawn from the solver stream.
fn grain_order(world: &mut World, ws: &mut SolidWorkspace) {
    let n = world.particles.len();
    // start[i]..start[i+1] are the sorted contacts whose lower id is grain i.
    ws.colour_mask.clear();
    ws.colour_mask.resize(n + 1, 0);
    for &key in &ws.keys {
        ws.colour_mask[split_key(key).0 as usize + 1] += 1;
    }
    for i in 0..n {
        ws.colour_mask[i + 1] += ws.colour_mask[i];
    }
    let mut grains: Vec<u32> = std::mem::take(&mut ws.grain_perm);
    grains.clear();
    grains.extend(0..n as u32);
    crate::world::rng_shuffle(&mut world.rng.solver, &mut grains);
    ws.order.clear();
    for &g in &grains {
        let (s, e) = (ws.colour_mask[g as usize], ws.colour_mask[g as usize + 1]);
        ws.order.extend(s as u32..e as u32);
    }
    ws.grain_perm = grains;
}

/// Greedy colouring of the sphere–sphere contacts (≤ 64 colours by bit masks); contacts with
/// a wall, and any that find no free colour, form a last group swept sequentially. Colours in
/// order, key order within; `colour_start` gets the group boundaries (C + 2 entries: colour c
/// is `colour_start[c]..colour_start[c+1]`, the sequential group `colour_start[C]..nc`).
fn colour_order(pos: &[crate::math::Vec3], ws: &mut SolidWorkspace) {
    const SEQUENTIAL: u16 = 64;
    let n_particles = pos.len();
    ws.colour_mask.clear();
    ws.colour_mask.resize(n_particles, 0);
    ws.colour_of.clear();
    let mut colours = 0u16;
    for &key in &ws.keys {
        let (a, b) = split_key(key);
        let c = if (b as usize) < n_particles {
            let free = !(ws.colour_mask[a as usize] | ws.colour_mask[b as usize]);
            if free == 0 {
                SEQUENTIAL
            } else {
                let c = free.trailing_zeros() as u16;
                ws.colour_mask[a as usize] |= 1 << c;
                ws.colour_mask[b as usize] |= 1 << c;
                colours = colours.max(c + 1);
                c
            }
        } else {
            SEQUENTIAL
        };
        ws.colour_of.push(c);
    }
    // Counting sort of contact indices by group (stable: key order within a group); the
    // sequential group is group `colours`.
    let groups = colours as usize + 1;
    let start = &mut ws.colour_start;
    start.clear();
    start.resize(groups + 1, 0);
    for &c in &ws.colour_of {
        start[(c.min(colours)) as usize + 1] += 1;
    }
    for g in 0..groups {
        start[g + 1] += start[g];
    }
    let mut next = std::mem::take(&mut ws.grain_perm);
    next.clear();
    next.extend_from_slice(&start[..groups]);
    for (k, &c) in ws.colour_of.iter().enumerate() {
        let g = c.min(colours) as usize;
        ws.order[next[g] as usize] = k as u32;
        next[g] += 1;
    }
    ws.grain_perm = next;
    // Within a colour, contacts by the x of their first grain (ties by key): the order does
    // not change a colour's result, and contiguous chunks then become slabs, so each sweep
    // thread keeps touching mostly its own grains from colour to colour (no cache-line
    // ping-pong between cores). Independent of the thread count, so results stay identical.
    let keys = &ws.keys;
    for c in 0..colours as usize {
        let (s, e) = (start[c] as usize, start[c + 1] as usize);
        ws.order[s..e].sort_unstable_by(|&i, &j| {
            let xi = pos[split_key(keys[i as usize]).0 as usize].x;
            let xj = pos[split_key(keys[j as usize]).0 as usize].x;
            xi.total_cmp(&xj).then(i.cmp(&j))
        });
    }
}

/// Sweeps until converged or `max_sweeps`.
pub fn solve_contacts(sp: &SolverParams, ws: &mut SolidWorkspace) -> SolveReport {
    let nc = ws.rows.len() as u32;
    let mut report = SolveReport {
        contacts: nc,
        ..Default::default()
    };
    if nc == 0 {
        report.converged = true;
        return report;
    }
    if sp.acceleration == Acceleration::Nesterov {
        return solve_nesterov(sp, ws, report);
    }
    let check = sp.check_interval.max(1);
    let relax = sp.relaxation;
    let bodies = &mut ws.bodies;
    let rows = &mut ws.rows;
    let trace = &mut ws.trace;
    loop {
        report.sweeps += 1;
        let checking = report.sweeps.is_multiple_of(check) || report.sweeps >= sp.max_sweeps;
        if checking {
            let sums = sweep::<FULL>(rows, bodies, relax);
            if judge(sp, &mut report, sums, trace) {
                return report;
            }
        } else {
            sweep::<NONE>(rows, bodies, relax);
        }
    }
}

/// Sweeps with Nesterov momentum between them (see [`Acceleration::Nesterov`]). Every sweep is
/// measured: its L1 change decides the restart.
fn solve_nesterov(
    sp: &SolverParams,
    ws: &mut SolidWorkspace,
    mut report: SolveReport,
) -> SolveReport {
    let check = sp.check_interval.max(1);
    let relax = sp.relaxation;
    let bodies = &mut ws.bodies;
    let rows = &mut ws.rows;
    let trace = &mut ws.trace;
    let (prev, prev_bodies) = (&mut ws.prev_p, &mut ws.prev_bodies);
    let mut momentum = Momentum::start(rows, bodies, prev, prev_bodies);
    loop {
        report.sweeps += 1;
        let checking = report.sweeps.is_multiple_of(check) || report.sweeps >= sp.max_sweeps;
        // The restart needs every sweep's change; Σ|P| only the checks.
        let sums = if checking {
            sweep::<FULL>(rows, bodies, relax)
        } else {
            sweep::<DP>(rows, bodies, relax)
        };
        if checking && judge(sp, &mut report, sums, trace) {
            return report;
        }
        let beta = momentum.beta(sums);
        extrapolate_bodies(bodies, prev_bodies, beta);
        for (r, pp) in rows.iter_mut().zip(prev.iter_mut()) {
            if let Some(dp) = extrapolate_row(r, pp, beta) {
                let (ba, bb) = two_mut(bodies, r.a as usize, r.b as usize);
                apply(ba, bb, r.n, dp);
            }
        }
    }
}

/// The Nesterov momentum across the sweeps of one solve: the counter k and the previous
/// sweep's L1 change. The previous sweep's impulses (row order) and body velocities live in
/// the workspace (`prev_p`, `prev_bodies`).
///
/// One extrapolation is y = x + β (x − x_prev) for every row, projected onto the row's
/// admissible set (P̃_n ≥ 0, |P_t| ≤ μ P̃_n). The body velocities are affine in the
/// impulses, so the bodies are extrapolated the same way ([`extrapolate_bodies`]) and each row
/// then applies only its projection's correction ([`extrapolate_row`]): one pass over the
/// bodies instead of two body updates per row.
pub(super) struct Momentum {
    k: u32,
    last: f64,
}

impl Momentum {
    /// Starts a solve: the previous sweep is the warm start.
    pub(super) fn start(
        rows: &[Row],
        bodies: &[super::Body],
        prev: &mut Vec<[f64; 3]>,
        prev_bodies: &mut Vec<super::Body>,
    ) -> Self {
        prev.clear();
        prev.extend(rows.iter().map(|r| r.p));
        prev_bodies.clear();
        prev_bodies.extend_from_slice(bodies);
        Momentum {
            k: 1,
            last: f64::INFINITY,
        }
    }

    /// After a sweep with convergence sums `sums`: restart (k = 1) if its change grew, else
    /// step k; returns β = (k − 1)/(k + 2).
    pub(super) fn beta(&mut self, sums: Sums) -> f64 {
        let change = sums.sum_dp;
        self.k = if change > self.last { 1 } else { self.k + 1 };
        self.last = change;
        (self.k - 1) as f64 / (self.k + 2) as f64
    }
}

/// v ← v + β (v − v_prev) and s likewise for each body; `prev` becomes the unextrapolated
/// state. Bodies are independent: any split of the slice gives the same bits.
#[inline(never)]
pub(super) fn extrapolate_bodies(bodies: &mut [super::Body], prev: &mut [super::Body], beta: f64) {
    if beta == 0.0 {
        prev.copy_from_slice(bodies);
        return;
    }
    for (b, pb) in bodies.iter_mut().zip(prev.iter_mut()) {
        let x = *b;
        for k in 0..3 {
            b.v[k] = x.v[k] + beta * (x.v[k] - pb.v[k]);
            b.s[k] = x.s[k] + beta * (x.s[k] - pb.s[k]);
        }
        *pb = x;
    }
}

/// One row's extrapolation: `prev` becomes x, the row's impulse becomes the projected y, and
/// the returned impulse (the projection's correction y − (x + β (x − x_prev))) is what its
/// two bodies, already extrapolated linearly, still need.
#[inline(always)]
pub(super) fn extrapolate_row(r: &mut Row, prev: &mut [f64; 3], beta: f64) -> Option<[f64; 3]> {
    let x = r.p;
    let old = *prev;
    *prev = x;
    if beta == 0.0 {
        return None;
    }
    let lin = [
        x[0] + beta * (x[0] - old[0]),
        x[1] + beta * (x[1] - old[1]),
        x[2] + beta * (x[2] - old[2]),
    ];
    let n = r.n;
    let yn = lin[0] * n[0] + lin[1] * n[1] + lin[2] * n[2];
    let t = [lin[0] - yn * n[0], lin[1] - yn * n[1], lin[2] - yn * n[2]];
    match project(n, yn + r.coh, t, r.mu, r.coh) {
        Projected::Inside => {
            r.p = lin;
            None
        }
        Projected::Onto(y) => {
            r.p = y;
            let dp = [y[0] - lin[0], y[1] - lin[1], y[2] - lin[2]];
            (dp != [0.0; 3]).then_some(dp)
        }
    }
}

/// Convergence test of a measured sweep: fills the report's residuals and says whether to stop.
pub(super) fn judge(
    sp: &SolverParams,
    report: &mut SolveReport,
    sums: Sums,
    trace: &mut Option<Vec<(u32, f64, f64)>>,
) -> bool {
    let Sums {
        sum_dp,
        max_dp,
        sum_p,
        loaded,
    } = sums;
    report.residual = if sum_p > 0.0 { sum_dp / sum_p } else { 0.0 };
    let mean = if loaded > 0 {
        sum_p / loaded as f64
    } else {
        0.0
    };
    report.residual_max = if mean > 0.0 { max_dp / mean } else { 0.0 };
    if let Some(t) = trace {
        t.push((report.sweeps, report.residual, report.residual_max));
    }
    let quiet = sum_p == 0.0 && sum_dp == 0.0;
    let small = report.residual < sp.tolerance && report.residual_max < sp.max_norm_tolerance;
    if report.sweeps >= sp.min_sweeps && (quiet || small) {
        report.converged = true;
        return true;
    }
    report.sweeps >= sp.max_sweeps
}

/// One local solve applied to its bodies: returns (ΔP, new P).
#[inline(always)]
pub(super) fn update(
    r: &mut Row,
    ba: &mut super::Body,
    bb: &mut super::Body,
    relax: f64,
) -> ([f64; 3], [f64; 3]) {
    let u = relative_velocity(ba, bb, r.n);
    let new = solve(r, u, relax);
    let dp = [new[0] - r.p[0], new[1] - r.p[1], new[2] - r.p[2]];
    if dp != [0.0; 3] {
        apply(ba, bb, r.n, dp);
        r.p = new;
    }
    (dp, new)
}

#[inline(always)]
pub(super) fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// The convergence sums of one measured sweep: Σ|ΔP|, max|ΔP|, Σ|P| and the number of loaded
/// contacts. Added in row order by both the sequential and the parallel sweep, which is what
/// makes their results bit-identical.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Sums {
    sum_dp: f64,
    max_dp: f64,
    sum_p: f64,
    loaded: u32,
}

impl Sums {
    /// The change only (Σ|P| and the loaded count stay 0).
    #[inline(always)]
    pub(super) fn add_dp(&mut self, d: f64) {
        self.sum_dp += d;
        self.max_dp = self.max_dp.max(d);
    }

    #[inline(always)]
    pub(super) fn add(&mut self, d: f64, pm: f64) {
        self.sum_dp += d;
        self.max_dp = self.max_dp.max(d);
        self.sum_p += pm;
        if pm > 0.0 {
            self.loaded += 1;
        }
    }
}

/// What a sweep measures: nothing, Σ|ΔP| and max|ΔP| only (the Nesterov restart), or all
/// the convergence sums (a check).
pub(super) const NONE: u8 = 0;
pub(super) const DP: u8 = 1;
pub(super) const FULL: u8 = 2;

/// One Gauss–Seidel sweep, returning the convergence sums `MEASURE` asks for (the square
/// roots are only paid where they are used).
#[inline(never)]
fn sweep<const MEASURE: u8>(rows: &mut [Row], bodies: &mut [super::Body], relax: f64) -> Sums {
    let mut sums = Sums::default();
    for r in rows.iter_mut() {
        let (ia, ib) = (r.a as usize, r.b as usize);
        let (ba, bb) = two_mut(bodies, ia, ib);
        let (dp, new) = update(r, ba, bb, relax);
        match MEASURE {
            FULL => sums.add(norm(dp), norm(new)),
            DP => sums.add_dp(norm(dp)),
            _ => {}
        }
    }
    sums
}
