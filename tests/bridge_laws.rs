//! Bridge laws against exact or independently computed answers.
use std::f64::consts::{FRAC_PI_2, PI};
use wetgran::cli::bridge::{compute, Args};
use wetgran::step::liquid::laws::bridge_table::{
    BeyondFold, BridgeTable, TableGrid, DEFAULT_THETA,
};
use wetgran::step::liquid::laws::lian1993::{self as yl, Options};
use wetgran::step::liquid::laws::willett2000::{
    self, RadiusRule, WillettCoefficient, WillettParams,
};
use wetgran::step::liquid::laws::{BridgeError, BridgeLaw};

const TH: f64 = DEFAULT_THETA;

fn solve(v: f64, s: f64, r: f64, theta: f64) -> yl::Bridge {
    yl::solve(v, s, r, theta, &Options::default())
        .expect("solve")
        .expect("bridge exists")
}

/// liquid_model.md §10.2, equal spheres, θ = 5°: (V, S, ΔP, δ°, F*), computed by the brief's
/// author with an independent Young–Laplace shooting code and printed to the digits below.
const REF: &[(f64, f64, f64, f64, f64)] = &[
    (0.001, 0.0, -63.59, 9.63, 0.932),
    (0.001, 0.02, -48.88, 6.99, 0.387),
    (0.001, 0.05, -22.66, 5.65, 0.128),
    (0.005, 0.0, -24.86, 14.81, 0.899),
    (0.005, 0.05, -17.68, 10.70, 0.355),
    (0.005, 0.1, -8.64, 9.50, 0.159),
    (0.01, 0.0, -16.10, 17.90, 0.880),
    (0.01, 0.02, -15.80, 16.03, 0.702),
    (0.01, 0.05, -13.43, 14.00, 0.472),
    (0.01, 0.1, -8.29, 12.29, 0.251),
    (0.02, 0.0, -10.11, 21.70, 0.857),
    (0.02, 0.05, -9.30, 18.11, 0.571),
    (0.05, 0.0, -5.05, 28.13, 0.819),
    (0.05, 0.1, -4.34, 22.77, 0.505),
    (0.1, 0.0, -2.66, 34.38, 0.783),
    (0.1, 0.1, -2.55, 29.39, 0.584),
    (0.0005, 0.0, -93.48, 8.03, 0.943),
    (0.002, 0.0, -42.83, 11.58, 0.920),
    (0.03, 0.0, -7.54, 24.32, 0.842),
    (0.07, 0.0, -3.77, 30.99, 0.803),
    (0.15, 0.0, -1.66, 38.74, 0.758),
];

#[test]
fn reference_bridges_of_the_brief() {
    // Tolerance: 0.6 units of the last printed digit (the brief's own solver agrees with itself
    // to 4-5 digits, so a printed value may be off by a little more than half a unit).
    for &(v, s, dp, deg, fs) in REF {
        let b = solve(v, s, 1.0, TH);
        let f_star = b.force / (2.0 * PI);
        assert!(
            (b.pressure - dp).abs() <= 0.006,
            "ΔP V={v} S={s}: {}",
            b.pressure
        );
        assert!(
            (b.delta1.to_degrees() - deg).abs() <= 0.006,
            "δ V={v} S={s}: {}",
            b.delta1.to_degrees()
        );
        assert!((f_star - fs).abs() <= 0.0006, "F* V={v} S={s}: {f_star}");
        // Equal spheres: the profile is symmetric.
        assert!((b.delta1 - b.delta2).abs() < 1e-9);
    }
}

#[test]
fn rupture_folds_of_the_brief() {
    // liquid_model.md §3.1 (fold re-checked there with an independent solver), 4 digits.
    for (v, fold) in [
        (0.001, 0.1024),
        (0.01, 0.2228),
        (0.05, 0.3882),
        (0.1, 0.4966),
    ] {
        let f = yl::rupture_gap(v, 1.0, TH, &Options::default()).unwrap();
        assert!(
            (f.gap - fold).abs() <= 0.00005 + 1e-9,
            "fold V={v}: {}",
            f.gap
        );
        // The fold lies 2-3 % below Willett's S_c at θ = 5° (same table).
        let sc = willett2000::rupture_gap(v, 1.0, 1.0, TH, RadiusRule::HarmonicMean).unwrap();
        assert!(
            f.gap < sc && f.gap > 0.96 * sc,
            "fold {} vs S_c {sc}",
            f.gap
        );
    }
}

#[test]
fn gorge_and_contact_line_forces_agree() {
    let mut worst: f64 = 0.0;
    for &(v, s, r, th) in &[
        (1e-5, 0.0, 1.0, TH),
        (0.001, 0.05, 1.0, TH),
        (0.01, 0.15, 1.0, TH),
        (0.1, 0.3, 1.0, TH),
        (0.01, 0.05, 0.6, TH),
        (0.05, 0.2, 0.8, 20f64.to_radians()),
        (0.003, 0.02, 1.0, 0.0),
    ] {
        let b = solve(v, s, r, th);
        let g = b.force_gorge.expect("neck");
        assert!(
            ((g - b.force) / b.force).abs() < 1e-8,
            "gorge {g} vs {}",
            b.force
        );
        // Both contact lines carry the same force (first integral at each end).
        let sh = b.shot;
        assert!(((sh.force_contact2 - sh.force_contact1) / sh.force_contact1).abs() < 1e-8);
        worst = worst.max(b.force_discrepancy);
        if r < 1.0 {
            assert!(
                b.delta2 > b.delta1,
                "smaller sphere has the larger filling angle"
            );
        }
    }
    println!("worst force-method discrepancy {worst:e}");
}

