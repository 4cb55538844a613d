//! wetgran: grain-resolved simulation of wet granular matter.
pub mod cli;
pub mod geometry;
pub mod io;
pub mod math;
pub mod step;
