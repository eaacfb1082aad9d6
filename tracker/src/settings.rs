//! Tracking mode and settings.

use std::fmt;
use std::str::FromStr;

use model::{CurrentField, Scenario, State, TrackerSpec};

use crate::error::TrackError;
use crate::noise::SensorNoise;

/// How the thrust is computed at each plant step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mode {
    /// The planned thrust T_plan(t) only.
    OpenLoop,
    /// Planned thrust plus a PD correction on the body-frame pose and velocity error,
    /// saturated to the thrust bounds (see [`crate::pd`]).
    Pd,
    /// PD tracking of a reference that a replanning loop (the `guidance` crate) replaces
    /// from the measured state while the vehicle flies; [`crate::Flight`] steers it as
    /// [`Mode::Pd`], [`crate::track()`] refuses it.
    Replan,
}

impl Mode {
    /// The modes [`crate::track()`] flies, open loop first.
    pub const ALL: [Mode; 2] = [Mode::OpenLoop, Mode::Pd];

    /// Every mode, the replanning loop last.
    pub const WITH_REPLAN: [Mode; 3] = [Mode::OpenLoop, Mode::Pd, Mode::Replan];

    /// Name used on the command line, in file names and reports: `open-loop`, `pd` or
    /// `replan`.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::OpenLoop => "open-loop",
            Mode::Pd => "pd",
            Mode::Replan => "replan",
        }
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Mode {
    type Err = TrackError;

    /// Parses `open-loop` (also `open_loop`, `openloop`), `pd` or `replan`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "open-loop" | "open_loop" | "openloop" => Ok(Mode::OpenLoop),
            "pd" => Ok(Mode::Pd),
            "replan" => Ok(Mode::Replan),
            _ => Err(TrackError::InvalidSettings {
                field: "mode",
                reason: format!(
                    "unknown tracker mode {s:?} (expected \"open-loop\", \"pd\" or \"replan\")"
                ),
            }),
        }
    }
}

/// Settings of one tracking run.
///
/// Override single fields with struct-update syntax:
/// `TrackSettings { settle_s: 5.0, ..TrackSettings::from_scenario(&scenario) }`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSettings {
    /// PD gains (default [`TrackerSpec::default`]); unused in open loop.
    pub gains: TrackerSpec,
    /// Integral gains (surge N/(m·s), sway N/(m·s), yaw N·m/(rad·s)) on the time integral
    /// of the pose error (default 0: a pure PD corrector); see [`crate::pd::Integral`].
    /// Unused in open loop.
    pub ki: [f64; 3],
    /// Lower thrust bounds (Tu N, Tv N, Tr N·m) (default the paper's −53).
    pub thrust_lb: [f64; 3],
    /// Upper thrust bounds (Tu N, Tv N, Tr N·m) (default the paper's 74).
    pub thrust_ub: [f64; 3],
    /// Time the run continues after the plan's final time, s (default 0).
    ///
    /// During settling the reference is the plan's final pose at rest over ground (zero
    /// velocity, or in [`TrackSettings::known_water`] the velocity against it) and the
    /// feed-forward thrust is zero, so PD holds the goal pose and open loop coasts. It is
    /// meant for plans that end at rest. Terminal errors are reported both at the plan's
    /// final time and, when `settle_s > 0`, at the end of settling.
    pub settle_s: f64,
    /// The water the plant's velocities are measured against (the scenario's `[current]`
    /// when the planner knows it, default none: over ground); at rest over ground is then
    /// (u, v) = −Rᵀ(ψ)·V_c(x, y).
    pub known_water: Option<CurrentField>,
    /// Largest number of plant steps a run may take (default 1 000 000, i.e. 10 000 s at
    /// dt = 0.01 s); guards against a tiny step or a huge horizon exhausting memory.
    pub max_steps: usize,
    /// Measurement noise of the state the PD corrector steers on (default zero: the exact
    /// state); unused in open loop. See [`crate::noise`].
    pub noise: SensorNoise,
}

impl Default for TrackSettings {
    fn default() -> Self {
        Self {
            gains: TrackerSpec::default(),
            ki: [0.0; 3],
            thrust_lb: [-53.0; 3],
            thrust_ub: [74.0; 3],
            settle_s: 0.0,
            known_water: None,
            max_steps: 1_000_000,
            noise: SensorNoise::default(),
        }
    }
}

impl TrackSettings {
    /// Gains from the scenario's `[tracker]` table, thrust bounds from its `[bounds]` and
    /// the sensor noise from its `[sim]` table (`sim.noise_*`); everything else default.
    pub fn from_scenario(scenario: &Scenario) -> Self {
        Self {
            gains: scenario.tracker,
            thrust_lb: scenario.bounds.thrust_lb,
            thrust_ub: scenario.bounds.thrust_ub,
            noise: SensorNoise::from_spec(&scenario.sim),
            known_water: scenario.current.planner_field(),
            ..Self::default()
        }
    }

    /// The settling reference of a plan ending in `last`: its pose, at rest over ground.
    pub fn hold(&self, last: &State) -> State {
        let at_rest = [last[0], last[1], last[2], 0.0, 0.0, 0.0];
        match &self.known_water {
            Some(f) => model::relative_to_water(&at_rest, f.velocity_mps(last[0], last[1])),
            None => at_rest,
        }
    }

    /// Returns a copy with the settle time set, s.
    pub fn with_settle_s(self, settle_s: f64) -> Self {
        Self { settle_s, ..self }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`TrackError::InvalidSettings`] naming the first offending field.
    pub fn validate(&self) -> Result<(), TrackError> {
        let bad = |field: &'static str, reason: String| {
            Err(TrackError::InvalidSettings { field, reason })
        };
        for (field, g) in [
            ("gains.kp", &self.gains.kp),
            ("gains.kd", &self.gains.kd),
            ("ki", &self.ki),
        ] {
            if let Some(v) = g.iter().find(|v| !(v.is_finite() && **v >= 0.0)) {
                return bad(field, format!("gains must be finite and >= 0, got {v}"));
            }
        }
        for i in 0..3 {
            let (lb, ub) = (self.thrust_lb[i], self.thrust_ub[i]);
            if !lb.is_finite() || !ub.is_finite() {
                return bad(
                    "thrust_lb/thrust_ub",
                    format!("channel {i}: bounds must be finite, got [{lb}, {ub}]"),
                );
            }
            if !(lb <= 0.0 && 0.0 <= ub && lb < ub) {
                return bad(
                    "thrust_lb/thrust_ub",
                    format!(
                        "channel {i}: need lower <= 0 <= upper and lower < upper, got [{lb}, {ub}]"
                    ),
                );
            }
        }
        if !(self.settle_s.is_finite() && self.settle_s >= 0.0) {
            return bad(
                "settle_s",
                format!("must be finite and >= 0 s, got {}", self.settle_s),
            );
        }
        if self.max_steps == 0 {
            return bad("max_steps", "must be >= 1".into());
        }
        let n = &self.noise;
        for (field, sigma, unit) in [
            ("noise.position_m", n.position_m, "m"),
            ("noise.heading_rad", n.heading_rad, "rad"),
            ("noise.velocity_mps", n.velocity_mps, "m/s"),
            ("noise.yaw_rate_radps", n.yaw_rate_radps, "rad/s"),
        ] {
            if !(sigma.is_finite() && sigma >= 0.0) {
                return bad(
                    field,
                    format!(
                        "a noise standard deviation must be finite and >= 0 {unit}, got {sigma}"
                    ),
                );
            }
        }
        Ok(())
    }
}
