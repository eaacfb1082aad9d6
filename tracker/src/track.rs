//! The closed (or open) loop over a plant, and the recorded time series.

use model::{Control, Plant, State, Trajectory};

use crate::clearance::Clearance;
use crate::error::TrackError;
use crate::flight::Flight;
use crate::metrics::TrackMetrics;
use crate::settings::{Mode, TrackSettings};

/// One recorded step of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackSample {
    /// Time on the plan's clock, s.
    pub t_s: f64,
    /// Plant state at `t_s`: the true state, never the noisy measurement the PD corrector
    /// steered on.
    pub state: State,
    /// Reference state at `t_s`.
    pub reference: State,
    /// Thrust applied over the step [t_s, t_s + dt) after saturation (Tu N, Tv N, Tr N·m).
    /// In the last sample, which starts no step, it is the command the tracker would
    /// apply next.
    pub thrust: Control,
    /// Which channels were clipped at a thrust bound.
    pub saturated: [bool; 3],
    /// Distance from the position to the planned path polyline, m.
    pub cross_track_m: f64,
    /// Along-track error, m (see [`crate::metrics`]).
    pub along_track_m: f64,
    /// Hull clearance to each obstacle, m.
    pub clearance_m: Vec<f64>,
}

impl TrackSample {
    /// Time-aligned position error |p_ref − p|, m.
    pub fn pos_err_m(&self) -> f64 {
        (self.reference[0] - self.state[0]).hypot(self.reference[1] - self.state[1])
    }

    /// Smallest clearance over the obstacles, m (`None` without obstacles).
    pub fn min_clearance_m(&self) -> Option<f64> {
        self.clearance_m.iter().copied().reduce(f64::min)
    }

    /// True when any thrust channel was clipped.
    pub fn any_saturated(&self) -> bool {
        self.saturated.iter().any(|&f| f)
    }
}

/// A recorded run: the time series and its metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct TrackResult {
    /// The time series, one sample per plant step plus the final state.
    pub samples: Vec<TrackSample>,
    /// The metrics.
    pub metrics: TrackMetrics,
}

/// Drives `plant` along `plan` in the given mode and records the run.
///
/// The plan's clock starts at the plant's current time: a plant at time t_p runs the plan at
/// `plan.t_start_s() + (t_p − t_p0)`. The run takes `ceil((t_f − t_0 + settle_s)/dt)` plant
/// steps; before each step the tracker reads the state, computes the demand (feed-forward
/// at the step midpoint, plus the PD correction in [`Mode::Pd`]), clips it to the thrust
/// bounds and holds it for the step. Contacts are those the plant records during the run.
///
/// Sensor noise ([`TrackSettings::noise`], see [`crate::noise`]): in [`Mode::Pd`] the PD
/// correction is computed from the measured state, the plant's state plus independent
/// zero-mean Gaussian noise N(0, σ²) on each of x, y, ψ, u, v, r, drawn afresh at every
/// step (the last sample's command included) from one
/// [`SplitMix64`](model::rng::SplitMix64) stream started from the noise's seed at the start
/// of the run, so the same seed gives the same run bit for bit. When every σ is zero
/// nothing is drawn and the corrector sees the true state, exactly as without noise. The
/// recorded [`TrackSample::state`], the clearances and every metric use the plant's true
/// state. [`Mode::OpenLoop`] reads no measurement: noise does not change an open-loop run.
///
/// # Errors
/// [`TrackError::InvalidSettings`], [`TrackError::InvalidPlan`] (empty, single sample,
/// non-finite, non-increasing times) or [`TrackError::InvalidPlant`] before the run starts;
/// [`TrackError::NonFinite`] for a non-finite plant state or clearance,
/// [`TrackError::ClearanceLength`] for an inconsistent clearance callback and
/// [`TrackError::Plant`] when a step fails; [`TrackError::InvalidSettings`] for
/// [`Mode::Replan`], which only the guidance loop flies. Poor tracking is not an error.
///
/// # Example
/// ```
/// # use model::{ContactEvent, Control, Plant, PlantError, State, Trajectory};
/// # use tracker::{Mode, NoObstacles, TrackSettings, track};
/// // a plant that never moves
/// struct Still { t: f64, thrust: Control }
/// impl Plant for Still {
///     fn time_s(&self) -> f64 { self.t }
///     fn dt_s(&self) -> f64 { 0.1 }
///     fn state(&self) -> State { [0.0; 6] }
///     fn set_thrust(&mut self, thrust: Control) { self.thrust = thrust; }
///     fn step(&mut self) -> Result<(), PlantError> { self.t += 0.1; Ok(()) }
///     fn contacts(&self) -> &[ContactEvent] { &[] }
/// }
/// let plan = Trajectory {
///     t_s: vec![0.0, 1.0],
///     states: vec![[0.0; 6], [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]],
///     controls: vec![[10.0, 0.0, 0.0]; 2],
/// };
/// let mut plant = Still { t: 0.0, thrust: [0.0; 3] };
/// let run = track(&mut plant, &plan, Mode::OpenLoop, &TrackSettings::default(), &NoObstacles)?;
/// assert_eq!(run.metrics.n_steps, 10);
/// assert!((run.metrics.at_final.pos_err_m - 1.0).abs() < 1e-12);
/// assert!((run.metrics.energy_used - 100.0).abs() < 1e-9);
/// # Ok::<(), tracker::TrackError>(())
/// ```
pub fn track<P: Plant + ?Sized>(
    plant: &mut P,
    plan: &Trajectory,
    mode: Mode,
    settings: &TrackSettings,
    clearance: &dyn Clearance,
) -> Result<TrackResult, TrackError> {
    if mode == Mode::Replan {
        return Err(TrackError::InvalidSettings {
            field: "mode",
            reason: "the replanning loop is flown by the guidance crate, not by track()".into(),
        });
    }
    let mut flight = Flight::new(plant, plan, mode, settings, clearance)?;
    flight.run_to_end()?;
    Ok(flight.finish())
}
