//! `wetgran network --spheres FILE.csv --out DIR`: pore network of a sphere packing.
//!
//! Reads sphere centres and radii, builds the Delaunay pore network and writes
//! `network.vtu` (cells with pore data), `throats.vtu` (faces with throat data), `cells.csv`
//! and `summary.json`; for a wet checkpoint (any keyframe of a run) also `liquid.vtu`, its
//! films, bridges and clusters ([`liquid_grid`]). Loading is separate from the work ([`run_on_spheres`]) so another source
//! (a simulation checkpoint) can feed the same pipeline.

pub use crate::io::sphere_file::{
    load_spheres_csv, parse_sphere_bytes, parse_spheres_csv, SphereErrorKind, SphereFileError,
    Spheres,
};

use crate::geometry::delaunay::DelaunayError;
use crate::geometry::pore::{
    NetworkError, PoreNetwork, WallExclusion, WallPlane, CELL_CLAMPED, CELL_DEGENERATE,
    CELL_INVERTED, CELL_OVERLAP, CELL_POKE_THROUGH,
};
use crate::io::vtk::{DataValues, UnstructuredGrid, VTK_TETRA, VTK_TRIANGLE};
use crate::math::Vec3;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Command-line arguments of `wetgran network`.
#[derive(clap::Args, Debug, Clone)]
pub struct Args {
    /// Sphere file: a header line naming columns x, y, z, r (any order, any case; other
    /// columns ignored), then one sphere per line, separated as the header is (commas, else
    /// semicolons, else tabs, else spaces); blank lines and lines starting with '#' are
    /// ignored; plain or zstd-compressed (`.csv.zst`); a pipe works too. A wetgran checkpoint
    /// is accepted as well (its grains, with its walls as exclusion planes unless --wall is
    /// given).
    #[arg(long, value_name = "FILE.csv")]
    pub spheres: PathBuf,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Wall plane `nx,ny,nz,c` (n·x = c) for the liquid-eligibility flags; repeatable.
    #[arg(long = "wall", value_name = "NX,NY,NZ,C", value_parser = parse_wall)]
    pub walls: Vec<WallPlane>,
    /// Wall exclusion distance in units of the mean grain radius (paper: d ≈ 2R).
    #[arg(long, default_value_t = WallExclusion::DEFAULT_RADII, value_name = "RADII",
          value_parser = parse_wall_distance)]
    pub wall_distance: f64,
}

fn parse_wall_distance(s: &str) -> Result<f64, String> {
    let x = s
        .trim()
        .parse::<f64>()
        .map_err(|e| format!("expected a number of radii: {e}"))?;
    check_wall_distance(x)
}

/// A wall distance is a finite number of radii ≥ 0 (also for [`Args`] built in code).
fn check_wall_distance(x: f64) -> Result<f64, String> {
    if x.is_finite() && x >= 0.0 {
        Ok(x)
    } else {
        Err(format!("{x} is not a finite distance ≥ 0"))
    }
}

fn parse_wall(s: &str) -> Result<WallPlane, String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("expected nx,ny,nz,c: {e}"))?;
    if v.len() != 4 {
        return Err(format!("expected 4 numbers nx,ny,nz,c, got {}", v.len()));
    }
    WallPlane::new([v[0], v[1], v[2]], v[3])
        .ok_or_else(|| "wall normal must be a finite nonzero vector".to_string())
}

/// Options of [`run_on_spheres`] beyond the spheres themselves.
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkOptions {
    pub walls: Vec<WallPlane>,
    /// Wall exclusion distance in length units.
    pub exclusion: WallExclusion,
    /// Recorded in `summary.json` (where the spheres came from).
    pub source: String,
    /// The file line of each sphere, for warnings that name spheres (by 0-based index if
    /// absent).
    pub lines: Option<Vec<u32>>,
}

/// Flag counts in `summary.json`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct FlagCounts {
    pub inverted: u32,
    pub poke_through: u32,
    pub clamped: u32,
    pub overlap: u32,
    pub degenerate: u32,
    pub poke_through_faces: u32,
}

