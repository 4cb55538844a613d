//! Exact-sign geometric predicates for the kernel: Shewchuk's `insphere` behind a cheaper
//! static filter, and `orient3d` with its first stage inlined. Both return a value with the sign
//! of the exact determinant.

use robust::{insphere, orient3d, Coord3D};

/// `robust`'s point type from an array.
#[inline(always)]
pub(crate) fn c3(p: [f64; 3]) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// Shewchuk's first-stage relative error bound of `insphere`, (16 + 224ε)ε.
const ISPERRBOUND_A: f64 = (16.0 + 224.0 * f64::EPSILON / 2.0) * (f64::EPSILON / 2.0);
/// Static bound on the permanent of the insphere determinant when every coordinate difference
/// is at most M in magnitude: 4 lifts ≤ 3M² times 3 terms ≤ 2M²·M, i.e. 72 M⁵; 1 % margin for
/// the rounding of the computed permanent, 1 % more for the squared comparison.
const INSPHERE_STATIC: f64 = 72.0 * 1.02 * ISPERRBOUND_A;
/// Its square, for the square-root-free test of [`insphere_filtered`] and [`insphere_float`].
const INSPHERE_STATIC_SQ: f64 = INSPHERE_STATIC * INSPHERE_STATIC;

/// `insphere(a, b, c, d, e)` with the sign of `robust::insphere`, cheaper in the common case:
/// the same first-stage determinant (same operations, same order), but certified by a static
/// bound 72·M⁵·errA instead of Shewchuk's computed permanent; when that bound cannot certify
/// the sign (near-cospherical points, or a lift outside [1e-50, 1e50] where the squared bound
/// could under- or overflow) the exact adaptive predicate decides. So the sign is always the
/// exact one.
#[inline(always)]
pub fn insphere_filtered(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3], e: [f64; 3]) -> f64 {
    let (det, l) = insphere_det(a, b, c, d, e);
    // Branches, not the selects of `insphere_float`: in the kernel's conflict test they are
    // well predicted and skip the bound's arithmetic (measured: 1.6 % more instructions per
    // build with selects).
    if l > 1e-50 && l < 1e50 {
        let l2 = l * l;
        if det * det > INSPHERE_STATIC_SQ * (l2 * l2 * l) {
            return det;
        }
    }
    insphere(c3(a), c3(b), c3(c), c3(d), c3(e))
}

/// The float stage of [`insphere_filtered`]: the determinant and whether the static bound
/// certifies its sign (then it is the exact sign). Branch-free, so a loop over lanes of queued
/// tests vectorizes.
#[inline(always)]
pub fn insphere_float(
    a: [f64; 3],
    b: [f64; 3],
    c: [f64; 3],
    d: [f64; 3],
    e: [f64; 3],
) -> (f64, bool) {
    let (det, l) = insphere_det(a, b, c, d, e);
    let l2 = l * l;
    let certified = (l > 1e-50) & (l < 1e50) & (det * det > INSPHERE_STATIC_SQ * (l2 * l2 * l));
    (det, certified)
}

/// Shewchuk's first-stage insphere determinant (same operations, same order as robust's) and
/// the largest lift L. Every coordinate difference is at most √L in magnitude, so the static
/// bound 72·M⁵·errA holds with M² = L. Comparing squares, det² > (72·errA)²·L⁵, needs no
/// square root and only three max operations (instead of twelve abs and eleven max); the
/// constant's 2 % margin covers the rounding of det², of L⁵ and of the lifts. L ≤ 3 M², so the
/// bound is at most 3^2.5 ≈ 16 times looser: still far below the determinant of any
/// configuration that is not nearly cospherical. Within [1e-50, 1e50] for L the squared bound
/// neither under- nor overflows.
#[inline(always)]
fn insphere_det(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3], e: [f64; 3]) -> (f64, f64) {
    let aex = a[0] - e[0];
    let bex = b[0] - e[0];
    let cex = c[0] - e[0];
    let dex = d[0] - e[0];
    let aey = a[1] - e[1];
    let bey = b[1] - e[1];
    let cey = c[1] - e[1];
    let dey = d[1] - e[1];
    let aez = a[2] - e[2];
    let bez = b[2] - e[2];
    let cez = c[2] - e[2];
    let dez = d[2] - e[2];
    let ab = aex * bey - bex * aey;
    let bc = bex * cey - cex * bey;
    let cd = cex * dey - dex * cey;
    let da = dex * aey - aex * dey;
    let ac = aex * cey - cex * aey;
    let bd = bex * dey - dex * bey;
    let abc = aez * bc - bez * ac + cez * ab;
    let bcd = bez * cd - cez * bd + dez * bc;
    let cda = cez * da + dez * ac + aez * cd;
    let dab = dez * ab + aez * bd + bez * da;
    let alift = aex * aex + aey * aey + aez * aez;
    let blift = bex * bex + bey * bey + bez * bez;
    let clift = cex * cex + cey * cey + cez * cez;
    let dlift = dex * dex + dey * dey + dez * dez;
    let det = (dlift * abc - clift * dab) + (blift * cda - alift * bcd);
    let mx = |a: f64, b: f64| if a > b { a } else { b };
    (det, mx(mx(alift, blift), mx(clift, dlift)))
}

