//! The columns of `series.csv`: one table gives each column's name, unit, meaning and value, and
//! the header, every row and the column documentation (`docs/outputs.md`) are written from it.
//!
//! A column's value is a function of what the runner has after a step ([`Row`]: the world, the
//! parameters, the step's statistics, the observables of [`super::observe`], and two
//! diagnostics computed once per row). Per-wall columns are a family ([`Entry::PerWall`]):
//! for each wall of the world, in its order, every member of the family, named
//! `<wall>_<suffix>`. Adding a column is adding one entry to [`TABLE`].
//!
//! Units are those of the scenario: length L, time T and mass M (grain mass = ρ · 4/3 π R³), so
//! a stress is M L⁻¹ T⁻² (force per area) and an energy M L² T⁻².

use super::observe::{observe, Observables};
use crate::params::Params;
use crate::step::solid::residual::{natural_residual, NaturalResidual};
use crate::step::{StepStats, Workspace};
use crate::world::World;
use std::fmt::Write as _;

/// Names of the columns that the analysis reads back (the summary, `plot`, `history`).
pub const STEP: &str = "step";
pub const PHASE: &str = "phase";
pub const NATURAL_RESIDUAL: &str = "natural_residual";
pub const EPS_A: &str = "eps_a";
pub const EPS_V: &str = "eps_v";
pub const Q: &str = "q";
pub const I1_PAIRS: &str = "i1_pairs";

/// What a column's value is computed from: the state after a step that writes a row.
pub struct Row<'a> {
    pub world: &'a World,
    pub params: &'a Params,
    pub stats: &'a StepStats,
    pub obs: Observables,
    /// The law's residual on the last solve's result (its rows and bodies are still in the
    /// workspace): a diagnostic, computed only on the steps that write a row.
    pub natural: NaturalResidual,
    /// Criterion i1 as the pendular model's validity check (None when dry, or when the exact
    /// table has no filling angles for the contact angle).
    pub i1_pairs: Option<u32>,
    /// Liquid structures by morphology.
    pub liquid: crate::analysis::observe::LiquidCounts,
}

impl<'a> Row<'a> {
    pub fn new(world: &'a World, params: &'a Params, ws: &'a Workspace) -> Row<'a> {
        let i1_pairs = params
            .liquid
            .as_ref()
            .and_then(|l| crate::step::liquid::wetting::i1_pairs(world, l))
            .and_then(|r| r.ok());
        Row {
            world,
            params,
            stats: &ws.stats,
            obs: observe(world, &ws.stats),
            liquid: crate::analysis::observe::liquid_counts(world),
            natural: natural_residual(&ws.solid),
            i1_pairs,
        }
    }
}

/// One field of a row, written as Rust's `Display` writes the value (shortest round-trip form
/// for reals; `NaN`, `inf`; an empty field for no value).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Cell {
    Int(u64),
    Real(f64),
    Empty,
}

impl std::fmt::Display for Cell {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Cell::Int(v) => write!(f, "{v}"),
            Cell::Real(v) => write!(f, "{v}"),
            Cell::Empty => Ok(()),
        }
    }
}

/// One column: its header name, unit, meaning, and value.
pub struct Column {
    pub name: &'static str,
    pub unit: &'static str,
    pub meaning: &'static str,
    pub value: fn(&Row) -> Cell,
}

/// A member of a per-wall family: the column `<wall>_<suffix>` of wall number `w`.
pub struct WallColumn {
    pub suffix: &'static str,
    pub unit: &'static str,
    pub meaning: &'static str,
    pub value: fn(&Row, usize) -> Cell,
}

