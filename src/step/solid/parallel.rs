//! Stage 3 on several threads: the coloured Gauss–Seidel sweep, bit-identical to the
//! sequential one for every thread count.
//!
//! Why it is exact: in the coloured order no two contacts of a colour share a body (walls are
//! kept out of the colours: their contacts form a last group swept by one thread, in key order).
//! So the contacts of a colour can be solved in any interleaving and each gives the same bits
//! as in the sequential sweep; a barrier after each colour keeps the colour order. The
//! convergence sums, the only order-dependent arithmetic, are taken afterwards over a per-row
//! buffer in row order, which is the order of the sequential sweep's running sums.

use super::local::apply;
use super::nlgs::{
    extrapolate_bodies, extrapolate_row, judge, norm, update, Momentum, SolveReport, Sums, DP,
    FULL, NONE,
};
use super::{Body, Row, SolidWorkspace};
use crate::params::{Acceleration, SolverParams};
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};

/// Raw views of the buffers the threads share. Safety: each row index and each body is
/// touched by one thread between two barriers (colouring), and the buffers outlive the scope.
struct Shared {
    rows: *mut Row,
    bodies: *mut Body,
    measure: *mut [f64; 2],
    prev_p: *mut [f64; 3],
    prev_bodies: *mut Body,
}
unsafe impl Sync for Shared {}

/// A sense-reversing spin barrier: a colour holds ~N/20 contacts (tens of microseconds), too
/// short for a futex round trip; it yields after a while so an oversubscribed machine still
/// makes progress.
struct SpinBarrier {
    arrived: AtomicU32,
    generation: AtomicU32,
    n: u32,
}

impl SpinBarrier {
    fn wait(&self) {
        let gen = self.generation.load(Ordering::Acquire);
        if self.arrived.fetch_add(1, Ordering::AcqRel) + 1 == self.n {
            self.arrived.store(0, Ordering::Relaxed);
            self.generation.fetch_add(1, Ordering::Release);
            return;
        }
        let mut spins = 0u32;
        while self.generation.load(Ordering::Acquire) == gen {
            if spins < 2000 {
                std::hint::spin_loop();
                spins += 1;
            } else {
                std::thread::yield_now();
            }
        }
    }
}

