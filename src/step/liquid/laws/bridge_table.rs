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
//! V = 1e-7 … 0.5 R1³ in 48 nodes uniform in ln V (spacing 0.328); S from 0 to S_f in 21 nodes.
//! A ratio outside the grid is a typed [`BridgeError::OutsideTable`]; beyond the fold and
//! outside the volume range, see below. Every column of the default grid solves (at r = 0.5,
//! V = 0.5 the contact bridge wets sphere 2 past its equator, δ2 = 92°). A column a grid puts
//! outside [`super::lian1993`] is [`BridgeError::OutOfDomain`]; a query whose cubic r-stencil
//! needs one falls back to linear interpolation between the two bracketing ratios, and errors
//! only if one of those is outside too.
//!
//! **Columns on demand.** One (r, V) column (a traced branch plus 19 solves on it) takes
//! 40–180 ms, the whole default grid ≈ 14 s on a 2-core VM, too long to build up front. So each
//! column is solved on first use and kept ([`OnceLock`] per column): a monodisperse run only
//! touches the r = 1 columns near its volumes (all 48 of them: ≈ 2.5 s). A column's values do
//! not depend on when or by which thread it is built, so results stay bit-identical.
//! [`BridgeTable::build`] solves every column at once.
//!
//! **Layout and interpolation.** The gap coordinate is the normalised `t = S/S_f` (the brief's
//! S/S_c, with the exact fold in place of Willett's S_c so the table is rectangular and ends
//! exactly at rupture), stored on a uniform grid in σ with `t = sin²(πσ/2)`: near the fold
//! S_f − S ∝ (branch parameter)², so every quantity is smooth in σ but has a square-root
//! singularity in t; near contact the nodes crowd where the force falls fastest. Per node we
//! store F/F_Willett(S) (Willett's c = 1.05 form with the harmonic radius: a smooth ratio near
//! 1), u·√V, δ1/V^¼ and δ2/V^¼ (the scalings remove the leading small-volume power laws).
//! Lookup: 4-point Lagrange (cubic) in r, ln V and σ; S_f itself is interpolated the same way
//! (cubic in r and ln V) to form t. The interpolant is continuous (C⁰ across nodes).
//!
//! **Outside [v_min, v_max]: the edge rule** \[PROPOSED\]. The scaled node values (u√V, δ/V^¼,
//! F/F_Willett) and S_f/V^⅓ are held at the edge column, at the same t = S/S_f: the small-volume
//! power laws (u ∝ V^-½ and δ ∝ V^¼ at contact, S_f ∝ V^⅓ as in Willett's and Lian's S_c)
//! continued. Continuous at the edge, flagged `extrapolated`, never an error. Measured against
//! direct solves at V = 1e-8 (a decade below the default v_min, r = 1): at contact F 0.3 %,
//! ΔP 0.8 % off; at S = S_f/2 F 1.6 % but ΔP 46 % off (the gap dependence at small V scales
//! with √V, not V^⅓), fold 1e-4. Above v_max = 0.5 the same rule; there the contact suction
//! is already ≲ 0 (V = 0.5, r = 1: u = −0.16), so pressure lookups at u ≥ 0.4 (the cluster's
//! lower bracket) stay inside the table.
//!
//! **Pressure-controlled lookup** ([`BridgeTable::at_pressure`], [`BridgeTable::max_suction`]).
//! A bridge in a cluster has its suction u set by the cluster (liquid_model.md §3.1, §4). At
//! fixed (S, r) the table's u(V) rises from the smallest volume that still spans S (its fold
//! gap is S) to a maximum u_max(S) and falls again; the stable branch is the larger-volume side
//! (dV/du < 0). We return its root of u(V) = u on the same interpolant as [`BridgeTable::lookup`]
//! (so `lookup` at the returned V gives ΔP = −u back to 1e-9), or `None` for u > u_max(S)
//! (the cluster bridge then holds V = 0). u_max(0) = ∞ (u ∝ V^-½ at contact). Search: a
//! bisection of the contact column for a node above the answer (at fixed V the suction falls
//! as the gap opens), a few node evaluations down the branch, Brent's root in one ln V
//! interval; Brent's maximiser for the top when u is within the last two intervals.
//! V(u) is continuous and non-increasing on the branch (tested on dense u sweeps).
//!
//! **Interpolation error** of the default table against direct solves at random points uniform
//! in (r, ln V, S/S_f) with V ≤ 0.1 (`cargo bench --bench bridge`, see `docs/bridge-table.md`
//! for the figures and their date; the errors are machine-independent), 300 points: force
//! 2.4e-3 relative (worst near contact at V ≈ 6e-7), ΔP 2.4e-3 relative to max(|ΔP|, 1 γ/R1),
//! filling angles 0.012°, fold 6.8e-5.
//! `tests/bridge_laws.rs` bounds the force error by 2e-3 and the fold error by 2e-4 (40
//! points; 3e-3 and 2e-4 over 500 points in its ignored sweep), and checks the range ends.
//!
//! **Choice where the source is silent.** Between the Young–Laplace fold and a larger rupture
//! distance (e.g. Willett's S_c, 2–3 % larger) the brief proposes to hold the fold values
//! \[PROPOSED\]: [`BeyondFold::HoldFoldValues`] (default); [`BeyondFold::Ruptured`] reports no
//! bridge instead.
use super::lian1993::{self, Options};
use super::{check_gap, check_ratio, check_theta, check_volume, BridgeError};
use crate::math::roots::{brent_min, brent_root};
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
    /// r = 0.5 … 1 in steps of 0.1, V = 1e-7 … 0.5 R1³ (48 nodes in ln V, spacing 0.328), 21 σ
    /// nodes, θ = 5°.
    fn default() -> Self {
        TableGrid {
            ratios: vec![0.5, 0.6, 0.7, 0.8, 0.9, 1.0],
            v_min: 1e-7,
            v_max: 0.5,
            n_volume: 48,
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
    /// True when V lies outside [v_min, v_max] and the edge rule (scaled values held) was used.
    pub extrapolated: bool,
}

/// A bridge at prescribed suction (pressure-controlled, [`BridgeTable::at_pressure`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PressureBridge {
    /// Liquid volume (R1³) on the stable branch at this suction and gap.
    pub volume: f64,
    /// Attractive force magnitude (γR1).
    pub force: f64,
    /// ΔP = −u of the table at `volume` (γ/R1): the requested −u to the root tolerance.
    pub pressure: f64,
    /// Filling half-angles on sphere 1 and 2 (rad).
    pub delta1: f64,
    pub delta2: f64,
    /// True when `volume` lies outside [v_min, v_max] (edge rule).
    pub extrapolated: bool,
}

