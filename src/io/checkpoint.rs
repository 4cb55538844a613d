//! Checkpoint files (DESIGN.md §5).
//!
//! ```text
//! "WETGRAN\x01" | format version u32 LE | header length u32 LE | header (JSON)
//!   | body length u64 LE | body = zstd(bincode(World, resolved scenario)) | blake3 of all before
//! ```
//! The header is readable without decoding the body (`wetgran info`). Reading checks magic,
//! version, lengths, checksum, decoding and the world digest, in that order, and names the
//! first thing that is wrong; it never panics. Writing goes to a temporary file in the same
//! folder that is synced and renamed, so a crash leaves either the old file or the new one.

use crate::diag::{hex, section_digests, world_digest};
use crate::world::World;
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};

pub const MAGIC: &[u8; 8] = b"WETGRAN\x01";
/// 2: bridges carry a stable structure id; the liquid counts structure and event ids.
/// 3: the pore network moves into the liquid and saves its topology and eligibility only.
/// 4: clusters (filled throats) and the liquid awaiting condensation.
/// 5: clusters' filled pore bodies and the trapped cells.
pub const FORMAT_VERSION: u32 = 5;
const ZSTD_LEVEL: i32 = 3;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub format_version: u32,
    pub crate_version: String,
    pub git_rev: String,
    pub target: String,
    pub scenario_name: String,
    pub scenario_hash: String,
    pub step: u64,
    pub time: f64,
    pub phase: String,
    pub world_digest: String,
    pub sections: Vec<(String, String)>,
}

#[derive(Serialize, Deserialize)]
struct Body {
    world: World,
    scenario_toml: String,
}

/// A checkpoint read back: the world and the resolved scenario it was run with.
#[derive(Clone, Debug)]
pub struct Checkpoint {
    pub header: Header,
    pub world: World,
    pub scenario_toml: String,
}

#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: not a wetgran checkpoint (bad magic bytes)")]
    NotACheckpoint { path: String },
    #[error("{path}: checkpoint format version {found}, this build reads version {supported}")]
    VersionMismatch {
        path: String,
        found: u32,
        supported: u32,
    },
    #[error("{path}: truncated: {what} needs {needed} bytes, file has {have}")]
    Truncated {
        path: String,
        what: &'static str,
        needed: u64,
        have: u64,
    },
    #[error("{path}: corrupted: {reason}")]
    Corrupted { path: String, reason: String },
    #[error("{path}: written by scenario {found}, expected {expected}")]
    ScenarioMismatch {
        path: String,
        expected: String,
        found: String,
    },
}

pub fn header_for(world: &World, scenario_name: &str, scenario_hash: &str, phase: &str) -> Header {
    Header {
        format_version: FORMAT_VERSION,
        crate_version: env!("CARGO_PKG_VERSION").to_string(),
        git_rev: env!("WETGRAN_GIT_REV").to_string(),
        target: env!("WETGRAN_TARGET").to_string(),
        scenario_name: scenario_name.to_string(),
        scenario_hash: scenario_hash.to_string(),
        step: world.clock.step,
        time: world.clock.time(),
        phase: phase.to_string(),
        world_digest: hex(&world_digest(world)),
        sections: section_digests(world)
            .into_iter()
            .map(|(n, d)| (n.to_string(), hex(&d)))
            .collect(),
    }
}

/// Serialises a checkpoint to bytes.
pub fn encode(header: &Header, world: &World, scenario_toml: &str) -> Vec<u8> {
    let body = Body {
        world: world.clone(),
        scenario_toml: scenario_toml.to_string(),
    };
    let raw = bincode::serde::encode_to_vec(&body, bincode::config::standard())
        .expect("in-memory serialisation of plain data cannot fail");
    let packed = zstd::bulk::compress(&raw, ZSTD_LEVEL).expect("zstd compression of a buffer");
    let head = serde_json::to_vec(header).expect("header serialises");
    let mut out = Vec::with_capacity(packed.len() + head.len() + 64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    out.extend_from_slice(&(head.len() as u32).to_le_bytes());
    out.extend_from_slice(&head);
    out.extend_from_slice(&(packed.len() as u64).to_le_bytes());
    out.extend_from_slice(&packed);
    let sum = blake3::hash(&out);
    out.extend_from_slice(sum.as_bytes());
    out
}

/// Writes atomically: temporary file in the same folder, fsync, rename, fsync the folder.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CheckpointError> {
    let io = |source| CheckpointError::Io {
        path: path.display().to_string(),
        source,
    };
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp: PathBuf = dir.join(format!(".{name}.tmp.{}", std::process::id()));
    {
        let mut f = std::fs::File::create(&tmp).map_err(io)?;
        f.write_all(bytes).map_err(io)?;
        f.sync_all().map_err(io)?;
    }
    std::fs::rename(&tmp, path).map_err(io)?;
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all(); // best effort: not every filesystem syncs directories
    }
    Ok(())
}