#[test]
fn volume_and_gap_are_recovered_and_converged() {
    for &(v, s, r) in &[(0.002, 0.03, 1.0), (0.04, 0.25, 0.7), (3e-5, 0.01, 0.5)] {
        let b = solve(v, s, r, TH);
        assert!(
            (b.shot.volume / v - 1.0).abs() < 1e-12,
            "V {}",
            b.shot.volume
        );
        assert!((b.shot.gap - s).abs() < 1e-12, "S {}", b.shot.gap);
        let fine = yl::shoot(b.shot.u, b.delta1, r, TH, 4 * Options::default().steps).unwrap();
        // Independent of the step count: 4x the steps changes V and S by < 1e-8 (RK4 at the
        // default 64 steps per unit τ: measured ≤ 4e-9).
        assert!((fine.volume / v - 1.0).abs() < 1e-8);
        assert!((fine.gap - s).abs() < 1e-8 * s.max(1e-3));
        assert!((fine.force_contact1 - b.shot.force_contact1).abs() < 1e-12);
        assert!(b.integration_error < 1e-8);
    }
}

#[test]
fn small_volume_contact_force_tends_to_2pi_cos_theta() {
    // At contact F* → cos θ as V → 0 with a correction linear in δ (§10.2 numbers fall like
    // V^¼). Richardson-extrapolate the two smallest volumes to δ = 0.
    let target = 2.0 * PI * libm::cos(TH); // 6.2593 γR for θ = 5°
    let a = solve(1e-6, 0.0, 1.0, TH);
    let b = solve(1e-5, 0.0, 1.0, TH);
    let c = solve(1e-4, 0.0, 1.0, TH);
    assert!((target - a.force) < (target - b.force) && (target - b.force) < (target - c.force));
    let f0 = (a.force * b.delta1 - b.force * a.delta1) / (b.delta1 - a.delta1);
    assert!(
        (f0 / target - 1.0).abs() < 2e-3,
        "extrapolated {f0} vs {target}"
    );
    assert!((a.force / target - 1.0).abs() < 0.02);
}

#[test]
fn toroidal_approximation_at_small_volume() {
    // θ = 0, equal spheres, contact. Fisher's toroid with the exact filling angle δ:
    // r1 = (1 − cos δ)/cos δ, r2 = sin δ − r1(1 − sin δ), ΔP = 1/r2 − 1/r1, gorge force
    // F = π r2 (1 + r2/r1). For small V the meniscus is nearly a torus; tolerance 2 % (the brief
    // quotes 2-6 % too small |ΔP| at V ~ 1e-3 … 0.1, shrinking with V).
    for v in [1e-5, 1e-4] {
        let b = solve(v, 0.0, 1.0, 0.0);
        let d = b.delta1;
        let (sd, cd) = (libm::sin(d), libm::cos(d));
        let r1 = (1.0 - cd) / cd;
        let r2 = sd - r1 * (1.0 - sd);
        let dp_t = 1.0 / r2 - 1.0 / r1; // P_liquid − P_gas (< 0)
        let f_t = PI * r2 * (1.0 + r2 / r1);
        assert!(
            (dp_t / b.pressure - 1.0).abs() < 0.02,
            "ΔP {dp_t} vs {}",
            b.pressure
        );
        assert!(dp_t.abs() < b.pressure.abs(), "toroid underestimates |ΔP|");
        assert!((f_t / b.force - 1.0).abs() < 0.02, "F {f_t} vs {}", b.force);
    }
}

