//! A tracking run stepped one plant step at a time, whose reference can be replaced while
//! it runs (the replanning loop of the `guidance` crate swaps in each new plan).
//!
//! [`track`](crate::track()) is a [`Flight`] run to its end without a replacement, so a
//! flight whose reference is never replaced is the same run, bit for bit.
//!
//! When the reference is replaced at plan-clock time t_r by a trajectory that starts at t_r,
//! the run continues to the new reference's final time (plus the settling time). The
//! reference actually flown, the old one before t_r and the new one from t_r on, is kept
//! ([`Flight::flown`]); the metrics of the run are taken against it: terminal errors at its
//! final time against its final state, energy planned over it, and each sample's
//! cross-track error against the path of the reference in force at that sample.

use model::{Control, Plant, State, Trajectory};

use crate::clearance::Clearance;
use crate::error::TrackError;
use crate::metrics::{PathPolyline, RunRecord, TrackMetrics, along_track_error_m};
use crate::noise::{Sensor, SensorNoise};
use crate::open_loop::{PlanReference, open_loop_demand};
use crate::pd::{Integral, pd_demand, saturate};
use crate::settings::{Mode, TrackSettings};
use crate::track::{TrackResult, TrackSample};

/// XORed into the noise seed for the stream of [`Flight::fix`].
pub const FIX_SEED_SALT: u64 = 0x9E37_79B9_7F4A_7C15;

/// A run of a plant along a reference that can be replaced between steps.
pub struct Flight<'a, P: Plant + ?Sized> {
    plant: &'a mut P,
    mode: Mode,
    settings: TrackSettings,
    clearance: &'a dyn Clearance,
    /// The reference in force.
    reference: Trajectory,
    /// Its final pose at rest (the settling reference).
    hold: State,
    /// Its path, for the cross-track error.
    path: PathPolyline,
    /// The reference flown so far: earlier references up to their replacement, then this one.
    flown: Trajectory,
    sensor: Sensor,
    /// The navigation fixes handed to a replanner: a stream of its own, so that reading
    /// them leaves the corrector's measurements (and so a run never replanned) unchanged.
    fix_sensor: Sensor,
    /// The integral of the pose error (used when some integral gain is not zero).
    integral: Integral,
    dt_s: f64,
    t_plant0: f64,
    t0: f64,
    /// Plant steps the run takes (to the reference's end plus settling).
    n_steps: usize,
    /// The next sample's index.
    k: usize,
    n_contacts0: usize,
    n_obstacles: Option<usize>,
    samples: Vec<TrackSample>,
}

impl<'a, P: Plant + ?Sized> Flight<'a, P> {
    /// Starts a run of `plant` along `plan` in `mode` ([`Mode::Replan`] steers as
    /// [`Mode::Pd`]); the plan's clock starts at the plant's current time.
    ///
    /// # Errors
    /// As [`track`](crate::track()) before its first step.
    pub fn new(
        plant: &'a mut P,
        plan: &Trajectory,
        mode: Mode,
        settings: &TrackSettings,
        clearance: &'a dyn Clearance,
    ) -> Result<Self, TrackError> {
        settings.validate()?;
        let reference = PlanReference::new(plan)?;
        let hold = settings.hold(&reference.hold());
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
        let n_contacts0 = plant.contacts().len();
        let mut flight = Self {
            plant,
            mode,
            settings: *settings,
            clearance,
            reference: plan.clone(),
            hold,
            path: PathPolyline::from_trajectory(plan),
            flown: plan.clone(),
            // one noise stream per run, drawn from only when the corrector reads the state
            sensor: Sensor::new(&settings.noise),
            fix_sensor: Sensor::new(&SensorNoise {
                seed: settings.noise.seed ^ FIX_SEED_SALT,
                ..settings.noise
            }),
            integral: Integral::default(),
            dt_s,
            t_plant0,
            t0: plan.t_start_s(),
            n_steps: 0,
            k: 0,
            n_contacts0,
            n_obstacles: None,
            samples: Vec::new(),
        };
        flight.n_steps = flight.steps_to(plan.t_end_s())?;
        flight.samples.reserve(flight.n_steps + 1);
        Ok(flight)
    }

