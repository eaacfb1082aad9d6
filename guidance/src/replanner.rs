//! What plans the rest of the way from a fix: the [`Replanner`] interface and the
//! planner's implementation of it.

use std::path::Path;

use model::{Control, Formulation, GuidanceSpec, MeshKind, Scenario, State, Trajectory};
use planner::guess::Guess;
use planner::{GuessChoice, PlanOptions};

use crate::observer::CurrentObserver;
use crate::window::{between, joined, shifted};

/// A new reference from a replan.
#[derive(Debug, Clone, PartialEq)]
pub struct Replan {
    /// The trajectory on the plan's clock, from the fix's time to the goal.
    pub trajectory: Trajectory,
    /// Wall time of the replan, s.
    pub solve_time_s: f64,
    /// Solver iterations of the replan.
    pub iterations: usize,
    /// Duration of the replanned part (to the goal or to the window's end), s.
    pub tf_s: f64,
}

/// A replan that gave no new reference.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplanFailure {
    /// What ended it, a word for reports: a planner status (`max_iter`, `time_limit`,
    /// `unsafe`, ...), `invalid` (the sub-problem from the fix could not be posed),
    /// `error` (the planner refused it), `refused` (the caller's check), `tracker` (the
    /// tracker refused the trajectory).
    pub status: String,
    /// What happened, in words.
    pub reason: String,
    /// Wall time spent, s.
    pub solve_time_s: f64,
    /// Solver iterations spent.
    pub iterations: usize,
}

impl ReplanFailure {
    fn new(status: &str, reason: String) -> Self {
        Self {
            status: status.into(),
            reason,
            solve_time_s: 0.0,
            iterations: 0,
        }
    }
}

/// Plans the rest of the way from a navigation fix.
pub trait Replanner {
    /// A new reference from `fix`, the state at `t_s` on the plan's clock, given the
    /// reference in force `in_force` (which covers `t_s`). `fix` is the measured state, or
    /// with a latency (`guidance.latency_s`) the fix carried forward to `t_s`, when the new
    /// reference will be flown.
    ///
    /// # Errors
    /// A [`ReplanFailure`] when there is no new reference; the vehicle keeps `in_force`.
    fn replan(
        &mut self,
        t_s: f64,
        fix: &State,
        in_force: &Trajectory,
    ) -> Result<Replan, ReplanFailure>;

    /// A navigation fix (the one the next [`Replanner::replan`] gets) and the thrust applied
    /// over each plant step of `dt_s` since the fix before (none at the first): what an
    /// observer of the water may use. The default ignores it.
    fn observe(&mut self, fix: &State, thrusts: &[Control], dt_s: f64) {
        let _ = (fix, thrusts, dt_s);
    }

    /// The uniform current the replans plan in beyond the scenario's known water, world
    /// frame `[east, north]`, m/s (the default: none, zero).
    fn estimated_current(&self) -> [f64; 2] {
        [0.0, 0.0]
    }
}

/// A check of a replanned trajectory before it is flown (e.g. the simulation's
/// certifier): `Err` with the reason refuses it.
pub type Check = Box<dyn FnMut(&Trajectory) -> Result<(), String>>;

/// Samples per second of a replanned trajectory handed to the tracker (the pipeline's
/// reference spacing, 0.05 s).
const SAMPLES_PER_S: f64 = 20.0;

/// Replans with the Gauss pseudospectral planner (see the [crate docs](crate)).
pub struct PlannerReplanner {
    scenario: Scenario,
    objective: String,
    spec: GuidanceSpec,
    check: Option<Check>,
    /// The uniform current the loop estimates beyond the water the scenario's planner
    /// knows, world frame `[east, north]`, m/s (zero: none).
    water_mps: [f64; 2],
    /// The observer that estimates it, with `guidance.estimate_current` (made at the first
    /// fix, when the plant's step is known).
    observer: Option<CurrentObserver>,
}

impl PlannerReplanner {
    /// Replans `scenario`'s `objective` with the settings of its `[guidance]` table.
    pub fn new(scenario: &Scenario, objective: &str) -> Self {
        Self {
            scenario: scenario.clone(),
            objective: objective.into(),
            spec: scenario.guidance,
            check: None,
            water_mps: [0.0, 0.0],
            observer: None,
        }
    }

    /// Replans from now on in the scenario's known water plus a uniform `current_mps`
    /// (world frame `[east, north]`, m/s; the loop's estimate of the water it does not know).
    /// Fixes, the plan in force and the returned trajectories stay in the plant's terms
    /// ((u, v) relative to the scenario's known water); the sub-problem sees them relative
    /// to the water with the estimate. A non-finite estimate is ignored (the water is then
    /// the scenario's).
    pub fn set_estimated_current(&mut self, current_mps: [f64; 2]) {
        self.water_mps = if current_mps.iter().all(|v| v.is_finite()) {
            current_mps
        } else {
            [0.0, 0.0]
        };
    }