pub fn save(
    path: &Path,
    world: &World,
    scenario_name: &str,
    scenario_toml: &str,
    scenario_hash: &str,
    phase: &str,
) -> Result<Header, CheckpointError> {
    let header = header_for(world, scenario_name, scenario_hash, phase);
    write_atomic(path, &encode(&header, world, scenario_toml))?;
    Ok(header)
}

struct Cursor<'a> {
    bytes: &'a [u8],
    at: usize,
    path: &'a str,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: u64, what: &'static str) -> Result<&'a [u8], CheckpointError> {
        let have = (self.bytes.len() - self.at) as u64;
        if n > have {
            return Err(CheckpointError::Truncated {
                path: self.path.to_string(),
                what,
                needed: self.at as u64 + n,
                have: self.bytes.len() as u64,
            });
        }
        let s = &self.bytes[self.at..self.at + n as usize];
        self.at += n as usize;
        Ok(s)
    }
}

fn parts<'a>(bytes: &'a [u8], path: &'a str) -> Result<(Header, &'a [u8]), CheckpointError> {
    let mut c = Cursor { bytes, at: 0, path };
    let corrupted = |reason: String| CheckpointError::Corrupted {
        path: path.to_string(),
        reason,
    };
    if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
        return Err(CheckpointError::NotACheckpoint {
            path: path.to_string(),
        });
    }
    c.take(8, "magic")?;
    let version = u32::from_le_bytes(c.take(4, "format version")?.try_into().unwrap());
    if version != FORMAT_VERSION {
        return Err(CheckpointError::VersionMismatch {
            path: path.to_string(),
            found: version,
            supported: FORMAT_VERSION,
        });
    }
    let head_len = u32::from_le_bytes(c.take(4, "header length")?.try_into().unwrap());
    let head = c.take(head_len as u64, "header")?;
    let body_len = u64::from_le_bytes(c.take(8, "body length")?.try_into().unwrap());
    let body = c.take(body_len, "body")?;
    let end = c.at;
    let sum = c.take(32, "checksum")?;
    if c.at != bytes.len() {
        return Err(corrupted(format!(
            "{} trailing bytes after the checksum",
            bytes.len() - c.at
        )));
    }
    if blake3::hash(&bytes[..end]).as_bytes() != sum {
        return Err(corrupted("checksum does not match the contents".into()));
    }
    let header: Header =
        serde_json::from_slice(head).map_err(|e| corrupted(format!("header: {e}")))?;
    Ok((header, body))
}

/// Reads only the header (checks everything up to and including the checksum).
pub fn read_header(path: &Path) -> Result<Header, CheckpointError> {
    let p = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
        path: p.clone(),
        source,
    })?;
    Ok(parts(&bytes, &p)?.0)
}

/// Decodes checkpoint bytes; `path` names the source in errors.
pub fn decode(bytes: &[u8], path: &str) -> Result<Checkpoint, CheckpointError> {
    let (header, packed) = parts(bytes, path)?;
    let corrupted = |reason: String| CheckpointError::Corrupted {
        path: path.to_string(),
        reason,
    };
    let raw = zstd::stream::decode_all(packed).map_err(|e| corrupted(format!("zstd: {e}")))?;
    let (body, used): (Body, usize) =
        bincode::serde::decode_from_slice(&raw, bincode::config::standard())
            .map_err(|e| corrupted(format!("body: {e}")))?;
    if used != raw.len() {
        return Err(corrupted("body has trailing bytes".into()));
    }
    let digest = hex(&world_digest(&body.world));
    if digest != header.world_digest {
        return Err(corrupted(format!(
            "world digest {digest} differs from the header's {}",
            header.world_digest
        )));
    }
    Ok(Checkpoint {
        header,
        world: body.world,
        scenario_toml: body.scenario_toml,
    })
}

pub fn load(path: &Path) -> Result<Checkpoint, CheckpointError> {
    let p = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| CheckpointError::Io {
        path: p.clone(),
        source,
    })?;
    decode(&bytes, &p)
}

/// Loads a checkpoint and checks that it was written by the expected scenario.
pub fn load_for(path: &Path, scenario_hash: &str) -> Result<Checkpoint, CheckpointError> {
    let ck = load(path)?;
    if ck.header.scenario_hash != scenario_hash {
        return Err(CheckpointError::ScenarioMismatch {
            path: path.display().to_string(),
            expected: scenario_hash.to_string(),
            found: ck.header.scenario_hash.clone(),
        });
    }
    Ok(ck)
}
