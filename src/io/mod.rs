//! Files: checkpoints and their archive, the event log, series, summaries, VTK.
pub mod archive;
pub mod checkpoint;
pub mod event_log;
pub mod plot;
pub mod vtk;
