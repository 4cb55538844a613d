//! The `wetgran` command line.
pub mod bridge;
pub mod envelope;
pub mod network;
pub mod plot;