#[test]
fn no_solution_beyond_the_fold_one_inside() {
    let o = Options::default();
    for &(v, r) in &[(0.001, 1.0), (0.03, 0.7)] {
        let br = yl::stable_branch(v, r, TH, &o).unwrap();
        let sf = br.fold.gap;
        assert!(yl::solve_on_branch(sf * (1.0 + 1e-6), &br, &o)
            .unwrap()
            .is_none());
        let inside = yl::solve_on_branch(sf * (1.0 - 1e-6), &br, &o)
            .unwrap()
            .unwrap();
        assert!((inside.shot.gap - sf * (1.0 - 1e-6)).abs() < 1e-12);
        // Independent of the branch search: no (δ1, u) near the fold shoots to a gap beyond it
        // with the right volume. Scan δ1 around the fold and solve V for u with a 1D root; the
        // gap never exceeds the fold by more than the root tolerance.
        let f = br.fold.shot;
        for k in -4..=4 {
            let d1 = f.delta1 * (1.0 + 0.002 * k as f64);
            let mut lo = f.u - 2.0;
            let mut hi = f.u + 2.0;
            let g = |u: f64| yl::shoot(u, d1, r, TH, o.steps).map(|s| s.volume - v);
            let (Ok(glo), Ok(ghi)) = (g(lo), g(hi)) else {
                continue;
            };
            if (glo > 0.0) == (ghi > 0.0) {
                continue;
            }
            for _ in 0..80 {
                let m = 0.5 * (lo + hi);
                if (g(m).unwrap() > 0.0) == (glo > 0.0) {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            let s = yl::shoot(0.5 * (lo + hi), d1, r, TH, o.steps).unwrap().gap;
            assert!(s <= sf + 1e-9, "gap {s} beyond fold {sf}");
        }
    }
}

#[test]
fn willett_values_by_hand() {
    let p = WillettParams::default();
    // V = 0.01, S = 0.05, R = 1: denominator 1 + 1.05·0.05·10 + 2.5·0.0025·100 = 2.15.
    let f = willett2000::force(0.05, 0.01, 1.0, 1.0, TH, 1.0, p).unwrap();
    assert!((f - 2.0 * PI * libm::cos(TH) / 2.15).abs() < 1e-12);
    // Seed-literal 0.5: 1 + 0.25 + 0.625 = 1.875.
    let pp = WillettParams {
        coefficient: WillettCoefficient::PaperPrinted,
        ..p
    };
    let f = willett2000::force(0.05, 0.01, 1.0, 1.0, TH, 1.0, pp).unwrap();
    assert!((f - 2.0 * PI * libm::cos(TH) / 1.875).abs() < 1e-12);
    // §10.2 lists F* = 0.463 (1.05) and 0.531 (0.5) for this case.
    assert!((f / (2.0 * PI) - 0.531).abs() < 5e-4);
    // Unequal: R1 = 1, R2 = 0.5 → R* = 2/3; S = 0.02, V = 0.004, γ = 2, θ = 0:
    // R*/V = 166.67, √ = 12.910; denominator 1 + 1.05·0.02·12.910 + 2.5·4e-4·166.67 = 1.43778.
    let f = willett2000::force(0.02, 0.004, 1.0, 0.5, 0.0, 2.0, p).unwrap();
    let q: f64 = (2.0 / 3.0) / 0.004;
    let den = 1.0 + 1.05 * 0.02 * q.sqrt() + 2.5 * 0.02 * 0.02 * q;
    assert!((den - 1.437_775).abs() < 1e-5);
    assert!((f - 2.0 * PI * (2.0 / 3.0) * 2.0 / den).abs() < 1e-12);
    // At contact the force is 2πRγ cos θ for any V.
    let f0 = willett2000::force(0.0, 0.123, 1.0, 1.0, TH, 1.0, p).unwrap();
    assert!((f0 - 6.259_28).abs() < 1e-5);
}

#[test]
fn willett_rupture_distance_values() {
    let th = TH; // 1 + θ/2 = 1.0436332
                 // V = 0.001: (1.0436332)(0.1 + 0.001) = 0.1054069; V = 0.01: (0.2154435 + 0.0046416)…
    let cases = [(0.001, 0.105_406_95), (0.01, 0.229_688_3), (0.1, 0.506_9)];
    for (v, sc) in cases {
        let got = willett2000::rupture_gap(v, 1.0, 1.0, th, RadiusRule::HarmonicMean).unwrap();
        assert!((got - sc).abs() < 1e-4 * sc.max(0.1), "S_c({v}) = {got}");
    }
    // Unequal with the harmonic radius R* = 2/3: (1 + θ/2)(V^⅓ + V^⅔/(10 R*)).
    let v: f64 = 0.008; // V^⅓ = 0.2, V^⅔ = 0.04
    let got = willett2000::rupture_gap(v, 1.0, 0.5, th, RadiusRule::HarmonicMean).unwrap();
    assert!((got - (1.0 + th / 2.0) * (0.2 + 0.04 / (10.0 * 2.0 / 3.0))).abs() < 1e-12);
    assert!(matches!(
        willett2000::rupture_gap(-1.0, 1.0, 1.0, th, RadiusRule::HarmonicMean),
        Err(BridgeError::InvalidVolume(_))
    ));
}

#[test]
fn bad_input_is_a_typed_error() {
    let o = Options::default();
    assert!(matches!(
        yl::solve(0.01, -1e-6, 1.0, TH, &o),
        Err(BridgeError::InvalidGap(_))
    ));
    assert!(matches!(
        yl::solve(f64::NAN, 0.0, 1.0, TH, &o),
        Err(BridgeError::InvalidVolume(_))
    ));
    assert!(matches!(
        yl::solve(0.01, 0.0, 1.5, TH, &o),
        Err(BridgeError::InvalidRatio(_))
    ));
    assert!(matches!(
        yl::solve(0.01, 0.0, 1.0, PI / 2.0, &o),
        Err(BridgeError::InvalidContactAngle(_))
    ));
    assert!(matches!(
        willett2000::force(0.0, 0.01, 0.0, 1.0, TH, 1.0, WillettParams::default()),
        Err(BridgeError::InvalidRadius(_))
    ));
}

#[test]
fn deterministic_bits() {
    let a = solve(0.0123, 0.0456, 0.77, TH);
    let b = solve(0.0123, 0.0456, 0.77, TH);
    assert_eq!(a.force.to_bits(), b.force.to_bits());
    assert_eq!(a.pressure.to_bits(), b.pressure.to_bits());
    assert_eq!(a.delta2.to_bits(), b.delta2.to_bits());
    let g = TableGrid {
        ratios: vec![0.9, 1.0],
        v_min: 1e-3,
        v_max: 1e-2,
        n_volume: 4,
        n_sigma: 9,
        ..TableGrid::default()
    };
    let t1 = BridgeTable::build(&g).unwrap();
    let t2 = BridgeTable::build(&g).unwrap();
    assert_eq!(t1, t2);
    let l1 = t1
        .lookup(0.03, 0.004, 0.95, BeyondFold::HoldFoldValues)
        .unwrap()
        .unwrap();
    let l2 = t2
        .lookup(0.03, 0.004, 0.95, BeyondFold::HoldFoldValues)
        .unwrap()
        .unwrap();
    assert_eq!(l1.force.to_bits(), l2.force.to_bits());
    // Columns solved on demand, in another order, give the same bits as the eager build.
    let t3 = BridgeTable::lazy(&g).unwrap();
    let p3 = t3.at_pressure(30.0, 0.01, 0.93).unwrap().unwrap();
    let l3 = t3
        .lookup(0.03, 0.004, 0.95, BeyondFold::HoldFoldValues)
        .unwrap()
        .unwrap();
    assert_eq!(l1.force.to_bits(), l3.force.to_bits());
    assert_eq!(l1.delta2.to_bits(), l3.delta2.to_bits());
    let p1 = t1.at_pressure(30.0, 0.01, 0.93).unwrap().unwrap();
    assert_eq!(p1.volume.to_bits(), p3.volume.to_bits());
    assert_eq!(p1.force.to_bits(), p3.force.to_bits());
}

/// Deterministic pseudo-random numbers in [0, 1) (splitmix64).
fn uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
}

/// Max relative force and fold errors of the default table against direct solves at `n`
/// random points (r, ln V, S/S_fold uniform), V ≤ 0.1 (above, r ≤ 0.7 is outside the solver).
fn table_error(n: usize, seed: u64) -> (f64, f64) {
    let tab = BridgeTable::default_table().unwrap();
    let g = tab.grid();
    let o = g.options;
    let mut st = seed;
    let (mut ef, mut es): (f64, f64) = (0.0, 0.0);
    for _ in 0..n {
        let r = g.ratios[0] + (1.0 - g.ratios[0]) * uniform(&mut st);
        let lv = g.v_min.ln() + (0.1f64.ln() - g.v_min.ln()) * uniform(&mut st);
        let v = libm::exp(lv);
        let br = yl::stable_branch(v, r, g.theta, &o).unwrap();
        let s = br.fold.gap * uniform(&mut st);
        let d = yl::solve_on_branch(s, &br, &o).unwrap().unwrap();
        let l = tab.lookup(s, v, r, BeyondFold::Ruptured).unwrap().unwrap();
        ef = ef.max((l.force / d.force - 1.0).abs());
        es = es.max((tab.rupture_gap(v, r).unwrap() / br.fold.gap - 1.0).abs());
    }
    (ef, es)
}

#[test]
fn table_matches_direct_solves() {
    // Measured max over 500 points: see the ignored sweep and `cargo bench --bench bridge`.
    let (ef, es) = table_error(40, 7);
    println!("table: max rel force error {ef:e}, max rel fold error {es:e}");
    assert!(ef < 2e-3, "force interpolation error {ef}");
    assert!(es < 2e-4, "fold interpolation error {es}");
}

#[test]
#[ignore = "slow sweep (≈10 s): cargo test --release --test bridge_laws -- --ignored"]
fn table_matches_direct_solves_sweep() {
    let (ef, es) = table_error(500, 11);
    println!("table (500 points): max rel force error {ef:e}, max rel fold error {es:e}");
    assert!(ef < 3e-3);
    assert!(es < 2e-4);
}

#[test]
fn table_nodes_are_direct_solves() {
    // On a node (r = 0.8, V = v_min, σ = 0 and 1) the table returns the direct solution.
    let tab = BridgeTable::default_table().unwrap();
    let g = tab.grid();
    let br = yl::stable_branch(g.v_min, 0.8, g.theta, &g.options).unwrap();
    let c = tab
        .lookup(0.0, g.v_min, 0.8, BeyondFold::Ruptured)
        .unwrap()
        .unwrap();
    // The column is solved at exp(ln v_min), an ulp or so off v_min.
    assert!((c.force / (2.0 * PI * br.contact.force_contact1) - 1.0).abs() < 1e-9);
    assert!((c.pressure + br.contact.u).abs() < 1e-9 * br.contact.u);
    assert!((tab.rupture_gap(g.v_min, 0.8).unwrap() - br.fold.gap).abs() < 1e-14);
    // Beyond the fold: held fold values, or none.
    let s = br.fold.gap * 1.01;
    let h = tab
        .lookup(s, g.v_min, 0.8, BeyondFold::HoldFoldValues)
        .unwrap()
        .unwrap();
    assert!(h.beyond_fold);
    // The fold sits on a flat maximum of S, so its location (and F there) is only fixed to
    // ~√ε: two traces at V one ulp apart (exp(ln V) in the table) agree to ~1e-7.
    assert!((h.force / (2.0 * PI * br.fold.shot.force_contact1) - 1.0).abs() < 1e-6);
    assert!(tab
        .lookup(s, g.v_min, 0.8, BeyondFold::Ruptured)
        .unwrap()
        .is_none());
    assert!(matches!(
        tab.lookup(0.0, 0.01, 0.3, BeyondFold::Ruptured),
        Err(BridgeError::OutsideTable { .. })
    ));
}

#[test]
fn bridge_law_switch() {
    let w = BridgeLaw::Willett {
        coefficient: WillettCoefficient::Willett2000,
    };
    let f = w.force(0.05, 0.01, 1.0, TH).unwrap();
    assert!((f - 2.0 * PI * libm::cos(TH) / 2.15).abs() < 1e-12);
    assert!((w.rupture_gap(0.01, 1.0, TH).unwrap() - 0.229_688_3).abs() < 1e-6);
    let e = BridgeLaw::ExactTable;
    let fe = e.force(0.05, 0.01, 1.0, TH).unwrap();
    assert!(
        (fe / (2.0 * PI) - 0.472).abs() < 1e-3,
        "table F* {}",
        fe / (2.0 * PI)
    );
    assert!((e.rupture_gap(0.01, 1.0, TH).unwrap() - 0.2228).abs() < 1e-4);
    // Dimensional helper: radii 2 and 1.6, γ = 3 is r = 0.8 scaled by R1 = 2.
    let fb = e.force_between(0.1, 0.08, 1.6, 2.0, TH, 3.0).unwrap();
    let fr = e.force(0.05, 0.01, 0.8, TH).unwrap();
    assert!((fb - 6.0 * fr).abs() < 1e-12 * fb);
    assert!(matches!(
        e.force(0.0, 0.01, 1.0, 0.2),
        Err(BridgeError::OutsideTable { .. })
    ));
}

fn args(volume: f64, gap: f64, ratio: f64, theta: f64) -> Args {
    Args {
        volume,
        gap,
        ratio,
        theta,
    }
}

#[test]
fn cli_output() {
    let v = compute(&args(0.01, 0.05, 1.0, 5.0)).unwrap();
    assert_eq!(v["exists"], true);
    assert!((v["pressure"].as_f64().unwrap() + 13.43).abs() < 0.005);
    let ha = v["half_angles_deg"].as_array().unwrap();
    assert!((ha[0].as_f64().unwrap() - 14.00).abs() < 0.005);
    assert!((v["force"].as_f64().unwrap() / (2.0 * PI) - 0.472).abs() < 1e-3);
    assert!((v["force_willett"].as_f64().unwrap() / (2.0 * PI) - 0.463).abs() < 5e-4);
    assert!((v["rupture_gap"].as_f64().unwrap() - 0.2228).abs() < 5e-5);
    assert!((v["rupture_gap_willett"].as_f64().unwrap() - 0.2297).abs() < 5e-5);
    // Beyond the fold but inside Willett's S_c.
    let v = compute(&args(0.01, 0.225, 1.0, 5.0)).unwrap();
    assert_eq!(v["exists"], false);
    assert!(v["pressure"].is_null() && v["force"].is_null() && v["half_angles_deg"].is_null());
    assert!(v["force_willett"].as_f64().unwrap() > 0.0);
    // Beyond both.
    let v = compute(&args(0.01, 0.3, 1.0, 5.0)).unwrap();
    assert!(v["force_willett"].is_null());
    // The force is the direct solve's (not a table interpolation, which is ~1e-3 off), on and
    // off the default table's (θ, r, V) range.
    for (vol, gap, r, deg) in [(0.01, 0.05, 1.0, 5.0), (0.02, 0.05, 0.45, 10.0)] {
        let v = compute(&args(vol, gap, r, deg)).unwrap();
        let d = solve(vol, gap, r, f64::to_radians(deg));
        assert_eq!(v["force"].as_f64().unwrap(), d.force);
    }
}

#[test]
fn cli_bad_arguments() {
    for (a, key) in [
        (args(-0.01, 0.0, 1.0, 5.0), "--volume"),
        (args(f64::NAN, 0.0, 1.0, 5.0), "--volume"),
        (args(0.01, -0.01, 1.0, 5.0), "--gap"),
        (args(0.01, f64::NAN, 1.0, 5.0), "--gap"),
        (args(0.01, 0.0, 1.2, 5.0), "--ratio"),
        (args(0.01, 0.0, 0.0, 5.0), "--ratio"),
        (args(0.01, 0.0, 1.0, 90.0), "--theta"),
        (args(0.01, 0.0, 1.0, -1.0), "--theta"),
        (args(0.01, 0.0, 1.0, f64::INFINITY), "--theta"),
    ] {
        let e = compute(&a).unwrap_err().to_string();
        assert!(e.contains(key), "{e}");
        assert!(!e.contains('\n'), "one line: {e}");
    }
}

#[test]
fn cli_parses_negative_numbers_as_values() {
    use clap::Parser;
    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        a: Args,
    }
    let c = Cli::try_parse_from(["x", "--volume", "0.01", "--gap", "-0.5"]).unwrap();
    assert_eq!(c.a.gap, -0.5);
    assert_eq!(c.a.ratio, 1.0);
    assert_eq!(c.a.theta, 5.0);
    assert!(compute(&c.a).is_err());
}

