//! Tabulated exact liquid bridge: the Young–Laplace solution of [`super::lian1993`] on a grid,
//! interpolated for runs (the run-time law [`super::BridgeLaw::ExactTable`]). An implementation
//! of that law, not a law of its own.
//!
//! **What it tabulates.** For two spheres R1 = 1 ≥ R2 = r at one contact angle θ, on the stable
//! branch of the fixed-volume bridge from contact (S = 0) to its fold: the attractive force F
//! (contact-line method), the suction u = −ΔP and the filling half-angles δ1, δ2 at every node
//! (r, V, S), and the fold S_f(r, V) (the rupture gap of a volume-controlled bridge) at every
//! (r, V). Every node is a direct solve of [`super::lian1993`] (see its `//!` block); the table
//! is built from code, reproducibly, with no data file (the seed interpolated the
//! Surface-Evolver tables of Semprebon et al. at θ = 5° in (R_i/R_j, V, S), which are not
//! public; liquid_model.md §3.1 "Table construction" \[PROPOSED\]).
//!
//! **Units.** R1 = 1 (larger sphere), r = R2/R1 ≤ 1, γ = 1: force in γR1, ΔP in γ/R1, V in
//! R1³, S in R1, angles in rad.
//!
//! **Ranges.** An explicit grid ([`TableGrid`]). The default, which the process-wide table
//! ([`BridgeTable::default_table`]) holds: θ = 5° (the seed's angle) only; r = 0.5, 0.6, …, 1.0;
//! V = 1e-5 … 0.1 R1³ in 29 nodes uniform in ln V; S from 0 to S_f in 21 nodes. A query
//! outside the grid is a typed [`BridgeError::OutsideTable`]; beyond the fold, see below.
//!
//! **Layout and interpolation.** The gap coordinate is the normalised `t = S/S_f` (the brief's
//! S/S_c, with the exact fold in place of Willett's S_c so the table is rectangular and ends
//! exactly at rupture), stored on a uniform grid in σ with `t = sin²(πσ/2)`: near the fold
//! S_f − S ∝ (branch parameter)², so every quantity is smooth in σ but has a square-root
//! singularity in t; near contact the nodes crowd where the force falls fastest. Per node we
//! store F/F_Willett(S) (Willett's c = 1.05 form with the harmonic radius: a smooth ratio near
//! 1), u·√V, δ1/V^¼ and δ2/V^¼ (the scalings remove the leading small-volume power laws).
//! Lookup: 4-point Lagrange (cubic) in r, ln V and σ; S_f itself is interpolated the same way
//! (cubic in r and ln V) to form t.
//!
//! **Interpolation error** of the default table against direct solves at 300 points uniform in
//! (r, ln V, S/S_f) (`cargo bench --bench bridge`, 2026-12-22, AMD EPYC VM, commit 2bd4897;
//! the errors are machine-independent): force 4.4e-4 relative (worst near contact at the
//! smallest volumes), ΔP 9.7e-4 relative to max(|ΔP|, 1 γ/R1), filling angles 0.011°, fold
//! 7.8e-5 relative. `tests/bridge_laws.rs` bounds the force error by 2e-3 and the fold error by
//! 2e-4 (40 points; 3e-3 and 2e-4 over 500 points in its ignored sweep).
//!
//! **Choice where the source is silent.** Between the Young–Laplace fold and a larger rupture
//! distance (e.g. Willett's S_c, 2–3 % larger) the brief proposes to hold the fold values
//! \[PROPOSED\]: [`BeyondFold::HoldFoldValues`] (default); [`BeyondFold::Ruptured`] reports no
//! bridge instead.
use super::lian1993::{self, Options};
use super::{check_gap, check_ratio, check_theta, check_volume, BridgeError};
use crate::math::{asin, cos, exp, ln, sin};
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Explicit table grid.
#[derive(Debug, Clone, PartialEq)]
pub struct TableGrid {
    /// Radius ratios r = R2/R1, increasing, in (0, 1].
    pub ratios: Vec<f64>,
    /// Volume range (R1³) and number of nodes, uniform in ln V.
    pub v_min: f64,
    pub v_max: f64,
    pub n_volume: usize,
    /// Number of nodes in σ over [0, 1], where S/S_f = sin²(πσ/2).
    pub n_sigma: usize,
    /// Contact angle (rad).
    pub theta: f64,
    /// Solver settings for the nodes.
    pub options: Options,
}

