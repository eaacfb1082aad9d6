//! Errors of the tracker crate.

use model::PlantError;

/// Why a tracking run could not be carried out.
///
/// Poor tracking is never an error: it shows up in the metrics. `Err` means the run could
/// not start or could not continue (bad input, a failing plant, a non-finite value).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum TrackError {
    /// The planned trajectory cannot be tracked (empty, one sample, length mismatch,
    /// non-finite value, times not increasing).
    #[error("invalid plan: {reason}")]
    InvalidPlan {
        /// What is wrong.
        reason: String,
    },
    /// A tracker setting is out of range.
    #[error("invalid tracker settings: {field}: {reason}")]
    InvalidSettings {
        /// The offending field (dotted path inside [`crate::TrackSettings`]).
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The plant reports an unusable clock (non-finite time, step length not > 0).
    #[error("invalid plant: {reason}")]
    InvalidPlant {
        /// What is wrong.
        reason: String,
    },
    /// A non-finite value appeared during the run (plant state or clearance callback).
    #[error("non-finite {what} at step {step}")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Step index (0 = the initial state).
        step: usize,
    },
    /// The clearance callback changed the number of values it returns.
    #[error("clearance callback returned {got} values at step {step}, expected {expected}")]
    ClearanceLength {
        /// Number of values at step 0.
        expected: usize,
        /// Number of values at `step`.
        got: usize,
        /// Step index.
        step: usize,
    },
    /// The plant failed to advance.
    #[error("plant failed at step {step}: {source}")]
    Plant {
        /// Step index that failed.
        step: usize,
        /// The plant's error.
        #[source]
        source: PlantError,
    },
}