    /// Plant steps from the start to `t_end_s` plus settling, checked against `max_steps`.
    fn steps_to(&self, t_end_s: f64) -> Result<usize, TrackError> {
        let horizon_s = t_end_s - self.t0 + self.settings.settle_s;
        let steps_f = (horizon_s / self.dt_s - 1e-9).ceil().max(0.0);
        if steps_f > self.settings.max_steps as f64 {
            return Err(TrackError::InvalidSettings {
                field: "max_steps",
                reason: format!(
                    "the run needs {steps_f} steps of {} s for {horizon_s} s, more than \
                     max_steps = {}",
                    self.dt_s, self.settings.max_steps
                ),
            });
        }
        Ok(steps_f as usize)
    }

    /// Time of the next sample on the plan's clock, s.
    pub fn time_s(&self) -> f64 {
        self.t0 + (self.plant.time_s() - self.t_plant0)
    }

    /// The plant's true state now.
    pub fn state(&self) -> State {
        self.plant.state()
    }

    /// A navigation fix of the present state: the true state plus the sensor noise of the
    /// settings ([`TrackSettings::noise`]), drawn from a stream of its own (seeded with the
    /// noise seed XOR [`FIX_SEED_SALT`]), so the fixes a replanner reads never change the
    /// corrector's measurements. Without noise it is the true state.
    pub fn fix(&mut self) -> State {
        let state = self.plant.state();
        self.fix_sensor.measure(&state)
    }

