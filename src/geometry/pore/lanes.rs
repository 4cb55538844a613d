//! Structure-of-arrays chunks for the cell and face passes of the refresh.
//!
//! Why: the arithmetic, ≈ 250 scalar floating-point operations and one `atan2` per cell, was the
//! largest part of the cell pass. Gathering a chunk of cells into lane arrays first lets the
//! compiler run it for several cells per SIMD instruction (2 lanes in the baseline x86-64 build,
//! 4 in the AVX2 build; measured: 2.29 → 2.00 ms per refresh of 29 856 cells with AVX2, about
//! the same without, and 33.5 → 23.1 M instructions). The lane loop calls the
//! very functions the scalar formulas use ([`formulas::circumcentre`],
//! [`formulas::solid_angle_product`], …) and fdlibm's `atan2` in branch-free form
//! ([`fdlibm_atan2`], bitwise `libm::atan2`); vector lanes round like scalar operations and the
//! compiler does not reassociate floating-point code, so every result keeps its bits
//! (`tests/network_digest.rs` guards that).

use super::formulas;
use crate::math::{fdlibm_atan2, Vec3};

/// Cells per chunk: the lane arrays (≈ 9 kB) stay in L1.
pub(super) const CH: usize = 32;

/// Gathered inputs of a chunk, one lane per cell.
pub(super) struct CellIn {
    /// `p[v][axis][lane]`: vertex positions in stored slot order.
    pub p: [[[f64; CH]; 3]; 4],
    /// Edge lengths in `LOCAL_EDGES` order.
    pub l: [[f64; CH]; 6],
    /// Area of the face opposite each slot.
    pub area: [[f64; CH]; 4],
}

/// Lane results of a chunk.
pub(super) struct CellOut {
    pub centre: [[f64; CH]; 3],
    pub circumradius: [f64; CH],
    /// 6V in the right-handed sense (negative for a stored, positively oriented cell).
    pub det: [f64; CH],
    pub lmax: [f64; CH],
    /// [`formulas::solid_angle_product`] of the cell (used for equal radii).
    pub re: [f64; CH],
    pub im: [f64; CH],
    /// Its argument, Σ Ω_v / 2, by [`fdlibm_atan2::atan2_lane`]: NaN where that needs the
    /// library.
    pub arg: [f64; CH],
    /// (2 × face area)² per slot.
    pub face2: [[f64; CH]; 4],
}

impl CellIn {
    pub fn new() -> Self {
        CellIn {
            p: [[[0.0; CH]; 3]; 4],
            l: [[0.0; CH]; 6],
            area: [[0.0; CH]; 4],
        }
    }
}

impl CellOut {
    pub fn new() -> Self {
        CellOut {
            centre: [[0.0; CH]; 3],
            circumradius: [0.0; CH],
            det: [0.0; CH],
            lmax: [0.0; CH],
            re: [0.0; CH],
            im: [0.0; CH],
            arg: [0.0; CH],
            face2: [[0.0; CH]; 4],
        }
    }
}

/// The arithmetic of every lane of a chunk, branch-free. Lanes past the chunk's fill hold stale
/// inputs; their results are never read.
#[inline(always)]
pub(super) fn cell_lanes(i: &CellIn, o: &mut CellOut) {
    for j in 0..CH {
        let p = [0, 1, 2, 3].map(|v| Vec3::new(i.p[v][0][j], i.p[v][1][j], i.p[v][2][j]));
        let (cc, det) = formulas::circumcentre(p[0], p[1], p[2], p[3]);
        o.circumradius[j] = (cc - p[0]).norm();
        o.centre[0][j] = cc.x;
        o.centre[1][j] = cc.y;
        o.centre[2][j] = cc.z;
        o.det[j] = det;
        let l = [0, 1, 2, 3, 4, 5].map(|k| i.l[k][j]);
        let lmax = formulas::max_length(l);
        o.lmax[j] = lmax;
        // As in the scalar pass: v6 = −det, N = |v6|.
        let (re, im) = formulas::solid_angle_product(l, (-det).abs(), lmax);
        o.re[j] = re;
        o.im[j] = im;
        o.arg[j] = fdlibm_atan2::atan2_lane(im, re);
        for k in 0..4 {
            let a2 = 2.0 * i.area[k][j];
            o.face2[k][j] = a2 * a2;
        }
    }
}

/// Gathered vertex positions of a chunk of faces, `p[v][axis][lane]`.
pub(super) struct FaceIn {
    pub p: [[[f64; CH]; 3]; 3],
}

/// Lane results of a chunk of faces: the scalars of [`formulas::FaceBase`] and the
/// circumradius (used for equal radii).
pub(super) struct FaceOut {
    pub n2: [f64; CH],
    pub nn: [f64; CH],
    pub lu2: [f64; CH],
    pub lv2: [f64; CH],
    pub lw2: [f64; CH],
    pub rcc: [f64; CH],
}

impl FaceIn {
    pub fn new() -> Self {
        FaceIn {
            p: [[[0.0; CH]; 3]; 3],
        }
    }
}

impl FaceOut {
    pub fn new() -> Self {
        FaceOut {
            n2: [0.0; CH],
            nn: [0.0; CH],
            lu2: [0.0; CH],
            lv2: [0.0; CH],
            lw2: [0.0; CH],
            rcc: [0.0; CH],
        }
    }

    /// Lane `j` as a [`formulas::FaceBase`] (side vectors zero: the finishing step does not
    /// read them).
    #[inline(always)]
    pub fn base(&self, j: usize) -> formulas::FaceBase {
        formulas::FaceBase {
            u: Vec3::zeros(),
            v: Vec3::zeros(),
            w: Vec3::zeros(),
            n2: self.n2[j],
            nn: self.nn[j],
            lu2: self.lu2[j],
            lv2: self.lv2[j],
            lw2: self.lw2[j],
        }
    }
}

/// The arithmetic of every lane of a face chunk, branch-free ([`formulas::FaceBase::new`] and
/// [`formulas::equal_circumradius`], as in `formulas::face_hot`).
#[inline(always)]
pub(super) fn face_lanes(i: &FaceIn, o: &mut FaceOut) {
    for j in 0..CH {
        let p = [0, 1, 2].map(|v| Vec3::new(i.p[v][0][j], i.p[v][1][j], i.p[v][2][j]));
        let b = formulas::FaceBase::new(p);
        o.n2[j] = b.n2;
        o.nn[j] = b.nn;
        o.lu2[j] = b.lu2;
        o.lv2[j] = b.lv2;
        o.lw2[j] = b.lw2;
        o.rcc[j] = formulas::equal_circumradius(&b);
    }
}
