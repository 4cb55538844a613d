//! What the runs' outputs are made of and what is computed from them afterwards: the
//! observables of the state, the column table of `series.csv`, reading a run folder back, the
//! triaxial read-out and the diagnostics of `summary.json`, and the Mohr–Coulomb envelope over
//! runs with its pooling of replicates.
//!
//! Reads the state (`world`, `step`'s statistics, `params`); nothing here writes it, and no
//! module below `analysis` imports it.
pub mod columns;
pub mod diagnostics;
pub mod envelope;
pub mod observe;
pub mod replicates;
pub mod run_dir;
pub mod triaxial;