    /// `state` (in the plant's terms) relative to the water with the estimate, or back
    /// (`back`).
    fn in_estimate(&self, state: &State, back: bool) -> State {
        let w = self.water_mps;
        match (w == [0.0, 0.0], back) {
            (true, _) => *state,
            (false, false) => model::relative_to_water(state, w),
            (false, true) => model::relative_to_water(state, [-w[0], -w[1]]),
        }
    }

    /// `traj` with every state moved as [`Self::in_estimate`].
    fn traj_in_estimate(&self, mut traj: Trajectory, back: bool) -> Trajectory {
        if self.water_mps != [0.0, 0.0] {
            for s in &mut traj.states {
                *s = self.in_estimate(s, back);
            }
        }
        traj
    }

    /// Every replanned trajectory must also pass `check` before it is flown.
    pub fn with_check(mut self, check: Check) -> Self {
        self.check = Some(check);
        self
    }

    /// The sub-problem from `fix` at `t_s`: the scenario with the fix (clamped to the state
    /// bounds) as its start and `goal` as its goal, the obstacles on a clock started at
    /// `t_s` (moving ones where they are then, and the horizon shortened by `t_s`), the
    /// replan's nodes and solver, a time limit of `budget_s`, a fixed mesh, one start,
    /// final times down to 0.1 s and, in the safe formulation, the margin `margin_m` (or the
    /// smaller one the fix leaves).
    fn sub_scenario(
        &self,
        t_s: f64,
        fix: &State,
        goal: State,
        margin_m: f64,
        budget_s: f64,
    ) -> Result<Scenario, ReplanFailure> {
        let mut sub = self.scenario.clone();
        let (lo, hi) = sub.bounds.state_bounds();
        for i in 0..6 {
            sub.start[i] = fix[i].clamp(lo[i], hi[i]);
        }
        sub.goal = goal;
        if self.water_mps != [0.0, 0.0] {
            let c = &mut sub.current;
            if !c.known_to_planner {
                *c = model::CurrentSpec::default();
            }
            c.uniform_mps = [
                c.uniform_mps[0] + self.water_mps[0],
                c.uniform_mps[1] + self.water_mps[1],
            ];
        }
        // the fix and the goal are in the planner's terms already
        sub.current.boundary_velocities = model::BoundaryVelocities::Water;
        if sub.obstacles.iter().any(model::Obstacle::is_moving) {
            sub.obstacles = sub.obstacles.iter().map(|o| o.from_time(t_s)).collect();
            let ub = &mut sub.planner.tf_bounds_s[1];
            *ub = (*ub - t_s).max(1.0);
        }
        sub.nodes = self.spec.nodes;
        let p = &mut sub.planner;
        p.solver = self.spec.solver;
        p.time_limit_s = budget_s;
        p.starts = 1;
        p.mesh = MeshKind::Fixed;
        p.coarse_nodes = 0;
        p.intermediate_nodes = 0;
        p.segments = 0;
        p.tf_bounds_s[0] = p.tf_bounds_s[0].min(0.1);
        if sub.planner.formulation == Formulation::Safe {
            sub.planner.margin_m = margin_m.min(start_margin_m(&sub)?);
        }
        sub.check(Path::new("<replan>"))
            .map_err(|e| ReplanFailure::new("invalid", e.to_string()))?;
        Ok(sub)
    }
}

/// Clearance the start of `sc` leaves beyond the hull's circumradius, less 1 mm, m: the
/// safe formulation needs its whole path (the start included) clear by the circumradius
/// plus `planner.margin_m`, and a fix in the margin's band (the tracker flies a path that
/// passes an obstacle at that clearance) is replanned with the margin it leaves.
///
/// # Errors
/// `invalid` when the start is within the circumradius of an obstacle: no safe replan
/// starts there.
fn start_margin_m(sc: &Scenario) -> Result<f64, ReplanFailure> {
    let radius = sc.hull.circumradius_m();
    let mut margin = f64::INFINITY;
    for (k, e) in sc.obstacles.iter().enumerate() {
        let (d, _) = e.shape().signed_distance(sc.start[0], sc.start[1]);
        let m = d - radius - START_SLACK_M;
        if m.is_nan() || m < 0.0 {
            return Err(ReplanFailure::new(
                "invalid",
                format!(
                    "the fix ({:.3}, {:.3}) is {d:.3} m from obstacles[{k}], within the hull \
                     circumradius {radius:.3} m: no safe replan from there",
                    sc.start[0], sc.start[1]
                ),
            ));
        }
        margin = margin.min(m);
    }
    Ok(margin)
}