/// Contents of `summary.json`.
#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Summary {
    pub source: String,
    pub grains: u32,
    pub cells: u32,
    pub faces: u32,
    pub hull_faces: u32,
    pub edges: u32,
    /// Σ pore-body volumes (clamped cells count 0).
    pub total_pore_volume: f64,
    /// Σ (tet volume − grain sectors) without clamping: equals hull volume − grain volume in the
    /// hull up to round-off; the gap to `total_pore_volume` is what clamping added.
    pub unclamped_pore_volume: f64,
    /// Convex-hull volume from the hull faces alone.
    pub hull_volume: f64,
    /// Σ tet volumes (equals `hull_volume` up to round-off).
    pub total_cell_volume: f64,
    /// Grain volume inside the hull, Σ over cells of the grain sectors: exact for grains
    /// whose ball stays inside the hull; for hull grains it is the solid-angle share R³Ω/3.
    pub grain_volume_in_hull: f64,
    pub flagged_cells: FlagCounts,
    pub liquid_eligible_cells: u32,
    /// Doubts about the input the numbers above cannot show (also printed on stderr).
    pub warnings: Vec<String>,
    pub timing_s: Timing,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Timing {
    pub triangulate: f64,
    pub geometry: f64,
    pub write: f64,
}

/// Where the spheres came from: a sphere file's errors name lines, a checkpoint's grains.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Origin {
    File,
    Checkpoint,
}

/// `wetgran network`.
pub fn run(args: &Args) -> anyhow::Result<()> {
    if let Err(e) = check_wall_distance(args.wall_distance) {
        anyhow::bail!("--wall-distance: {e}");
    }
    // Read once: the input may be a pipe, which cannot be opened again after a look at its
    // first bytes. A simulation checkpoint is told by its magic bytes: its grains are used, and
    // its walls are the exclusion planes unless --wall is given.
    let bytes = std::fs::read(&args.spheres).map_err(|e| SphereFileError {
        path: args.spheres.clone(),
        line: 0,
        kind: SphereErrorKind::Io(e.to_string()),
    })?;
    let magic = crate::io::checkpoint::MAGIC;
    // A checkpoint cut inside its magic bytes is a truncated checkpoint, not a sphere table.
    let checkpoint = bytes.starts_with(magic) || (!bytes.is_empty() && magic.starts_with(&bytes));
    let mut liquid_vtu = None;
    let (s, mut walls, origin) = if checkpoint {
        let ck = crate::io::checkpoint::decode(&bytes, &args.spheres.display().to_string())?;
        liquid_vtu = ck.world.liquid.is_some().then(|| liquid_grid(&ck.world));
        let p = ck.world.particles;
        let walls: Vec<WallPlane> = ck
            .world
            .walls
            .iter()
            .filter_map(|w| WallPlane::new([w.normal.x, w.normal.y, w.normal.z], w.offset))
            .collect();
        let n = p.pos.len() as u32;
        let s = Spheres {
            pos: p.pos,
            radius: p.radius,
            lines: (1..=n).collect(),
        };
        (s, walls, Origin::Checkpoint)
    } else {
        (
            parse_sphere_bytes(bytes, &args.spheres)?,
            Vec::new(),
            Origin::File,
        )
    };
    if !args.walls.is_empty() {
        walls = args.walls.clone();
    }
    let mean_r = s.radius.iter().sum::<f64>() / s.radius.len() as f64;
    let opts = NetworkOptions {
        walls,
        exclusion: WallExclusion {
            distance: args.wall_distance * mean_r,
        },
        source: args.spheres.display().to_string(),
        lines: (origin == Origin::File).then(|| s.lines.clone()),
    };
    let summary = match run_on_spheres(&s.pos, &s.radius, &args.out, &opts) {
        Ok(x) => x,
        Err(e) => return Err(explain(e, &s, &args.spheres, origin)),
    };
    for w in &summary.warnings {
        eprintln!("wetgran: warning: {}: {w}", args.spheres.display());
    }
    if let Some(grid) = liquid_vtu {
        let path = args.out.join("liquid.vtu");
        grid?.write_file(&path)?;
        crate::outln!("{}", path.display());
    }
    crate::outln!(
        "{} grains -> {} cells; hull volume {:.6}, grain volume in the hull {:.6}, pore volume \
         {:.6} (hull - grains); the per-cell pore volumes, {} cells clamped at 0, sum to {:.6}; \
         wrote {}",
        summary.grains,
        summary.cells,
        summary.hull_volume,
        summary.grain_volume_in_hull,
        summary.unclamped_pore_volume,
        summary.flagged_cells.clamped,
        summary.total_pore_volume,
        args.out.display()
    );
    Ok(())
}

