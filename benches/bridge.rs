//! Bridge table: column solve time, lookup and pressure-lookup time (ns per query) and
//! interpolation error against direct Young–Laplace solves.
//! `cargo bench --bench bridge [-- N]` (N random points, default 300).
use std::hint::black_box;
use std::time::Instant;
use wetgran::step::liquid::laws::bridge_table::{BeyondFold, BridgeTable, TableGrid};
use wetgran::step::liquid::laws::lian1993 as yl;

/// splitmix64 in [0, 1): fixed sequence, so the error report is reproducible.
fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

fn main() {
    let n: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(300);
    // Errors and timings sample V ≤ 0.1, where every ratio of the default table solves (at
    // r ≤ 0.7 larger bridges wet sphere 2 beyond its equator, outside the solver).
    let full = TableGrid::default();
    let grid = full.clone();
    let v_hi: f64 = 0.1;
    let nodes = grid.ratios.len() * 43 * grid.n_sigma;
    // Equal spheres only (what a monodisperse run solves), then the whole table.
    let t0 = Instant::now();
    let eq = BridgeTable::build(&TableGrid {
        ratios: vec![1.0],
        ..full.clone()
    })
    .expect("r = 1 table");
    let b1 = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let table = BridgeTable::build(&TableGrid {
        v_max: v_hi,
        n_volume: 43,
        ..grid.clone()
    })
    .expect("table");
    let table_full = BridgeTable::lazy(&grid).expect("table");
    let build = t0.elapsed().as_secs_f64();
    println!(
        "build: default grid at r = 1 only ({} columns, V = 1e-7 … 0.5) {b1:.2} s; every ratio at V = 1e-7 … 0.1: {build:.2} s for {} (r) x {} (V) x {} (sigma) = {nodes} nodes",
        eq.columns_built(),
        grid.ratios.len(),
        43,
        grid.n_sigma
    );

    let mut st = 42u64;
    let pts: Vec<(f64, f64, f64, yl::StableBranch)> = (0..n)
        .map(|_| {
            let r = grid.ratios[0] + (1.0 - grid.ratios[0]) * uniform(&mut st);
            let lv = grid.v_min.ln() + (v_hi.ln() - grid.v_min.ln()) * uniform(&mut st);
            let v = libm::exp(lv);
            let br = yl::stable_branch(v, r, grid.theta, &grid.options).expect("branch");
            let s = br.fold.gap * uniform(&mut st);
            (r, v, s, br)
        })
        .collect();

    // Lookup timing over the query set, repeated.
    let reps = 2000;
    let t1 = Instant::now();
    let mut acc = 0.0;
    for _ in 0..reps {
        for (r, v, s, _) in &pts {
            let b = table
                .lookup(
                    black_box(*s),
                    black_box(*v),
                    black_box(*r),
                    BeyondFold::HoldFoldValues,
                )
                .expect("lookup");
            acc += b.map(|b| b.force).unwrap_or(0.0);
        }
    }
    let per = t1.elapsed().as_secs_f64() * 1e9 / (reps * pts.len()) as f64;
    black_box(acc);
    println!("lookup: {per:.0} ns per query");

    // Cluster-like pressure lookups: equal spheres, u = 0.4 … 20 (log-uniform), S = 0 … 0.1.
    let cl: Vec<(f64, f64)> = (0..1000)
        .map(|_| {
            let u = 0.4 * libm::exp(libm::log(50.0) * uniform(&mut st));
            (u, 0.1 * uniform(&mut st))
        })
        .collect();
    for &(u, s) in &cl {
        table_full.at_pressure(u, s, 1.0).expect("at_pressure");
    }
    let reps = 50;
    let t1 = Instant::now();
    let mut hits = 0usize;
    for _ in 0..reps {
        for &(u, s) in &cl {
            if let Some(b) = table_full
                .at_pressure(black_box(u), black_box(s), 1.0)
                .expect("at_pressure")
            {
                acc += b.volume;
                hits += 1;
            }
        }
    }
    let per = t1.elapsed().as_secs_f64() * 1e9 / (reps * cl.len()) as f64;
    println!(
        "at_pressure, r = 1, u = 0.4 … 20, S = 0 … 0.1: {per:.0} ns per query ({:.0} % with a stable bridge)",
        100.0 * hits as f64 / (reps * cl.len()) as f64
    );
    let t1 = Instant::now();
    for _ in 0..reps {
        for &(_, s) in &cl {
            acc += table_full
                .max_suction(black_box(s), 1.0)
                .expect("max_suction");
        }
    }
    let per = t1.elapsed().as_secs_f64() * 1e9 / (reps * cl.len()) as f64;
    println!("max_suction, r = 1, S = 0 … 0.1: {per:.0} ns per query");
    let mut worst = (0.0, 0.0, 0.0);
    for &(u, s) in &cl {
        let t = Instant::now();
        black_box(table_full.at_pressure(u, s, 1.0).expect("at_pressure"));
        let dt = t.elapsed().as_secs_f64() * 1e9;
        if dt > worst.0 {
            worst = (dt, u, s);
        }
    }
    let mut again = f64::INFINITY;
    for _ in 0..20 {
        let t = Instant::now();
        black_box(
            table_full
                .at_pressure(worst.1, worst.2, 1.0)
                .expect("at_pressure"),
        );
        again = again.min(t.elapsed().as_secs_f64() * 1e9);
    }
    println!(
        "  slowest single call {:.0} ns at u = {:.3}, S = {:.4} (best of 20 repeats: {again:.0} ns)",
        worst.0, worst.1, worst.2
    );

    // Pressure lookups: the suction of each query point's bridge, at its gap and ratio.
    let pq: Vec<(f64, f64, f64)> = pts
        .iter()
        .map(|(r, v, s, _)| {
            let b = table
                .lookup(*s, *v, *r, BeyondFold::HoldFoldValues)
                .expect("lookup")
                .expect("bridge");
            (-b.pressure, *s, *r)
        })
        // The cluster's suctions (u ≥ 0.4); lower ones have their stable bridge above 0.1 R1³.
        .filter(|q| q.0 >= 0.4)
        .collect();
    let reps = 200;
    // Queries whose stable bridge needs a column outside the solver (r < 0.8 and V beyond
    // ≈ 0.13–0.35) are dropped first (a typed error; see bridge_table's `//!`).
    let pq: Vec<(f64, f64, f64)> = pq
        .into_iter()
        .filter(|&(u, s, r)| table_full.at_pressure(u, s, r).is_ok())
        .collect();
    let t1 = Instant::now();
    let mut hits = 0usize;
    for _ in 0..reps {
        for &(u, s, r) in &pq {
            if let Some(b) = table_full
                .at_pressure(black_box(u), black_box(s), black_box(r))
                .expect("at_pressure")
            {
                acc += b.volume;
                hits += 1;
            }
        }
    }
    let per = t1.elapsed().as_secs_f64() * 1e9 / (reps * pq.len()) as f64;
    black_box(acc);
    let mut slow: Vec<(f64, (f64, f64, f64))> = pq
        .iter()
        .map(|&q| {
            let t = Instant::now();
            black_box(table_full.at_pressure(q.0, q.1, q.2).expect("at_pressure"));
            (t.elapsed().as_secs_f64() * 1e9, q)
        })
        .collect();
    slow.sort_by(|a, b| b.0.total_cmp(&a.0));
    let (t, (u, s, r)) = slow[0];
    println!("  slowest single call {t:.0} ns at u = {u:.4}, S = {s:.4}, r = {r:.3}");
    println!(
        "at_pressure: {per:.0} ns per query over {} queries ({:.0} % with a stable bridge)",
        pq.len(),
        100.0 * hits as f64 / (reps * pq.len()) as f64
    );
    let pq: Vec<(f64, f64, f64)> = pq
        .into_iter()
        .filter(|&(_, s, r)| table_full.max_suction(s, r).is_ok())
        .collect();
    let t1 = Instant::now();
    for _ in 0..reps {
        for &(_, s, r) in &pq {
            acc += table_full
                .max_suction(black_box(s), black_box(r))
                .expect("max_suction");
        }
    }
    let per = t1.elapsed().as_secs_f64() * 1e9 / (reps * pq.len()) as f64;
    black_box(acc);
    println!(
        "max_suction: {per:.0} ns per query over {} queries",
        pq.len()
    );

    // Direct solves (timed) and interpolation errors.
    let t2 = Instant::now();
    let (mut ef, mut ep, mut ed, mut es) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut worst = (0.0, 0.0, 0.0);
    let mut disc = 0.0f64;
    for (r, v, s, br) in &pts {
        let d = yl::solve_on_branch(*s, br, &grid.options)
            .expect("solve")
            .expect("exists");
        disc = disc.max(d.force_discrepancy);
        let l = table
            .lookup(*s, *v, *r, BeyondFold::Ruptured)
            .expect("lookup")
            .expect("inside fold");
        let e = (l.force / d.force - 1.0).abs();
        if e > ef {
            ef = e;
            worst = (*r, *v, *s / br.fold.gap);
        }
        ep = ep.max((l.pressure - d.pressure).abs() / d.pressure.abs().max(1.0));
        ed = ed.max((l.delta1 - d.delta1).abs().max((l.delta2 - d.delta2).abs()));
        es = es.max((table.rupture_gap(*v, *r).expect("fold") / br.fold.gap - 1.0).abs());
    }
    let direct = t2.elapsed().as_secs_f64() * 1e3 / pts.len() as f64;
    println!("direct solve (branch already traced): {direct:.2} ms per query");
    println!("interpolation error over {n} random points (r, ln V, S/S_fold uniform):");
    println!(
        "  max rel force error {ef:.2e} (worst at r = {:.3}, V = {:.3e}, S/S_fold = {:.3})",
        worst.0, worst.1, worst.2
    );
    println!("  max pressure error {ep:.2e} (relative to max(|dP|, 1 gamma/R1))");
    println!("  max filling-angle error {:.2e} deg", ed.to_degrees());
    println!("  max rel fold (rupture gap) error {es:.2e}");
    println!("gorge vs contact-line force: max rel discrepancy {disc:.2e}");
}
