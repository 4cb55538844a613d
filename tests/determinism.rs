//! The determinism contract (DESIGN.md §4): same scenario ⇒ same bytes at every step; a run
//! resumed from a checkpoint at any step k equals the uninterrupted run byte for byte.

mod common;
use common::*;
use wetgran::diag::world_digest;
use wetgran::io::checkpoint;

fn digests(steps: u64) -> Vec<[u8; 32]> {
    let (mut w, p, mut ws) = setup(SMALL_POUR);
    let mut out = vec![world_digest(&w)];
    for _ in 0..steps {
        wetgran::step::step(&mut w, &p, &mut ws).unwrap();
        out.push(world_digest(&w));
    }
    out
}

#[test]
fn same_scenario_gives_identical_state_at_every_step() {
    let a = digests(300);
    let b = digests(300);
    assert_eq!(a, b);
    // And the state really evolves (a frozen state would pass trivially).
    assert_ne!(a[0], a[300]);
    assert_ne!(a[150], a[300]);
}

#[test]
fn resume_at_any_step_is_byte_identical() {
    let reference = digests(300);
    let (_, p, _) = setup(SMALL_POUR);
    for k in [0u64, 1, 37, 149, 150, 151, 263] {
        let (mut w, _, mut ws) = setup(SMALL_POUR);
        common::advance(&mut w, &p, &mut ws, k);
        let header = checkpoint::header_for(&w, "small-pour", "h", "x");
        let bytes = checkpoint::encode(&header, &w, "toml");
        // The workspace is dropped: a resumed run starts with fresh scratch space.
        let ck = checkpoint::decode(&bytes, "mem").unwrap();
        let mut w2 = ck.world;
        assert_eq!(world_digest(&w2), reference[k as usize]);
        let mut ws2 = wetgran::step::Workspace::default();
        for s in k..300 {
            wetgran::step::step(&mut w2, &p, &mut ws2).unwrap();
            assert_eq!(
                world_digest(&w2),
                reference[s as usize + 1],
                "resumed at {k}, step {s}"
            );
        }
    }
}

#[test]
fn runner_resume_matches_uninterrupted_run() {
    let dir = temp_dir("runner-resume");
    let sc = wetgran::scenario::Scenario::parse(SMALL_POUR, "small").unwrap();
    let full = wetgran::run::Runner::new(sc.clone(), &dir.join("full"))
        .unwrap()
        .run(&Default::default())
        .unwrap();
    assert!(full.finished);
    assert_eq!(full.final_step, 300);
    let part = wetgran::run::Runner::new(sc, &dir.join("part"))
        .unwrap()
        .run(&wetgran::run::RunOptions {
            until_step: Some(120),
            progress: false,
        })
        .unwrap();
    assert!(!part.finished);
    let ck = dir.join("part/checkpoints/ckpt_0000000120.wgc");
    assert!(ck.exists());
    // Resume into the same folder: the series is cut back and continued.
    let resumed = wetgran::run::Runner::resume(&ck, &dir.join("part"))
        .unwrap()
        .run(&Default::default())
        .unwrap();
    assert_eq!(resumed.final_digest, full.final_digest);
    let a = std::fs::read_to_string(dir.join("full/series.csv")).unwrap();
    let b = std::fs::read_to_string(dir.join("part/series.csv")).unwrap();
    assert_eq!(a, b, "resumed series must equal the uninterrupted one");
    // Every scheduled checkpoint of both runs has the same bytes.
    for name in [
        "ckpt_0000000100.wgc",
        "ckpt_0000000200.wgc",
        "phase_0_pour.wgc",
        "final.wgc",
    ] {
        let x = std::fs::read(dir.join("full/checkpoints").join(name)).unwrap();
        let y = std::fs::read(dir.join("part/checkpoints").join(name)).unwrap();
        assert_eq!(x, y, "{name}");
    }
}

