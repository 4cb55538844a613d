//! The passes of [`PoreNetwork::refresh`](super::PoreNetwork::refresh): edges, faces, cells,
//! local Delaunay check. `rad(v)` is the radius of grain v.

use super::{
    formulas, CellArrays, EdgeArrays, FaceArrays, Point3, RefreshReport, CELL_CLAMPED,
    CELL_INVERTED, CELL_OVERLAP, CELL_POKE_THROUGH, FACE_POKE_THROUGH,
};
use crate::geometry::delaunay::{Triangulation, NONE};
use crate::math::Vec3;

#[inline(never)]
pub(super) fn refresh_edges<P: Point3>(
    t: &Triangulation,
    pos: &[P],
    rad: impl Fn(u32) -> f64,
    e: &mut EdgeArrays,
) {
    let out = e.length.iter_mut().zip(e.gap.iter_mut());
    for (&[a, b], (len, gap)) in t.edges.iter().zip(out) {
        let d = (pos[b as usize].vec3() - pos[a as usize].vec3()).norm();
        *len = d;
        *gap = d - rad(a) - rad(b);
    }
}

/// Face pass; returns the number of poke-through faces.
#[inline(never)]
pub(super) fn refresh_faces<P: Point3>(
    t: &Triangulation,
    pos: &[P],
    rad: impl Fn(u32) -> f64,
    f: &mut FaceArrays,
) -> u32 {
    let mut poke = 0;
    let out = f
        .area
        .iter_mut()
        .zip(f.void_area.iter_mut())
        .zip(f.throat_radius.iter_mut().zip(f.flags.iter_mut()));
    for (tri, ((area, void_area), (throat, flags))) in t.faces.iter().zip(out) {
        let p = tri.map(|v| pos[v as usize].vec3());
        let r = tri.map(&rad);
        let h = formulas::face_hot(p, r);
        *area = h.area;
        *void_area = h.void_area;
        *throat = h.throat_radius;
        *flags = h.flags;
        poke += u32::from(h.flags & FACE_POKE_THROUGH != 0);
    }
    poke
}

/// Cell pass: the pieces of [`formulas::cell_hot_with`] (same operations, same bits), in two
/// loops: this one stores everything but what needs the one `atan2` of an equal-radii cell, and
/// parks that call's arguments in the output arrays (no scratch allocation); [`finish_cells`]
/// then makes the calls. The rare exact tests (near-flat sign, poke-through distance) re-read
/// the positions out of line.
#[inline(never)]
pub(super) fn refresh_cells<P: Point3>(
    t: &Triangulation,
    pos: &[P],
    rad: impl Fn(u32) -> f64,
    e: &EdgeArrays,
    f: &FaceArrays,
    c: &mut CellArrays,
    rep: &mut RefreshReport,
) {
    let nc = t.cells.len();
    let (cells, cell_edges, cell_faces) =
        (&t.cells[..nc], &t.cell_edges[..nc], &t.cell_faces[..nc]);
    let (volume, grain_volume) = (&mut c.volume[..nc], &mut c.grain_volume[..nc]);
    let (pore_volume, flags_out) = (&mut c.pore_volume[..nc], &mut c.flags[..nc]);
    let (centre, circumradius) = (&mut c.circumcentre[..nc], &mut c.circumradius[..nc]);
    let pore_radius = &mut c.pore_radius[..nc];
    let gather = |w: [u32; 4]| w.map(|v| pos[v as usize].vec3());
    for i in 0..nc {
        let w = cells[i];
        let p = gather(w);
        let (cc, det) = formulas::circumcentre(p[0], p[1], p[2], p[3]);
        // Stored cells are positive in robust's sense, i.e. det < 0 in the right-handed one.
        let v6 = -det;
        let cr = (cc - p[0]).norm();
        centre[i] = [cc.x, cc.y, cc.z];
        circumradius[i] = cr;
        let r = w.map(&rad);
        pore_radius[i] = cr - formulas::max_radius(r);
        let l = cell_edges[i].map(|ei| e.length[ei as usize]);
        let lmax = formulas::max_length(l);
        let n = v6.abs();
        let equal = r[0] == r[1] && r[1] == r[2] && r[2] == r[3];
        let mut fl =
            formulas::inverted_flag(v6, lmax, || gather(w)) | formulas::overlap_flag(l, r, equal);
        let face2 = cell_faces[i].map(|fi| {
            let a2 = 2.0 * f.area[fi as usize];
            a2 * a2
        });
        let mask = formulas::poke_candidates(n, r, face2);
        if mask != 0 && formulas::poke_exact(gather(w), r, mask) {
            fl |= CELL_POKE_THROUGH;
        }
        volume[i] = n;
        if equal {
            let (re, im) = formulas::solid_angle_product(l, n, lmax);
            grain_volume[i] = re;
            pore_volume[i] = im;
            fl |= PENDING_ATAN2;
        } else {
            grain_volume[i] = formulas::unequal_sector_volume(l, n, r);
        }
        flags_out[i] = fl;
    }
    finish_cells(t, rad, c, rep);
}

