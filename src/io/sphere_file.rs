//! Sphere files: a table of sphere centres and radii, one sphere per line, as packings from
//! tomography or other codes come (read by `wetgran network`).
//!
//! Format: a header line naming the columns, then one line per sphere.
//! - The header names columns `x`, `y`, `z` and `r` (any case, any order, optionally in double
//!   quotes), each exactly once; other columns (an `id`, a label) are allowed and ignored.
//! - The separator is the header's: a comma if it has one, else a semicolon, else a tab, else
//!   runs of spaces. Every data line has as many fields as the header.
//! - Blank lines and lines starting with `#` are skipped; line endings LF, CRLF or CR; a UTF-8
//!   byte-order mark is skipped.
//! - The text may be zstd-compressed (told by its magic bytes, whatever the name).
//! - Numbers are finite, with a decimal point (not a comma). Nonzero coordinates and radii must
//!   lie between [`VALUE_MIN`] (1e-40) and [`VALUE_MAX`] (1e50) in magnitude, so that the exact geometric
//!   predicates of the tetrahedralization neither underflow nor overflow (change the length
//!   unit otherwise); radii are positive.
//!
//! Every problem is reported with the file and the 1-based line of the (decompressed) text.

use crate::math::Vec3;
use std::path::{Path, PathBuf};

/// Smallest magnitude of a nonzero coordinate or radius (also [`crate::geometry::delaunay`]'s
/// limit).
pub const VALUE_MIN: f64 = crate::geometry::delaunay::COORD_MIN;
/// Largest magnitude of a coordinate or radius (also [`crate::geometry::delaunay`]'s limit).
pub const VALUE_MAX: f64 = crate::geometry::delaunay::COORD_MAX;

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
    #[error("gzip-compressed: decompress it first (zstd-compressed files are read directly)")]
    Gzip,
    #[error("no header line: expected a line naming the columns x, y, z, r before the data")]
    MissingHeader,
    #[error("header {header:?} has no column named {column:?} (columns x, y, z and r are needed; others are ignored)")]
    MissingColumn {
        header: String,
        column: &'static str,
    },
    #[error("header {header:?} names column {column:?} more than once")]
    RepeatedColumn {
        header: String,
        column: &'static str,
    },
    #[error("expected {expected} fields as in the header, found {found}")]
    ColumnCount { expected: usize, found: usize },
    #[error("column {column}: {text:?} is not a number{hint}")]
    NotANumber {
        column: &'static str,
        text: String,
        hint: &'static str,
    },
    #[error("column {column}: {text:?} is not a finite number")]
    NonFinite { column: &'static str, text: String },
    #[error(
        "column {column}: {text} is out of range: nonzero values must lie between {VALUE_MIN:e} \
         and {VALUE_MAX:e} in magnitude (the exact geometric predicates would underflow or \
         overflow); change the length unit"
    )]
    OutOfRange { column: &'static str, text: String },
    #[error("radius {0} must be positive")]
    BadRadius(f64),
    #[error("sphere centre coincides with the sphere on line {0}")]
    Duplicate(u32),
    #[error("grains {first} and {second} of the checkpoint have the same centre")]
    DuplicateGrain { first: u32, second: u32 },
    #[error("{0} spheres: need at least 4 for a tetrahedralization")]
    TooFew(usize),
    #[error("all {0} sphere centres are coplanar (or collinear): no tetrahedron can be formed")]
    Flat(usize),
    #[error(
        "the sphere centres lie in one plane: the hull is {thickness:e} thick (its volume over \
         its area), {relative:.1e} of the mean radius; a pore network needs a 3D packing"
    )]
    NearlyFlat { thickness: f64, relative: f64 },
}

/// First bytes of a zstd frame (RFC 8878 §3.1.1).
const ZSTD_MAGIC: [u8; 4] = [0x28, 0xB5, 0x2F, 0xFD];
/// First bytes of a gzip member (RFC 1952 §2.3.1).
const GZIP_MAGIC: [u8; 2] = [0x1F, 0x8B];

/// Reads a sphere file, plain or zstd-compressed.
pub fn load_spheres_csv(path: &Path) -> Result<Spheres, SphereFileError> {
    let bytes = std::fs::read(path).map_err(|e| SphereFileError {
        path: path.to_path_buf(),
        line: 0,
        kind: SphereErrorKind::Io(e.to_string()),
    })?;
    parse_sphere_bytes(bytes, path)
}

/// Parses the bytes of a sphere file (already read: the caller may have looked at them to tell
/// a checkpoint, and a pipe cannot be read twice); `path` names the source in errors.
pub fn parse_sphere_bytes(bytes: Vec<u8>, path: &Path) -> Result<Spheres, SphereFileError> {
    let whole = |kind| SphereFileError {
        path: path.to_path_buf(),
        line: 0,
        kind,
    };
    if bytes.starts_with(&GZIP_MAGIC) {
        return Err(whole(SphereErrorKind::Gzip));
    }
    let bytes = if bytes.starts_with(&ZSTD_MAGIC) {
        zstd::decode_all(&bytes[..])
            .map_err(|e| whole(SphereErrorKind::Io(format!("bad zstd data: {e}"))))?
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

/// How the fields of a line are separated (told by the header).
#[derive(Clone, Copy)]
enum Separator {
    Char(char),
    Spaces,
}

impl Separator {
    fn of_header(line: &str) -> Self {
        [',', ';', '\t']
            .into_iter()
            .find(|&c| line.contains(c))
            .map_or(Separator::Spaces, Separator::Char)
    }

    /// The fields of `line`, trimmed and unquoted, into `out`.
    fn split<'a>(self, line: &'a str, out: &mut Vec<&'a str>) {
        out.clear();
        let unquote = |f: &'a str| {
            let f = f.trim();
            f.strip_prefix('"')
                .and_then(|g| g.strip_suffix('"'))
                .unwrap_or(f)
        };
        match self {
            Separator::Char(c) => out.extend(line.split(c).map(unquote)),
            Separator::Spaces => out.extend(line.split_whitespace().map(unquote)),
        }
    }
}

