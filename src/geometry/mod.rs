//! Geometry: broad phase (cell grid), Delaunay tetrahedralization, pore/throat geometry.
pub mod broad_phase;
pub mod delaunay;
pub mod pore;
#[doc(hidden)]
pub mod samples;
