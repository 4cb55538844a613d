//! Diagnostics: per-section digests of the state.
//!
//! Each section of `World` is serialised on its own and hashed with blake3, so when two runs
//! diverge the digest names the culprit (particles, contacts, rng, …). The world digest hashes
//! the section digests in a fixed order. The state never holds `-0.0` (see `math::canon`), so
//! these bytes compare values.

use crate::world::World;
use serde::Serialize;

pub type Digest = [u8; 32];

pub fn hex(d: &Digest) -> String {
    d.iter().map(|b| format!("{b:02x}")).collect()
}

fn hash<T: Serialize>(value: &T) -> Digest {
    let bytes = bincode::serde::encode_to_vec(value, bincode::config::standard())
        .expect("in-memory serialisation of plain data cannot fail");
    *blake3::hash(&bytes).as_bytes()
}

/// Digests of the sections of `World`, in a fixed order.
pub fn section_digests(w: &World) -> Vec<(&'static str, Digest)> {
    vec![
        ("clock", hash(&w.clock)),
        ("gravity", hash(&w.gravity)),
        ("law", hash(&w.law)),
        ("particles", hash(&w.particles)),
        ("walls", hash(&w.walls)),
        ("contacts", hash(&w.contacts)),
        ("coupling", hash(&w.coupling)),
        ("rng", hash(&w.rng)),
        ("phase", hash(&w.phase)),
        ("averages", hash(&w.averages)),
        ("liquid", hash(&w.liquid)),
    ]
}

pub fn world_digest(w: &World) -> Digest {
    let mut h = blake3::Hasher::new();
    for (name, d) in section_digests(w) {
        h.update(name.as_bytes());
        h.update(&d);
    }
    *h.finalize().as_bytes()
}