fn table() -> &'static BridgeTable {
    BridgeTable::default_table().unwrap()
}

#[test]
fn pressure_lookup_regular_touching_geometry() {
    // liquid_model.md §4, regular touching geometry (S = 0, θ = 5°, equal spheres): at the d1
    // level u = 9.512 each bridge holds V_lb = 0.02180 with δ = 22.23°; at i4, u = 8.871,
    // V_lb = 0.02404, δ = 22.85°. Tolerances: the printed digit plus the table's ~1e-3.
    let t = table();
    for (u, v, deg) in [(9.512, 0.02180, 22.23), (8.871, 0.02404, 22.85)] {
        let b = t.at_pressure(u, 0.0, 1.0).unwrap().unwrap();
        assert!((b.volume - v).abs() < 3e-5, "V_lb({u}) = {}", b.volume);
        assert!(
            (b.delta1.to_degrees() - deg).abs() < 0.01,
            "δ = {}",
            b.delta1.to_degrees()
        );
        // δ1 and δ2 are interpolated separately from node solves equal to ~1e-11.
        assert!((b.delta1 - b.delta2).abs() < 1e-9);
        assert!((b.pressure + u).abs() < 1e-9 * u);
        assert!(!b.extrapolated);
    }
    // Two bridges on one sphere 60° apart touch at δ = 30°: V ≈ 0.063, u ≈ 4.2.
    let b = t.at_pressure(4.2, 0.0, 1.0).unwrap().unwrap();
    assert!(
        (b.delta1.to_degrees() - 30.0).abs() < 0.15,
        "{}",
        b.delta1.to_degrees()
    );
    assert!((b.volume - 0.063).abs() < 1.5e-3, "{}", b.volume);
}