/// A world that carries a pore network refreshes it every step and still resumes byte for
/// byte: the topology and eligibility are saved with the state, the geometry is derived and
/// follows the grains; after a load it is rebuilt, and where the liquid reads it (the region)
/// it has the uninterrupted run's bits.
#[test]
fn resume_with_a_pore_network_is_byte_identical() {
    let (mut w, p, mut ws) = setup(SMALL_POUR);
    assert!(w.liquid.is_none(), "a dry scene builds no pore network");
    common::advance(&mut w, &p, &mut ws, 5);
    assert!(
        ws.stats.network.is_none() && ws.pores.network().is_none(),
        "and the liquid stage does nothing"
    );
    attach_network(&mut w);
    let cells0 = wetgran::geometry::pore::PoreNetwork::on_shared(
        network(&w).topology().clone(),
        None,
        &w.particles.pos,
        &w.particles.radius,
    )
    .unwrap()
    .cells()
    .volume
    .clone();
    let mut reference = Vec::new();
    let mut w_ref = w.clone();
    let mut ws_ref = wetgran::step::Workspace::default();
    for _ in 0..60 {
        wetgran::step::step(&mut w_ref, &p, &mut ws_ref).unwrap();
        reference.push(world_digest(&w_ref));
    }
    assert!(ws_ref.stats.network.is_some());
    assert_ne!(
        ws_ref.pores.network().unwrap().cells().volume,
        cells0,
        "geometry must follow the grains"
    );
    let mut ws2 = wetgran::step::Workspace::default();
    for _ in 0..25 {
        wetgran::step::step(&mut w, &p, &mut ws2).unwrap();
    }
    let bytes = checkpoint::encode(&checkpoint::header_for(&w, "n", "h", "x"), &w, "t");
    let mut w3 = checkpoint::decode(&bytes, "mem").unwrap().world;
    let mut ws3 = wetgran::step::Workspace::default();
    for (k, expected) in reference.iter().enumerate().skip(25) {
        wetgran::step::step(&mut w3, &p, &mut ws3).unwrap();
        assert_eq!(&world_digest(&w3), expected, "step {k}");
    }
    let (a, b) = (
        ws_ref.pores.network().unwrap(),
        ws3.pores.network().unwrap(),
    );
    assert_eq!(a.vertex_eligible(), b.vertex_eligible());
    let (ca, cb) = (a.cells(), b.cells());
    let region: Vec<usize> = (0..ca.eligible.len()).filter(|&c| ca.eligible[c]).collect();
    assert!(!region.is_empty());
    for c in region {
        assert_eq!(
            ca.pore_volume[c].to_bits(),
            cb.pore_volume[c].to_bits(),
            "cell {c}"
        );
    }
}

