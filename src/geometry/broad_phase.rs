//! Cell-grid broad phase: all sphere pairs whose surface gap is below a cut-off.
//!
//! Spheres are counting-sorted into cubic cells of side ≥ 2 R_max + cut-off; each sphere
//! checks the 27 cells around its own. Pairs come out sorted by (i, j) because spheres are
//! visited in index order and each sphere's partners are sorted before they are appended —
//! the canonical contact order, independent of the grid.

use crate::math::Vec3;

/// Reusable buffers (never saved: rebuilt from positions at every call).
#[derive(Default, Debug)]
pub struct CellGrid {
    cell_start: Vec<u32>,
    cell_items: Vec<u32>,
    cell_of: Vec<u32>,
    partners: Vec<(u32, f64)>,
}

/// One candidate pair: i < j, with its gap at the start of the step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair {
    pub i: u32,
    pub j: u32,
    pub gap: f64,
}

impl CellGrid {
    /// Appends to `out` (cleared first) every pair with `|x_j − x_i| − R_i − R_j < cutoff`.
    pub fn pairs(&mut self, pos: &[Vec3], radius: &[f64], cutoff: f64, out: &mut Vec<Pair>) {
        out.clear();
        let n = pos.len();
        if n < 2 {
            return;
        }
        let r_max = radius.iter().cloned().fold(0.0, f64::max);
        let mut lo = pos[0];
        let mut hi = pos[0];
        for p in pos {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        let mut h = 2.0 * r_max + cutoff.max(0.0);
        // A dilute gas spread over a huge box would ask for more cells than grains: coarsen
        // the grid until it has at most ~8 cells per grain.
        let dims = |h: f64| -> [u64; 3] {
            let d = |a: usize| (((hi[a] - lo[a]) / h).floor() as u64 + 1).max(1);
            [d(0), d(1), d(2)]
        };
        let mut d = dims(h);
        while d[0] * d[1] * d[2] > 8 * n as u64 + 64 {
            h *= 1.5;
            d = dims(h);
        }
        let (nx, ny, nz) = (d[0] as usize, d[1] as usize, d[2] as usize);
        let ncell = nx * ny * nz;
        let cell_coord = |p: &Vec3| -> [usize; 3] {
            let c = |a: usize, m: usize| (((p[a] - lo[a]) / h) as usize).min(m - 1);
            [c(0, nx), c(1, ny), c(2, nz)]
        };
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        self.cell_of.clear();
        for p in pos {
            let [cx, cy, cz] = cell_coord(p);
            let c = (cz * ny + cy) * nx + cx;
            self.cell_of.push(c as u32);
            self.cell_start[c + 1] += 1;
        }
        for c in 0..ncell {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cell_items.clear();
        self.cell_items.resize(n, 0);
        let mut fill = self.cell_start.clone();
        for (i, &c) in self.cell_of.iter().enumerate() {
            let slot = &mut fill[c as usize];
            self.cell_items[*slot as usize] = i as u32;
            *slot += 1;
        }
        for i in 0..n {
            let [cx, cy, cz] = cell_coord(&pos[i]);
            self.partners.clear();
            for z in cz.saturating_sub(1)..(cz + 2).min(nz) {
                for y in cy.saturating_sub(1)..(cy + 2).min(ny) {
                    for x in cx.saturating_sub(1)..(cx + 2).min(nx) {
                        let c = (z * ny + y) * nx + x;
                        let (s, e) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
                        for &j in &self.cell_items[s..e] {
                            if (j as usize) <= i {
                                continue;
                            }
                            let d = pos[j as usize] - pos[i];
                            let gap = d.norm() - radius[i] - radius[j as usize];
                            if gap < cutoff {
                                self.partners.push((j, gap));
                            }
                        }
                    }
                }
            }
            self.partners.sort_unstable_by_key(|p| p.0);
            out.extend(self.partners.iter().map(|&(j, gap)| Pair {
                i: i as u32,
                j,
                gap,
            }));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand_chacha::rand_core::{Rng, SeedableRng};

    #[test]
    fn matches_all_pairs_search_in_canonical_order() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let n = 400;
        let pos: Vec<Vec3> = (0..n)
            .map(|_| {
                // Uniform in [0, 12) from the top 53 bits.
                let mut u = || (rng.next_u64() >> 11) as f64 * (12.0 / (1u64 << 53) as f64);
                Vec3::new(u(), u(), u())
            })
            .collect();
        let radius: Vec<f64> = (0..n).map(|i| 0.5 + 0.1 * (i % 5) as f64).collect();
        let cutoff = 0.3;
        let mut brute = Vec::new();
        for i in 0..n {
            for j in i + 1..n {
                let gap = (pos[j] - pos[i]).norm() - radius[i] - radius[j];
                if gap < cutoff {
                    brute.push(Pair {
                        i: i as u32,
                        j: j as u32,
                        gap,
                    });
                }
            }
        }
        let mut grid = CellGrid::default();
        let mut out = Vec::new();
        grid.pairs(&pos, &radius, cutoff, &mut out);
        assert!(brute.len() > 100, "test set too sparse: {}", brute.len());
        assert_eq!(out, brute);
    }
}