/// Turns a network error into a message naming the file and its lines (or the checkpoint's
/// grains).
fn explain(e: RunError, s: &Spheres, path: &Path, origin: Origin) -> anyhow::Error {
    let at = |line: u32, kind| {
        anyhow::Error::new(SphereFileError {
            path: path.to_path_buf(),
            line,
            kind,
        })
    };
    match e {
        RunError::Network(NetworkError::Delaunay(DelaunayError::Duplicate {
            first,
            second,
            ..
        })) => match origin {
            Origin::File => at(
                s.lines[second as usize],
                SphereErrorKind::Duplicate(s.lines[first as usize]),
            ),
            Origin::Checkpoint => at(0, SphereErrorKind::DuplicateGrain { first, second }),
        },
        RunError::Network(NetworkError::Delaunay(DelaunayError::TooFewPoints(n))) => {
            at(0, SphereErrorKind::TooFew(n))
        }
        RunError::Network(NetworkError::Delaunay(
            DelaunayError::Coplanar | DelaunayError::Collinear,
        )) => at(0, SphereErrorKind::Flat(s.pos.len())),
        RunError::NearlyFlat {
            thickness,
            relative,
        } => at(
            0,
            SphereErrorKind::NearlyFlat {
                thickness,
                relative,
            },
        ),
        other => anyhow::Error::new(other).context(format!("network of {}", path.display())),
    }
}

