//! Seeded sample packings shared by the tests, benchmarks and tools (not part of the simulator:
//! hidden from the docs). In the library because that is the one place all three can import;
//! the network digests in `tests/network_digest.rs` pin these points bit for bit.

use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// FCC close-packing fraction π/(3√2).
const PHI_FCC: f64 = 0.740_480_489_693_061;

/// A uniform number in [0, 1) from the top 53 bits of one draw.
pub fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}

/// Fisher–Yates shuffle, one draw per swap from the end.
pub fn shuffle<T>(v: &mut [T], rng: &mut ChaCha8Rng) {
    for i in (1..v.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        v.swap(i, j);
    }
}

/// Centres of radius-1 spheres on `m`³ cubic FCC cells (4m³ points), the lattice dilated by
/// s = (φ_FCC/`phi`)^⅓ to solid fraction `phi` (≤ φ_FCC), each coordinate then moved uniformly
/// within ±(s − 1)/√3, so no two spheres overlap. Draws from `rng`, three per point, in the
/// order the points are made (cells by x, y, z index, then the four basis points).
pub fn jittered_fcc(m: usize, phi: f64, rng: &mut ChaCha8Rng) -> Vec<[f64; 3]> {
    let s = crate::math::cbrt(PHI_FCC / phi);
    let a = 2.0 * 2f64.sqrt() * s; // cubic cell edge: nearest neighbours at 2s
    let half = (s - 1.0) / 3f64.sqrt();
    let basis = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.0],
        [0.5, 0.0, 0.5],
        [0.0, 0.5, 0.5],
    ];
    let mut pts = Vec::with_capacity(4 * m * m * m);
    for i in 0..m {
        for j in 0..m {
            for k in 0..m {
                for b in &basis {
                    let mut jit = || (2.0 * uniform(rng) - 1.0) * half;
                    pts.push([
                        (i as f64 + b[0]) * a + jit(),
                        (j as f64 + b[1]) * a + jit(),
                        (k as f64 + b[2]) * a + jit(),
                    ]);
                }
            }
        }
    }
    pts
}

/// The first `n` points of [`jittered_fcc`] on the smallest cube of cells that holds them,
/// from a ChaCha8 stream seeded with `seed`; with `shuffled`, their order is then shuffled
/// ([`shuffle`]) with the same stream.
pub fn jittered_fcc_points(n: usize, phi: f64, seed: u64, shuffled: bool) -> Vec<[f64; 3]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let m = libm::ceil(crate::math::cbrt(n as f64 / 4.0)) as usize;
    let mut pts = jittered_fcc(m, phi, &mut rng);
    pts.truncate(n);
    if shuffled {
        shuffle(&mut pts, &mut rng);
    }
    pts
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fcc_points_keep_their_distance_and_the_solid_fraction() {
        let phi = 0.55;
        let m = 3;
        let p = jittered_fcc(m, phi, &mut ChaCha8Rng::seed_from_u64(1));
        assert_eq!(p.len(), 4 * m * m * m);
        let mut dmin = f64::MAX;
        for a in 0..p.len() {
            for b in a + 1..p.len() {
                let d: f64 = (0..3).map(|k| (p[a][k] - p[b][k]).powi(2)).sum();
                dmin = dmin.min(d.sqrt());
            }
        }
        assert!(dmin >= 2.0, "spheres overlap: {dmin}");
        // Four spheres of volume 4π/3 per cubic cell of edge a: the lattice's solid fraction.
        let s = crate::math::cbrt(PHI_FCC / phi);
        let a = 2.0 * 2f64.sqrt() * s;
        let frac = 4.0 * 4.0 / 3.0 * std::f64::consts::PI / (a * a * a);
        assert!((frac - phi).abs() < 1e-12, "{frac}");
    }

    #[test]
    fn points_are_a_prefix_of_the_lattice_then_shuffled() {
        let seed = 7;
        let n = 100; // 2 cells do not hold it: m = 3, 108 points cut to 100
        let full = jittered_fcc(3, 0.6, &mut ChaCha8Rng::seed_from_u64(seed));
        let p = jittered_fcc_points(n, 0.6, seed, false);
        assert_eq!(p, full[..n]);
        let q = jittered_fcc_points(n, 0.6, seed, true);
        assert_ne!(p, q);
        let key = |v: &[[f64; 3]]| {
            let mut k: Vec<[u64; 3]> = v.iter().map(|x| x.map(f64::to_bits)).collect();
            k.sort_unstable();
            k
        };
        assert_eq!(key(&p), key(&q));
    }
}
