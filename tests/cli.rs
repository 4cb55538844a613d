//! The command line end to end: outputs, digests, and one-line errors.

mod common;
use common::*;
use std::process::Command;

fn wetgran(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_wetgran"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// `wetgran run SC --out OUT --quiet EXTRA…`.
fn run_quiet(
    sc: &std::path::Path,
    out: &std::path::Path,
    extra: &[&str],
) -> (bool, String, String) {
    let mut args = vec![
        "run",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    wetgran(&args)
}

#[test]
fn run_digest_info_resume() {
    let dir = temp_dir("cli");
    let sc = dir.join("s.toml");
    std::fs::write(&sc, SMALL_POUR).unwrap();
    let out = dir.join("run");
    let (ok, _, err) = wetgran(&[
        "run",
        sc.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(ok, "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["steps"], 300);
    assert_eq!(summary["finished"], true);
    let digest = summary["final_digest"].as_str().unwrap().to_string();
    assert_eq!(digest.len(), 64);
    assert!(summary["wall_seconds"]["stages"]["nlgs"].as_f64().unwrap() > 0.0);
    for stage in ["phase", "geometry", "events", "forces", "end"] {
        assert!(
            summary["wall_seconds"]["stages"][stage].is_number(),
            "stage {stage} timed"
        );
    }
    let series = std::fs::read_to_string(out.join("series.csv")).unwrap();
    assert_eq!(
        series.lines().count(),
        1 + 30,
        "header + a row every 10 steps"
    );
    assert!(out.join("scenario.resolved.toml").exists());

    let fin = out.join("checkpoints/final.wgc");
    let (ok, stdout, _) = wetgran(&["digest", fin.to_str().unwrap()]);
    assert!(ok);
    assert_eq!(stdout.lines().last().unwrap(), digest);
    let (ok, stdout, _) = wetgran(&["info", fin.to_str().unwrap()]);
    assert!(ok);
    assert!(
        stdout.contains("\"step\": 300") && stdout.contains("\"scenario_name\": \"small-pour\"")
    );

    let mid = out.join("checkpoints/ckpt_0000000100.wgc");
    let out2 = dir.join("resumed");
    let (ok, _, err) = wetgran(&[
        "resume",
        mid.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(ok, "{err}");
    let s2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out2.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s2["final_digest"].as_str().unwrap(), digest);
    assert_eq!(s2["first_step"], 100);

    // The same checkpoint with a pore network attached: the resumed run derives its geometry
    // and refreshes it every step.
    let ck = wetgran::io::checkpoint::load(&mid).unwrap();
    let mut w = ck.world;
    attach_network(&mut w);
    let h = &ck.header;
    let header =
        wetgran::io::checkpoint::header_for(&w, &h.scenario_name, &h.scenario_hash, &h.phase);
    let with_net = dir.join("with_network.wgc");
    let bytes = wetgran::io::checkpoint::encode(&header, &w, &ck.scenario_toml);
    wetgran::io::checkpoint::write_atomic(&with_net, &bytes).unwrap();
    let out3 = dir.join("with_network");
    let (ok, _, err) = wetgran(&[
        "resume",
        with_net.to_str().unwrap(),
        "--out",
        out3.to_str().unwrap(),
        "--until-step",
        "110",
        "--quiet",
    ]);
    assert!(ok, "{err}");
    let s3: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out3.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s3["steps"], 10);
    assert!(s3["wall_seconds"]["stages"]["geometry"].as_f64().unwrap() > 0.0);

    // A reader that closes the pipe before the output (`wetgran digest … | head -0`) ends the
    // command quietly with success, not with a panic.
    for cmd in ["digest", "info"] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_wetgran"))
            .args([cmd, fin.to_str().unwrap()])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            o.status.success() && err.is_empty(),
            "{cmd}: {:?} {err}",
            o.status
        );
    }
}

#[test]
fn errors_are_one_line_and_non_zero() {
    let dir = temp_dir("cli-errors");
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        SMALL_POUR.replace("max_sweeps = 300", "max_sweep = 300"),
    )
    .unwrap();
    let out = dir.join("o");
    let (ok, _, err) = wetgran(&["run", bad.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!ok);
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("max_sweep") && err.contains("line"), "{err}");

    let junk = dir.join("junk.wgc");
    std::fs::write(&junk, b"not a checkpoint at all").unwrap();
    for cmd in ["digest", "info"] {
        let (ok, _, err) = wetgran(&[cmd, junk.to_str().unwrap()]);
        assert!(!ok);
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(err.contains("not a wetgran checkpoint"), "{err}");
    }
    let (ok, _, err) = wetgran(&[
        "resume",
        dir.join("none.wgc").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok && err.trim().lines().count() == 1, "{err}");
    let (ok, _, err) = wetgran(&[
        "run",
        dir.join("missing.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("cannot read"), "{err}");
    // Threads need the coloured sweep (the only one that is thread-count independent).
    let good = dir.join("good.toml");
    std::fs::write(&good, SMALL_POUR).unwrap();
    let (ok, _, err) = wetgran(&[
        "run",
        good.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--threads",
        "2",
    ]);
    assert!(!ok && err.trim().lines().count() == 1, "{err}");
    assert!(err.contains("coloured") && err.contains("random"), "{err}");
}

/// An error that quotes its cause prints it once (anyhow's chain would repeat it), and
/// `network` reports a bad --out before any work.
#[test]
fn a_quoted_cause_is_printed_once() {
    let dir = temp_dir("cli-cause");
    let csv = dir.join("s.csv");
    std::fs::write(&csv, "x,y,z,r\n0,0,0,1\n3,0,0,1\n0,3,0,1\n0,0,3,1\n").unwrap();
    let file = dir.join("a_file");
    std::fs::write(&file, b"").unwrap();
    let (ok, _, err) = wetgran(&[
        "network",
        "--spheres",
        csv.to_str().unwrap(),
        "--out",
        file.to_str().unwrap(),
    ]);
    assert!(!ok && err.trim().lines().count() == 1, "{err}");
    // The OS's text of the cause, whatever it is, is the last part and appears once.
    let cause = err.trim().rsplit(": ").next().unwrap();
    assert_eq!(err.matches(cause).count(), 1, "{err}");
}

/// `run --from PACKING` starts from the packing's grains, contacts and wall positions (here the
/// end of one run continues under the same scenario: its step-0 state holds the packing's
/// positions exactly), and a packing with other walls is refused with a one-line error.
#[test]
fn run_from_a_packing() {
    let dir = temp_dir("cli-from");
    let sc = dir.join("s.toml");
    std::fs::write(&sc, SMALL_POUR).unwrap();
    let first = dir.join("first");
    let (ok, _, err) = wetgran(&[
        "run",
        sc.to_str().unwrap(),
        "--out",
        first.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(ok, "{err}");
    let packing = first.join("checkpoints/final.wgc");
    let scenario = wetgran::scenario::Scenario::load(&sc).unwrap();
    let w = wetgran::run::packing_world(&scenario, &packing).unwrap();
    let ck = wetgran::io::checkpoint::load(&packing).unwrap().world;
    assert_eq!(w.particles.pos, ck.particles.pos);
    assert_eq!(w.contacts.keys, ck.contacts.keys);
    assert_eq!(w.clock.step, 0);
    for (a, b) in w.walls.iter().zip(&ck.walls) {
        assert_eq!(a.offset, b.offset);
    }
    let second = dir.join("second");
    let (ok, _, err) = wetgran(&[
        "run",
        sc.to_str().unwrap(),
        "--from",
        packing.to_str().unwrap(),
        "--out",
        second.to_str().unwrap(),
        "--quiet",
        "--until-step",
        "5",
    ]);
    assert!(ok, "{err}");
    // A scenario with one plane instead of the box has other walls.
    let planes = dir.join("planes.toml");
    std::fs::write(
        &planes,
        SMALL_POUR
            .replace(
                "[walls.box]\nmin = [0.0, 0.0, 0.0]\nmax = [6.0, 6.0, 20.0]",
                "[[walls.planes]]\nname = \"floor\"\nnormal = [0.0, 0.0, 1.0]\noffset = 0.0",
            )
            .replace(
                "walls.z_max = { control = \"stress\", stress = 2.0, mass = 100.0 }\n",
                "",
            ),
    )
    .unwrap();
    let (ok, _, err) = wetgran(&[
        "run",
        planes.to_str().unwrap(),
        "--from",
        packing.to_str().unwrap(),
        "--out",
        dir.join("third").to_str().unwrap(),
    ]);
    assert!(!ok && err.trim().lines().count() == 1, "{err}");
    assert!(err.contains("walls") && err.contains("floor"), "{err}");
}

/// `run --from PACKING --start-phase shear` runs only the shear phase of a two-phase scenario,
/// with the earlier phase's settings in force (side walls stress-controlled at σ3) and the shear
/// phase's own (friction, the driven top wall); an unknown phase name is a one-line error.
#[test]
fn start_phase_skips_the_preparation() {
    let dir = temp_dir("cli-start-phase");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/triaxial_small_dry.toml"
    ))
    .unwrap()
    .replace(
        "max_steps = 2500, min_steps = 300",
        "max_steps = 60, min_steps = 60",
    )
    .replace("max_steps = 5000, axial_strain = 0.04", "max_steps = 40");
    let sc = dir.join("s.toml");
    std::fs::write(&sc, &text).unwrap();
    let prep = dir.join("prep");
    let (ok, _, err) = run_quiet(&sc, &prep, &[]);
    assert!(ok, "{err}");
    let packing = prep.join("checkpoints/phase_0_compact.wgc");
    let shear = dir.join("shear");
    let from = packing.to_str().unwrap();
    let (ok, _, err) = run_quiet(&sc, &shear, &["--from", from, "--start-phase", "shear"]);
    assert!(ok, "{err}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(shear.join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["steps"], 40, "only the shear phase ran");
    let phases = summary["phases"].as_array().unwrap();
    assert_eq!(phases.len(), 1);
    assert_eq!(phases[0]["name"], "shear");
    let w = wetgran::io::checkpoint::load(&shear.join("checkpoints/final.wgc"))
        .unwrap()
        .world;
    assert_eq!(w.law.friction, 0.3);
    for wall in &w.walls {
        let expect_stress = !wall.name.starts_with('z');
        match wall.control {
            wetgran::world::WallControl::Stress { stress, .. } => {
                assert!(expect_stress && stress == 20.0, "{}", wall.name)
            }
            wetgran::world::WallControl::Velocity { speed } => {
                assert!(wall.name == "z_max" && speed > 0.0, "{}", wall.name)
            }
            wetgran::world::WallControl::Fixed => assert_eq!(wall.name, "z_min"),
        }
    }
    let (ok, _, err) = run_quiet(
        &sc,
        &dir.join("bad"),
        &["--from", from, "--start-phase", "sheer"],
    );
    assert!(!ok && err.trim().lines().count() == 1, "{err}");
    assert!(
        err.contains("sheer") && err.contains("compact, shear"),
        "{err}"
    );
}
