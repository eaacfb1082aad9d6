//! The reference and the feed-forward thrust taken from a plan; open loop applies the
//! feed-forward alone.
//!
//! The plan is extended past its final time t_f for the optional settling phase:
//!
//! ```text
//! X_ref(t) = plan state at t                      t ≤ t_f (linear interpolation of samples)
//!          = (x_f, y_f, ψ_f, 0, 0, 0)             t > t_f (final pose held, at rest)
//! T_ff(t)  = plan thrust at t                     t < t_f
//!          = 0                                    t ≥ t_f
//! ```
//!
//! A plant holds each thrust for one step [t_k, t_k + dt). The feed-forward for that step is
//! T_ff at the step's midpoint t_k + dt/2: the midpoint rule makes the impulse over the step
//! second-order accurate, so open loop on a smooth plan converges as dt² instead of dt.

use model::{Control, State, Trajectory};

use crate::error::TrackError;

/// A validated plan seen as a reference signal (state and feed-forward thrust).
#[derive(Debug, Clone, Copy)]
pub struct PlanReference<'a> {
    plan: &'a Trajectory,
    hold: State,
}

impl<'a> PlanReference<'a> {
    /// Checks the plan and wraps it.
    ///
    /// # Errors
    /// [`TrackError::InvalidPlan`] if the plan fails [`Trajectory::check`] or has fewer than
    /// two samples (no duration to track).
    pub fn new(plan: &'a Trajectory) -> Result<Self, TrackError> {
        plan.check()
            .map_err(|reason| TrackError::InvalidPlan { reason })?;
        if plan.len() < 2 {
            return Err(TrackError::InvalidPlan {
                reason: format!("need at least 2 samples, got {}", plan.len()),
            });
        }
        let last = plan.states[plan.len() - 1];
        let hold = [last[0], last[1], last[2], 0.0, 0.0, 0.0];
        Ok(Self { plan, hold })
    }

    /// A reference over a plan already checked by [`Self::new`], with its `hold` pose.
    pub(crate) fn trusted(plan: &'a Trajectory, hold: State) -> Self {
        Self { plan, hold }
    }

    /// The reference after the plan's final time: its final pose, at rest in still water
    /// ([`crate::TrackSettings::hold`] puts it at rest over ground in a known current).
    pub fn hold(&self) -> State {
        self.hold
    }

    /// The plan.
    pub fn plan(&self) -> &'a Trajectory {
        self.plan
    }

    /// Plan start time, s.
    pub fn t_start_s(&self) -> f64 {
        self.plan.t_start_s()
    }

    /// Plan final time t_f, s.
    pub fn t_end_s(&self) -> f64 {
        self.plan.t_end_s()
    }

    /// Reference state at plan time `t_s`.
    pub fn state(&self, t_s: f64) -> State {
        if t_s <= self.t_end_s() {
            self.plan.sample(t_s).0
        } else {
            self.hold
        }
    }

    /// Feed-forward thrust at plan time `t_s` (zero from t_f on).
    pub fn thrust(&self, t_s: f64) -> Control {
        if t_s < self.t_end_s() {
            self.plan.sample(t_s).1
        } else {
            [0.0; 3]
        }
    }

    /// Feed-forward thrust to hold over the step [t_s, t_s + dt_s): [`Self::thrust`] at the
    /// midpoint.
    pub fn feedforward(&self, t_s: f64, dt_s: f64) -> Control {
        self.thrust(t_s + 0.5 * dt_s)
    }
}

/// Open-loop thrust demand for the step starting at `t_s`: the feed-forward alone.
pub fn open_loop_demand(reference: &PlanReference<'_>, t_s: f64, dt_s: f64) -> Control {
    reference.feedforward(t_s, dt_s)
}
