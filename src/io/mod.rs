//! Files: checkpoints, series, summaries, VTK.
pub mod checkpoint;
pub mod vtk;