/// Error of [`run_on_spheres`].
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error(transparent)]
    Network(#[from] NetworkError),
    #[error(transparent)]
    Vtk(#[from] crate::io::vtk::VtkError),
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(
        "centres in one plane: the hull is {thickness:e} thick, {relative:.1e} of the mean radius"
    )]
    NearlyFlat { thickness: f64, relative: f64 },
    #[error("{field} is not finite ({value}): the sizes overflow; change the length unit")]
    NonFinite { field: &'static str, value: f64 },
}

/// A hull thinner than this fraction of the mean grain radius (thickness = hull volume / hull
/// area: about a third of the thickness for a slab) is centres in one plane: its cells are all
/// flat, its grains poke through them and the pore volumes mean nothing. Rounding leaves
/// ≈ 1e-16 of the size, a monolayer written with 6 decimals ≈ 1e-6; two layers of grains give
/// ≈ R / 2, and a far outlier row only thickens the hull.
const FLAT_RELATIVE: f64 = 1e-3;

/// A sphere whose nearest neighbour is farther than this many times the median
/// nearest-neighbour distance is reported as a likely bad row (a missing decimal point, a
/// sentinel value).
const OUTLIER_FACTOR: f64 = 100.0;

/// The hull volume from the hull faces and the sum of the cell volumes agree to round-off
/// unless the input spans many orders of magnitude (an outlier row).
const HULL_MISMATCH: f64 = 1e-9;

/// Builds the network of the given spheres and writes all outputs into `out`: written under
/// temporary names, then renamed into place with `summary.json` last (the old one removed
/// first), so a folder with a `summary.json` has a complete set; a failed write leaves the old
/// set and no temporary files.
pub fn run_on_spheres(
    pos: &[Vec3],
    radius: &[f64],
    out: &Path,
    opts: &NetworkOptions,
) -> Result<Summary, RunError> {
    // A bad --out is reported before the work, not after it; so is an output name taken by a
    // directory (its rename would fail after the others had replaced their files).
    const NAMES: [&str; 4] = ["network.vtu", "throats.vtu", "cells.csv", "summary.json"];
    std::fs::create_dir_all(out).map_err(io_error(out))?;
    let probe = crate::io::vtk::tmp_path(&out.join("summary.json"));
    std::fs::write(&probe, b"").map_err(io_error(&probe))?;
    std::fs::remove_file(&probe).map_err(io_error(&probe))?;
    for n in NAMES {
        let path = out.join(n);
        if path.is_dir() {
            let source = std::io::Error::other("is a directory, not a file");
            return Err(RunError::Io { path, source });
        }
    }

    let t0 = Instant::now();
    let mut net = PoreNetwork::build(pos, radius)?;
    let t1 = Instant::now();
    net.update_eligibility(pos, &opts.walls, opts.exclusion)
        .map_err(NetworkError::from)?;
    let hull_volume = net.hull_volume(pos);
    let topo = net.topology();
    let hull: Vec<bool> = (0..topo.num_faces() as u32)
        .map(|i| topo.face_on_hull(i))
        .collect();
    let hull_area: f64 = (net.faces().area.iter().zip(&hull))
        .filter(|(_, &h)| h)
        .map(|(a, _)| a)
        .sum();
    let thickness = hull_volume / hull_area;
    let mean_radius = radius.iter().sum::<f64>() / radius.len() as f64;
    let relative = thickness / mean_radius;
    // NaN (zero hull area) counts as flat.
    if relative.is_nan() || relative <= FLAT_RELATIVE {
        return Err(RunError::NearlyFlat {
            thickness,
            relative,
        });
    }
    let t2 = Instant::now();

    let c = net.cells();
    let count = |bit: u8| c.flags.iter().filter(|&&x| x & bit != 0).count() as u32;
    let total_cell_volume = net.total_cell_volume();
    let grain_volume_in_hull = net.total_grain_volume();
    let mut warnings = Vec::new();
    let mismatch = (hull_volume - total_cell_volume).abs() / hull_volume;
    if mismatch > HULL_MISMATCH {
        warnings.push(format!(
            "the hull volume from the hull faces ({hull_volume:e}) and the sum of the cell \
             volumes ({total_cell_volume:e}) differ by {mismatch:.1e} (relative): the centres \
             span many orders of magnitude; look for an outlier row"
        ));
    }
    let far = outliers(&net);
    if !far.is_empty() {
        let name = |i: u32| match opts.lines.as_ref().and_then(|l| l.get(i as usize)) {
            Some(line) => format!("line {line}"),
            None => format!("sphere {i}"),
        };
        let list: Vec<String> = far.iter().take(10).map(|&i| name(i)).collect();
        warnings.push(format!(
            "{} sphere(s) lie more than {OUTLIER_FACTOR} times the median nearest-neighbour \
             distance from every other sphere, likely bad rows: {}{}",
            far.len(),
            list.join(", "),
            if far.len() > 10 { ", …" } else { "" }
        ));
    }
    if grain_volume_in_hull > hull_volume {
        warnings.push(format!(
            "the grain volume inside the hull ({grain_volume_in_hull:e}) exceeds the hull volume \
             ({hull_volume:e}): grains overlap heavily or reach far beyond the hull"
        ));
    }
    let mut summary = Summary {
        source: opts.source.clone(),
        grains: pos.len() as u32,
        cells: topo.num_cells() as u32,
        faces: topo.num_faces() as u32,
        hull_faces: hull.iter().filter(|&&h| h).count() as u32,
        edges: topo.num_edges() as u32,
        total_pore_volume: net.total_pore_volume(),
        unclamped_pore_volume: total_cell_volume - grain_volume_in_hull,
        hull_volume,
        total_cell_volume,
        grain_volume_in_hull,
        flagged_cells: FlagCounts {
            inverted: count(CELL_INVERTED),
            poke_through: count(CELL_POKE_THROUGH),
            clamped: count(CELL_CLAMPED),
            overlap: count(CELL_OVERLAP),
            degenerate: count(CELL_DEGENERATE),
            poke_through_faces: net.last_refresh().poke_through_faces,
        },
        liquid_eligible_cells: (0..topo.num_cells() as u32)
            .filter(|&i| net.cell_liquid_ok(i))
            .count() as u32,
        warnings,
        timing_s: Timing {
            triangulate: (t1 - t0).as_secs_f64(),
            geometry: (t2 - t1).as_secs_f64(),
            write: 0.0,
        },
    };
    for (field, value) in [
        ("total_pore_volume", summary.total_pore_volume),
        ("unclamped_pore_volume", summary.unclamped_pore_volume),
        ("hull_volume", summary.hull_volume),
        ("total_cell_volume", summary.total_cell_volume),
        ("grain_volume_in_hull", summary.grain_volume_in_hull),
    ] {
        if !value.is_finite() {
            return Err(RunError::NonFinite { field, value });
        }
    }

    let tmps = NAMES.map(|n| crate::io::vtk::tmp_path(&out.join(n)));
    if let Err(e) = write_outputs(&net, pos, radius, &hull, &tmps, &mut summary, t2) {
        remove_all(&tmps);
        return Err(e);
    }
    // summary.json goes last and the old one first: a folder without it is incomplete.
    match std::fs::remove_file(out.join("summary.json")) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            remove_all(&tmps);
            return Err(io_error(&out.join("summary.json"))(e));
        }
        _ => {}
    }
    for (k, (t, n)) in tmps.iter().zip(NAMES).enumerate() {
        let path = out.join(n);
        if let Err(e) = std::fs::rename(t, &path) {
            remove_all(&tmps[k..]);
            return Err(io_error(&path)(e));
        }
    }
    Ok(summary)
}