#[test]
fn branch_top_and_largest_gap_at_fixed_suction() {
    let t = table();
    // §3.1: at S = 0.1 the maximum of u(V) is 8.677.
    let um = t.max_suction(0.1, 1.0).unwrap();
    assert!((um - 8.677).abs() < 3e-3, "u_max(0.1) = {um}");
    assert!(t.max_suction(0.0, 1.0).unwrap().is_infinite());
    // At the top a bridge exists, just above it none.
    assert!(t.at_pressure(um, 0.1, 1.0).unwrap().is_some());
    assert!(t
        .at_pressure(um * (1.0 + 1e-9), 0.1, 1.0)
        .unwrap()
        .is_none());
    // §3.1: at u = 9.5 the stable bridge exists only up to S* ≈ 0.094.
    let (mut lo, mut hi) = (0.05, 0.15);
    for _ in 0..40 {
        let m = 0.5 * (lo + hi);
        if t.max_suction(m, 1.0).unwrap() >= 9.5 {
            lo = m;
        } else {
            hi = m;
        }
    }
    assert!((lo - 0.094).abs() < 1e-3, "S*(9.5) = {lo}");
    assert!(t.at_pressure(9.5, lo - 1e-4, 1.0).unwrap().is_some());
    assert!(t.at_pressure(9.5, lo + 1e-4, 1.0).unwrap().is_none());
    // u_max falls as the gap opens.
    let mut prev = f64::INFINITY;
    for k in 1..30 {
        let u = t.max_suction(0.01 * k as f64, 0.8).unwrap();
        assert!(u < prev, "u_max not decreasing at S = {}", 0.01 * k as f64);
        prev = u;
    }
}

#[test]
fn pressure_lookup_against_direct_solves() {
    // Independent answer: the direct Young–Laplace bridge of the returned volume has the
    // requested suction, and a 5 % larger one a lower suction (the stable branch, dV/du < 0).
    let t = table();
    for &(u, s, r) in &[
        (9.5, 0.05, 1.0),
        (9.5, 0.09, 1.0),
        (20.0, 0.02, 0.8),
        (3.0, 0.1, 0.9),
        (100.0, 0.005, 1.0),
        (5.0, 0.05, 0.65),
        (0.6, 0.0, 1.0),
    ] {
        let b = t.at_pressure(u, s, r).unwrap().unwrap();
        let d = solve(b.volume, s, r, TH);
        assert!(
            (d.pressure + u).abs() < 2e-3 * u,
            "u = {u}, S = {s}, r = {r}: direct ΔP {} at V {}",
            d.pressure,
            b.volume
        );
        assert!((d.delta1 - b.delta1).abs().to_degrees() < 0.02);
        assert!((d.delta2 - b.delta2).abs().to_degrees() < 0.02);
        assert!((d.force / b.force - 1.0).abs() < 2e-3);
        let bigger = solve(1.05 * b.volume, s, r, TH);
        assert!(
            -bigger.pressure < u,
            "not the stable branch at u = {u}, S = {s}"
        );
    }
}

