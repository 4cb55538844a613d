//! Files: checkpoints and their archive, the event log, series, summaries, sphere tables, VTK.
pub mod archive;
pub mod checkpoint;
pub mod event_log;
pub mod plot;
pub mod sphere_file;
pub mod vtk;
