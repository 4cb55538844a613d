//! Files: checkpoints, series, summaries, VTK.
pub mod checkpoint;
pub mod plot;
pub mod vtk;