/// The error of a failed file operation on `path`.
fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> RunError {
    let path = path.to_path_buf();
    move |source| RunError::Io { path, source }
}

/// Removes the temporary files that exist of `tmps` (after a failed write or rename).
fn remove_all(tmps: &[PathBuf]) {
    for t in tmps {
        let _ = std::fs::remove_file(t);
    }
}

/// Spheres whose nearest neighbour (always joined to them by a Delaunay edge) is farther than
/// [`OUTLIER_FACTOR`] times the median nearest-neighbour distance, in index order.
fn outliers(net: &PoreNetwork) -> Vec<u32> {
    let topo = net.topology();
    let mut nearest = vec![f64::INFINITY; topo.num_vertices as usize];
    for (&[a, b], &l) in topo.edges.iter().zip(&net.edges().length) {
        for v in [a, b] {
            let d = &mut nearest[v as usize];
            *d = d.min(l);
        }
    }
    let mut sorted = nearest.clone();
    sorted.sort_by(f64::total_cmp);
    let median = sorted[sorted.len() / 2];
    (0..nearest.len() as u32)
        .filter(|&v| nearest[v as usize] > OUTLIER_FACTOR * median)
        .collect()
}

/// Writes the four outputs to the paths `tmps` (network.vtu, throats.vtu, cells.csv,
/// summary.json, in that order), the write time into `summary`.
fn write_outputs(
    net: &PoreNetwork,
    pos: &[Vec3],
    radius: &[f64],
    hull: &[bool],
    tmps: &[PathBuf; 4],
    summary: &mut Summary,
    t2: Instant,
) -> Result<(), RunError> {
    let topo = net.topology();
    let points: Vec<[f64; 3]> = pos.iter().map(|p| [p.x, p.y, p.z]).collect();
    let c = net.cells();
    let f = net.faces();
    let u8s = |v: &[bool]| DataValues::U8(v.iter().map(|&b| u8::from(b)).collect());

    let mut g = UnstructuredGrid::with_cells(points.clone(), &topo.cells, VTK_TETRA);
    g.add_point_data_f64("radius", radius.to_vec())?;
    g.add_point_data("on_hull", 1, u8s(&topo.vertex_on_hull))?;
    g.add_cell_data_f64("tet_volume", c.volume.clone())?;
    g.add_cell_data_f64("pore_volume", c.pore_volume.clone())?;
    g.add_cell_data_f64("grain_volume", c.grain_volume.clone())?;
    g.add_cell_data_f64("pore_radius", c.pore_radius.clone())?;
    g.add_cell_data("flags", 1, DataValues::U8(c.flags.clone()))?;
    g.add_cell_data("liquid_eligible", 1, u8s(&c.eligible))?;
    g.write_new_file(&tmps[0])?;

    let mut th = UnstructuredGrid::with_cells(points, &topo.faces, VTK_TRIANGLE);
    th.add_cell_data_f64("throat_radius", f.throat_radius.clone())?;
    th.add_cell_data_f64("void_area", f.void_area.clone())?;
    th.add_cell_data_f64("area", f.area.clone())?;
    th.add_cell_data("flags", 1, DataValues::U8(f.flags.clone()))?;
    th.add_cell_data("on_hull", 1, u8s(hull))?;
    th.add_cell_data("liquid_eligible", 1, u8s(&f.eligible))?;
    th.write_new_file(&tmps[1])?;

    let mut csv = String::with_capacity(64 * topo.num_cells() + 64);
    csv.push_str("a,b,c,d,tet_volume,pore_volume\n");
    for (i, w) in topo.cells.iter().enumerate() {
        let mut s = *w;
        s.sort_unstable();
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{}",
            s[0], s[1], s[2], s[3], c.volume[i], c.pore_volume[i]
        );
    }
    std::fs::write(&tmps[2], csv.as_bytes()).map_err(io_error(&tmps[2]))?;

    summary.timing_s.write = t2.elapsed().as_secs_f64();
    let json = serde_json::to_string_pretty(&summary).map_err(|e| RunError::Io {
        path: tmps[3].clone(),
        source: std::io::Error::other(e),
    })?;
    std::fs::write(&tmps[3], json.as_bytes()).map_err(io_error(&tmps[3]))
}