    /// The plant's step length, s.
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }

    /// The reference in force.
    pub fn reference(&self) -> &Trajectory {
        &self.reference
    }

    /// The reference flown so far (see the [module docs](self)).
    pub fn flown(&self) -> &Trajectory {
        &self.flown
    }

    /// The samples recorded so far, one per step taken: a replanner's observer reads the
    /// thrust applied over each step from them (their states are the true ones, which a
    /// loop that only has its fixes must not read).
    pub fn samples(&self) -> &[TrackSample] {
        &self.samples
    }

    /// True when every sample of the run has been recorded.
    pub fn is_done(&self) -> bool {
        self.k > self.n_steps
    }

    /// Replaces the reference from now on by `next`, which must start no later than
    /// [`Self::time_s`] (to within 1e-9 s) and end after it; the run then continues to
    /// `next`'s final time plus the settling time.
    ///
    /// # Errors
    /// [`TrackError::InvalidPlan`] for a trajectory that fails [`Trajectory::check`], has
    /// fewer than two samples, or does not cover the present; [`TrackError::InvalidSettings`]
    /// (`max_steps`) when the longer run would exceed it. The reference is unchanged then.
    pub fn replace_reference(&mut self, next: Trajectory) -> Result<(), TrackError> {
        let r = PlanReference::new(&next)?;
        let now = self.time_s();
        let eps = 1e-9 * now.abs().max(1.0);
        if r.t_start_s() > now + eps || r.t_end_s() <= now {
            return Err(TrackError::InvalidPlan {
                reason: format!(
                    "a replacement reference must cover the present t = {now} s, it spans \
                     [{}, {}] s",
                    r.t_start_s(),
                    r.t_end_s()
                ),
            });
        }
        let n_steps = self.steps_to(r.t_end_s())?.max(self.k);
        let hold = self.settings.hold(&r.hold());
        let start = r.t_start_s();
        let keep = self.flown.t_s.partition_point(|&t| t < start);
        self.flown.t_s.truncate(keep);
        self.flown.states.truncate(keep);
        self.flown.controls.truncate(keep);
        self.flown.t_s.extend_from_slice(&next.t_s);
        self.flown.states.extend_from_slice(&next.states);
        self.flown.controls.extend_from_slice(&next.controls);
        self.path = PathPolyline::from_trajectory(&next);
        self.hold = hold;
        self.reference = next;
        self.n_steps = n_steps;
        Ok(())
    }

    /// Records the present sample and, unless it is the last, applies the thrust for one
    /// plant step and steps the plant. Does nothing once [`Self::is_done`].
    ///
    /// # Errors
    /// [`TrackError::NonFinite`], [`TrackError::ClearanceLength`], [`TrackError::Plant`]
    /// as in [`track`](crate::track()).
    pub fn step(&mut self) -> Result<(), TrackError> {
        if self.is_done() {
            return Ok(());
        }
        let k = self.k;
        let t_plant = self.plant.time_s();
        if !t_plant.is_finite() {
            return Err(TrackError::NonFinite {
                what: "plant time",
                step: k,
            });
        }
        let t_s = self.t0 + (t_plant - self.t_plant0);
        let state = self.plant.state();
        if state.iter().any(|v| !v.is_finite()) {
            return Err(TrackError::NonFinite {
                what: "plant state",
                step: k,
            });
        }
        let reference = PlanReference::trusted(&self.reference, self.hold);
        let x_ref = reference.state(t_s);
        let (thrust, saturated) = self.thrust(t_s, &state, &x_ref);
        let clearance_m = self.clearance.clearances_m(t_s, &state);
        let expected = *self.n_obstacles.get_or_insert(clearance_m.len());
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
        self.samples.push(TrackSample {
            t_s,
            state,
            reference: x_ref,
            thrust,
            saturated,
            cross_track_m: self.path.distance_m([state[0], state[1]]),
            along_track_m: along_track_error_m(&state, &x_ref),
            clearance_m,
        });
        if k < self.n_steps {
            self.plant.set_thrust(thrust);
            self.plant
                .step()
                .map_err(|source| TrackError::Plant { step: k, source })?;
        }
        self.k += 1;
        Ok(())
    }

    /// The saturated thrust over the step from `t_s` and the clipped channels; with
    /// integral gains, the integral steps on.
    fn thrust(&mut self, t_s: f64, state: &State, x_ref: &State) -> (Control, [bool; 3]) {
        let (lb, ub) = (self.settings.thrust_lb, self.settings.thrust_ub);
        let reference = PlanReference::trusted(&self.reference, self.hold);
        if self.mode == Mode::OpenLoop {
            return saturate(&open_loop_demand(&reference, t_s, self.dt_s), &lb, &ub);
        }
        let feedforward = reference.feedforward(t_s, self.dt_s);
        let measured = self.sensor.measure(state);
        let mut demand = pd_demand(&self.settings.gains, &measured, x_ref, &feedforward);
        let ki = self.settings.ki;
        if ki.iter().all(|&k| k == 0.0) {
            return saturate(&demand, &lb, &ub);
        }
        let integral = self.integral.demand(&ki, &measured);
        for i in 0..3 {
            demand[i] += integral[i];
        }
        let (thrust, saturated) = saturate(&demand, &lb, &ub);
        self.integral
            .integrate(&measured, x_ref, self.dt_s, saturated);
        (thrust, saturated)
    }

    /// Steps to the end of the run.
    ///
    /// # Errors
    /// As [`Self::step`].
    pub fn run_to_end(&mut self) -> Result<(), TrackError> {
        while !self.is_done() {
            self.step()?;
        }
        Ok(())
    }

    /// The recorded run and its metrics (against [`Self::flown`]); call after
    /// [`Self::is_done`] for a complete run.
    pub fn finish(self) -> TrackResult {
        let contacts = self.plant.contacts();
        let contacts = contacts.get(self.n_contacts0..).unwrap_or(&[]);
        let metrics = TrackMetrics::compute(RunRecord {
            mode: self.mode,
            samples: &self.samples,
            plan: &self.flown,
            dt_s: self.dt_s,
            contacts,
            settle: self.settings.settle_s > 0.0,
            thrust_lb: self.settings.thrust_lb,
            thrust_ub: self.settings.thrust_ub,
        });
        TrackResult {
            samples: self.samples,
            metrics,
        }
    }
}
