//! The replanning loop over a plant.

use model::{GuidanceSpec, Plant, State, Trajectory};
use tracker::{Clearance, Flight, Mode, TrackError, TrackResult, TrackSettings};

use crate::replanner::{ReplanFailure, Replanner};

/// One replan of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplanRecord {
    /// Time of the fix on the plan's clock, s.
    pub t_s: f64,
    /// `ok` when the new trajectory is flown, else the [`ReplanFailure::status`] (or
    /// `late`: the run ended before the latency `guidance.latency_s` had passed).
    pub status: String,
    /// Why it failed (empty when it is flown).
    pub reason: String,
    /// Wall time of the replan, s.
    pub solve_time_s: f64,
    /// Solver iterations.
    pub iterations: usize,
    /// Duration of the replanned part, s (NaN when it failed).
    pub tf_s: f64,
    /// Final time of the reference in force after this replan, s.
    pub t_end_s: f64,
    /// The uniform current the replan planned in beyond the scenario's known water, world
    /// frame `[east, north]`, m/s ([`Replanner::estimated_current`]; zero without one).
    pub current_mps: [f64; 2],
}

impl ReplanRecord {
    /// True when the replan's trajectory is flown.
    pub fn accepted(&self) -> bool {
        self.status == "ok"
    }
}

/// A run of the replanning loop.
#[derive(Debug, Clone, PartialEq)]
pub struct GuidedRun {
    /// The run, its metrics against the reference actually flown (mode
    /// [`Mode::Replan`]).
    pub track: TrackResult,
    /// Every replan, in time order.
    pub replans: Vec<ReplanRecord>,
    /// The trajectories flown, on the plan's clock: the first plan, then every accepted
    /// replan's.
    pub trajectories: Vec<Trajectory>,
}

impl GuidedRun {
    /// Replans that gave no flown trajectory.
    pub fn failures(&self) -> usize {
        self.replans.iter().filter(|r| !r.accepted()).count()
    }
}

/// Flies `plan` on `plant` with the PD tracker, replanning every
/// `spec.replan_period_s` from a fix ([`Flight::fix`]) while at least
/// `spec.min_remaining_s` of the reference in force remains (see the [crate docs](crate)).
/// The tracker is `settings` with the loop's integral gains `spec.ki`.
///
/// # Errors
/// The tracker's ([`Flight::new`], [`Flight::step`]): bad settings or plan, a plant that
/// fails or stops being finite. A failed replan is no error.
pub fn fly<P: Plant + ?Sized>(
    plant: &mut P,
    plan: &Trajectory,
    replanner: &mut dyn Replanner,
    spec: &GuidanceSpec,
    settings: &TrackSettings,
    clearance: &dyn Clearance,
) -> Result<GuidedRun, TrackError> {
    let settings = TrackSettings {
        ki: spec.ki,
        ..*settings
    };
    let mut flight = Flight::new(plant, plan, Mode::Replan, &settings, clearance)?;
    // replans on whole steps, counted, so the times do not drift with the clock's sums
    let every = ((spec.replan_period_s / flight.dt_s()).round() as usize).max(1);
    // the latency, in whole steps, less than a period: a replan is flown before the next fix
    let delay = ((spec.latency_s / flight.dt_s()).round() as usize).min(every - 1);
    let mut replans = Vec::new();
    let mut trajectories = vec![plan.clone()];
    let mut step = 0usize;
    // the samples up to the fix before: the thrust since then is what the observer sees
    let mut observed = 0usize;
    // a replan solved at its fix, waiting for its latency to pass
    let mut pending: Option<Pending> = None;
    while !flight.is_done() {
        if let Some(p) = pending.take_if(|p| p.at_step == step) {
            replans.push(p.apply(&mut flight, &mut trajectories));
        }
        if step > 0 && step.is_multiple_of(every) {
            let t_s = flight.time_s();
            if flight.reference().t_end_s() - t_s >= spec.min_remaining_s {
                let fix = flight.fix();
                let samples = flight.samples();
                let thrusts: Vec<_> = samples[observed.min(samples.len())..]
                    .iter()
                    .map(|s| s.thrust)
                    .collect();
                observed = samples.len();
                replanner.observe(&fix, &thrusts, flight.dt_s());
                // with a latency, plan from where the vehicle will be when the replan is
                // flown: the fix carried along the reference in force, its error held
                let lead_s = delay as f64 * flight.dt_s();
                let (from, t_from) = if delay == 0 {
                    (fix, t_s)
                } else {
                    (carried(&fix, flight.reference(), t_s, lead_s), t_s + lead_s)
                };
                let p = Pending {
                    at_step: step + delay,
                    t_s,
                    outcome: replanner.replan(t_from, &from, flight.reference()),
                    current_mps: replanner.estimated_current(),
                };
                if delay == 0 {
                    replans.push(p.apply(&mut flight, &mut trajectories));
                } else {
                    pending = Some(p);
                }
            }
        }
        flight.step()?;
        step += 1;
    }
    if let Some(p) = pending {
        replans.push(p.late(&flight, spec.latency_s));
    }
    Ok(GuidedRun {
        track: flight.finish(),
        replans,
        trajectories,
    })
}

