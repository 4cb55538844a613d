use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Every random number comes from one of these streams, saved with the state. One stream per
/// purpose, so adding draws for one purpose never shifts another's sequence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rngs {
    /// Sweep order of the Gauss–Seidel solver (one permutation per step).
    pub solver: ChaCha8Rng,
    /// Sample generation (positions, velocities).
    pub generate: ChaCha8Rng,
}

impl Rngs {
    pub fn from_seed(seed: u64) -> Self {
        use rand_chacha::rand_core::SeedableRng;
        let mut solver = ChaCha8Rng::seed_from_u64(seed);
        solver.set_stream(1);
        let mut generate = ChaCha8Rng::seed_from_u64(seed);
        generate.set_stream(2);
        Rngs { solver, generate }
    }
}

/// Uniform in [0, 1) from the top 53 bits: value-stable across library versions.
pub fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (next_u64(rng) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

pub fn next_u64(rng: &mut ChaCha8Rng) -> u64 {
    use rand_chacha::rand_core::Rng;
    rng.next_u64()
}

/// Uniform integer in 0..n (n > 0), unbiased (Lemire's multiply-shift with rejection).
pub fn below(rng: &mut ChaCha8Rng, n: u32) -> u32 {
    let n64 = n as u64;
    let threshold = (1u64 << 32).wrapping_sub(n64) % n64; // 2^32 mod n
    loop {
        let x = next_u64(rng) >> 32;
        let m = x * n64;
        if (m & 0xffff_ffff) >= threshold {
            return (m >> 32) as u32;
        }
    }
}

/// Fisher–Yates shuffle of `v` in place.
pub fn shuffle<T>(rng: &mut ChaCha8Rng, v: &mut [T]) {
    for i in (1..v.len()).rev() {
        let j = below(rng, (i + 1) as u32) as usize;
        v.swap(i, j);
    }
}
