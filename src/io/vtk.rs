//! VTK XML (.vtu) writer (in progress).