#[test]
fn pressure_lookup_is_monotone_continuous_and_consistent() {
    let t = table();
    for &(s, r) in &[
        (0.0, 1.0),
        (0.02, 1.0),
        (0.1, 1.0),
        (0.05, 0.85),
        (0.2, 0.9),
    ] {
        let top = t.max_suction(s, r).unwrap().min(300.0);
        let n = 300;
        let mut prev: Option<f64> = None;
        for k in 0..=n {
            // u from 0.4 (the cluster's lower bracket) to just below the top, geometric.
            let u = 0.4 * libm::pow(0.9999 * top / 0.4, k as f64 / n as f64);
            let b = t.at_pressure(u, s, r).unwrap().unwrap();
            let l = t
                .lookup(s, b.volume, r, BeyondFold::Ruptured)
                .unwrap()
                .unwrap();
            assert!((l.pressure + u).abs() < 1e-9 * u, "lookup(V_lb) returns −u");
            if let Some(p) = prev {
                assert!(b.volume <= p, "V_lb increases at u = {u}, S = {s}, r = {r}");
                // No jumps: the steps are 1.7 % in u; V − V_top ∝ √(u_max − u) near the top.
                if u < 0.8 * top {
                    assert!(libm::log(p / b.volume) < 0.1, "jump at u = {u}, S = {s}");
                }
            }
            prev = Some(b.volume);
        }
        if s > 0.0 {
            // Continuous up to the top.
            let um = t.max_suction(s, r).unwrap();
            let a = t.at_pressure(um, s, r).unwrap().unwrap().volume;
            let b = t
                .at_pressure(um * (1.0 - 1e-8), s, r)
                .unwrap()
                .unwrap()
                .volume;
            assert!(b >= a && b / a - 1.0 < 1e-2, "top: {a} vs {b}");
        }
    }
}

#[test]
fn pressure_lookup_bad_input() {
    let t = table();
    assert!(matches!(
        t.at_pressure(f64::NAN, 0.0, 1.0),
        Err(BridgeError::InvalidSuction(_))
    ));
    assert!(matches!(
        t.at_pressure(5.0, -0.1, 1.0),
        Err(BridgeError::InvalidGap(_))
    ));
    assert!(matches!(
        t.at_pressure(5.0, 0.0, 0.3),
        Err(BridgeError::OutsideTable { .. })
    ));
    assert!(matches!(
        t.max_suction(f64::INFINITY, 1.0),
        Err(BridgeError::InvalidGap(_))
    ));
}

#[test]
fn edge_rule_below_the_table() {
    // Below v_min the scaled values (u√V, δ/V^¼, F/F_Willett, S_f/V^⅓) are held at the edge:
    // continuous at v_min, and close to the direct solve a decade below.
    let t = table();
    let g = t.grid();
    for s_rel in [0.0, 0.3, 0.8] {
        let sf = t.rupture_gap(g.v_min, 1.0).unwrap();
        let a = t
            .lookup(
                s_rel * sf,
                g.v_min * (1.0 + 1e-9),
                1.0,
                BeyondFold::Ruptured,
            )
            .unwrap()
            .unwrap();
        let b = t
            .lookup(
                s_rel * sf,
                g.v_min * (1.0 - 1e-9),
                1.0,
                BeyondFold::Ruptured,
            )
            .unwrap()
            .unwrap();
        assert!(!a.extrapolated && b.extrapolated);
        assert!((a.force / b.force - 1.0).abs() < 1e-8);
        assert!((a.pressure / b.pressure - 1.0).abs() < 1e-8);
        assert!((a.delta1 / b.delta1 - 1.0).abs() < 1e-8);
    }
    let v = 1e-8;
    for s_rel in [0.0, 0.5] {
        let br = yl::stable_branch(v, 1.0, TH, &Options::default()).unwrap();
        let s = s_rel * br.fold.gap;
        let d = yl::solve_on_branch(s, &br, &Options::default())
            .unwrap()
            .unwrap();
        let l = t.lookup(s, v, 1.0, BeyondFold::Ruptured).unwrap().unwrap();
        println!(
            "V = 1e-8, S/S_f = {s_rel}: F {} vs {}, ΔP {} vs {}, fold {} vs {}",
            l.force,
            d.force,
            l.pressure,
            d.pressure,
            t.rupture_gap(v, 1.0).unwrap(),
            br.fold.gap
        );
        // Measured: F 0.3 % / 1.6 %, ΔP 0.8 % / 46 % (at S/S_f = 0 / 0.5), fold 1e-4: the
        // rule is a continuation, not an accurate law, away from contact.
        let (ef, ep) = if s_rel == 0.0 {
            (0.005, 0.01)
        } else {
            (0.03, 0.6)
        };
        assert!((l.force / d.force - 1.0).abs() < ef);
        assert!((l.pressure / d.pressure - 1.0).abs() < ep);
        assert!((t.rupture_gap(v, 1.0).unwrap() / br.fold.gap - 1.0).abs() < 1e-3);
    }
    // The pressure lookup continues below the table the same way.
    let b = t.at_pressure(2e4, 0.0, 1.0).unwrap().unwrap();
    assert!(b.volume < g.v_min && b.extrapolated);
    let l = t
        .lookup(0.0, b.volume, 1.0, BeyondFold::Ruptured)
        .unwrap()
        .unwrap();
    assert!((l.pressure + 2e4).abs() < 1e-9 * 2e4);
}

#[test]
fn table_covers_the_run_range_at_equal_radii() {
    // The default table reaches V = 1e-7 … 0.5 R1³ (a seeded bridge below the old 1e-5 edge
    // used to abort a run); spot checks against direct solves at both ends and in between.
    let t = table();
    assert!(t.grid().v_min <= 1e-7 && t.grid().v_max >= 0.5);
    for &(v, s_rel) in &[(1.3e-7, 0.4), (2e-6, 0.1), (0.3, 0.5), (0.45, 0.9)] {
        let br = yl::stable_branch(v, 1.0, TH, &Options::default()).unwrap();
        let s = s_rel * br.fold.gap;
        let d = yl::solve_on_branch(s, &br, &Options::default())
            .unwrap()
            .unwrap();
        let l = t.lookup(s, v, 1.0, BeyondFold::Ruptured).unwrap().unwrap();
        assert!((l.force / d.force - 1.0).abs() < 2e-3, "F at V = {v}");
        assert!(
            (l.pressure - d.pressure).abs() < 2e-3 * d.pressure.abs().max(1.0),
            "ΔP at V = {v}"
        );
    }
}