/// The liquid stage refreshes the network's liquid region for the world's walls: after every
/// step of a pressed pour (the lid moves, so grains cross the exclusion distance), the
/// eligibility is that of the walls at 2 R_max and every eligible cell, face and edge holds the
/// bits a full refresh of the same topology gives it; the elements next to the walls are left
/// out.
#[test]
fn liquid_stage_refreshes_the_region_for_the_walls() {
    use wetgran::geometry::pore::{WallExclusion, WallPlane};
    let (mut w, p, mut ws) = setup(SMALL_POUR);
    common::advance(&mut w, &p, &mut ws, 140);
    attach_network(&mut w);
    let r_max = w.particles.radius.iter().fold(0.0, |m: f64, &r| m.max(r));
    let (mut changed_eligibility, mut outside_stale) = (0, 0);
    let mut last_eligible: Option<Vec<bool>> = None;
    for k in 0..30 {
        wetgran::step::step(&mut w, &p, &mut ws).unwrap();
        let net = ws.pores.network().unwrap();
        let planes: Vec<WallPlane> = w
            .walls
            .iter()
            .map(|wl| WallPlane::new([wl.normal.x, wl.normal.y, wl.normal.z], wl.offset).unwrap())
            .collect();
        let mut full = net.clone();
        full.update_eligibility(&w.particles.pos, &planes, WallExclusion::for_radius(r_max))
            .unwrap();
        full.refresh(
            &w.particles.pos,
            &w.particles.radius,
            wetgran::geometry::pore::RefreshScope::All,
        )
        .unwrap();
        assert_eq!(full.vertex_eligible(), net.vertex_eligible(), "step {k}");
        let ce = &net.cells().eligible;
        let n_el = ce.iter().filter(|&&e| e).count();
        assert!(
            n_el > 0 && n_el < ce.len(),
            "step {k}: {n_el} of {} eligible",
            ce.len()
        );
        let (a, b) = (full.cells(), net.cells());
        for c in (0..ce.len()).filter(|&c| ce[c]) {
            let same = |x: f64, y: f64| x.to_bits() == y.to_bits();
            assert!(
                same(a.volume[c], b.volume[c])
                    && same(a.pore_volume[c], b.pore_volume[c])
                    && same(a.circumradius[c], b.circumradius[c])
                    && a.flags[c] == b.flags[c],
                "step {k}, cell {c}"
            );
        }
        let (fa, fb) = (full.faces(), net.faces());
        for f in (0..fb.eligible.len()).filter(|&f| fb.eligible[f]) {
            assert!(
                fa.area[f].to_bits() == fb.area[f].to_bits()
                    && fa.throat_radius[f].to_bits() == fb.throat_radius[f].to_bits()
                    && fa.flags[f] == fb.flags[f],
                "step {k}, face {f}"
            );
        }
        let (ea, eb) = (full.edges(), net.edges());
        for e in (0..eb.eligible.len()).filter(|&e| eb.eligible[e]) {
            assert_eq!(
                ea.gap[e].to_bits(),
                eb.gap[e].to_bits(),
                "step {k}, edge {e}"
            );
        }
        assert_eq!(full.eligible_defects(), net.eligible_defects(), "step {k}");
        assert_eq!(ws.stats.network, Some(net.last_refresh()));
        let region = net.region_size();
        assert!((region.cells as usize) < net.topology().num_cells());
        // Cells with fewer than three eligible vertices are outside the region: not refreshed,
        // so while the grains move they lag the full refresh.
        let ve = net.vertex_eligible();
        let topo = net.topology();
        outside_stale += (0..ce.len())
            .filter(|&c| topo.cells[c].iter().filter(|&&v| ve[v as usize]).count() < 3)
            .filter(|&c| a.volume[c].to_bits() != b.volume[c].to_bits())
            .count();
        if let Some(prev) = &last_eligible {
            changed_eligibility += usize::from(prev.as_slice() != net.vertex_eligible());
        }
        last_eligible = Some(net.vertex_eligible().to_vec());
    }
    assert!(
        changed_eligibility > 0,
        "the lid must move some grain across the exclusion distance"
    );
    assert!(outside_stale > 0, "the stage refreshes the region only");
}

/// Any thread count gives the same bytes (DESIGN.md §4): the coloured sweep on 1, 2 and 3
/// threads, with a stress-controlled wall pressing a frictional pile, equals itself at every
/// step, and hits the sweep cap often enough that the convergence sums decide the sweep count.
#[test]
fn thread_count_does_not_change_the_state() {
    for accel in ["none", "nesterov"] {
        let toml = SMALL_POUR.replace(
            "max_sweeps = 300",
            &format!("max_sweeps = 300\norder = \"coloured\"\nacceleration = \"{accel}\""),
        );
        threads_agree(&toml, accel);
    }
}

fn threads_agree(toml: &str, label: &str) {
    let run = |threads: u32| {
        let (mut w, mut p, mut ws) = setup(toml);
        p.threads = threads;
        let mut out = Vec::new();
        let mut sweeps = 0u64;
        for _ in 0..300 {
            wetgran::step::step(&mut w, &p, &mut ws).unwrap();
            out.push(world_digest(&w));
            sweeps += ws.stats.solve.sweeps as u64;
        }
        (out, sweeps)
    };
    let (one, sweeps) = run(1);
    assert!(
        sweeps > 2000,
        "{label}: the solve must do real work ({sweeps} sweeps)"
    );
    for t in [2, 3] {
        let (other, s) = run(t);
        assert_eq!(s, sweeps, "{label}, {t} threads: sweep count");
        for (k, (a, b)) in one.iter().zip(&other).enumerate() {
            assert_eq!(a, b, "{label}: {t} threads differ from 1 at step {}", k + 1);
        }
    }
}
