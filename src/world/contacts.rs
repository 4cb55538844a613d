use crate::math::Vec3;
use serde::{Deserialize, Serialize};

/// A contact key packs the two body ids into one sortable integer: particle ids are
/// 0..N, wall w has id N + w, and the smaller id is in the high half. Sorting keys sorts
/// contacts by (i, j), which fixes the canonical contact order.
pub type ContactKey = u64;

pub fn key(i: u32, j: u32) -> ContactKey {
    debug_assert!(i < j);
    ((i as u64) << 32) | j as u64
}

pub fn split(k: ContactKey) -> (u32, u32) {
    ((k >> 32) as u32, k as u32)
}

/// The impulses of the previous step, sorted by key, in the world frame: for a sphere pair
/// (i, j) the impulse on j (−impulse on i); for a wall contact (i, N + w) the impulse on the
/// sphere i.
/// Only non-zero impulses are kept: a zero warm start and an absent one are the same.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Contacts {
    pub keys: Vec<ContactKey>,
    pub impulse: Vec<Vec3>,
}

impl Contacts {
    pub fn len(&self) -> usize {
        self.keys.len()
    }

    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }
}
