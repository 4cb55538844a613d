//! Cell-grid broad phase.
