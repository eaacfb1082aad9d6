//! Sequential quadratic programming with Clarabel QP subproblems.

mod eigen;
mod settings;
mod solver;
mod stats;

pub use settings::SqpSettings;
pub use solver::{SqpResult, solve, solve_warm};
pub use stats::{IterRecord, SqpStats, SqpStatus};
