//! The natural-map residual (step::solid::residual): exact values on hand cases, zero at the
//! exact local solve in every regime, and small only when the solve converged.
mod common;

use common::*;
use wetgran::scenario::{build_world, Scenario};
use wetgran::step::solid::local::{apply, relative_velocity, solve};
use wetgran::step::solid::residual::{contact_residual, natural_residual};
use wetgran::step::solid::{Body, Row};
use wetgran::step::Workspace;

fn row(n: [f64; 3], p: [f64; 3], mu: f64, inv_wn: f64) -> Row {
    Row {
        a: 0,
        b: 1,
        n,
        bias: 0.0,
        inv_wn,
        inv_wt: inv_wn,
        mu,
        coh: 0.0,
        p,
    }
}

fn body(v: [f64; 3]) -> Body {
    Body {
        v,
        ..Default::default()
    }
}

/// Test-local random numbers (xorshift64).
struct Xorshift(u64);

impl Xorshift {
    fn uni(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in (−s, s).
    fn g(&mut self, s: f64) -> f64 {
        s * (2.0 * self.uni() - 1.0)
    }
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Hand-computed residuals. Open and approaching: F = −ρ u_n n. Sticking impulse inside the
/// cone but slipping: F = (μ|u_t| ρ) n + ρ u_t.
#[test]
fn hand_cases() {
    let z = [0.0, 0.0, 1.0];
    let r = row(z, [0.0; 3], 0.3, 0.5);
    let f = contact_residual(&r, &body([0.0; 3]), &body([0.0, 0.0, -1.0]));
    assert_eq!(f, [0.0, 0.0, -0.5]);
    // Separating and open: lawful.
    let f = contact_residual(&r, &body([0.0; 3]), &body([0.3, 0.0, 1.0]));
    assert_eq!(f, [0.0; 3]);
    // P = (0.1, 0, 1), u = (0.2, 0, 0), ρ = 1: x = (−0.1, 0, 0.94) is inside the cone, so
    // F = r̃ − x = (0.2, 0, 0.06).
    let r = row(z, [0.1, 0.0, 1.0], 0.3, 1.0);
    let f = contact_residual(&r, &body([0.0; 3]), &body([0.2, 0.0, 0.0]));
    let want = [0.2, 0.0, 0.06];
    assert!((0..3).all(|k| (f[k] - want[k]).abs() < 1e-15), "{f:?}");
    // Sliding at the cone with the slip opposite to friction: lawful. P_t = −μ P_n along x,
    // u_t = +0.5 x, u_n = 0.
    let r = row(z, [-0.3, 0.0, 1.0], 0.3, 1.0);
    let f = contact_residual(&r, &body([0.0; 3]), &body([0.5, 0.0, 0.0]));
    assert!(norm(f) < 1e-15, "{f:?}");
    // The same sliding impulse but slip along friction: unlawful.
    let f = contact_residual(&r, &body([0.0; 3]), &body([-0.5, 0.0, 0.0]));
    assert!(norm(f) > 0.1, "{f:?}");
}

/// After the exact local solve of a lone contact the law holds: F = 0 to round-off, for open,
/// sticking and sliding outcomes, with cohesion and a gap bias.
#[test]
fn zero_after_the_exact_local_solve() {
    let mut rng = Xorshift(0x1234_5678_9abc_def0);
    let mut regimes = [0u32; 3];
    for _ in 0..20_000 {
        let n = {
            let v = [rng.g(1.0), rng.g(1.0), rng.g(1.0)];
            let l = norm(v);
            [v[0] / l, v[1] / l, v[2] / l]
        };
        let mut ba = Body {
            v: [rng.g(1.0), rng.g(1.0), rng.g(1.0)],
            s: [rng.g(1.0), rng.g(1.0), rng.g(1.0)],
            im: 0.5 + rng.uni(),
            irot: 1.0 + rng.uni(),
        };
        let mut bb = Body {
            v: [rng.g(1.0), rng.g(1.0), rng.g(1.0)],
            s: [rng.g(1.0), rng.g(1.0), rng.g(1.0)],
            im: 0.5 + rng.uni(),
            irot: 1.0 + rng.uni(),
        };
        let wn = ba.im + bb.im;
        let wt = wn + ba.irot + bb.irot;
        let coh = if rng.uni() < 0.3 {
            0.2 * rng.uni()
        } else {
            0.0
        };
        let mut r = Row {
            a: 0,
            b: 1,
            n,
            bias: rng.g(0.5),
            inv_wn: 1.0 / wn,
            inv_wt: 1.0 / wt,
            mu: [0.0, 0.3, 1.0][(rng.uni() * 3.0) as usize % 3],
            coh,
            p: [0.0; 3],
        };
        // An admissible start: P̃_n ≥ 0 and inside the cone.
        let pn = rng.uni() - coh;
        let t = [rng.g(0.2), rng.g(0.2), rng.g(0.2)];
        let tn = t[0] * n[0] + t[1] * n[1] + t[2] * n[2];
        let t = [t[0] - tn * n[0], t[1] - tn * n[1], t[2] - tn * n[2]];
        let s = (r.mu * (pn + coh) / norm(t).max(1e-300)).min(1.0);
        r.p = [
            pn * n[0] + s * t[0],
            pn * n[1] + s * t[1],
            pn * n[2] + s * t[2],
        ];
        apply(&mut ba, &mut bb, n, r.p);
        let u = relative_velocity(&ba, &bb, n);
        let new = solve(&r, u, 1.0);
        let dp = [new[0] - r.p[0], new[1] - r.p[1], new[2] - r.p[2]];
        apply(&mut ba, &mut bb, n, dp);
        r.p = new;
        let f = contact_residual(&r, &ba, &bb);
        let scale = norm(new) + coh + r.inv_wn * norm(relative_velocity(&ba, &bb, n)) + 1.0;
        assert!(norm(f) < 1e-12 * scale, "F = {f:?} for {r:?}");
        let pn = new[0] * n[0] + new[1] * n[1] + new[2] * n[2] + coh;
        let pt = norm([
            new[0] - (pn - coh) * n[0],
            new[1] - (pn - coh) * n[1],
            new[2] - (pn - coh) * n[2],
        ]);
        let k = if pn <= 1e-14 {
            0
        } else if pt >= r.mu * pn * (1.0 - 1e-12) {
            1
        } else {
            2
        };
        regimes[k] += 1;
    }
    assert!(
        regimes.iter().all(|&c| c > 1000),
        "open / slide / stick: {regimes:?}"
    );
}

/// On a dense packing the residual of a tightly converged solve is tiny and that of a
/// three-sweep solve is not: it measures convergence, whatever the stopping rule said.
#[test]
fn small_only_when_converged() {
    let sc = Scenario::load(std::path::Path::new("scenarios/triaxial_small_dry.toml")).unwrap();
    let mut w = build_world(&sc).unwrap();
    let p = sc.params();
    let mut ws = Default::default();
    // 400 compaction steps: a dense packing of 150 grains between the stress walls.
    advance(&mut w, &p, &mut ws, 400);
    // The next step from the same state, solved tightly and with three sweeps.
    let residual = |edit: &dyn Fn(&mut wetgran::params::SolverParams)| {
        let mut p = p.clone();
        edit(&mut p.solver);
        let (mut w, mut ws) = (w.clone(), Workspace::default());
        advance(&mut w, &p, &mut ws, 1);
        (natural_residual(&ws.solid), ws.stats.solve)
    };
    let (tight, rep) = residual(&|s| {
        s.tolerance = 1e-13;
        s.max_norm_tolerance = 1e-11;
        s.max_sweeps = 200_000;
    });
    assert!(rep.converged && rep.contacts > 100, "{rep:?}");
    let (loose, rep3) = residual(&|s| {
        s.tolerance = 1e-13;
        s.max_sweeps = 3;
        s.min_sweeps = 1;
        s.check_interval = 1;
    });
    assert!(!rep3.converged);
    println!(
        "tight {tight:?} ({} sweeps), 3 sweeps {loose:?}",
        rep.sweeps
    );
    assert!(tight.relative < 1e-10 && tight.max < 1e-8, "{tight:?}");
    assert!(loose.relative > 1e-4, "{loose:?}");
    assert!(loose.relative > 1e5 * tight.relative);
}
