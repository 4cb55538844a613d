//! `wetgran network --spheres FILE.csv --out DIR`: pore network of a sphere packing.
//!
//! Reads sphere centres and radii, builds the Delaunay pore network and writes
//! `network.vtu` (cells with pore data), `throats.vtu` (faces with throat data), `cells.csv`
//! and `summary.json`. Loading is separate from the work ([`run_on_spheres`]) so another source
//! (a simulation checkpoint) can feed the same pipeline.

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
    /// Sphere file: CSV with a header line `x,y,z,r` (any column order), one sphere per line;
    /// blank lines and lines starting with '#' are ignored; plain or zstd-compressed
    /// (`.csv.zst`). A wetgran checkpoint is accepted too
    /// (its grains, with its walls as exclusion planes unless --wall is given).
    #[arg(long, value_name = "FILE.csv")]
    pub spheres: PathBuf,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Wall plane `nx,ny,nz,c` (n·x = c) for the liquid-eligibility flags; repeatable.
    #[arg(long = "wall", value_name = "NX,NY,NZ,C", value_parser = parse_wall)]
    pub walls: Vec<WallPlane>,
    /// Wall exclusion distance in units of the mean grain radius (paper: d ≈ 2R).
    #[arg(long, default_value_t = WallExclusion::DEFAULT_RADII, value_name = "RADII")]
    pub wall_distance: f64,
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

/// Spheres read from a file, with the line each came from (for error messages).
#[derive(Debug, Clone, PartialEq)]
pub struct Spheres {
    pub pos: Vec<Vec3>,
    pub radius: Vec<f64>,
    /// 1-based line number of each sphere in its file.
    pub lines: Vec<u32>,
}

/// What is wrong with a sphere file, at `path:line`.
#[derive(Debug, thiserror::Error)]
#[error("{}{}: {kind}", path.display(), if *line > 0 { format!(":{line}") } else { String::new() })]
pub struct SphereFileError {
    pub path: PathBuf,
    /// 1-based; 0 when the problem is the file as a whole.
    pub line: u32,
    pub kind: SphereErrorKind,
}

