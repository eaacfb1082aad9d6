//! Gauss pseudospectral transcription.

pub mod accuracy;
pub mod costate;
pub mod diff_matrix;
pub mod dynamics;
pub mod mesh;
pub mod nodes;
pub mod samples;
pub mod solution;
pub mod transcription;

pub use accuracy::{MeshError, mesh_error};
pub use costate::Costates;
pub use diff_matrix::LgBasis;
pub use dynamics::{AuvDynamics, Dynamics};
pub use mesh::Mesh;
pub use nodes::lg_points;
pub use solution::ContinuousSolution;
pub use transcription::{FinalTime, GpmTranscription, NodeValues, OcpProblem, PathPoint};