pub enum Entry {
    One(Column),
    /// For each wall in the world's order, each member in this order.
    PerWall(&'static [WallColumn]),
}

const fn one(
    name: &'static str,
    unit: &'static str,
    meaning: &'static str,
    value: fn(&Row) -> Cell,
) -> Entry {
    Entry::One(Column {
        name,
        unit,
        meaning,
        value,
    })
}

fn int(v: impl Into<u64>) -> Cell {
    Cell::Int(v.into())
}

const STRESS: &str = "M L⁻¹ T⁻²";

/// The columns of `series.csv`, in order.
pub static TABLE: &[Entry] = &[
    one(STEP, "1", "step number at the end of which the row is written", |r| {
        int(r.obs.step)
    }),
    one("time", "T", "simulated time, step × dt", |r| {
        Cell::Real(r.obs.time)
    }),
    one(PHASE, "1", "index of the current phase in the scenario's list (from 0)", |r| {
        int(r.world.phase.index)
    }),
    one("kinetic_energy", "M L² T⁻²", "translational and rotational kinetic energy of the grains", |r| {
        Cell::Real(r.obs.kinetic_energy)
    }),
    one("contacts", "1", "candidate contacts (grain–grain and grain–wall rows) in the step's solve", |r| {
        int(r.stats.solve.contacts)
    }),
    one("closed", "1", "contacts with a repulsive (or cohesion-held) impulse after the solve", |r| {
        int(r.stats.solid.closed)
    }),
    one("sweeps", "1", "Gauss–Seidel sweeps of the step's solve", |r| {
        int(r.stats.solve.sweeps)
    }),
    one("residual", "1", "relative L1 impulse change per sweep at the solver's last check", |r| {
        Cell::Real(r.stats.solve.residual)
    }),
    one("residual_max", "1", "max-norm impulse change max|ΔP| / mean|P| at the solver's last check", |r| {
        Cell::Real(r.stats.solve.residual_max)
    }),
    one(NATURAL_RESIDUAL, "1", "natural-map residual of the solve's result, Σ|F| / Σ|P| (F = r − P_K(r − u/w_n), De Saxcé's velocity)", |r| {
        Cell::Real(r.natural.relative)
    }),
    one("natural_residual_max", "1", "natural-map residual max|F| / mean|P| over loaded contacts", |r| {
        Cell::Real(r.natural.max)
    }),
    one("converged", "0/1", "1 when the solve met its tolerances before max_sweeps", |r| {
        int(r.stats.solve.converged)
    }),
    one("sliding_fraction", "1", "fraction of closed contacts at the Coulomb limit (frictionless contacts count as sliding)", |r| {
        Cell::Real(r.stats.solid.sliding_fraction)
    }),
    one("max_penetration", "L", "largest overlap after the step, on the new positions", |r| {
        Cell::Real(r.stats.solid.max_penetration)
    }),
    one("Lx", "L", "box extent along x between the opposing walls (NaN without a box)", |r| {
        Cell::Real(r.obs.extents[0])
    }),
    one("Ly", "L", "box extent along y (NaN without a box)", |r| {
        Cell::Real(r.obs.extents[1])
    }),
    one("Lz", "L", "box extent along z (NaN without a box)", |r| {
        Cell::Real(r.obs.extents[2])
    }),
    one("volume", "L³", "box volume Lx · Ly · Lz", |r| Cell::Real(r.obs.volume)),
    one("solid_fraction", "1", "grain volume / box volume", |r| {
        Cell::Real(r.obs.solid_fraction)
    }),
    one(EPS_A, "1", "axial strain |Lz − Lz0| / Lz0, Lz0 at the start of the current phase", |r| {
        Cell::Real(r.obs.eps_a)
    }),
    one(EPS_V, "1", "volumetric strain (V − V0) / V0, V0 at the start of the current phase", |r| {
        Cell::Real(r.obs.eps_v)
    }),
    one("sigma1", STRESS, "axial stress σ1: the stress on the top wall z_max", |r| {
        Cell::Real(r.obs.sigma1)
    }),
    one("sigma3", STRESS, "lateral stress σ3: the mean stress on x_min, x_max, y_min, y_max", |r| {
        Cell::Real(r.obs.sigma3)
    }),
    one(Q, STRESS, "deviatoric stress q = σ1 − σ3", |r| Cell::Real(r.obs.q)),
    one("coordination", "1", "mean number of force-carrying contacts (walls included) of the grains with at least 4", |r| {
        Cell::Real(r.obs.coordination)
    }),
    one("non_rattlers", "1", "grains with at least 4 force-carrying contacts", |r| {
        int(r.obs.non_rattlers)
    }),
    one("bridges", "1", "isolated liquid bridges after the step (0 when dry)", |r| {
        int(r.stats.bridges.unwrap_or_default().bridges)
    }),
    one("trimers", "1", "liquid clusters of 3 member bridges (one filled throat)", |r| int(r.liquid.trimers)),
    one("pentamers", "1", "liquid clusters of 5 member bridges", |r| int(r.liquid.pentamers)),
    one("heptamers", "1", "liquid clusters of 7 member bridges", |r| int(r.liquid.heptamers)),
    one("larger_clusters", "1", "liquid clusters without filled pores of any other number of member bridges (4, 6, more than 7)", |r| {
        int(r.liquid.larger)
    }),
    one("tetrahedral_clusters", "1", "liquid clusters of one filled pore body, four menisci and six bridges", |r| {
        int(r.liquid.tetrahedral)
    }),
    one("pore_clusters", "1", "other liquid clusters holding filled pore bodies", |r| int(r.liquid.pore_clusters)),
    one("filled_cells", "1", "pore bodies (network cells) filled with liquid", |r| int(r.liquid.filled_cells)),
    one("trapped_cells", "1", "pore bodies holding gas enclosed by menisci on all four faces", |r| {
        int(r.liquid.trapped_cells)
    }),
    one("fills_refused", "1", "after the step's instability loop: pore-filling criteria (i2–i4) holding at cells where liquid may not live (wall layers, inverted, flat, poke-through or clamped cells, hull cells), left pinned", |r| {
        int(r.stats.bridges.unwrap_or_default().refused_fills)
    }),
    one("fills_held", "1", "after the step's instability loop: pore fills held back by the anti-oscillation rule (the new cluster would drain)", |r| {
        int(r.stats.bridges.unwrap_or_default().held_fills)
    }),
    one("drains_closed", "1", "after the step's instability loop: d2 candidates on poke-through throats (no throat opening), not drained", |r| {
        int(r.stats.bridges.unwrap_or_default().closed_throats)
    }),
    one("cluster_liquid_fraction", "1", "Σ cluster volumes / liquid put in (0 when dry)", |r| {
        Cell::Real(r.liquid.cluster_fraction)
    }),
    one("largest_cluster_volume", "L³", "volume of the largest liquid cluster (0 without clusters)", |r| {
        Cell::Real(r.liquid.largest)
    }),
    one("event_sweep_cap", "0/1", "1 when the step's instability loop stopped at liquid.event_sweeps with events still firing", |r| {
        int(r.stats.bridges.unwrap_or_default().sweep_cap_reached as u32)
    }),
    one("pore_filling_pinned", "0/1", "1 when a pore-filling criterion (i2, i4) holds and its meniscus is held pinned (liquid.pore_filling = \"pin\", pores kept empty)", |r| {
        int(r.stats.bridges.unwrap_or_default().pinned)
    }),
    one("liquid_volume_error", "1", "(Σ films + Σ isolated bridges + Σ clusters − liquid put in) / liquid put in (0 when dry)", |r| {
        Cell::Real(r.stats.bridges.unwrap_or_default().volume_error)
    }),
    one(I1_PAIRS, "1", "criterion i1: pairs of bridges on one grain whose wetted caps touch (empty when dry, or when the exact table has no filling angles for the contact angle)", |r| {
        r.i1_pairs.map_or(Cell::Empty, int)
    }),
    Entry::PerWall(&[
        WallColumn {
            suffix: "pos",
            unit: "L",
            meaning: "offset d of the wall's plane n · x = d, n its normal into the sample (for a box's _max walls, minus the wall's coordinate)",
            value: |r, w| Cell::Real(r.world.walls[w].offset),
        },
        WallColumn {
            suffix: "stress",
            unit: STRESS,
            meaning: "mean normal force of the grains on the wall since the previous row (the last step's before any average), over its current area (NaN where the area is 0)",
            value: |r, w| Cell::Real(r.obs.wall_stress[w]),
        },
    ]),
];

/// One field of a line: a column, or a member of a per-wall family for wall number `w`.
enum Field {
    One(&'static Column),
    Wall(&'static WallColumn, usize),
}

/// Calls `f` with each field of a line for a world with `walls` walls, in order, and whether it
/// is the first.
fn for_each_field(walls: usize, mut f: impl FnMut(bool, Field)) {
    let mut first = true;
    for e in TABLE {
        match e {
            Entry::One(c) => f(std::mem::take(&mut first), Field::One(c)),
            Entry::PerWall(family) => {
                for w in 0..walls {
                    for c in *family {
                        f(std::mem::take(&mut first), Field::Wall(c, w));
                    }
                }
            }
        }
    }
}

/// The header line (without its newline) for a world with walls of these names.
pub fn header(walls: &[String]) -> String {
    let mut h = String::new();
    for_each_field(walls.len(), |first, f| {
        if !first {
            h.push(',');
        }
        match f {
            Field::One(c) => h.push_str(c.name),
            Field::Wall(c, w) => {
                let _ = write!(h, "{}_{}", walls[w], c.suffix);
            }
        }
    });
    h
}

/// Appends one row (without its newline) to `out`.
pub fn write_row(row: &Row, out: &mut String) {
    for_each_field(row.world.walls.len(), |first, f| {
        if !first {
            out.push(',');
        }
        let cell = match f {
            Field::One(c) => (c.value)(row),
            Field::Wall(c, w) => (c.value)(row, w),
        };
        let _ = write!(out, "{cell}");
    });
}

/// The columns as a Markdown table (the generated part of `docs/outputs.md`), one line per
/// column and the per-wall family once, as `<wall>_<suffix>`.
pub fn markdown() -> String {
    // A `|` in a cell would end it.
    let cell = |t: &str| t.replace('|', "\\|");
    let mut s = String::from("| column | unit | meaning |\n|---|---|---|\n");
    for e in TABLE {
        match e {
            Entry::One(c) => {
                let (u, m) = (cell(c.unit), cell(c.meaning));
                let _ = writeln!(s, "| `{}` | {u} | {m} |", c.name);
            }
            Entry::PerWall(family) => {
                for c in *family {
                    let (u, m) = (cell(c.unit), cell(c.meaning));
                    let _ = writeln!(s, "| `<wall>_{}` | {u} | {m} |", c.suffix);
                }
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header of a box run is the format that earlier runs wrote (a resumed run continues
    /// their files, and readers find columns by these names).
    #[test]
    fn box_header_is_unchanged() {
        let walls: Vec<String> = ["x_min", "x_max", "y_min", "y_max", "z_min", "z_max"]
            .map(String::from)
            .to_vec();
        let mut want = String::from(
            "step,time,phase,kinetic_energy,contacts,closed,sweeps,residual,residual_max,\
             natural_residual,natural_residual_max,converged,sliding_fraction,max_penetration,\
             Lx,Ly,Lz,volume,solid_fraction,eps_a,eps_v,sigma1,sigma3,q,coordination,\
             non_rattlers,bridges,trimers,pentamers,heptamers,larger_clusters,\
             tetrahedral_clusters,pore_clusters,filled_cells,trapped_cells,fills_refused,\
             fills_held,drains_closed,\
             cluster_liquid_fraction,largest_cluster_volume,event_sweep_cap,pore_filling_pinned,\
             liquid_volume_error,i1_pairs",
        );
        for w in &walls {
            want.push_str(&format!(",{w}_pos,{w}_stress"));
        }
        assert_eq!(header(&walls), want);
    }

    #[test]
    fn the_names_the_analysis_reads_are_columns() {
        let h = header(&[]);
        let names: Vec<&str> = h.split(',').collect();
        for n in [STEP, PHASE, NATURAL_RESIDUAL, EPS_A, EPS_V, Q, I1_PAIRS] {
            assert!(names.contains(&n), "{n} is not in {h}");
        }
    }
}