impl Default for TableGrid {
    /// r = 0.5 … 1 in steps of 0.1, V = 1e-5 … 0.1 R1³ (29 nodes in ln V), 21 σ nodes, θ = 5°.
    /// (At r = 0.5 and V ≳ 0.2 the liquid wets sphere 2 beyond its equator, outside the solver.)
    fn default() -> Self {
        TableGrid {
            ratios: vec![0.5, 0.6, 0.7, 0.8, 0.9, 1.0],
            v_min: 1e-5,
            v_max: 0.1,
            n_volume: 29,
            n_sigma: 21,
            theta: DEFAULT_THETA,
            options: Options::default(),
        }
    }
}

/// The seed's contact angle, 5° in rad.
pub const DEFAULT_THETA: f64 = 5.0 * PI / 180.0;

/// What a lookup reports for S beyond the tabulated fold [PROPOSED default: hold].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum BeyondFold {
    #[default]
    HoldFoldValues,
    Ruptured,
}

/// One interpolated bridge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TableBridge {
    /// Attractive force magnitude (γR1).
    pub force: f64,
    /// ΔP = P_liquid − P_gas (γ/R1).
    pub pressure: f64,
    /// Filling half-angles on sphere 1 and 2 (rad).
    pub delta1: f64,
    pub delta2: f64,
    /// True when S was beyond the interpolated fold and fold values were held.
    pub beyond_fold: bool,
}

/// Node values: F/F_Willett, u√V, δ1/V^¼, δ2/V^¼.
const NQ: usize = 4;

/// The table.
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeTable {
    grid: TableGrid,
    ln_v: Vec<f64>,
    /// Fold gap per (r, V) node: index ir * n_volume + iv.
    fold: Vec<f64>,
    /// Values per (r, V, σ) node: ((ir * n_volume + iv) * n_sigma + is) * NQ + q.
    values: Vec<f64>,
}

/// Indices and weights of a 4-point Lagrange stencil on a uniform grid x0 + k·h, k = 0..n
/// (stencil shifted inwards at the edges; linear for n < 4). `x` must lie inside the grid.
fn cubic_weights(x: f64, x0: f64, h: f64, n: usize) -> (usize, [f64; 4], usize) {
    let f = ((x - x0) / h).clamp(0.0, (n - 1) as f64);
    if n < 4 {
        let i = (f.floor() as usize).min(n.saturating_sub(2));
        let a = f - i as f64;
        return (i, [1.0 - a, a, 0.0, 0.0], 2.min(n));
    }
    let i = (f.floor() as usize).clamp(1, n - 3) - 1;
    let a = f - i as f64; // in [0, 3]: position within the stencil i..i+3
    let w = [
        -(a - 1.0) * (a - 2.0) * (a - 3.0) / 6.0,
        a * (a - 2.0) * (a - 3.0) / 2.0,
        -a * (a - 1.0) * (a - 3.0) / 2.0,
        a * (a - 1.0) * (a - 2.0) / 6.0,
    ];
    (i, w, 4)
}

/// Gap coordinate: t = S/S_f = sin²(πσ/2). Near the fold 1 − t ∝ (1 − σ)², which undoes the
/// square-root singularity of the branch there; near contact t ∝ σ², which puts nodes where the
/// force falls fastest (on the scale S ~ √V ≪ S_f at small V).
fn t_of_sigma(sigma: f64) -> f64 {
    let x = sin(0.5 * PI * sigma);
    x * x
}

fn sigma_of_t(t: f64) -> f64 {
    asin(t.clamp(0.0, 1.0).sqrt()) * (2.0 / PI)
}

