//! Online replanning in the loop, above the planner and the tracker (which knows no
//! planner).
//!
//! [`fly`] flies a plan with the PD tracker ([`tracker::Flight`]) and, every
//! `replan_period_s` of the plan's clock, hands a navigation fix (the measured state, with
//! the sensor noise of the tracker settings) to a [`Replanner`], which plans the rest of the
//! way from there. A new trajectory replaces the tracker's reference at once; a replan that
//! fails, runs out of its budget or is refused by the caller's check never stops the
//! vehicle: it flies on along the reference it has, and the failure is recorded
//! ([`ReplanRecord`]).
//!
//! [`PlannerReplanner`] replans with the Gauss pseudospectral planner: the scenario's
//! objective, formulation and bounds, from the fix to the goal (a shrinking horizon) or,
//! with `guidance.horizon_s`, over a window that ends on the plan in force (whose tail is
//! then the cost-to-go), warm-started from the plan in force shifted in time, under the
//! wall-time budget `guidance.budget_s`. With `guidance.estimate_current` (the default) it
//! plans in the scenario's known water plus the uniform current that the
//! [`CurrentObserver`] fits to the fixes and the thrust applied between them.
//!
//! The computation's latency is `guidance.latency_s` on the vehicle's clock (default 0): a
//! replan is flown that long after its fix, planned from the fix carried forward to then.
//! It is a setting, not the solve's wall time, so that runs stay deterministic; the wall
//! time is recorded and compared with the period in docs/GUIDANCE.md.

pub mod observer;
pub mod replan_loop;
pub mod replanner;
pub mod window;

pub use observer::CurrentObserver;
pub use replan_loop::{GuidedRun, ReplanRecord, fly};
pub use replanner::{PlannerReplanner, Replan, ReplanFailure, Replanner};