/// Node values: F/F_Willett, u√V, δ1/V^¼, δ2/V^¼.
const NQ: usize = 4;
const Q_FORCE: usize = 0;
const Q_SUCTION: usize = 1;

/// One (r, V) column of the table: the fold and the node values along σ.
#[derive(Debug, Clone, PartialEq)]
struct Column {
    fold: f64,
    /// Values per σ node: is * NQ + q.
    values: Vec<f64>,
}

/// The table. Columns are solved on first use (each is one traced branch plus n_sigma − 2
/// solves on it) and then kept: a run touches only the few columns around its radius ratios
/// and volumes, and a column's content does not depend on when or by whom it was built.
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeTable {
    grid: TableGrid,
    ln_v: Vec<f64>,
    /// Uniform spacing of `ln_v`.
    h: f64,
    /// Column (ir, iv) at ir * n_volume + iv.
    columns: Vec<OnceLock<Result<Column, BridgeError>>>,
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

/// Interpolation stencil in r (weights that are exactly 0 are skipped, so a query on a ratio
/// node touches only that node's columns).
#[derive(Debug, Clone, Copy)]
struct RStencil {
    i: usize,
    w: [f64; 4],
    n: usize,
    /// Linear stencil between the two bracketing ratio nodes: the fallback where a column of
    /// the cubic one is outside the solver (large V at small r).
    lin: (usize, [f64; 4], usize),
}

/// Interpolation stencil in ln V, with the edge rule outside [v_min, v_max].
#[derive(Debug, Clone, Copy)]
struct VStencil {
    i: usize,
    w: [f64; 4],
    n: usize,
    /// ln(V/V_edge) outside the table, 0 inside.
    beyond: f64,
}

/// Interpolated quantities at one (S, ln V, r).
#[derive(Debug, Clone, Copy)]
struct Interp {
    /// Fold gap S_f at this V.
    fold: f64,
    /// S/S_f (not clamped).
    t: f64,
    q: [f64; NQ],
}

/// Most node steps of one pressure scan: 64 grid spacings (≈ 9 decades in V at the default
/// spacing), far beyond any physical bridge; bounds the cost of queries outside the table.
const SCAN_LIMIT: i64 = 64;

impl BridgeTable {
    /// Builds the whole table by direct Young–Laplace solves at every node (deterministic).
    pub fn build(grid: &TableGrid) -> Result<BridgeTable, BridgeError> {
        let t = BridgeTable::lazy(grid)?;
        for ir in 0..grid.ratios.len() {
            for iv in 0..grid.n_volume {
                t.column(ir, iv)?;
            }
        }
        Ok(t)
    }

    /// A table on `grid` whose columns are solved on first use (same values as [`Self::build`]).
    pub fn lazy(grid: &TableGrid) -> Result<BridgeTable, BridgeError> {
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
        let ln_v: Vec<f64> = (0..nv)
            .map(|k| l0 + (l1 - l0) * k as f64 / (nv - 1) as f64)
            .collect();
        Ok(BridgeTable {
            grid: grid.clone(),
            h: (l1 - l0) / (nv - 1) as f64,
            ln_v,
            columns: (0..grid.ratios.len() * nv)
                .map(|_| OnceLock::new())
                .collect(),
        })
    }

    /// The process-wide default table (θ = 5°, [`TableGrid::default`]), created once; its
    /// columns are solved on first use.
    pub fn default_table() -> Result<&'static BridgeTable, BridgeError> {
        static TABLE: OnceLock<Result<BridgeTable, BridgeError>> = OnceLock::new();
        TABLE
            .get_or_init(|| BridgeTable::lazy(&TableGrid::default()))
            .as_ref()
            .map_err(|e| e.clone())
    }

    pub fn grid(&self) -> &TableGrid {
        &self.grid
    }

    /// Number of columns solved so far (of ratios × n_volume).
    pub fn columns_built(&self) -> usize {
        self.columns.iter().filter(|c| c.get().is_some()).count()
    }

    fn column(&self, ir: usize, iv: usize) -> Result<&Column, BridgeError> {
        self.columns[ir * self.grid.n_volume + iv]
            .get_or_init(|| self.solve_column(ir, iv))
            .as_ref()
            .map_err(|e| e.clone())
    }

    fn solve_column(&self, ir: usize, iv: usize) -> Result<Column, BridgeError> {
        let g = &self.grid;
        let r = g.ratios[ir];
        let v = exp(self.ln_v[iv]);
        let ns = g.n_sigma;
        let branch = lian1993::stable_branch(v, r, g.theta, &g.options)?;
        let sf = branch.fold.gap;
        let sv = v.sqrt();
        let v4 = sv.sqrt();
        let mut values = Vec::with_capacity(ns * NQ);
        for k in 0..ns {
            let sigma = k as f64 / (ns - 1) as f64;
            let sh = if k == 0 {
                branch.contact
            } else if k == ns - 1 {
                branch.fold.shot
            } else {
                let s = sf * t_of_sigma(sigma);
                lian1993::shot_on_branch(s, &branch, &g.options)?
                    .ok_or(BridgeError::NoConvergence("table node beyond fold"))?
            };
            values.extend_from_slice(&[
                2.0 * PI * sh.force_contact1 / willett_shape(sh.gap.max(0.0), v, r, g.theta),
                sh.u * sv,
                sh.delta1 / v4,
                sh.delta2 / v4,
            ]);
        }
        Ok(Column { fold: sf, values })
    }

    /// 4-point Lagrange weights in r on the (possibly non-uniform) ratio nodes, stencil shifted
    /// inwards at the edges; linear with 2–3 nodes, constant with 1.
    fn r_stencil(&self, r: f64) -> Result<RStencil, BridgeError> {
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
            return Ok(RStencil {
                i: 0,
                w: [1.0, 0.0, 0.0, 0.0],
                n: 1,
                lin: (0, [1.0, 0.0, 0.0, 0.0], 1),
            });
        }
        let i = rs.partition_point(|&x| x <= r).clamp(1, n - 1) - 1;
        let a = (r - rs[i]) / (rs[i + 1] - rs[i]);
        let lin = (i, [1.0 - a, a, 0.0, 0.0], 2);
        if n < 4 {
            return Ok(RStencil {
                i,
                w: lin.1,
                n: 2,
                lin,
            });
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
        Ok(RStencil {
            i: i0,
            w,
            n: 4,
            lin,
        })
    }

    /// Stencil in x = ln V. Outside [ln v_min, ln v_max] the edge column alone, with
    /// `beyond` = x − x_edge for the edge rule.
    fn v_stencil(&self, x: f64) -> VStencil {
        let nv = self.grid.n_volume;
        let (x0, x1) = (self.ln_v[0], self.ln_v[nv - 1]);
        if x < x0 {
            VStencil {
                i: 0,
                w: [1.0, 0.0, 0.0, 0.0],
                n: 1,
                beyond: x - x0,
            }
        } else if x > x1 {
            VStencil {
                i: nv - 1,
                w: [1.0, 0.0, 0.0, 0.0],
                n: 1,
                beyond: x - x1,
            }
        } else {
            let (i, w, n) = cubic_weights(x, x0, self.h, nv);
            VStencil {
                i,
                w,
                n,
                beyond: 0.0,
            }
        }
    }

    /// Interpolated fold and the quantities `qs` (a range of indices into the node values) at
    /// gap `s` (t clamped to the fold), x = ln V, on the stencil `rs`.
    fn interp(
        &self,
        s: f64,
        x: f64,
        rs: &RStencil,
        qs: std::ops::Range<usize>,
    ) -> Result<Interp, BridgeError> {
        match self.interp_on(s, x, rs, qs.clone()) {
            Err(BridgeError::OutOfDomain(_) | BridgeError::NoConvergence(_)) if rs.n == 4 => {
                let (i, w, n) = rs.lin;
                self.interp_on(
                    s,
                    x,
                    &RStencil {
                        i,
                        w,
                        n,
                        lin: rs.lin,
                    },
                    qs,
                )
            }
            other => other,
        }
    }

    // kr and kv index three arrays in step (weights, stencil offsets, fetched columns).
    #[allow(clippy::needless_range_loop)]
    fn interp_on(
        &self,
        s: f64,
        x: f64,
        rs: &RStencil,
        qs: std::ops::Range<usize>,
    ) -> Result<Interp, BridgeError> {
        let vs = self.v_stencil(x);
        let ns = self.grid.n_sigma;
        // Each column is fetched once (its fold here, its values below).
        let mut cols: [[&[f64]; 4]; 4] = [[&[]; 4]; 4];
        let mut fold = 0.0;
        for kr in 0..rs.n {
            if rs.w[kr] == 0.0 {
                continue;
            }
            for kv in 0..vs.n {
                let c = self.column(rs.i + kr, vs.i + kv)?;
                fold += rs.w[kr] * vs.w[kv] * c.fold;
                cols[kr][kv] = &c.values;
            }
        }
        if vs.beyond != 0.0 {
            // Edge rule: S_f/V^⅓ held (Willett's and Lian's S_c ∝ V^⅓ at small V).
            fold *= exp(vs.beyond / 3.0);
        }
        let t = s / fold;
        let (is, ws, nsw) = cubic_weights(sigma_of_t(t), 0.0, 1.0 / (ns - 1) as f64, ns);
        let mut q = [0.0; NQ];
        for kr in 0..rs.n {
            if rs.w[kr] == 0.0 {
                continue;
            }
            for kv in 0..vs.n {
                let w1 = rs.w[kr] * vs.w[kv];
                let col = cols[kr][kv];
                for (ks, &w2) in ws.iter().enumerate().take(nsw) {
                    let w = w1 * w2;
                    let base = (is + ks) * NQ;
                    for qi in qs.clone() {
                        q[qi] += w * col[base + qi];
                    }
                }
            }
        }
        Ok(Interp { fold, t, q })
    }

    /// Interpolated Young–Laplace fold (rupture gap, R1) at (V, r); edge rule outside
    /// [v_min, v_max].
    pub fn rupture_gap(&self, v: f64, r: f64) -> Result<f64, BridgeError> {
        check_volume(v)?;
        let rs = self.r_stencil(r)?;
        Ok(self.interp(0.0, ln(v), &rs, 0..0)?.fold)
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
        check_volume(v)?;
        let rs = self.r_stencil(r)?;
        let x = ln(v);
        let it = self.interp(s, x, &rs, 0..NQ)?;
        let beyond_fold = it.t > 1.0;
        if beyond_fold && beyond == BeyondFold::Ruptured {
            return Ok(None);
        }
        let b = self.unscale(s, v, r, &it);
        Ok(Some(TableBridge {
            force: b.force,
            pressure: b.pressure,
            delta1: b.delta1,
            delta2: b.delta2,
            beyond_fold,
            extrapolated: b.extrapolated,
        }))
    }

    /// Physical values from the interpolated scaled ones.
    fn unscale(&self, s: f64, v: f64, r: f64, it: &Interp) -> PressureBridge {
        let sv = v.sqrt();
        let v4 = sv.sqrt();
        PressureBridge {
            volume: v,
            force: it.q[Q_FORCE] * willett_shape(s.min(it.fold), v, r, self.grid.theta),
            pressure: -it.q[Q_SUCTION] / sv,
            delta1: it.q[2] * v4,
            delta2: it.q[3] * v4,
            extrapolated: !(v >= self.grid.v_min && v <= self.grid.v_max),
        }
    }

    /// Table suction u(S, ln V) at fixed r, with t clamped at the fold; `None` beyond the fold.
    fn suction(&self, s: f64, x: f64, rs: &RStencil) -> Result<Option<f64>, BridgeError> {
        let it = self.interp(s, x, rs, Q_SUCTION..Q_SUCTION + 1)?;
        Ok((it.t <= 1.0).then(|| it.q[Q_SUCTION] * exp(-0.5 * x)))
    }

    /// As [`Self::suction`], continued beyond the fold by a steep linear fall in t, so that
    /// the maximiser sees a continuous function that drops into the no-bridge region.
    fn suction_or_penalty(&self, s: f64, x: f64, rs: &RStencil) -> Result<f64, BridgeError> {
        let it = self.interp(s, x, rs, Q_SUCTION..Q_SUCTION + 1)?;
        let u = it.q[Q_SUCTION] * exp(-0.5 * x);
        Ok(if it.t <= 1.0 {
            u
        } else {
            u - 1e3 * (1.0 + u.abs()) * (it.t - 1.0)
        })
    }

    /// x = ln V of the (possibly virtual, outside the table) node k.
    fn node_x(&self, k: i64) -> f64 {
        let nv = self.grid.n_volume as i64;
        if (0..nv).contains(&k) {
            self.ln_v[k as usize]
        } else if k < 0 {
            self.ln_v[0] + k as f64 * self.h
        } else {
            self.ln_v[(nv - 1) as usize] + (k - nv + 1) as f64 * self.h
        }
    }

    /// The top of the stable branch at fixed gap: (ln V, u) where u(V) at fixed S is largest,
    /// `None` at S = 0 (u grows without bound as V → 0 at contact). Found from the fold volume
    /// upwards: the first node whose successor has a lower suction, then Brent's maximiser on
    /// its two neighbour intervals; never below the best node.
    fn peak(&self, s: f64, rs: &RStencil) -> Result<Option<(f64, f64)>, BridgeError> {
        if s == 0.0 {
            return Ok(None);
        }
        // Lowest node with a bridge at this gap (the fold S_f grows with V): bisection on the
        // table nodes, the edge rule's S_f ∝ V^⅓ outside.
        let nv = self.grid.n_volume as i64;
        let fold_at = |k: i64| -> Result<f64, BridgeError> {
            Ok(self.interp(0.0, self.node_x(k), rs, 0..0)?.fold)
        };
        // A column outside the solver (large V at small r) counts as a fold above s.
        let fold_or_high = |k: i64| -> Result<f64, BridgeError> {
            match fold_at(k) {
                Err(BridgeError::OutOfDomain(_) | BridgeError::NoConvergence(_)) => {
                    Ok(f64::INFINITY)
                }
                other => other,
            }
        };
        let (f0, f1) = (fold_at(0)?, fold_or_high(nv - 1)?);
        let mut k = if s < f0 {
            (3.0 * ln(s / f0) / self.h).floor() as i64
        } else if s >= f1 {
            nv - 1 + (3.0 * ln(s / f1) / self.h).floor() as i64
        } else {
            let (mut lo, mut hi) = (0i64, nv - 1); // fold(lo) ≤ s < fold(hi)
            while hi - lo > 1 {
                let m = (lo + hi) / 2;
                if fold_or_high(m)? <= s {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            lo
        };
        // Rounding of the edge rule: step to the first node with a bridge.
        let mut n = 0;
        while self.suction(s, self.node_x(k), rs)?.is_none() {
            k += 1;
            n += 1;
            if n > SCAN_LIMIT {
                return Err(BridgeError::NoConvergence("pressure lookup: fold node"));
            }
        }
        let mut uk = self
            .suction(s, self.node_x(k), rs)?
            .unwrap_or(f64::NEG_INFINITY);
        let mut n = 0;
        loop {
            let un = self
                .suction(s, self.node_x(k + 1), rs)?
                .unwrap_or(f64::NEG_INFINITY);
            if un <= uk {
                break;
            }
            k += 1;
            uk = un;
            n += 1;
            if n > SCAN_LIMIT {
                // Above v_max the edge rule holds u√V at the edge column's value for the same
                // t = S/S_f, so at a gap past the fold of v_max u(V) rises towards 0⁻ as V → ∞
                // without a top: the last node scanned stands for it (its u ≤ 0 admits no
                // bridge at any suction a cluster holds).
                if k >= nv && uk <= 0.0 {
                    break;
                }
                return Err(BridgeError::NoConvergence("pressure lookup: branch top"));
            }
        }
        let (a, b) = (self.node_x(k - 1), self.node_x(k + 1));
        let (xm, fm) = brent_min(
            |x| self.suction_or_penalty(s, x, rs).map(|u| -u),
            a,
            b,
            // In ln V; the top's u is flat there, so its error is ~(1e-7)² relative.
            1e-7,
            200,
        )?;
        Ok(Some(if -fm > uk {
            (xm, -fm)
        } else {
            (self.node_x(k), uk)
        }))
    }

    /// Largest suction u = −ΔP (γ/R1) at which a stable (pressure-controlled) bridge exists at
    /// gap `s` between spheres 1 and `r`: the top of the branch u(V) at fixed S, the upper
    /// bracket end for [`Self::at_pressure`]. +∞ at S = 0 (the contact bridge's suction grows
    /// like V^-½ as V → 0, edge rule below v_min).
    pub fn max_suction(&self, s: f64, r: f64) -> Result<f64, BridgeError> {
        check_gap(s)?;
        let rs = self.r_stencil(r)?;
        Ok(self.peak(s, &rs)?.map_or(f64::INFINITY, |p| p.1))
    }

    /// The pressure-controlled bridge: at suction `u` = −ΔP (γ/R1, > 0 for suction), gap `s` and
    /// ratio `r`, the bridge on the stable branch (the larger-volume root of u(V) = u at fixed
    /// S, where dV/du < 0), or `None` when u exceeds [`Self::max_suction`] (no bridge at this
    /// suction and gap). V(u) is continuous and non-increasing in u: it is the root of the same
    /// continuous interpolant [`Self::lookup`] uses (so `lookup(s, V)` returns ΔP = −u back),
    /// on the part of the branch above the top.
    ///
    /// Cost: a bisection on the contact column for a start below the answer, a few node
    /// evaluations downwards, then Brent's root in one ln V interval; no allocation once the
    /// touched columns are solved.
    pub fn at_pressure(
        &self,
        u: f64,
        s: f64,
        r: f64,
    ) -> Result<Option<PressureBridge>, BridgeError> {
        if !u.is_finite() {
            return Err(BridgeError::InvalidSuction(u));
        }
        check_gap(s)?;
        let rs = self.r_stencil(r)?;
        let nv = self.grid.n_volume as i64;
        // Contact suction at table node k (σ = 0 there, so one value per ratio node).
        let contact = |k: i64| -> Result<f64, BridgeError> {
            let k = k.clamp(0, nv - 1) as usize;
            let at = |i: usize, w: &[f64; 4], n: usize| -> Result<f64, BridgeError> {
                let mut q = 0.0;
                for (kr, &wk) in w.iter().enumerate().take(n) {
                    if wk != 0.0 {
                        q += wk * self.column(i + kr, k)?.values[Q_SUCTION];
                    }
                }
                Ok(q * exp(-0.5 * self.ln_v[k]))
            };
            match at(rs.i, &rs.w, rs.n) {
                Err(BridgeError::OutOfDomain(_) | BridgeError::NoConvergence(_)) if rs.n == 4 => {
                    at(rs.lin.0, &rs.lin.1, rs.lin.2)
                }
                other => other,
            }
        };
        // Start: a node above the answer. At fixed V the suction falls as the gap opens, so
        // the contact bridge at suction u is larger than the answer: the first node whose
        // contact suction is below u (bisection; the contact suction falls with V).
        // A column outside the solver (large V at small r) counts as below u: the answer lies
        // under it, or the scan below reports the error.
        let contact_or_low = |k: i64| -> Result<f64, BridgeError> {
            match contact(k) {
                Err(BridgeError::OutOfDomain(_) | BridgeError::NoConvergence(_)) => {
                    Ok(f64::NEG_INFINITY)
                }
                other => other,
            }
        };
        let (c0, c1) = (contact(0)?, contact_or_low(nv - 1)?);
        let mut k = if c0 < u {
            // Below the table: u = u√V|edge / √V at contact.
            if c0 > 0.0 && u > 0.0 {
                (2.0 * ln(c0 / u) / self.h).ceil() as i64
            } else {
                0
            }
        } else if c1 >= u {
            if c1 > 0.0 && u > 0.0 {
                nv - 1 + (2.0 * ln(c1 / u) / self.h).ceil() as i64
            } else {
                nv
            }
        } else {
            let (mut lo, mut hi) = (0i64, nv - 1); // contact(lo) ≥ u > contact(hi)
            while hi - lo > 1 {
                let m = (lo + hi) / 2;
                if contact_or_low(m)? >= u {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            hi
        };
        let f =
            |k: i64| -> Result<Option<f64>, BridgeError> { self.suction(s, self.node_x(k), &rs) };
        // Guard (the start rule is a property of the branch, not of the interpolant): move up
        // until the node's suction is below u.
        let mut uk = f(k)?;
        let mut n = 0;
        while uk.is_some_and(|x| x >= u) {
            k += 1;
            uk = f(k)?;
            n += 1;
            if n > SCAN_LIMIT {
                return Err(BridgeError::OutsideTable {
                    what: "suction (edge rule does not reach it)",
                    value: u,
                    lo: contact_or_low(nv - 1)?,
                    hi: f64::INFINITY,
                });
            }
        }
        // Down the stable branch: u grows as V falls, until a node reaches u (bracket) or the
        // suction stops growing (the top of the branch lies within the last two intervals).
        let mut prev = uk.unwrap_or(f64::NEG_INFINITY);
        let mut n = 0;
        let (xa, xb) = loop {
            let uj = f(k - 1)?;
            match uj {
                Some(x) if x > prev => {
                    if x >= u {
                        break (self.node_x(k - 1), self.node_x(k));
                    }
                    prev = x;
                    k -= 1;
                }
                _ => {
                    let Some((xp, up)) = self.peak(s, &rs)? else {
                        return Err(BridgeError::NoConvergence("pressure lookup: no top"));
                    };
                    if u > up {
                        return Ok(None);
                    }
                    // The first node above the top with a suction below u (the scanned nodes
                    // have one; this also holds if the start was not above the top).
                    let mut j = k - 1;
                    while self.node_x(j) <= xp {
                        j += 1;
                    }
                    let mut m = 0;
                    let mut xa = xp;
                    while f(j)?.is_some_and(|x| x >= u) {
                        xa = self.node_x(j);
                        j += 1;
                        m += 1;
                        if m > SCAN_LIMIT {
                            return Err(BridgeError::NoConvergence("pressure lookup: bracket"));
                        }
                    }
                    break (xa, self.node_x(j));
                }
            }
            n += 1;
            if n > SCAN_LIMIT {
                return Err(BridgeError::NoConvergence("pressure lookup: scan"));
            }
        };
        let g =
            |x: f64| -> Result<f64, BridgeError> { Ok(self.suction_or_penalty(s, x, &rs)? - u) };
        let (ga, gb) = (g(xa)?, g(xb)?);
        // The bracket's ends came from node evaluations; a rounding-level sign slip there
        // puts the root on that end.
        let x = if ga <= 0.0 {
            xa
        } else if gb >= 0.0 {
            xb
        } else {
            brent_root(g, xa, xb, ga, gb, 1e-12, 100)?
        };
        let it = self.interp(s, x, &rs, 0..NQ)?;
        Ok(Some(self.unscale(s, exp(x), r, &it)))
    }
}