/// Willett's closed form (c = 1.05, harmonic radius): the table stores F divided by it, a smooth
/// ratio of order 1, and multiplies it back on lookup.
fn willett_shape(s: f64, v: f64, r: f64, theta: f64) -> f64 {
    let rs = 2.0 * r / (1.0 + r);
    let q = rs / v;
    2.0 * PI * rs * cos(theta) / (1.0 + 1.05 * s * q.sqrt() + 2.5 * s * s * q)
}

impl BridgeTable {
    /// Builds the table by direct Young–Laplace solves at every node (deterministic).
    pub fn build(grid: &TableGrid) -> Result<BridgeTable, BridgeError> {
        check_theta(grid.theta)?;
        check_volume(grid.v_min)?;
        check_volume(grid.v_max)?;
        if grid.ratios.is_empty()
            || grid.n_volume < 2
            || grid.n_sigma < 2
            || grid.v_max <= grid.v_min
            || grid.ratios.windows(2).any(|w| w[1] <= w[0])
        {
            return Err(BridgeError::OutOfDomain("table grid is not increasing"));
        }
        for &r in &grid.ratios {
            check_ratio(r)?;
        }
        let (l0, l1) = (ln(grid.v_min), ln(grid.v_max));
        let nv = grid.n_volume;
        let ns = grid.n_sigma;
        let ln_v: Vec<f64> = (0..nv)
            .map(|k| l0 + (l1 - l0) * k as f64 / (nv - 1) as f64)
            .collect();
        let mut fold = Vec::with_capacity(grid.ratios.len() * nv);
        let mut values = Vec::with_capacity(grid.ratios.len() * nv * ns * NQ);
        for &r in &grid.ratios {
            for &lv in &ln_v {
                let v = exp(lv);
                let branch = lian1993::stable_branch(v, r, grid.theta, &grid.options)?;
                let sf = branch.fold.gap;
                fold.push(sf);
                let sv = v.sqrt();
                let v4 = sv.sqrt();
                for k in 0..ns {
                    let sigma = k as f64 / (ns - 1) as f64;
                    let sh = if k == 0 {
                        branch.contact
                    } else if k == ns - 1 {
                        branch.fold.shot
                    } else {
                        let s = sf * t_of_sigma(sigma);
                        lian1993::shot_on_branch(s, &branch, &grid.options)?
                            .ok_or(BridgeError::NoConvergence("table node beyond fold"))?
                    };
                    values.extend_from_slice(&[
                        2.0 * PI * sh.force_contact1
                            / willett_shape(sh.gap.max(0.0), v, r, grid.theta),
                        sh.u * sv,
                        sh.delta1 / v4,
                        sh.delta2 / v4,
                    ]);
                }
            }
        }
        Ok(BridgeTable {
            grid: grid.clone(),
            ln_v,
            fold,
            values,
        })
    }

