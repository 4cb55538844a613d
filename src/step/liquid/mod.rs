//! Liquid phase: laws, bridge tables, pressures, transport.
pub mod laws;