/// A branch traced from contact to the fold, with the checks every branch must pass: the contact
/// bridge at S = 0, an open fold at the branch's volume, the three force methods agreeing.
fn checked_branch(th: f64, r: f64, v: f64) -> yl::StableBranch {
    let case = format!("θ = {th}°, r = {r}, V = {v}");
    let br = yl::stable_branch(v, r, f64::to_radians(th), &Options::default())
        .unwrap_or_else(|e| panic!("{case}: {e}"));
    assert!(
        br.contact.gap.abs() < 1e-9,
        "{case}: contact S {}",
        br.contact.gap
    );
    assert!(br.fold.gap > 0.0, "{case}");
    let f = br.fold.shot;
    assert!(
        (f.volume / v - 1.0).abs() < 1e-9,
        "{case}: fold V {}",
        f.volume
    );
    assert!(
        f.force_discrepancy() < 1e-6,
        "{case}: {}",
        f.force_discrepancy()
    );
    br
}

#[test]
fn solver_domain_contact_angles_and_ratios() {
    // θ = 0–40°, r = 0.2–1, V = 1e-5 … 0.1: every branch is traced from contact to the fold
    // (≈ 8 s in release). Before the solver's charts, r = 0.2 failed at V = 0.1 (and at 0.01
    // for θ ≥ 30°), r = 0.5 at V = 0.1 for θ ≥ 35°, and contacts past sphere 2's equator were
    // rejected.
    let mut past_equator = Vec::new();
    for th in [0.0, 10.0, 20.0, 25.0, 30.0, 35.0, 40.0] {
        for r in [0.2, 0.5, 0.999, 0.9999, 1.0] {
            for v in [1e-5, 3e-5, 1e-3, 0.01, 0.1] {
                let br = checked_branch(th, r, v);
                if br.contact.delta2 > FRAC_PI_2 {
                    past_equator.push((th, r, v));
                }
            }
        }
    }
    // r = 0.2 at V = 0.1 wets sphere 2 past its equator at contact (δ2 = 102–110°), at every θ.
    assert_eq!(past_equator.len(), 7, "{past_equator:?}");
    assert!(past_equator.iter().all(|&(_, r, v)| r == 0.2 && v == 0.1));
    // Large bridges at θ = 5° up to V = 0.5 (r = 0.5 at V = 0.5: δ2 = 92° at contact).
    for r in [0.5, 0.6, 0.7] {
        for v in [0.13, 0.2, 0.3, 0.4, 0.5] {
            let br = checked_branch(5.0, r, v);
            assert_eq!(br.contact.delta2 > FRAC_PI_2, r == 0.5 && v == 0.5);
        }
    }
    // θ = 0, equal spheres, V = 1e-7: the contact lies within a fraction of a step of ψ = 90°.
    checked_branch(0.0, 1.0, 1e-7);
}

