//! The `wetgran` command line.
pub mod bridge;
pub mod network;