#[derive(Debug, thiserror::Error)]
pub enum SphereErrorKind {
    #[error("cannot read file: {0}")]
    Io(String),
    #[error("not UTF-8 text")]
    NotUtf8,
    #[error("no header line: expected `x,y,z,r` before the data")]
    MissingHeader,
    #[error("header {0:?} must name the four columns x, y, z, r (each once)")]
    BadHeader(String),
    #[error("expected 4 columns (x,y,z,r), found {0}")]
    ColumnCount(usize),
    #[error("column {column}: {text:?} is not a number")]
    NotANumber { column: &'static str, text: String },
    #[error("column {column}: {value} is not finite")]
    NonFinite { column: &'static str, value: f64 },
    #[error("radius {0} must be positive")]
    BadRadius(f64),
    #[error("sphere centre coincides with the sphere on line {0}")]
    Duplicate(u32),
    #[error("{0} spheres: need at least 4 for a tetrahedralization")]
    TooFew(usize),
    #[error("all {0} sphere centres are coplanar (or collinear): no tetrahedron can be formed")]
    Flat(usize),
}

/// First bytes of a zstd frame (RFC 8878 §3.1.1).
const ZSTD_MAGIC: [u8; 4] = [0x28, 0xB5, 0x2F, 0xFD];

/// Reads a sphere CSV, plain or zstd-compressed (recognised by its magic bytes, whatever the
/// file name: packings from tomography run to millions of lines). Every problem names the file
/// and the line (of the decompressed text).
pub fn load_spheres_csv(path: &Path) -> Result<Spheres, SphereFileError> {
    let io = |e: String| SphereFileError {
        path: path.to_path_buf(),
        line: 0,
        kind: SphereErrorKind::Io(e),
    };
    let bytes = std::fs::read(path).map_err(|e| io(e.to_string()))?;
    let bytes = if bytes.starts_with(&ZSTD_MAGIC) {
        zstd::decode_all(&bytes[..]).map_err(|e| io(format!("bad zstd data: {e}")))?
    } else {
        bytes
    };
    let text = String::from_utf8(bytes).map_err(|e| {
        let ln = 1 + e.as_bytes()[..e.utf8_error().valid_up_to()]
            .iter()
            .filter(|&&b| b == b'\n')
            .count();
        SphereFileError {
            path: path.to_path_buf(),
            line: ln as u32,
            kind: SphereErrorKind::NotUtf8,
        }
    })?;
    parse_spheres_csv(&text, path)
}

/// Parses sphere CSV text; `path` names the source in errors.
pub fn parse_spheres_csv(text: &str, path: &Path) -> Result<Spheres, SphereFileError> {
    let err = |line: u32, kind| SphereFileError {
        path: path.to_path_buf(),
        line,
        kind,
    };
    const NAMES: [&str; 4] = ["x", "y", "z", "r"];
    let mut col: Option<[usize; 4]> = None; // col[k] = position of NAMES[k]
    let mut out = Spheres {
        pos: Vec::new(),
        radius: Vec::new(),
        lines: Vec::new(),
    };
    for (i, raw) in text.lines().enumerate() {
        let ln = (i + 1) as u32;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let Some(cols) = col else {
            let lower: Vec<String> = fields.iter().map(|f| f.to_ascii_lowercase()).collect();
            if lower.iter().all(|f| f.parse::<f64>().is_ok()) {
                return Err(err(ln, SphereErrorKind::MissingHeader));
            }
            let mut c = [usize::MAX; 4];
            for (k, name) in NAMES.iter().enumerate() {
                let hits: Vec<usize> = (0..lower.len()).filter(|&j| lower[j] == *name).collect();
                if hits.len() != 1 {
                    return Err(err(ln, SphereErrorKind::BadHeader(line.to_string())));
                }
                c[k] = hits[0];
            }
            if lower.len() != 4 {
                return Err(err(ln, SphereErrorKind::BadHeader(line.to_string())));
            }
            col = Some(c);
            continue;
        };
        if fields.len() != 4 {
            return Err(err(ln, SphereErrorKind::ColumnCount(fields.len())));
        }
        let mut v = [0.0f64; 4];
        for k in 0..4 {
            let text = fields[cols[k]];
            let x: f64 = text.parse().map_err(|_| {
                err(
                    ln,
                    SphereErrorKind::NotANumber {
                        column: NAMES[k],
                        text: text.to_string(),
                    },
                )
            })?;
            if !x.is_finite() {
                return Err(err(
                    ln,
                    SphereErrorKind::NonFinite {
                        column: NAMES[k],
                        value: x,
                    },
                ));
            }
            v[k] = x;
        }
        if v[3] <= 0.0 {
            return Err(err(ln, SphereErrorKind::BadRadius(v[3])));
        }
        out.pos.push(Vec3::new(v[0], v[1], v[2]));
        out.radius.push(v[3]);
        out.lines.push(ln);
    }
    if col.is_none() {
        return Err(err(0, SphereErrorKind::MissingHeader));
    }
    if out.pos.len() < 4 {
        return Err(err(0, SphereErrorKind::TooFew(out.pos.len())));
    }
    Ok(out)
}

/// Options of [`run_on_spheres`] beyond the spheres themselves.
#[derive(Debug, Clone, PartialEq)]
pub struct NetworkOptions {
    pub walls: Vec<WallPlane>,
    /// Wall exclusion distance in length units.
    pub exclusion: WallExclusion,
    /// Recorded in `summary.json` (where the spheres came from).
    pub source: String,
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
    pub timing_s: Timing,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Timing {
    pub triangulate: f64,
    pub geometry: f64,
    pub write: f64,
}

/// `wetgran network`.
pub fn run(args: &Args) -> anyhow::Result<()> {
    // A simulation checkpoint is recognised by its magic bytes: its grains are used, and its
    // walls are the exclusion planes unless --wall is given.
    // Only the first bytes: a sphere file from tomography may be large.
    let head = {
        use std::io::Read;
        let magic = crate::io::checkpoint::MAGIC;
        let mut buf = vec![0u8; magic.len()];
        std::fs::File::open(&args.spheres)
            .and_then(|mut f| f.read_exact(&mut buf))
            .map(|()| buf == magic)
            .unwrap_or(false)
    };
    let (s, mut walls) = if head {
        let ck = crate::io::checkpoint::load(&args.spheres)?;
        let p = ck.world.particles;
        let walls: Vec<WallPlane> = ck
            .world
            .walls
            .iter()
            .filter_map(|w| WallPlane::new([w.normal.x, w.normal.y, w.normal.z], w.offset))
            .collect();
        let n = p.pos.len() as u32;
        (
            Spheres {
                pos: p.pos,
                radius: p.radius,
                lines: (1..=n).collect(),
            },
            walls,
        )
    } else {
        (load_spheres_csv(&args.spheres)?, Vec::new())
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
    };
    let summary = match run_on_spheres(&s.pos, &s.radius, &args.out, &opts) {
        Ok(x) => x,
        Err(e) => return Err(explain(e, &s, &args.spheres)),
    };
    crate::outln!(
        "{} grains -> {} cells, pore volume {:.6} of hull {:.6}; wrote {}",
        summary.grains,
        summary.cells,
        summary.total_pore_volume,
        summary.hull_volume,
        args.out.display()
    );
    Ok(())
}

/// Turns a network error on file input into a message naming file and lines.
fn explain(e: RunError, s: &Spheres, path: &Path) -> anyhow::Error {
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
        })) => at(
            s.lines[second as usize],
            SphereErrorKind::Duplicate(s.lines[first as usize]),
        ),
        RunError::Network(NetworkError::Delaunay(DelaunayError::TooFewPoints(n))) => {
            at(0, SphereErrorKind::TooFew(n))
        }
        RunError::Network(NetworkError::Delaunay(
            DelaunayError::Coplanar | DelaunayError::Collinear,
        )) => at(0, SphereErrorKind::Flat(s.pos.len())),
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
}

