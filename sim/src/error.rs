//! Errors of the sim crate.

/// A simulation or certification that could not run.
///
/// Contacts and collisions are *results*, never errors; an `Err` means the inputs were
/// invalid or the simulation state stopped being finite.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A setting or scenario value is out of its valid range.
    #[error("invalid setting {field}: {reason}")]
    InvalidSettings {
        /// Name of the offending field.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A value of a rigid body became non-finite.
    #[error("non-finite state of {body} at step {step}")]
    NonFinite {
        /// Which body (`"auv"`).
        body: &'static str,
        /// Step index (0-based) at which it was detected.
        step: u64,
    },
    /// The trajectory given to the certifier is malformed.
    #[error("invalid trajectory: {0}")]
    InvalidTrajectory(String),
    /// An obstacle could not be turned into a collider.
    #[error("obstacle {index}: {reason}")]
    InvalidObstacle {
        /// Index of the obstacle in the scenario.
        index: usize,
        /// What is wrong.
        reason: String,
    },
}

impl From<SimError> for model::PlantError {
    fn from(e: SimError) -> Self {
        match e {
            SimError::NonFinite { step, .. } => model::PlantError::NonFinite { step },
            other => model::PlantError::Other(other.to_string()),
        }
    }
}