/// The meridian of `sh` integrated again, independently of the solver: as a graph ρ(z),
/// ρ'' = (1 + ρ'²)/ρ + u(1 + ρ'²)^{3/2}, by RK4 in z with `n` steps from sphere 1's contact line
/// (ρ = sin δ1, ρ' = tan(δ1 + θ − 90°)) to the z of sphere 2's. Returns ρ and ψ there, the volume
/// π∫ρ² dz − caps, the largest deviation of the first integral ρ cos ψ + (u/2)ρ² from the
/// contact-line force F*, and the meridian's smallest clearance from the two spheres (distance
/// to a centre minus the radius, over the interior points).
fn meridian_by_quadrature(
    sh: &yl::Shot,
    r: f64,
    theta: f64,
    n: usize,
) -> (f64, f64, f64, f64, f64) {
    use libm::{atan, cos, sin, sqrt, tan};
    let u = sh.u;
    let zc2 = 1.0 + r + sh.gap;
    let (z1, z2) = (cos(sh.delta1), zc2 - r * cos(sh.delta2));
    let f = |y: [f64; 3]| {
        let q = 1.0 + y[1] * y[1];
        [y[1], q / y[0] + u * q * sqrt(q), y[0] * y[0]]
    };
    let first_integral = |y: [f64; 3]| y[0] / sqrt(1.0 + y[1] * y[1]) + 0.5 * u * y[0] * y[0];
    let clearance = |z: f64, rho: f64| {
        (sqrt(z * z + rho * rho) - 1.0).min(sqrt((z - zc2) * (z - zc2) + rho * rho) - r)
    };
    let h = (z2 - z1) / n as f64;
    let mut y = [sin(sh.delta1), tan(sh.delta1 + theta - FRAC_PI_2), 0.0];
    let (mut dev, mut clear): (f64, f64) = (0.0, f64::INFINITY);
    for i in 0..n {
        let add =
            |a: [f64; 3], k: [f64; 3], c: f64| [a[0] + c * k[0], a[1] + c * k[1], a[2] + c * k[2]];
        let k1 = f(y);
        let k2 = f(add(y, k1, 0.5 * h));
        let k3 = f(add(y, k2, 0.5 * h));
        let k4 = f(add(y, k3, h));
        for j in 0..3 {
            y[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        dev = dev.max((first_integral(y) - sh.force_contact1).abs());
        if i + 1 < n {
            clear = clear.min(clearance(z1 + (i + 1) as f64 * h, y[0]));
        }
    }
    let cap = |rad: f64, d: f64| PI * rad.powi(3) * (1.0 - cos(d)).powi(2) * (2.0 + cos(d)) / 3.0;
    let volume = PI * y[2] - cap(1.0, sh.delta1) - cap(r, sh.delta2);
    (y[0], atan(y[1]), volume, dev, clear)
}

#[test]
fn past_equator_bridges_independent_checks() {
    for &(th, r, v) in &[(5.0, 0.5, 0.5), (20.0, 0.2, 0.1), (40.0, 0.2, 0.1)] {
        let theta = f64::to_radians(th);
        let br = yl::stable_branch(v, r, theta, &Options::default()).unwrap();
        // A bridge past the equator with an open gap: 1 % of the way to the fold.
        let s = 0.01 * br.fold.gap;
        for sh in [
            br.contact,
            yl::shot_on_branch(s, &br, &Options::default())
                .unwrap()
                .unwrap(),
        ] {
            let case = format!("θ = {th}°, r = {r}, V = {v}, S = {}", sh.gap);
            assert!(
                sh.delta2 > FRAC_PI_2,
                "{case}: δ2 = {}",
                sh.delta2.to_degrees()
            );
            // The same meridian by quadrature as a graph ρ(z) ends on sphere 2 at the contact
            // angle, holds the same volume, keeps its first integral (the force) and stays out of
            // both spheres: sphere 2 does not cut the meridian traced before the contact.
            let (rho2, psi2, vol, dev, clear) = meridian_by_quadrature(&sh, r, theta, 20_000);
            assert!(
                (rho2 - r * libm::sin(sh.delta2)).abs() < 1e-8,
                "{case}: ρ2 {rho2}"
            );
            assert!(
                (psi2 - (FRAC_PI_2 - theta - sh.delta2)).abs() < 1e-7,
                "{case}: ψ2 {psi2}"
            );
            assert!((vol / v - 1.0).abs() < 1e-8, "{case}: V {vol}");
            assert!(
                dev < 1e-8 * sh.force_contact1.abs(),
                "{case}: first integral {dev}"
            );
            assert!(clear > 0.0, "{case}: clearance {clear}");
        }
        // Twice the RK4 steps: the same branch to 1e-8.
        let fine = yl::stable_branch(
            v,
            r,
            theta,
            &Options {
                steps: 128,
                ..Options::default()
            },
        )
        .unwrap();
        assert!((fine.contact.delta2 / br.contact.delta2 - 1.0).abs() < 1e-8);
        assert!((fine.contact.u - br.contact.u).abs() < 1e-8 * br.contact.u.abs().max(1.0));
        assert!((fine.fold.gap / br.fold.gap - 1.0).abs() < 1e-8);
        // Near the fold the bridge has a neck again: gorge and contact-line forces agree.
        let b = yl::solve_on_branch(0.9 * br.fold.gap, &br, &Options::default())
            .unwrap()
            .unwrap();
        let g = b.force_gorge.expect("neck");
        assert!(
            ((g - b.force) / b.force).abs() < 1e-8,
            "gorge {g} vs {}",
            b.force
        );
        assert!(b.delta2 < FRAC_PI_2);
    }
}

#[test]
fn catenoid_shot_from_sphere_2_past_its_equator() {
    // θ = 0, u = 0: the meridian is a catenoid ρ = a cosh t, z = z0 + a t, tan ψ = sinh t, with
    // ρ cos ψ = a. Shot from sphere 2 (radius r) at δ2 > 90°: ψ2 = δ2 − 90°, a = r sin²δ2; it
    // meets sphere 1 (θ = 0: ρ = cos ψ) where cosh t = 1/√a, with cos δ1 = sin ψ = tanh t. (Such a
    // catenoid overlaps the spheres, S < 0, so it is no physical bridge; the shot's geometry,
    // volume and forces are those of the closed form all the same.)
    use libm::{acosh, asinh, atan, cos, sin, sinh, sqrt, tan, tanh};
    let chart = yl::Chart {
        start: yl::Start::Sphere2,
        root: yl::Root::Rising,
    };
    for (r, d2deg) in [(0.5, 100.0), (0.8, 120.0), (0.3, 95.0)] {
        let d2 = f64::to_radians(d2deg);
        let sh = yl::shoot_in(chart, 0.0, d2, r, 0.0, 64).unwrap();
        let a = r * sin(d2) * sin(d2);
        let t2 = asinh(tan(d2 - FRAC_PI_2));
        let t1 = acosh(1.0 / sqrt(a));
        let d1 = FRAC_PI_2 - atan(sinh(t1));
        let gap = r * cos(d2) + a * (t1 - t2) + tanh(t1) - r - 1.0;
        let w = |t: f64| t / 2.0 + libm::sinh(2.0 * t) / 4.0;
        let cap =
            |rad: f64, d: f64| PI * rad.powi(3) * (1.0 - cos(d)).powi(2) * (2.0 + cos(d)) / 3.0;
        let vol = PI * a.powi(3) * (w(t1) - w(t2)) - cap(r, d2) - cap(1.0, d1);
        let case = format!("r = {r}, δ2 = {d2deg}°");
        assert!(
            (sh.delta1 - d1).abs() < 1e-9,
            "{case}: δ1 {} vs {d1}",
            sh.delta1
        );
        assert!((sh.gap - gap).abs() < 1e-9, "{case}: S {} vs {gap}", sh.gap);
        assert!(
            (sh.volume - vol).abs() < 1e-8 * vol.abs(),
            "{case}: V {} vs {vol}",
            sh.volume
        );
        assert!((sh.force_contact1 - a).abs() < 1e-9 && (sh.force_contact2 - a).abs() < 1e-9);
        assert!(
            sh.neck_radius.is_none(),
            "{case}: the neck is behind sphere 2"
        );
    }
}

#[test]
fn cli_answers_a_bridge_past_the_equator() {
    // r = 0.2, V = 0.1, θ = 20°: δ2 = 105° at contact.
    let v = compute(&args(0.1, 0.0, 0.2, 20.0)).unwrap();
    assert_eq!(v["exists"], true);
    assert!(v["half_angles_deg"][1].as_f64().unwrap() > 90.0);
    let fold = v["rupture_gap"].as_f64().unwrap();
    assert!(fold > 0.3, "{fold}");
    let mid = compute(&args(0.1, 0.5 * fold, 0.2, 20.0)).unwrap();
    assert_eq!(mid["exists"], true);
    let d = solve(0.1, 0.5 * fold, 0.2, f64::to_radians(20.0));
    assert_eq!(mid["force"].as_f64().unwrap(), d.force);
}
