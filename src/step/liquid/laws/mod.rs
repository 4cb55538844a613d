//! Physical laws of the liquid phase, one file per source.
pub mod bridge_table;
pub mod willett2000;
pub mod young_laplace;
