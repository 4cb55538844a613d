//! Pore-body and throat geometry of the Delaunay network (in progress).