/// Shewchuk's first-stage relative error bound of `orient3d`, (7 + 56ε)ε.
const O3DERRBOUND_A: f64 = (7.0 + 56.0 * f64::EPSILON / 2.0) * (f64::EPSILON / 2.0);

/// `robust::orient3d(a, b, c, d)`, the same value: its first stage (same operations, same order,
/// same error bound) inlined, and the library call only when that stage cannot certify the sign.
/// The walk and the hull tests call it about twenty times per insertion.
#[inline(always)]
pub fn orient3d_inline(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> f64 {
    let adx = a[0] - d[0];
    let bdx = b[0] - d[0];
    let cdx = c[0] - d[0];
    let ady = a[1] - d[1];
    let bdy = b[1] - d[1];
    let cdy = c[1] - d[1];
    let adz = a[2] - d[2];
    let bdz = b[2] - d[2];
    let cdz = c[2] - d[2];
    let bdxcdy = bdx * cdy;
    let cdxbdy = cdx * bdy;
    let cdxady = cdx * ady;
    let adxcdy = adx * cdy;
    let adxbdy = adx * bdy;
    let bdxady = bdx * ady;
    let det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * adz.abs()
        + (cdxady.abs() + adxcdy.abs()) * bdz.abs()
        + (adxbdy.abs() + bdxady.abs()) * cdz.abs();
    let errbound = O3DERRBOUND_A * permanent;
    if det > errbound || -det > errbound {
        return det;
    }
    orient3d(c3(a), c3(b), c3(c), c3(d))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Five random points on the sphere of radius `scale` (cospherical up to rounding).
    fn on_sphere(next: &mut impl FnMut() -> f64, scale: f64) -> [[f64; 3]; 5] {
        let mut pts = [[0.0f64; 3]; 5];
        for p in pts.iter_mut() {
            let (u, v) = (next() * 2.0 - 1.0, next() * std::f64::consts::TAU);
            let s = (1.0 - u * u).sqrt();
            *p = [
                scale * s * libm::cos(v),
                scale * s * libm::sin(v),
                scale * u,
            ];
        }
        pts
    }

    /// The filtered and the exact insphere agree in sign (zero included).
    fn assert_same_sign(pts: [[f64; 3]; 5], what: &str) {
        let exact = insphere(c3(pts[0]), c3(pts[1]), c3(pts[2]), c3(pts[3]), c3(pts[4]));
        let fast = insphere_filtered(pts[0], pts[1], pts[2], pts[3], pts[4]);
        let sign = |x: f64| x.signum() as i32 * i32::from(x != 0.0);
        assert_eq!(sign(exact), sign(fast), "{what}");
        // The branch-free stage certifies only exact signs, and agrees with the filtered one.
        let (det, certified) = insphere_float(pts[0], pts[1], pts[2], pts[3], pts[4]);
        if certified {
            assert_eq!(sign(det), sign(exact), "{what}");
            assert_eq!(det.to_bits(), fast.to_bits(), "{what}");
        }
    }

    /// The filtered predicate has the exact sign on random, near-cospherical and exactly
    /// cospherical configurations, at several scales.
    #[test]
    fn filtered_insphere_has_the_exact_sign() {
        let mut next = crate::math::test_uniform(0x9E37_79B9_7F4A_7C15);
        let mut tested = 0;
        for scale in [1e-30, 1e-3, 1.0, 1e4, 1e40] {
            for k in 0..4000 {
                // Points on the unit sphere (cospherical up to rounding), e perturbed by a tiny
                // radial amount for k % 3 == 1, exactly on a lattice sphere for k % 3 == 2.
                let mut pts = on_sphere(&mut next, scale);
                if k % 3 == 1 {
                    let f = 1.0 + (next() - 0.5) * 1e-14;
                    pts[4] = pts[4].map(|x| x * f);
                } else if k % 3 == 2 {
                    pts = [
                        [1.0, 0.0, 0.0],
                        [0.0, 1.0, 0.0],
                        [0.0, 0.0, 1.0],
                        [-1.0, 0.0, 0.0],
                        [0.0, -1.0, 0.0],
                    ];
                    pts = pts.map(|p| p.map(|x| x * scale));
                }
                assert_same_sign(pts, &format!("scale {scale:e}, case {k}"));
                tested += 1;
            }
        }
        assert_eq!(tested, 20_000);
    }

    /// The squared static bound is used only while the largest lift is in [1e-50, 1e50]; near
    /// both ends of that range (coordinates around 1e±25) the sign must still be exact.
    #[test]
    fn filtered_insphere_is_exact_near_the_range_limits() {
        let mut next = crate::math::test_uniform(0x2545_F491_4F6C_DD1D);
        for scale in [3e-26, 1e-25, 1e-24, 1e24, 1e25, 3e25] {
            for k in 0..2000 {
                let mut pts = on_sphere(&mut next, scale);
                if k % 2 == 1 {
                    let f = 1.0 + (next() - 0.5) * 1e-13;
                    pts[4] = pts[4].map(|x| x * f);
                }
                assert_same_sign(pts, &format!("scale {scale:e}, case {k}"));
            }
        }
    }
}
