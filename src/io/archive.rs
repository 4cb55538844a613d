//! The keyframe archive of a run folder: the scheduled checkpoints in `checkpoints/` and their
//! index `checkpoints/index.json` (step, file, world digest, why it was written, size).
//!
//! Keyframes are written every `output.checkpoint_every` steps, every
//! `output.keyframe_seconds` of wall time, at phase ends, at the start and at the end. The
//! wall clock only decides *when* a keyframe is written, never the physics; but a wall-clock
//! schedule makes the set of keyframe files differ from run to run (each file is still the
//! exact state at its step). Replay starts from the nearest keyframe at or before the event's
//! step and checks its world digest against the index.

use crate::io::checkpoint::{self, Checkpoint, CheckpointError};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

pub const INDEX_NAME: &str = "index.json";
pub const INDEX_FORMAT: u32 = 1;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Keyframe {
    /// Steps done in the state it holds.
    pub step: u64,
    /// File name inside `checkpoints/`.
    pub file: String,
    pub world_digest: String,
    /// `start`, `every`, `wall_clock`, `phase_end` or `end`.
    pub reason: String,
    pub bytes: u64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Index {
    pub format: u32,
    /// Sorted by step, then file name.
    pub keyframes: Vec<Keyframe>,
}

impl Default for Index {
    fn default() -> Self {
        Index {
            format: INDEX_FORMAT,
            keyframes: Vec::new(),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ArchiveError {
    #[error("{path}: {source}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: not a keyframe index: {reason}")]
    BadIndex { path: String, reason: String },
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error("keyframe {file}: world digest {found} differs from the index's {expected}")]
    DigestMismatch {
        file: String,
        expected: String,
        found: String,
    },
    #[error("no keyframe at or before step {step} in {dir}")]
    NoKeyframe { step: u64, dir: String },
}

pub fn index_path(run_dir: &Path) -> PathBuf {
    run_dir.join("checkpoints").join(INDEX_NAME)
}

impl Index {
    /// Adds a keyframe; one written again under the same name replaces the old entry.
    pub fn add(&mut self, k: Keyframe) {
        self.keyframes.retain(|x| x.file != k.file);
        let at = self
            .keyframes
            .partition_point(|x| (x.step, &x.file) < (k.step, &k.file));
        self.keyframes.insert(at, k);
    }
    /// Forgets keyframes after `step` (a run resumed at `step` writes them again).
    pub fn cut(&mut self, step: u64) {
        self.keyframes.retain(|k| k.step <= step);
    }
    /// The latest keyframe at or before `step`.
    pub fn nearest(&self, step: u64) -> Option<&Keyframe> {
        self.keyframes.iter().rev().find(|k| k.step <= step)
    }
}

/// Reads `RUN_DIR/checkpoints/index.json`; a missing index is an empty one.
pub fn read_index(run_dir: &Path) -> Result<Index, ArchiveError> {
    let path = index_path(run_dir);
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Index::default()),
        Err(source) => {
            return Err(ArchiveError::Io {
                path: path.display().to_string(),
                source,
            })
        }
    };
    let bad = |reason: String| ArchiveError::BadIndex {
        path: path.display().to_string(),
        reason,
    };
    let index: Index = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    if index.format != INDEX_FORMAT {
        return Err(bad(format!(
            "format {}, this build reads {INDEX_FORMAT}",
            index.format
        )));
    }
    Ok(index)
}

pub fn write_index(run_dir: &Path, index: &Index) -> Result<(), CheckpointError> {
    let text = serde_json::to_string_pretty(index).expect("index serialises");
    checkpoint::write_atomic(&index_path(run_dir), text.as_bytes())
}

/// Loads the nearest keyframe at or before `step` and checks its world digest against the
/// index (the checkpoint reader also checks it against the file's own header).
pub fn load_nearest(run_dir: &Path, step: u64) -> Result<(Keyframe, Checkpoint), ArchiveError> {
    let index = read_index(run_dir)?;
    let k = index
        .nearest(step)
        .ok_or_else(|| ArchiveError::NoKeyframe {
            step,
            dir: run_dir.display().to_string(),
        })?
        .clone();
    let ck = checkpoint::load(&run_dir.join("checkpoints").join(&k.file))?;
    if ck.header.world_digest != k.world_digest {
        return Err(ArchiveError::DigestMismatch {
            file: k.file,
            expected: k.world_digest,
            found: ck.header.world_digest,
        });
    }
    Ok((k, ck))
}
