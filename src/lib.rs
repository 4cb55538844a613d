//! wetgran: grain-resolved simulation of wet granular matter.
//!
//! The solid phase is Contact Dynamics for rigid frictional spheres; the liquid phase (in
//! progress) is a pore-scale model on the Delaunay network of the grain centres.
//!
//! * [`world::World`] — the whole state; serialised, it is the checkpoint.
//! * [`step::step`] — the only function that advances time, stage by stage.
//! * [`scenario`] — TOML scenario files → `World` + [`params::Params`].
//! * [`io::checkpoint`] — atomic, checksummed, versioned checkpoints; [`io::archive`] — the
//!   keyframe index of a run; [`io::event_log`] — the instability event log.
//! * [`diag`] — per-section digests of the state.
//! * [`analysis`] — observables, the columns of `series.csv`, the triaxial read-out and the
//!   Mohr–Coulomb envelope.
//!
//! Determinism contract: same binary + scenario + seed ⇒ identical state bytes at every step;
//! a run resumed from a checkpoint is byte-identical to the uninterrupted one.
pub mod analysis;
pub mod cli;
pub mod diag;
pub mod geometry;
pub mod io;
pub mod math;
pub mod params;
pub mod run;
pub mod scenario;
pub mod step;
pub mod world;
