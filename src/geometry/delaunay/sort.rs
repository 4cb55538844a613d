//! Insertion order for Bowyer–Watson: BRIO rounds, Hilbert order inside each round.
//!
//! Why: a walk-based point location is fast only when consecutive insertions are close in space
//! (Hilbert order keeps them close), and BRIO (biased randomized insertion order, Amenta–Choi–Rote
//! 2003) keeps the expected cavity size bounded even for adversarial inputs such as lattices, where
//! a pure space-filling-curve order can grow long thin hull fans. The "randomness" is a fixed hash
//! of the input index, so the order, and therefore the triangulation of cospherical ties, is a pure
//! function of the input.

/// Bits per axis of the quantized Hilbert coordinates (3 × 20 = 60-bit keys).
const HILBERT_BITS: u32 = 20;

/// Smallest number of points wanted in the first BRIO round.
const FIRST_ROUND_MIN: usize = 64;

/// splitmix64 finaliser: a fixed, well-mixed hash used to draw BRIO rounds reproducibly.
#[inline]
fn splitmix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Hilbert index of a point with `bits`-bit integer coordinates (Skilling 2004, "Programming the
/// Hilbert curve": axes → transposed index, then bit interleave).
pub fn hilbert_key(mut x: [u32; 3], bits: u32) -> u64 {
    let m = 1u32 << (bits - 1);
    let mut q = m;
    while q > 1 {
        let p = q - 1;
        for i in 0..3 {
            // Branch-free form of: if bit q of x[i] is set, invert the low bits of x[0], else
            // exchange them between x[0] and x[i] (for i = 0 the exchange is a no-op). The
            // bits are coin flips, so a branch here mispredicts half the time.
            let set = 0u32.wrapping_sub(u32::from(x[i] & q != 0));
            let t = (x[0] ^ x[i]) & p;
            x[0] ^= (p & set) | (t & !set);
            x[i] ^= t & !set;
        }
        q >>= 1;
    }
    x[1] ^= x[0];
    x[2] ^= x[1];
    let mut t = 0u32;
    q = m;
    while q > 1 {
        t ^= (q - 1) & 0u32.wrapping_sub(u32::from(x[2] & q != 0));
        q >>= 1;
    }
    for xi in x.iter_mut() {
        *xi ^= t;
    }
    let mut key = 0u64;
    for b in (0..bits).rev() {
        for xi in x.iter() {
            key = (key << 1) | u64::from((xi >> b) & 1);
        }
    }
    key
}

/// Insertion order of `pts` (indices into `pts`). Requires finite coordinates.
pub fn insertion_order(pts: &[[f64; 3]]) -> Vec<u32> {
    let n = pts.len();
    if n == 0 {
        return Vec::new();
    }
    let mut lo = pts[0];
    let mut hi = pts[0];
    for p in pts {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    // One common scale for all axes keeps the curve's locality isotropic.
    let ext = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(hi[2] - lo[2]);
    let cells = f64::from((1u32 << HILBERT_BITS) - 1);
    let scale = if ext > 0.0 { cells / ext } else { 0.0 };

    // Number of BRIO levels: the first round keeps about n / 2^levels >= FIRST_ROUND_MIN points.
    let mut levels = 0u32;
    while (n >> (levels + 1)) >= FIRST_ROUND_MIN && levels < 30 {
        levels += 1;
    }

    // Sort key (round, Hilbert key, index) packed into one u128 (5 + 60 + 32 bits): the same
    // lexicographic order as the tuple, with one wide integer comparison.
    let mut keyed: Vec<u128> = pts
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let mut q = [0u32; 3];
            for a in 0..3 {
                // Truncation toward zero of a value in [0, cells]: exact and portable.
                q[a] = ((p[a] - lo[a]) * scale) as u32;
            }
            // P(level >= k) = 2^-k; points of the highest level go first.
            let level = splitmix64(i as u64).trailing_zeros().min(levels);
            (u128::from(levels - level) << 92)
                | (u128::from(hilbert_key(q, HILBERT_BITS)) << 32)
                | i as u128
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|k| k as u32).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A Hilbert curve visits every cell once and each step moves to a face neighbour.
    #[test]
    fn hilbert_is_a_continuous_bijection_on_a_small_grid() {
        let bits = 3;
        let side = 1u32 << bits;
        let mut cells: Vec<(u64, [u32; 3])> = Vec::new();
        for x in 0..side {
            for y in 0..side {
                for z in 0..side {
                    cells.push((hilbert_key([x, y, z], bits), [x, y, z]));
                }
            }
        }
        cells.sort_unstable();
        for (i, (k, _)) in cells.iter().enumerate() {
            assert_eq!(*k, i as u64);
        }
        for w in cells.windows(2) {
            let d: u32 = (0..3).map(|a| w[0].1[a].abs_diff(w[1].1[a])).sum();
            assert_eq!(d, 1, "{:?} -> {:?}", w[0].1, w[1].1);
        }
    }

    #[test]
    fn order_is_a_permutation() {
        let pts: Vec<[f64; 3]> = (0..1000)
            .map(|i| {
                let h = splitmix64(i);
                [
                    (h & 0xffff) as f64,
                    ((h >> 16) & 0xffff) as f64,
                    ((h >> 32) & 0xffff) as f64,
                ]
            })
            .collect();
        let mut o = insertion_order(&pts);
        o.sort_unstable();
        assert!(o.iter().enumerate().all(|(i, &v)| v == i as u32));
    }
}
