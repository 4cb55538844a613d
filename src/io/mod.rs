//! Files: checkpoints, series, summaries, VTK.
pub mod vtk;
