//! Vectors and deterministic scalar functions.
//!
//! `Vec3` is nalgebra's fixed-size `Vector3<f64>`: plain IEEE arithmetic, never contracted into
//! FMA by rustc, so bit-portable. Transcendentals come from the `libm` crate, never from `std`
//! (glibc chooses FMA code paths by CPU, which would make results machine-dependent), or from
//! [`fdlibm_atan2`], a branch-free transcription of libm's `atan2` that gives its bits.
//! [`roots`] holds the bracketed root and minimum finders the laws solve with.

pub mod fdlibm_atan2;
pub mod roots;

pub type Vec3 = nalgebra::Vector3<f64>;

/// xorshift64 uniform numbers in [0, 1), for unit tests that need many cheap, seeded inputs
/// (the simulation's own streams are ChaCha, `world::rng`).
#[cfg(test)]
pub(crate) fn test_uniform(mut x: u64) -> impl FnMut() -> f64 {
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `x + 0.0` maps `-0.0` to `+0.0` and leaves every other value unchanged, so the saved state
/// never holds a negative zero and byte digests compare values, not signs of zero.
#[inline(always)]
pub fn canon(x: f64) -> f64 {
    x + 0.0
}

#[inline(always)]
pub fn canon3(v: Vec3) -> Vec3 {
    Vec3::new(canon(v.x), canon(v.y), canon(v.z))
}

#[inline(always)]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}
#[inline(always)]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}
#[inline(always)]
pub fn atan(x: f64) -> f64 {
    libm::atan(x)
}
#[inline(always)]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}
#[inline(always)]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}
#[inline(always)]
pub fn acos(x: f64) -> f64 {
    libm::acos(x)
}
#[inline(always)]
pub fn cbrt(x: f64) -> f64 {
    libm::cbrt(x)
}
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}
#[inline(always)]
pub fn pow(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// Unit vector; the zero vector maps to `fallback`.
#[inline]
pub fn normalize_or(v: Vec3, fallback: Vec3) -> Vec3 {
    let n2 = v.dot(&v);
    if n2 > 0.0 {
        v / n2.sqrt()
    } else {
        fallback
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// If rustc ever contracted `a*b + c` into a fused multiply-add, the result below would
    /// change: with these operands the unfused product rounds away exactly the bit the sum keeps.
    #[test]
    fn a_times_b_plus_c_is_not_fused() {
        let a = std::hint::black_box(1.0 + f64::EPSILON);
        let b = std::hint::black_box(1.0 - f64::EPSILON);
        let c = std::hint::black_box(-1.0);
        let unfused = a * b + c;
        let fused = a.mul_add(b, c);
        assert_eq!(unfused, 0.0, "a*b+c must round the product first");
        assert_eq!(fused, -f64::EPSILON * f64::EPSILON);
        assert_ne!(unfused.to_bits(), fused.to_bits());
    }

    #[test]
    fn canon_removes_negative_zero_only() {
        assert_eq!(canon(-0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(canon(-1.5).to_bits(), (-1.5f64).to_bits());
        assert_eq!(canon(3e-320).to_bits(), 3e-320f64.to_bits());
    }
}
