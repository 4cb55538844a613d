//! Deterministic 3D Delaunay tetrahedralization (in progress).