/// A header line or field as quoted in messages: at most 80 characters.
fn quoted(line: &str) -> String {
    const MAX: usize = 80;
    match line.char_indices().nth(MAX) {
        Some((i, _)) => format!("{}…", &line[..i]),
        None => line.to_string(),
    }
}

/// Parses sphere-file text; `path` names the source in errors.
pub fn parse_spheres_csv(text: &str, path: &Path) -> Result<Spheres, SphereFileError> {
    let err = |line: u32, kind| SphereFileError {
        path: path.to_path_buf(),
        line,
        kind,
    };
    const NAMES: [&str; 4] = ["x", "y", "z", "r"];
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    // LF or CRLF (`lines` drops the CR); a file with CRs and no LF has old-Mac line ends.
    let lines: Box<dyn Iterator<Item = &str>> = if !text.contains('\n') && text.contains('\r') {
        Box::new(text.split('\r'))
    } else {
        Box::new(text.lines())
    };
    // Per column of the header: which of x, y, z, r it is, if any.
    let mut layout: Option<(Separator, Vec<Option<usize>>)> = None;
    let mut fields: Vec<&str> = Vec::new();
    let mut out = Spheres {
        pos: Vec::new(),
        radius: Vec::new(),
        lines: Vec::new(),
    };
    for (i, raw) in lines.enumerate() {
        let ln = (i + 1) as u32;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let Some((sep, cols)) = &layout else {
            let sep = Separator::of_header(line);
            sep.split(line, &mut fields);
            if fields.iter().all(|f| f.parse::<f64>().is_ok()) {
                return Err(err(ln, SphereErrorKind::MissingHeader));
            }
            let lower: Vec<String> = fields.iter().map(|f| f.to_ascii_lowercase()).collect();
            for name in NAMES {
                let header = || quoted(line);
                match lower.iter().filter(|f| *f == name).count() {
                    0 => {
                        let kind = SphereErrorKind::MissingColumn {
                            header: header(),
                            column: name,
                        };
                        return Err(err(ln, kind));
                    }
                    1 => {}
                    _ => {
                        let kind = SphereErrorKind::RepeatedColumn {
                            header: header(),
                            column: name,
                        };
                        return Err(err(ln, kind));
                    }
                }
            }
            let cols = lower
                .iter()
                .map(|f| NAMES.iter().position(|n| n == f))
                .collect();
            layout = Some((sep, cols));
            continue;
        };
        sep.split(line, &mut fields);
        if fields.len() != cols.len() {
            let kind = SphereErrorKind::ColumnCount {
                expected: cols.len(),
                found: fields.len(),
            };
            return Err(err(ln, kind));
        }
        let mut v = [0.0f64; 4];
        for (text, k) in fields.iter().zip(cols) {
            let Some(k) = *k else { continue };
            v[k] = number(text, NAMES[k]).map_err(|kind| err(ln, kind))?;
        }
        if v[3] <= 0.0 {
            return Err(err(ln, SphereErrorKind::BadRadius(v[3])));
        }
        out.pos.push(Vec3::new(v[0], v[1], v[2]));
        out.radius.push(v[3]);
        out.lines.push(ln);
    }
    if layout.is_none() {
        return Err(err(0, SphereErrorKind::MissingHeader));
    }
    if out.pos.len() < 4 {
        return Err(err(0, SphereErrorKind::TooFew(out.pos.len())));
    }
    Ok(out)
}

/// The value of field `text` of column `column`, checked to be finite and in range.
fn number(text: &str, column: &'static str) -> Result<f64, SphereErrorKind> {
    let x: f64 = text.parse().map_err(|_| SphereErrorKind::NotANumber {
        column,
        text: quoted(text),
        hint: if text.contains(',') {
            " (decimal commas are not read: use a point)"
        } else {
            ""
        },
    })?;
    let spelled_infinite = {
        let t = text.trim_start_matches(['+', '-']).to_ascii_lowercase();
        t == "inf" || t == "infinity"
    };
    if x.is_nan() || spelled_infinite {
        return Err(SphereErrorKind::NonFinite {
            column,
            text: quoted(text),
        });
    }
    // Overflow (1e400) parses as infinite; underflow (1e-400) as 0, which is in range.
    if x.abs() > VALUE_MAX || (x != 0.0 && x.abs() < VALUE_MIN) {
        return Err(SphereErrorKind::OutOfRange {
            column,
            text: quoted(text),
        });
    }
    Ok(x)
}
