//! The `wetgran` command line.
pub mod bridge;
pub mod envelope;
pub mod events;
pub mod history;
pub mod network;
pub mod plot;
pub mod replay;