/// What a replan's start keeps clear beyond the circumradius in [`start_margin_m`], m.
const START_SLACK_M: f64 = 1e-3;

impl Replanner for PlannerReplanner {
    fn observe(&mut self, fix: &State, thrusts: &[Control], dt_s: f64) {
        if !self.spec.estimate_current {
            return;
        }
        let scenario = &self.scenario;
        let observer = self
            .observer
            .get_or_insert_with(|| CurrentObserver::new(scenario, dt_s));
        observer.add_fix(fix, thrusts);
        if let Some(c) = observer.estimate() {
            self.set_estimated_current(c);
        }
    }

    fn estimated_current(&self) -> [f64; 2] {
        self.water_mps
    }

    fn replan(
        &mut self,
        t_s: f64,
        fix: &State,
        in_force: &Trajectory,
    ) -> Result<Replan, ReplanFailure> {
        let t_end = in_force.t_end_s();
        // a window ends on the plan in force; one that reaches (almost) to its end is the
        // shrinking horizon
        let window_end = self
            .spec
            .horizon_s
            .map(|h| t_s + h)
            .filter(|&t| t < t_end - self.spec.replan_period_s);
        let (goal, tail) = match window_end {
            Some(t) => (in_force.sample(t).0, between(in_force, t, t_end)),
            None => (self.scenario.goal_in_water(), None),
        };
        let (fix, goal) = (
            &self.in_estimate(fix, false),
            self.in_estimate(&goal, false),
        );
        let piece = between(in_force, t_s, window_end.unwrap_or(t_end)).ok_or_else(|| {
            ReplanFailure::new("invalid", format!("no plan left after t = {t_s} s"))
        })?;
        let piece = self.traj_in_estimate(piece, false);
        let guess = Guess::from_trajectory(shifted(piece, -t_s), "previous-plan");
        let opts = PlanOptions {
            objective: Some(self.objective.clone()),
            guess: Some(GuessChoice::Trajectory(Box::new(guess))),
            ..PlanOptions::default()
        };
        // the loop's margin first; when no plan keeps it (a gap narrower than the hull
        // with it), the scenario's, in what is left of the budget; a second sub-problem the
        // same as the first (the fix leaves less than either margin, or the formulation has
        // none) is not solved again
        let mut margins = vec![self.spec.margin_m];
        if self.scenario.planner.margin_m < self.spec.margin_m {
            margins.push(self.scenario.planner.margin_m);
        }
        let (mut solve_time_s, mut iterations) = (0.0, 0);
        let mut last = None;
        let mut solved_margin: Option<u64> = None;
        for margin in margins {
            let budget_s = self.spec.budget_s - solve_time_s;
            if budget_s < 1e-3 {
                break;
            }
            let sub = self.sub_scenario(t_s, fix, goal, margin, budget_s)?;
            let effective = sub.planner.margin_m.to_bits();
            if solved_margin == Some(effective) {
                break;
            }
            solved_margin = Some(effective);
            let plan = planner::plan(&sub, &opts)
                .map_err(|e| ReplanFailure::new("error", e.to_string()))?;
            solve_time_s += plan.solve_time_s;
            iterations += plan.iterations;
            let done = plan.status.is_success();
            last = Some(plan);
            if done {
                break;
            }
        }
        let spent = |status: &str, reason: String| ReplanFailure {
            solve_time_s,
            iterations,
            ..ReplanFailure::new(status, reason)
        };
        let plan = last.ok_or_else(|| spent("time_limit", "no budget left".into()))?;
        if !plan.status.is_success() {
            return Err(spent(
                plan.status.as_str(),
                format!("the replan at t = {t_s} s ended {}", plan.status.as_str()),
            ));
        }
        let n = ((plan.tf_s * SAMPLES_PER_S).ceil() as usize + 1).clamp(50, 20_000);
        let head = shifted(self.traj_in_estimate(plan.dense(n), true), t_s);
        let trajectory = match (window_end, tail) {
            (Some(t_w), Some(tail)) => {
                let dt = head.t_end_s() - t_w;
                joined(head, &shifted(tail, dt))
            }
            _ => head,
        };
        if let Some(check) = self.check.as_mut() {
            check(&trajectory).map_err(|reason| spent("refused", reason))?;
        }
        Ok(Replan {
            trajectory,
            solve_time_s,
            iterations,
            tf_s: plan.tf_s,
        })
    }
}
