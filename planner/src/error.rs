//! Errors of the planner: the solver could not run at all. Not converging is a status.

/// The planner could not run (bad input, mismatched dimensions, non-finite values).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlannerError {
    /// An input or setting is invalid.
    #[error("invalid {field}: {reason}")]
    InvalidInput {
        /// The offending field.
        field: String,
        /// Why.
        reason: String,
    },
    /// A dimension does not match.
    #[error("dimension mismatch in {what}: expected {expected}, got {got}")]
    Dimension {
        /// What was checked.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// A non-finite value where finite data is required.
    #[error("non-finite value in {what} (iteration {iter})")]
    NonFinite {
        /// Where.
        what: &'static str,
        /// SQP iteration (0 = initial point).
        iter: usize,
    },
    /// An initial-guess file could not be read or parsed.
    #[error("{file}: {reason}")]
    GuessFile {
        /// The file.
        file: String,
        /// Why.
        reason: String,
    },
}

impl PlannerError {
    /// Shorthand for [`PlannerError::InvalidInput`].
    pub fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        PlannerError::InvalidInput {
            field: field.into(),
            reason: reason.into(),
        }
    }
}
