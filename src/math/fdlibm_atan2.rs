//! `atan2` for SIMD lanes, bit for bit the `libm` crate's (FreeBSD msun / fdlibm `e_atan2.c`
//! and `s_atan.c`) on its main domain.
//!
//! Why: the refresh needs one `atan2` per cell (the solid-angle sum of the cell, see
//! `geometry::pore::formulas::solid_angle_product`); called one by one, `libm::atan2` took
//! about a fifth of the refresh. fdlibm's algorithm is branchy only in its choice of reduction
//! interval, and every interval's reduction has the form (a·t + b)/(c·t + d): with the
//! coefficients selected per lane (a = 1, b = 0 and c = 0, d = 1 give t itself; each such
//! product and sum is exact, so the reduced argument has the same bits as fdlibm's), one
//! division and one polynomial serve every lane, and the compiler vectorizes the loop around it.
//!
//! Domain: x and y finite and nonzero with |y/x| in [2⁻²⁶, 2⁶⁰]. There the result equals
//! `libm::atan2(y, x)` bit for bit (tested on millions of inputs, including every interval
//! boundary). Outside it (zeros, infinities, NaN, extreme ratios: the special cases of fdlibm)
//! the result is NaN, and callers fall back to `libm::atan2` (as [`atan2`] does; the refresh's
//! cell pass does the same per lane).
//!
//! Units: radians, in (−π, π]. Source: Sun Microsystems fdlibm 5.3 (1993), via the `libm`
//! crate 0.2 (`src/math/atan2.rs`, `src/math/atan.rs`), whose constants are used here.

// The constants by their bit patterns, as fdlibm's comments give them.
const PI: f64 = std::f64::consts::PI; // 0x400921FB_54442D18
const PI_LO: f64 = f64::from_bits(0x3CA1_A626_3314_5C07);

/// atan(0.5), atan(1), atan(1.5), atan(∞): high and low parts.
const ATANHI: [f64; 4] = [
    f64::from_bits(0x3FDD_AC67_0561_BB4F),
    f64::from_bits(0x3FE9_21FB_5444_2D18),
    f64::from_bits(0x3FEF_730B_D281_F69B),
    f64::from_bits(0x3FF9_21FB_5444_2D18),
];
const ATANLO: [f64; 4] = [
    f64::from_bits(0x3C7A_2B7F_222F_65E2),
    f64::from_bits(0x3C81_A626_3314_5C07),
    f64::from_bits(0x3C70_0788_7AF0_CBBD),
    f64::from_bits(0x3C91_A626_3314_5C07),
];
const AT: [f64; 11] = [
    f64::from_bits(0x3FD5_5555_5555_550D),
    f64::from_bits(0xBFC9_9999_9998_EBC4),
    f64::from_bits(0x3FC2_4924_9200_83FF),
    f64::from_bits(0xBFBC_71C6_FE23_1671),
    f64::from_bits(0x3FB7_45CD_C54C_206E),
    f64::from_bits(0xBFB3_B0F2_AF74_9A6D),
    f64::from_bits(0x3FB1_0D66_A0D0_3D51),
    f64::from_bits(0xBFAD_DE2D_52DE_FD9A),
    f64::from_bits(0x3FA9_7B4B_2476_0DEB),
    f64::from_bits(0xBFA2_B444_2C6A_6C2F),
    f64::from_bits(0x3F90_AD3A_E322_DA11),
];

/// Lower end of the domain of |y/x|: fdlibm returns t itself below 2⁻²⁷ (and treats ratios
/// below 2⁻⁶⁴ specially); one octave of margin.
const T_MIN: f64 = f64::from_bits(0x3E50_0000_0000_0000); // 2^-26
/// Upper end: fdlibm treats ratios above 2⁶⁴ specially and t ≥ 2⁶⁶ in `atan`.
const T_MAX: f64 = f64::from_bits(0x43B0_0000_0000_0000); // 2^60