/// `fix` at `t_s` carried `lead_s` ahead along `reference`: the reference's change over
/// that time added (the heading's wrapped), the tracking error held.
fn carried(fix: &State, reference: &Trajectory, t_s: f64, lead_s: f64) -> State {
    let (now, _) = reference.sample(t_s);
    let (ahead, _) = reference.sample(t_s + lead_s);
    let mut s = *fix;
    for i in 0..6 {
        let d = ahead[i] - now[i];
        s[i] += if i == 2 { model::wrap_angle(d) } else { d };
    }
    s
}

/// A replan solved at its fix, to be flown once the latency has passed.
struct Pending {
    /// The step at which it replaces the reference.
    at_step: usize,
    /// Its fix's time, s.
    t_s: f64,
    outcome: Result<crate::Replan, ReplanFailure>,
    /// The current estimate it planned in, m/s.
    current_mps: [f64; 2],
}

impl Pending {
    /// Hands it to the flight now; its record.
    fn apply<P: Plant + ?Sized>(
        self,
        flight: &mut Flight<'_, P>,
        trajectories: &mut Vec<Trajectory>,
    ) -> ReplanRecord {
        ReplanRecord {
            current_mps: self.current_mps,
            ..apply(flight, self.t_s, self.outcome, trajectories)
        }
    }

    /// The record of a replan the run ended before it was flown.
    fn late<P: Plant + ?Sized>(self, flight: &Flight<'_, P>, latency_s: f64) -> ReplanRecord {
        let (solve_time_s, iterations) = match &self.outcome {
            Ok(r) => (r.solve_time_s, r.iterations),
            Err(f) => (f.solve_time_s, f.iterations),
        };
        ReplanRecord {
            t_s: self.t_s,
            status: "late".into(),
            reason: format!("the run ended before its latency of {latency_s} s had passed"),
            solve_time_s,
            iterations,
            tf_s: f64::NAN,
            t_end_s: flight.reference().t_end_s(),
            current_mps: self.current_mps,
        }
    }
}

/// Hands a replan's trajectory to the flight; the record of what came of it.
fn apply<P: Plant + ?Sized>(
    flight: &mut Flight<'_, P>,
    t_s: f64,
    outcome: Result<crate::Replan, ReplanFailure>,
    trajectories: &mut Vec<Trajectory>,
) -> ReplanRecord {
    let failed = |f: ReplanFailure, flight: &Flight<'_, P>| ReplanRecord {
        t_s,
        status: f.status,
        reason: f.reason,
        solve_time_s: f.solve_time_s,
        iterations: f.iterations,
        tf_s: f64::NAN,
        t_end_s: flight.reference().t_end_s(),
        current_mps: [0.0, 0.0],
    };
    match outcome {
        Err(f) => failed(f, flight),
        Ok(r) => match flight.replace_reference(r.trajectory.clone()) {
            Ok(()) => {
                trajectories.push(r.trajectory);
                ReplanRecord {
                    t_s,
                    status: "ok".into(),
                    reason: String::new(),
                    solve_time_s: r.solve_time_s,
                    iterations: r.iterations,
                    tf_s: r.tf_s,
                    t_end_s: flight.reference().t_end_s(),
                    current_mps: [0.0, 0.0],
                }
            }
            Err(e) => failed(
                ReplanFailure {
                    status: "tracker".into(),
                    reason: e.to_string(),
                    solve_time_s: r.solve_time_s,
                    iterations: r.iterations,
                },
                flight,
            ),
        },
    }
}
