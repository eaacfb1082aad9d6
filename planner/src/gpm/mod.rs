//! Gauss pseudospectral transcription.

pub mod diff_matrix;
pub mod dynamics;
pub mod nodes;
pub mod samples;
pub mod solution;
pub mod transcription;

pub use diff_matrix::LgBasis;
pub use dynamics::{AuvDynamics, Dynamics};
pub use nodes::lg_points;
pub use solution::ContinuousSolution;
pub use transcription::{FinalTime, GpmTranscription, NodeValues, OcpProblem, PathPoint};
