//! The time step.
pub mod liquid;