    /// The process-wide default table (θ = 5°, [`TableGrid::default`]), built once on first use.
    pub fn default_table() -> Result<&'static BridgeTable, BridgeError> {
        static TABLE: OnceLock<Result<BridgeTable, BridgeError>> = OnceLock::new();
        TABLE
            .get_or_init(|| BridgeTable::build(&TableGrid::default()))
            .as_ref()
            .map_err(|e| e.clone())
    }

    pub fn grid(&self) -> &TableGrid {
        &self.grid
    }

    /// 4-point Lagrange weights in r on the (possibly non-uniform) ratio nodes, stencil shifted
    /// inwards at the edges; linear with 2–3 nodes, constant with 1.
    fn r_weights(&self, r: f64) -> Result<(usize, [f64; 4], usize), BridgeError> {
        check_ratio(r)?;
        let rs = &self.grid.ratios;
        let n = rs.len();
        let (lo, hi) = (rs[0], rs[n - 1]);
        if !(r >= lo && r <= hi) {
            return Err(BridgeError::OutsideTable {
                what: "radius ratio",
                value: r,
                lo,
                hi,
            });
        }
        if n == 1 {
            return Ok((0, [1.0, 0.0, 0.0, 0.0], 1));
        }
        let i = rs.partition_point(|&x| x <= r).clamp(1, n - 1) - 1;
        if n < 4 {
            let a = (r - rs[i]) / (rs[i + 1] - rs[i]);
            return Ok((i, [1.0 - a, a, 0.0, 0.0], 2));
        }
        let i0 = i.clamp(1, n - 3) - 1;
        let x = [rs[i0], rs[i0 + 1], rs[i0 + 2], rs[i0 + 3]];
        let mut w = [1.0; 4];
        for (j, wj) in w.iter_mut().enumerate() {
            for (k, &xk) in x.iter().enumerate() {
                if k != j {
                    *wj *= (r - xk) / (x[j] - xk);
                }
            }
        }
        Ok((i0, w, 4))
    }

    fn v_weights(&self, v: f64) -> Result<(usize, [f64; 4], usize), BridgeError> {
        check_volume(v)?;
        let (lo, hi) = (self.grid.v_min, self.grid.v_max);
        if !(v >= lo && v <= hi) {
            return Err(BridgeError::OutsideTable {
                what: "volume",
                value: v,
                lo,
                hi,
            });
        }
        let nv = self.grid.n_volume;
        let h = (self.ln_v[nv - 1] - self.ln_v[0]) / (nv - 1) as f64;
        Ok(cubic_weights(ln(v), self.ln_v[0], h, nv))
    }

    /// Interpolated Young–Laplace fold (rupture gap, R1) at (V, r).
    pub fn rupture_gap(&self, v: f64, r: f64) -> Result<f64, BridgeError> {
        let (ir, wrs, nr) = self.r_weights(r)?;
        let (iv, wv, nw) = self.v_weights(v)?;
        let nv = self.grid.n_volume;
        let mut sf = 0.0;
        for (kr, &wr) in wrs.iter().enumerate().take(nr) {
            let jr = ir + kr;
            for (k, &w) in wv.iter().enumerate().take(nw) {
                sf += wr * w * self.fold[jr * nv + iv + k];
            }
        }
        Ok(sf)
    }

    /// Interpolated bridge at gap `s`, volume `v`, ratio `r` (table θ). `None` only for
    /// [`BeyondFold::Ruptured`] beyond the interpolated fold.
    pub fn lookup(
        &self,
        s: f64,
        v: f64,
        r: f64,
        beyond: BeyondFold,
    ) -> Result<Option<TableBridge>, BridgeError> {
        check_gap(s)?;
        let sf = self.rupture_gap(v, r)?;
        let mut t = s / sf;
        let beyond_fold = t > 1.0;
        if beyond_fold {
            match beyond {
                BeyondFold::Ruptured => return Ok(None),
                BeyondFold::HoldFoldValues => t = 1.0,
            }
        }
        let sigma = sigma_of_t(t);
        let (ir, wrs, nr) = self.r_weights(r)?;
        let (iv, wv, nw) = self.v_weights(v)?;
        let ns = self.grid.n_sigma;
        let nv = self.grid.n_volume;
        let (is, ws, nsw) = cubic_weights(sigma, 0.0, 1.0 / (ns - 1) as f64, ns);
        let mut q = [0.0; NQ];
        for (kr, &wr) in wrs.iter().enumerate().take(nr) {
            let jr = ir + kr;
            for (kv, &w1) in wv.iter().enumerate().take(nw) {
                let node = (jr * nv + iv + kv) * ns;
                for (ks, &w2) in ws.iter().enumerate().take(nsw) {
                    let w = wr * w1 * w2;
                    let base = (node + is + ks) * NQ;
                    for (qi, qv) in q.iter_mut().enumerate() {
                        *qv += w * self.values[base + qi];
                    }
                }
            }
        }
        let sv = v.sqrt();
        let v4 = sv.sqrt();
        Ok(Some(TableBridge {
            force: q[0] * willett_shape(s.min(sf), v, r, self.grid.theta),
            pressure: -q[1] / sv,
            delta1: q[2] * v4,
            delta2: q[3] * v4,
            beyond_fold,
        }))
    }
}