/// Builds the network of the given spheres and writes all outputs into `out`.
pub fn run_on_spheres(
    pos: &[Vec3],
    radius: &[f64],
    out: &Path,
    opts: &NetworkOptions,
) -> Result<Summary, RunError> {
    let t0 = Instant::now();
    let mut net = PoreNetwork::build(pos, radius)?;
    let t1 = Instant::now();
    net.update_eligibility(pos, &opts.walls, opts.exclusion)
        .map_err(NetworkError::from)?;
    let hull_volume = net.hull_volume(pos);
    let t2 = Instant::now();
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| RunError::Io { path, source }
    };
    std::fs::create_dir_all(out).map_err(io(out))?;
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
    g.write_file(&out.join("network.vtu"))?;

    let mut th = UnstructuredGrid::with_cells(points, &topo.faces, VTK_TRIANGLE);
    th.add_cell_data_f64("throat_radius", f.throat_radius.clone())?;
    th.add_cell_data_f64("void_area", f.void_area.clone())?;
    th.add_cell_data_f64("area", f.area.clone())?;
    th.add_cell_data("flags", 1, DataValues::U8(f.flags.clone()))?;
    let hull: Vec<bool> = (0..topo.num_faces() as u32)
        .map(|i| topo.face_on_hull(i))
        .collect();
    th.add_cell_data("on_hull", 1, u8s(&hull))?;
    th.add_cell_data("liquid_eligible", 1, u8s(&f.eligible))?;
    th.write_file(&out.join("throats.vtu"))?;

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
    write_atomic(&out.join("cells.csv"), csv.as_bytes())?;

    let count = |bit: u8| c.flags.iter().filter(|&&x| x & bit != 0).count() as u32;
    let rep = net.last_refresh();
    let t3 = Instant::now();
    let summary = Summary {
        source: opts.source.clone(),
        grains: pos.len() as u32,
        cells: topo.num_cells() as u32,
        faces: topo.num_faces() as u32,
        hull_faces: hull.iter().filter(|&&h| h).count() as u32,
        edges: topo.num_edges() as u32,
        total_pore_volume: net.total_pore_volume(),
        unclamped_pore_volume: net.total_cell_volume() - net.total_grain_volume(),
        hull_volume,
        total_cell_volume: net.total_cell_volume(),
        grain_volume_in_hull: net.total_grain_volume(),
        flagged_cells: FlagCounts {
            inverted: count(CELL_INVERTED),
            poke_through: count(CELL_POKE_THROUGH),
            clamped: count(CELL_CLAMPED),
            overlap: count(CELL_OVERLAP),
            degenerate: count(CELL_DEGENERATE),
            poke_through_faces: rep.poke_through_faces,
        },
        liquid_eligible_cells: (0..topo.num_cells() as u32)
            .filter(|&i| net.cell_liquid_ok(i))
            .count() as u32,
        timing_s: Timing {
            triangulate: (t1 - t0).as_secs_f64(),
            geometry: (t2 - t1).as_secs_f64(),
            write: (t3 - t2).as_secs_f64(),
        },
    };
    let json = serde_json::to_string_pretty(&summary).map_err(|e| RunError::Io {
        path: out.join("summary.json"),
        source: std::io::Error::other(e),
    })?;
    write_atomic(&out.join("summary.json"), json.as_bytes())?;
    Ok(summary)
}

fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RunError> {
    let tmp = crate::io::vtk::tmp_path(path);
    let io = |source| RunError::Io {
        path: path.to_path_buf(),
        source,
    };
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}
