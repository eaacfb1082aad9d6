//! Gauss pseudospectral transcription.

pub mod diff_matrix;
pub mod dynamics;
pub mod nodes;
pub mod transcription;

pub use diff_matrix::LgBasis;
pub use dynamics::{AuvDynamics, Dynamics};
pub use nodes::lg_points;
pub use transcription::{FinalTime, GpmTranscription, NodeValues, OcpProblem};