/// Sweeps until converged or `max_sweeps`, with `threads` threads (the caller's included).
/// Needs the coloured order (`ws.colour_start` filled by `nlgs::prepare`).
pub fn solve_contacts(sp: &SolverParams, ws: &mut SolidWorkspace, threads: u32) -> SolveReport {
    let nc = ws.rows.len();
    let mut report = SolveReport {
        contacts: nc as u32,
        ..Default::default()
    };
    if nc == 0 {
        report.converged = true;
        return report;
    }
    debug_assert!(
        ws.colour_start.len() >= 2,
        "parallel sweep needs the coloured order"
    );
    let groups = ws.colour_start.len() - 1; // colours, then the sequential group
    let colours = groups - 1;
    ws.measure.clear();
    ws.measure.resize(nc, [0.0; 2]);
    let n_bodies = ws.bodies.len();
    // Nesterov: every sweep is measured (the restart needs its change); thread 0 judges and
    // sets β, then all threads extrapolate: the bodies in contiguous shares (independent),
    // the rows colour by colour like a sweep (a row's correction touches its two bodies), the
    // wall group by thread 0. Each body so sees the same operations in the same order as in
    // the sequential solve, which keeps the bits.
    let nesterov = sp.acceleration == Acceleration::Nesterov;
    let mut momentum = nesterov
        .then(|| Momentum::start(&ws.rows, &ws.bodies, &mut ws.prev_p, &mut ws.prev_bodies));
    let shared = Shared {
        rows: ws.rows.as_mut_ptr(),
        bodies: ws.bodies.as_mut_ptr(),
        measure: ws.measure.as_mut_ptr(),
        prev_p: ws.prev_p.as_mut_ptr(),
        prev_bodies: ws.prev_bodies.as_mut_ptr(),
    };
    let start: &[u32] = &ws.colour_start;
    let barrier = SpinBarrier {
        arrived: AtomicU32::new(0),
        generation: AtomicU32::new(0),
        n: threads,
    };
    let stop = AtomicBool::new(false);
    let beta_bits = AtomicU64::new(0);
    let check = sp.check_interval.max(1);
    let relax = sp.relaxation;
    let trace = &mut ws.trace;
    // This thread's share lo..hi of the colour (or body range) s..e.
    let share = |s: usize, e: usize, t: u32| {
        let len = e - s;
        (
            s + len * t as usize / threads as usize,
            s + len * (t as usize + 1) / threads as usize,
        )
    };

    // Visits this thread's rows lo..hi of each colour, a barrier after each, then (thread 0)
    // the sequential group, then a barrier: the order of a sweep, shared by the sweep and the
    // extrapolation's corrections.
    let by_colour = |t: u32, visit: &dyn Fn(usize, usize)| {
        for c in 0..colours {
            let (lo, hi) = share(start[c] as usize, start[c + 1] as usize, t);
            visit(lo, hi);
            barrier.wait();
        }
        if t == 0 {
            visit(start[colours] as usize, nc);
        }
        barrier.wait();
    };
    // One thread's share of every sweep; thread 0 also sweeps the sequential group and judges.
    // SAFETY (both closures): rows lo..hi belong to this thread in this colour; their bodies
    // are touched by no other row of the colour (colouring; the sequential group is thread 0's).
    let work = |t: u32, measuring: u8| {
        by_colour(t, &|lo, hi| unsafe {
            visit_range(&shared, lo, hi, relax, measuring)
        });
    };
    // One thread's share of a Nesterov extrapolation with factor β.
    let extrapolate = |t: u32, beta: f64| {
        let (lo, hi) = share(0, n_bodies, t);
        // SAFETY: bodies lo..hi are this thread's alone until the barrier.
        unsafe {
            extrapolate_bodies(
                std::slice::from_raw_parts_mut(shared.bodies.add(lo), hi - lo),
                std::slice::from_raw_parts_mut(shared.prev_bodies.add(lo), hi - lo),
                beta,
            )
        };
        barrier.wait();
        by_colour(t, &|lo, hi| unsafe {
            extrapolate_range(&shared, lo, hi, beta)
        });
    };

    std::thread::scope(|scope| {
        for t in 1..threads {
            let (work, extrapolate) = (&work, &extrapolate);
            let (stop, barrier, beta_bits) = (&stop, &barrier, &beta_bits);
            scope.spawn(move || {
                let mut sweeps = 0u32;
                loop {
                    sweeps += 1;
                    let checking = sweeps.is_multiple_of(check) || sweeps >= sp.max_sweeps;
                    work(t, measure_level(checking, nesterov));
                    if checking || nesterov {
                        barrier.wait(); // thread 0 has judged
                        if stop.load(Ordering::Acquire) {
                            return;
                        }
                        if nesterov {
                            extrapolate(t, f64::from_bits(beta_bits.load(Ordering::Acquire)));
                        }
                    }
                }
            });
        }
        loop {
            report.sweeps += 1;
            let checking = report.sweeps.is_multiple_of(check) || report.sweeps >= sp.max_sweeps;
            work(0, measure_level(checking, nesterov));
            if checking || nesterov {
                // SAFETY: every thread is past the sweep's last barrier; only thread 0 reads.
                let m = unsafe { std::slice::from_raw_parts(shared.measure, nc) };
                let sums = reduce(m);
                let done = checking && judge(sp, &mut report, sums, trace);
                let beta = match momentum.as_mut() {
                    Some(mo) if !done => mo.beta(sums),
                    _ => 0.0,
                };
                beta_bits.store(beta.to_bits(), Ordering::Release);
                stop.store(done, Ordering::Release);
                barrier.wait();
                if done {
                    break;
                }
                if nesterov {
                    extrapolate(0, beta);
                }
            }
        }
    });
    report
}

/// Extrapolates rows lo..hi in order, each applying its correction to its bodies.
///
/// # Safety
/// No other thread may touch these rows, or the bodies they name, during the call.
unsafe fn extrapolate_range(sh: &Shared, lo: usize, hi: usize, beta: f64) {
    for k in lo..hi {
        let r = &mut *sh.rows.add(k);
        if let Some(dp) = extrapolate_row(r, &mut *sh.prev_p.add(k), beta) {
            apply(
                &mut *sh.bodies.add(r.a as usize),
                &mut *sh.bodies.add(r.b as usize),
                r.n,
                dp,
            );
        }
    }
}

/// Solves rows lo..hi in order.
///
/// # Safety
/// No other thread may touch these rows, or the bodies they name, during the call.
unsafe fn visit_range(sh: &Shared, lo: usize, hi: usize, relax: f64, measuring: u8) {
    for k in lo..hi {
        let r = &mut *sh.rows.add(k);
        let ba = &mut *sh.bodies.add(r.a as usize);
        let bb = &mut *sh.bodies.add(r.b as usize);
        let (dp, new) = update(r, ba, bb, relax);
        match measuring {
            FULL => *sh.measure.add(k) = [norm(dp), norm(new)],
            DP => *sh.measure.add(k) = [norm(dp), 0.0],
            _ => {}
        }
    }
}

/// What a sweep measures (see [`FULL`]): all on a check, the change alone between checks of
/// a Nesterov solve (its restart), else nothing.
fn measure_level(checking: bool, nesterov: bool) -> u8 {
    if checking {
        FULL
    } else if nesterov {
        DP
    } else {
        NONE
    }
}

/// The convergence sums in row order (the sequential sweep's order of accumulation).
fn reduce(m: &[[f64; 2]]) -> Sums {
    let mut sums = Sums::default();
    for &[d, pm] in m {
        sums.add(d, pm);
    }
    sums
}