/// The liquid of a checkpoint for ParaView (`liquid.vtu`): the grains as vertices (point data
/// radius and film), isolated bridges as lines, and each cluster's filled pore bodies as
/// tetrahedra, filled throats as triangles and member bridges as lines; cell data `structure_id` (colour clusters by it), `volume`
/// (a cluster's whole volume on each of its cells), `pressure` (a cluster's ΔP; 0 on grains and
/// isolated bridges, whose pressure the default law does not give) and `kind`
/// (0 grain, 1 isolated bridge, 2 member bridge, 3 filled throat, 4 filled pore body, 5 trapped
/// gas cell), all on the saved topology.
pub fn liquid_grid(world: &crate::world::World) -> anyhow::Result<UnstructuredGrid> {
    use crate::io::vtk::{VTK_LINE, VTK_VERTEX};
    let p = &world.particles;
    let points = p.pos.iter().map(|x| [x.x, x.y, x.z]).collect();
    let mut grid = UnstructuredGrid::new(points);
    let (mut sid, mut vol, mut pres, mut kind) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let Some(liq) = &world.liquid else {
        anyhow::bail!("the checkpoint holds no liquid");
    };
    for g in 0..p.len() as u32 {
        grid.push_cell(VTK_VERTEX, &[g]);
        sid.push(0.0);
        vol.push(liq.film[g as usize]);
        pres.push(0.0);
        kind.push(0u8);
    }
    for b in &liq.bridges {
        let (i, j) = crate::world::split_key(b.key);
        grid.push_cell(VTK_LINE, &[i, j]);
        sid.push(b.id as f64);
        vol.push(b.volume);
        pres.push(0.0);
        kind.push(1);
    }
    for (ty, ids, k) in crate::io::vtk::cluster_cells(liq, Some) {
        let c = &liq.clusters[k];
        grid.push_cell(ty, &ids);
        sid.push(c.id as f64);
        vol.push(c.volume);
        pres.push(c.pressure);
        kind.push(match ty {
            VTK_TRIANGLE => 3,
            crate::io::vtk::VTK_TETRA => 4,
            _ => 2,
        });
    }
    if let Some(net) = &liq.network {
        for &c in &liq.trapped {
            grid.push_cell(crate::io::vtk::VTK_TETRA, &net.topology().cells[c as usize]);
            sid.push(0.0);
            vol.push(0.0);
            pres.push(0.0);
            kind.push(5);
        }
    }
    grid.add_point_data_f64("radius", p.radius.clone())?;
    grid.add_point_data_f64("film", liq.film.clone())?;
    grid.add_cell_data_f64("structure_id", sid)?;
    grid.add_cell_data_f64("volume", vol)?;
    grid.add_cell_data_f64("pressure", pres)?;
    grid.add_cell_data("kind", 1, DataValues::U8(kind))?;
    Ok(grid)
}
