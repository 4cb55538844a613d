//! How fast the pore network of a run stops being Delaunay: builds the network of the first
//! checkpoint in a run's `checkpoints/` folder, keeps its topology, refreshes it at every later
//! checkpoint (grains moved as in the run) and prints, per checkpoint, the inverted cells and
//! non-Delaunay faces, all of them and those in the liquid-eligible region (more than 2 R from
//! every wall of that checkpoint, R the mean radius).
//!
//! `cargo run --release --example network_strain -- RUN_DIR/checkpoints`
//!
//! Between walls the global counts are non-zero from the first steps (the flat cells of the
//! wall layers flip with any motion); the eligible counts are what a re-triangulation trigger
//! should read.

use std::path::{Path, PathBuf};
use wetgran::geometry::delaunay::Triangulation;
use wetgran::geometry::pore::{PoreNetwork, RefreshScope, WallExclusion, WallPlane};

struct Frame {
    step: u64,
    pos: Vec<[f64; 3]>,
    radius: Vec<f64>,
    walls: Vec<WallPlane>,
}

fn load(path: &Path) -> anyhow::Result<Frame> {
    let ck = wetgran::io::checkpoint::load(path)?;
    let walls = ck
        .world
        .walls
        .iter()
        .filter_map(|w| WallPlane::new([w.normal.x, w.normal.y, w.normal.z], w.offset))
        .collect();
    let p = ck.world.particles;
    Ok(Frame {
        step: ck.world.clock.step,
        pos: p.pos.iter().map(|q| [q.x, q.y, q.z]).collect(),
        radius: p.radius,
        walls,
    })
}

fn main() -> anyhow::Result<()> {
    let dir = std::env::args()
        .nth(1)
        .ok_or_else(|| anyhow::anyhow!("usage: network_strain RUN_DIR/checkpoints"))?;
    // Keyframes are named by zero-padded step, so name order is step order.
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("ckpt_") && n.ends_with(".wgc"))
        })
        .collect();
    files.sort();
    anyhow::ensure!(
        files.len() >= 2,
        "{dir}: need at least two ckpt_*.wgc files"
    );
    let first = load(&files[0])?;
    let tri = Triangulation::build(&first.pos)?;
    let mut net = PoreNetwork::new(tri, &first.pos, &first.radius)?;
    let mean_r = first.radius.iter().sum::<f64>() / first.radius.len() as f64;
    println!(
        "# network of step {} ({} cells), refreshed at later checkpoints",
        first.step,
        net.topology().num_cells()
    );
    println!("step,inverted_cells,non_delaunay_faces,non_delaunay_cells,eligible_cells,eligible_inverted_cells,eligible_non_delaunay_faces");
    for f in &files[1..] {
        let fr = load(f)?;
        let rep = net.refresh(&fr.pos, &fr.radius, RefreshScope::All)?;
        net.update_eligibility(&fr.pos, &fr.walls, WallExclusion::for_radius(mean_r))?;
        let d = net.eligible_defects();
        let eligible = net.cells().eligible.iter().filter(|&&e| e).count();
        println!(
            "{},{},{},{},{},{},{}",
            fr.step,
            rep.inverted_cells,
            rep.non_delaunay_faces,
            net.non_delaunay_cells(),
            eligible,
            d.inverted_cells,
            d.non_delaunay_faces
        );
    }
    Ok(())
}