/// Temporary `flags` bit of the cell pass: the cell's grain volume still needs its `atan2`
/// (equal radii); meanwhile `grain_volume` / `pore_volume` hold the (re, im) of the solid-angle
/// product and `volume` holds N = |6V|. Cleared by [`finish_cells`].
const PENDING_ATAN2: u8 = 0x80;

/// Second loop of the cell pass: the `atan2` of each pending cell, back to back (independent
/// calls that overlap in the pipeline, instead of one long latency chain inside each cell's
/// work), then the volumes, the clamping and the counters, as in [`formulas::cell_hot_with`].
#[inline(always)]
fn finish_cells(
    t: &Triangulation,
    rad: impl Fn(u32) -> f64,
    c: &mut CellArrays,
    rep: &mut RefreshReport,
) {
    let out = c
        .volume
        .iter_mut()
        .zip(c.grain_volume.iter_mut())
        .zip(c.pore_volume.iter_mut().zip(c.flags.iter_mut()));
    for (w, ((vol, g), (pv, fl))) in t.cells.iter().zip(out) {
        let gv = if *fl & PENDING_ATAN2 != 0 {
            formulas::equal_sector_volume(*g, *pv, rad(w[0]))
        } else {
            *g
        };
        let (v, p, clamped) = formulas::cell_volumes(*vol, gv);
        let f = (*fl & !PENDING_ATAN2) | clamped;
        (*vol, *g, *pv, *fl) = (v, gv, p, f);
        rep.inverted_cells += u32::from(f & CELL_INVERTED != 0);
        rep.poke_through_cells += u32::from(f & CELL_POKE_THROUGH != 0);
        rep.clamped_cells += u32::from(f & CELL_CLAMPED != 0);
        rep.overlap_cells += u32::from(f & CELL_OVERLAP != 0);
    }
}

/// Interior faces whose far vertex lies strictly inside the circumsphere of the face's lower
/// cell.
#[inline(never)]
pub(super) fn count_non_delaunay<P: Point3>(
    t: &Triangulation,
    face_far: &[u32],
    pos: &[P],
    c: &CellArrays,
) -> u32 {
    let mut count = 0;
    // All cell arrays re-sliced to one length, so one bounds check on c0 covers every read.
    let nc = c.volume.len();
    let (centre, radius) = (&c.circumcentre[..nc], &c.circumradius[..nc]);
    let (flags, volume) = (&c.flags[..nc], &c.volume[..nc]);
    for (&far, fc) in face_far.iter().zip(t.face_cells.iter()) {
        if far == NONE {
            continue;
        }
        // Float filter on the stored circumsphere. The computed circumcentre's relative error
        // grows like ε·R³/V; with V ≥ 1e-9·R³ it stays far below the 1e-6 margin, so the
        // float answer is certain outside that margin. Near ties, inverted and sliver cells
        // go to the exact predicate.
        let c0 = fc[0] as usize;
        let cc = Vec3::from(centre[c0]);
        let rc = radius[c0];
        let r2 = rc * rc;
        let d2 = (pos[far as usize].vec3() - cc).norm_squared();
        let well_shaped =
            flags[c0] & CELL_INVERTED == 0 && r2.is_finite() && volume[c0] > 1e-9 * r2 * rc;
        let violated = if well_shaped && (d2 - r2).abs() > 1e-6 * r2 {
            d2 < r2
        } else {
            exact_violation(t, pos, c0, far)
        };
        count += u32::from(violated);
    }
    count
}

/// Exact local Delaunay test of cell `c` against vertex `far`, sign-corrected for orientation.
/// Rare (near ties and badly shaped cells), so kept out of the float-filter loop.
#[cold]
#[inline(never)]
fn exact_violation<P: Point3>(t: &Triangulation, pos: &[P], c: usize, far: u32) -> bool {
    let q = |i: u32| {
        let v = pos[i as usize].vec3();
        robust::Coord3D {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    };
    let w = t.cells[c];
    let o = robust::orient3d(q(w[0]), q(w[1]), q(w[2]), q(w[3]));
    let s = robust::insphere(q(w[0]), q(w[1]), q(w[2]), q(w[3]), q(far));
    (o > 0.0 && s > 0.0) || (o < 0.0 && s < 0.0)
}
