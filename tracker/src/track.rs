//! The closed (or open) loop over a plant, and the recorded time series.

use model::{Control, Plant, State, Trajectory};

use crate::clearance::Clearance;
use crate::error::TrackError;
use crate::metrics::{PathPolyline, RunRecord, TrackMetrics, along_track_error_m};
use crate::noise::Sensor;
use crate::open_loop::{PlanReference, open_loop_demand};
use crate::pd::{pd_demand, saturate};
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
/// [`TrackError::Plant`] when a step fails. Poor tracking is not an error.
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
    settings.validate()?;
    let reference = PlanReference::new(plan)?;
    let dt_s = plant.dt_s();
    if !(dt_s.is_finite() && dt_s > 0.0) {
        return Err(TrackError::InvalidPlant {
            reason: format!("step length must be finite and > 0 s, got {dt_s}"),
        });
    }
    let t_plant0 = plant.time_s();
    if !t_plant0.is_finite() {
        return Err(TrackError::InvalidPlant {
            reason: format!("plant time must be finite, got {t_plant0}"),
        });
    }
    let t0 = reference.t_start_s();
    let horizon_s = reference.t_end_s() - t0 + settings.settle_s;
    let steps_f = (horizon_s / dt_s - 1e-9).ceil().max(0.0);
    if steps_f > settings.max_steps as f64 {
        return Err(TrackError::InvalidSettings {
            field: "max_steps",
            reason: format!(
                "the run needs {steps_f} steps of {dt_s} s for {horizon_s} s, more than max_steps = {}",
                settings.max_steps
            ),
        });
    }
    let n_steps = steps_f as usize;
    let n_contacts0 = plant.contacts().len();
    let path = PathPolyline::from_trajectory(plan);
    let mut samples = Vec::with_capacity(n_steps + 1);
    let mut n_obstacles = None;
    // one noise stream per run, drawn from only when the corrector reads the state
    let mut sensor = Sensor::new(&settings.noise);

    for k in 0..=n_steps {
        let t_plant = plant.time_s();
        if !t_plant.is_finite() {
            return Err(TrackError::NonFinite {
                what: "plant time",
                step: k,
            });
        }
        let t_s = t0 + (t_plant - t_plant0);
        let state = plant.state();
        if state.iter().any(|v| !v.is_finite()) {
            return Err(TrackError::NonFinite {
                what: "plant state",
                step: k,
            });
        }
        let x_ref = reference.state(t_s);
        let demand = match mode {
            Mode::OpenLoop => open_loop_demand(&reference, t_s, dt_s),
            Mode::Pd => pd_demand(
                &settings.gains,
                &sensor.measure(&state),
                &x_ref,
                &reference.feedforward(t_s, dt_s),
            ),
        };
        let (thrust, saturated) = saturate(&demand, &settings.thrust_lb, &settings.thrust_ub);
        let clearance_m = clearance.clearances_m(&state);
        let expected = *n_obstacles.get_or_insert(clearance_m.len());
        if clearance_m.len() != expected {
            return Err(TrackError::ClearanceLength {
                expected,
                got: clearance_m.len(),
                step: k,
            });
        }
        if clearance_m.iter().any(|v| !v.is_finite()) {
            return Err(TrackError::NonFinite {
                what: "clearance",
                step: k,
            });
        }
        samples.push(TrackSample {
            t_s,
            state,
            reference: x_ref,
            thrust,
            saturated,
            cross_track_m: path.distance_m([state[0], state[1]]),
            along_track_m: along_track_error_m(&state, &x_ref),
            clearance_m,
        });
        if k < n_steps {
            plant.set_thrust(thrust);
            plant
                .step()
                .map_err(|source| TrackError::Plant { step: k, source })?;
        }
    }

    let contacts = plant.contacts();
    let contacts = contacts.get(n_contacts0..).unwrap_or(&[]);
    let metrics = TrackMetrics::compute(RunRecord {
        mode,
        samples: &samples,
        plan,
        dt_s,
        contacts,
        settle: settings.settle_s > 0.0,
        thrust_lb: settings.thrust_lb,
        thrust_ub: settings.thrust_ub,
    });
    Ok(TrackResult { samples, metrics })
}