/// fdlibm's `atan2(y, x)` on the domain above, NaN outside it. Branch-free.
#[inline(always)]
pub fn atan2_lane(y: f64, x: f64) -> f64 {
    let t = (y / x).abs();
    // fdlibm picks the interval by the high word of t; for t ≥ 0 "high word < H" is "t < the
    // double with high word H and low word 0": 7/16, 11/16, 19/16, 39/16.
    let (id0, id1, id2, id3) = (t >= 0.4375, t >= 0.6875, t >= 1.1875, t >= 2.4375);
    // (a·t + b)/(c·t + d): t; (2t − 1)/(2 + t); (t − 1)/(t + 1); (t − 1.5)/(1 + 1.5t); −1/t.
    let (a, b, c, d, hi, lo) = if id3 {
        (0.0, -1.0, 1.0, 0.0, ATANHI[3], ATANLO[3])
    } else if id2 {
        (1.0, -1.5, 1.5, 1.0, ATANHI[2], ATANLO[2])
    } else if id1 {
        (1.0, -1.0, 1.0, 1.0, ATANHI[1], ATANLO[1])
    } else if id0 {
        (2.0, -1.0, 1.0, 2.0, ATANHI[0], ATANLO[0])
    } else {
        // fdlibm returns x − x·(s1 + s2) here, which is 0 − ((x·S − 0) − x) exactly.
        (1.0, 0.0, 0.0, 1.0, 0.0, 0.0)
    };
    let x_red = (a * t + b) / (c * t + d);
    let z = x_red * x_red;
    let w = z * z;
    let s1 = z * (AT[0] + w * (AT[2] + w * (AT[4] + w * (AT[6] + w * (AT[8] + w * AT[10])))));
    let s2 = w * (AT[1] + w * (AT[3] + w * (AT[5] + w * (AT[7] + w * AT[9]))));
    let at = hi - (x_red * (s1 + s2) - lo - x_red);
    // Quadrants: fdlibm's m = 2·sign(x) + sign(y); (z − π_lo) − π is −(π − (z − π_lo)) exactly.
    let q = if x < 0.0 { PI - (at - PI_LO) } else { at };
    let r = if y < 0.0 { -q } else { q };
    let inside = (T_MIN..=T_MAX).contains(&t);
    if inside {
        r
    } else {
        f64::NAN
    }
}

/// `libm::atan2(y, x)`, bit for bit: [`atan2_lane`] where it applies, else the library.
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    or_library(atan2_lane(y, x), y, x)
}

/// Completes a lane result `lane` = [`atan2_lane`]`(y, x)`: itself inside the lane domain,
/// the library's `atan2(y, x)` where it is NaN. For callers that ran the lanes in bulk.
#[inline(always)]
pub fn or_library(lane: f64, y: f64, x: f64) -> f64 {
    if lane.is_nan() {
        libm::atan2(y, x)
    } else {
        lane
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(y: f64, x: f64) {
        let want = libm::atan2(y, x);
        let got = atan2(y, x);
        assert!(
            got.to_bits() == want.to_bits() || (got.is_nan() && want.is_nan()),
            "atan2({y:e}, {x:e}): {got:e} vs libm {want:e}"
        );
    }

    /// Random magnitudes over 2⁻⁷⁰…2⁷⁰ in ratio and ±10³⁰⁰ in scale, all four quadrants.
    #[test]
    fn equals_libm_bitwise_on_random_inputs() {
        let mut u = crate::math::test_uniform(0x9E37_79B9_7F4A_7C15);
        let mut lanes = 0;
        for _ in 0..2_000_000 {
            let scale = libm::exp2(600.0 * u() - 300.0);
            let ratio = libm::exp2(140.0 * u() - 70.0);
            let (sx, sy) = (
                if u() < 0.5 { -1.0 } else { 1.0 },
                if u() < 0.5 { -1.0 } else { 1.0 },
            );
            let (y, x) = (sy * ratio * scale, sx * scale);
            check(y, x);
            lanes += u32::from(!atan2_lane(y, x).is_nan());
        }
        // The lane path must carry most of them (ratios 2⁻²⁶…2⁶⁰ are 86/140 of the draws).
        assert!(lanes > 1_100_000, "{lanes}");
    }

    /// Around every interval boundary of the reduction and the ends of the domain, to the ulp.
    #[test]
    fn equals_libm_bitwise_at_boundaries() {
        for t in [0.4375, 0.6875, 1.1875, 2.4375, T_MIN, T_MAX, 1.0, 0.5, 1.5] {
            let mut v = t;
            for _ in 0..64 {
                v = f64::from_bits(v.to_bits() - 1);
            }
            for _ in 0..128 {
                for x in [1.0, -1.0, 3.7, -0.21, 1e-200, -1e200] {
                    check(v * x, x);
                    check(-v * x, x);
                }
                v = f64::from_bits(v.to_bits() + 1);
            }
        }
    }

    #[test]
    fn domain_ends_are_powers_of_two() {
        assert_eq!(T_MIN, libm::exp2(-26.0));
        assert_eq!(T_MAX, libm::exp2(60.0));
    }

    /// fdlibm's special cases are left to the library.
    #[test]
    fn special_cases_fall_back() {
        let specials = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            5e-324,
        ];
        for &y in &specials {
            for &x in &specials {
                check(y, x);
            }
        }
        assert!(atan2_lane(0.0, 1.0).is_nan());
        assert!(atan2_lane(1.0, 0.0).is_nan());
        assert!(atan2_lane(1e-30, 1.0).is_nan());
    }
}
