//! One case end to end: plan a scenario's objective, certify the continuous path, track
//! the plan in the simulation in both modes.
//!
//! ```text
//! planner::plan ──► Plan ──► reference = Plan::dense(n)      (n: one sample per ≤ 20 ms)
//!                              ├─► sim::certify(reference, hull)     exact hull clearance
//!                              ├─► sim::certify(reference, point)    does the path itself cut in?
//!                              ├─► tracker::track(SimAuv, reference, open-loop | pd)
//!                              └─► guidance::fly(SimAuv, reference, replan)   on request
//! ```
//!
//! The certifier proves the clearance of the piecewise-linear path through the reference
//! samples (see [`sim::certify()`]); at 20 ms spacing that path is within a few micrometres
//! of the planner's state polynomial. The tracked runs use the same reference, the
//! scenario's `[sim]` and `[tracker]` settings and the exact hull–obstacle distance of the
//! sim crate as their clearance. A plan that did not converge is certified but not
//! tracked.

use anyhow::Context as _;
use guidance::{PlannerReplanner, ReplanRecord};
use model::{Formulation, Hull, Scenario, Trajectory};
use planner::multistart::{Portfolio, PortfolioOptions};
use planner::{Plan, PlanOptions};
use sim::{Certificate, CertifySettings, HullShape, SimAuv};
use tracker::{Mode, TrackResult, TrackSettings};

/// Sample spacing of the reference trajectory, s.
pub const REFERENCE_SPACING_S: f64 = 0.02;

/// Fewest samples of the reference trajectory.
pub const REFERENCE_MIN_SAMPLES: usize = 1000;

/// Most samples of the reference trajectory (a 2000 s plan at 20 ms).
pub const REFERENCE_MAX_SAMPLES: usize = 100_001;

/// Samples of `plan.dense` in `plan_dense.csv`.
pub const DENSE_CSV_SAMPLES: usize = 1000;

/// Path point below which the reference point counts as inside an obstacle, m: deeper than
/// the planner's feasibility tolerance at an active node constraint.
pub const CUT_TOL_M: f64 = 1e-6;

/// Plans one objective of a scenario.
///
/// # Errors
/// The planner's errors, with context naming the scenario; invalid options (unknown
/// objective, bad node count, unreadable guess file) count as invalid input
/// ([`crate::error::is_user_error`]). Not converging is not an error.
pub fn plan(sc: &Scenario, opts: &PlanOptions) -> anyhow::Result<Plan> {
    planner::plan(sc, opts).with_context(|| plan_context(sc, opts))
}

/// A plan chosen from a multistart portfolio, and the portfolio.
#[derive(Debug, Clone)]
pub struct Planned {
    /// The reported plan: the winner's, or the first start's when none won.
    pub plan: Plan,
    /// Every start and what became of it.
    pub portfolio: Portfolio,
}

/// Plans one objective of a scenario from the portfolio of starts `po`
/// ([`planner::multistart`]): in the safe formulation a start's successful plan competes
/// only when the certifier ([`certify`]) finds its hull clear of every obstacle.
///
/// # Errors
/// As [`plan`]; invalid input when the budget let no start begin.
pub fn plan_portfolio(
    sc: &Scenario,
    opts: &PlanOptions,
    po: &PortfolioOptions,
) -> anyhow::Result<Planned> {
    let safe = opts.formulation.unwrap_or(sc.planner.formulation) == Formulation::Safe;
    let accept = |p: &Plan| -> Result<(), String> {
        if !safe {
            return Ok(());
        }
        match certify(sc, &reference(p)) {
            Ok(c) if c.hull_clear() => Ok(()),
            Ok(c) => Err(format!(
                "certifier: {}",
                crate::report::certification_text(&c)
            )),
            Err(e) => Err(format!("certifier: {e:#}")),
        }
    };
    let portfolio = planner::multistart::plan_portfolio(sc, opts, po, &accept)
        .with_context(|| plan_context(sc, opts))?;
    let plan = portfolio.reported().cloned().ok_or_else(|| {
        crate::error::invalid_input(format!(
            "{}: the budget of {:.3} s ran out before any start began",
            plan_context(sc, opts),
            po.budget.map_or(0.0, |b| b.as_secs_f64())
        ))
    })?;
    Ok(Planned { plan, portfolio })
}

/// `planning scenario "NAME", objective "OBJ"`, the context of planning errors.
fn plan_context(sc: &Scenario, opts: &PlanOptions) -> String {
    format!(
        "planning scenario {:?}, objective {:?}",
        sc.name,
        opts.objective
            .as_deref()
            .unwrap_or_else(|| sc.objectives[0].name.as_str())
    )
}

/// The plan sampled for certification and tracking: one sample per
/// [`REFERENCE_SPACING_S`] or less, between [`REFERENCE_MIN_SAMPLES`] and
/// [`REFERENCE_MAX_SAMPLES`].
pub fn reference(plan: &Plan) -> Trajectory {
    let n = (plan.tf_s / REFERENCE_SPACING_S).ceil() + 1.0;
    let n = if n.is_finite() { n as usize } else { 0 };
    plan.dense(n.clamp(REFERENCE_MIN_SAMPLES, REFERENCE_MAX_SAMPLES))
}

/// What the certifier says about a path.
#[derive(Debug, Clone, PartialEq)]
pub struct Certification {
    /// Samples of the certified path.
    pub samples: usize,
    /// With the scenario's hull.
    pub hull: Certificate,
    /// With a point vehicle at the body origin: the path itself.
    pub point: Certificate,
}

impl Certification {
    /// True when the hull touches no obstacle anywhere on the path.
    pub fn hull_clear(&self) -> bool {
        self.hull.is_clear()
    }

    /// The smallest hull clearance, m (`None` without obstacles).
    pub fn hull_min_clearance_m(&self) -> Option<f64> {
        self.hull.min_clearance.map(|c| c.clearance_m)
    }

    /// The smallest clearance of the path itself (point vehicle), m.
    pub fn point_min_clearance_m(&self) -> Option<f64> {
        self.point.min_clearance.map(|c| c.clearance_m)
    }

    /// True when the path itself enters an obstacle by more than [`CUT_TOL_M`]: a plan
    /// whose obstacle constraints hold only at the nodes cuts in between them.
    pub fn path_cuts_obstacle(&self) -> bool {
        self.point_min_clearance_m().is_some_and(|c| c < -CUT_TOL_M)
    }
}

/// Certifies the continuous path of `reference` for the scenario's hull and for a point.
///
/// # Errors
/// The certifier's, for a malformed trajectory (a bug here).
pub fn certify(sc: &Scenario, reference: &Trajectory) -> anyhow::Result<Certification> {
    let settings = CertifySettings::default();
    let hull = sim::certify(
        reference,
        &HullShape::from_hull(&sc.hull),
        &sc.obstacles,
        &settings,
    )
    .context("certifying the planned path")?;
    let point = sim::certify(
        reference,
        &HullShape::from_hull(&Hull::POINT),
        &sc.obstacles,
        &settings,
    )
    .context("certifying the planned path (point vehicle)")?;
    Ok(Certification {
        samples: reference.len(),
        hull,
        point,
    })
}

/// Tracks `reference` with the simulated AUV of the scenario in `mode`.
///
/// # Errors
/// The sim's or the tracker's, for settings they reject or a state that stops being finite.
pub fn track(sc: &Scenario, reference: &Trajectory, mode: Mode) -> anyhow::Result<TrackResult> {
    let mut auv = SimAuv::from_scenario(sc).context("building the simulation")?;
    tracker::track(
        &mut auv,
        reference,
        mode,
        &TrackSettings::from_scenario(sc),
        &sim::clearances_of(sc),
    )
    .with_context(|| format!("tracking the plan ({mode})"))
}

/// Settling of the replanning loop's run after its last reference ends, s: the loop holds
/// the goal pose (with its integral, so a current does not push it off), and its terminal
/// errors are taken at the end of settling.
pub const REPLAN_SETTLE_S: f64 = 10.0;

/// What the replanning loop did in a case ([`Mode::Replan`]).
#[derive(Debug, Clone, PartialEq)]
pub struct Guided {
    /// Every replan, in time order.
    pub replans: Vec<ReplanRecord>,
    /// The trajectories flown on the plan's clock: the plan, then every accepted replan's.
    pub trajectories: Vec<Trajectory>,
}

impl Guided {
    /// Replans that gave no flown trajectory.
    pub fn failures(&self) -> usize {
        self.replans.iter().filter(|r| !r.accepted()).count()
    }

    /// Median and largest wall time of the replans, s (`None` without replans).
    pub fn solve_time_median_max_s(&self) -> Option<(f64, f64)> {
        let mut t: Vec<f64> = self.replans.iter().map(|r| r.solve_time_s).collect();
        t.sort_by(f64::total_cmp);
        let n = t.len();
        let median = match n {
            0 => return None,
            _ if n % 2 == 1 => t[n / 2],
            _ => 0.5 * (t[n / 2 - 1] + t[n / 2]),
        };
        Some((median, t[n - 1]))
    }
}

/// Flies `reference` with the replanning loop ([`guidance::fly`]) in the scenario's
/// simulation: replans of objective `objective` with its `[guidance]` settings; in the safe
/// formulation each replanned trajectory is certified (hull) before it is flown, and one the
/// certifier finds in contact is refused. Settles [`REPLAN_SETTLE_S`].
///
/// # Errors
/// The sim's or the tracker's, as [`track`].
pub fn fly_replan(
    sc: &Scenario,
    reference: &Trajectory,
    objective: &str,
) -> anyhow::Result<(TrackResult, Guided)> {
    let mut auv = SimAuv::from_scenario(sc).context("building the simulation")?;
    let mut replanner = PlannerReplanner::new(sc, objective);
    if sc.planner.formulation == Formulation::Safe {
        let hull = HullShape::from_hull(&sc.hull);
        let obstacles = sc.obstacles.clone();
        replanner = replanner.with_check(Box::new(move |traj: &Trajectory| {
            let c = sim::certify(traj, &hull, &obstacles, &CertifySettings::default())
                .map_err(|e| format!("the certifier failed: {e}"))?;
            match &c.first_contact {
                None => Ok(()),
                Some(e) => Err(format!(
                    "the certifier finds hull contact with obstacle {} at t = {:.2} s",
                    e.obstacle, e.time_s
                )),
            }
        }));
    }
    let run = guidance::fly(
        &mut auv,
        reference,
        &mut replanner,
        &sc.guidance,
        &TrackSettings::from_scenario(sc).with_settle_s(REPLAN_SETTLE_S),
        &sim::clearances_of(sc),
    )
    .context("flying the replanning loop")?;
    let guided = Guided {
        replans: run.replans,
        trajectories: run.trajectories,
    };
    Ok((run.track, guided))
}

/// Everything one case produced.
#[derive(Debug, Clone)]
pub struct CaseResult {
    /// The plan (the portfolio's winner, or its first start's plan when none won).
    pub plan: Plan,
    /// The portfolio it was chosen from: every start.
    pub portfolio: Portfolio,
    /// The reference the path was certified and tracked with.
    pub reference: Trajectory,
    /// The certifier's findings.
    pub certification: Certification,
    /// The tracker modes asked for ([`Mode::ALL`] in [`run_case`]), in order.
    pub modes: Vec<Mode>,
    /// One run per mode of `modes`, in that order; empty when the plan did not converge.
    pub tracks: Vec<TrackResult>,
    /// What the replanning loop did, when [`Mode::Replan`] was flown.
    pub guided: Option<Guided>,
}

impl CaseResult {
    /// The run of `mode`, if tracked.
    pub fn track(&self, mode: Mode) -> Option<&TrackResult> {
        self.tracks.iter().find(|t| t.metrics.mode == mode)
    }

    /// True when the plan converged.
    pub fn converged(&self) -> bool {
        self.plan.status.is_success()
    }

    /// What contradicts a plan reported safe (a successful plan of the safe formulation):
    /// hull contact on its certified path, or collisions of its PD-tracked run or of the
    /// replanning loop's run, as
    /// `scenario/objective (what)`; `None` when nothing does, or when the plan makes no such
    /// claim (the paper formulation, a plan that did not succeed). The open-loop run is no
    /// claim either: replayed without feedback, a bang-bang minimum-time plan drifts off its
    /// path by metres (`docs/reference/README.md`) and may hit what the plan clears.
    pub fn safety_contradiction(&self) -> Option<String> {
        if self.plan.formulation != model::Formulation::Safe || !self.converged() {
            return None;
        }
        let mut what = Vec::new();
        if let Some(e) = &self.certification.hull.first_contact {
            what.push(format!(
                "the certifier finds hull contact with obstacle {} at t = {:.2} s",
                e.obstacle, e.time_s
            ));
        }
        for t in [Mode::Pd, Mode::Replan]
            .into_iter()
            .filter_map(|m| self.track(m))
        {
            let n = t.metrics.n_collisions();
            if n > 0 {
                let s = if n == 1 { "" } else { "s" };
                what.push(format!("the {} run has {n} collision{s}", t.metrics.mode));
            }
        }
        (!what.is_empty()).then(|| {
            format!(
                "{}/{} ({})",
                self.plan.scenario,
                self.plan.objective,
                what.join(", ")
            )
        })
    }
}

/// What [`run_case`] is doing, for progress reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Planning.
    Plan,
    /// Certifying the path.
    Certify,
    /// Tracking in a mode.
    Track(Mode),
}

impl std::fmt::Display for Stage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Stage::Plan => f.write_str("planning"),
            Stage::Certify => f.write_str("certifying"),
            Stage::Track(m) => write!(f, "tracking {m}"),
        }
    }
}

/// Plans from the portfolio `po`, certifies and (when the plan converged) tracks in both
/// modes.
///
/// # Errors
/// Those of [`plan`], [`certify`] and [`track`].
pub fn run_case(
    sc: &Scenario,
    opts: &PlanOptions,
    po: &PortfolioOptions,
    on_stage: &mut dyn FnMut(Stage),
) -> anyhow::Result<CaseResult> {
    run_case_in(sc, opts, po, &Mode::ALL, on_stage)
}

/// As [`run_case`], tracking in `modes` only (in that order).
///
/// # Errors
/// Those of [`plan`], [`certify`] and [`track`].
pub fn run_case_in(
    sc: &Scenario,
    opts: &PlanOptions,
    po: &PortfolioOptions,
    modes: &[Mode],
    on_stage: &mut dyn FnMut(Stage),
) -> anyhow::Result<CaseResult> {
    on_stage(Stage::Plan);
    let Planned { plan, portfolio } = plan_portfolio(sc, opts, po)?;
    let reference = reference(&plan);
    on_stage(Stage::Certify);
    let certification = certify(sc, &reference)?;
    let mut tracks = Vec::new();
    let mut guided = None;
    if plan.status.is_success() {
        for &mode in modes {
            on_stage(Stage::Track(mode));
            if mode == Mode::Replan {
                let (run, g) = fly_replan(sc, &reference, &plan.objective)?;
                tracks.push(run);
                guided = Some(g);
            } else {
                tracks.push(track(sc, &reference, mode)?);
            }
        }
    }
    Ok(CaseResult {
        plan,
        portfolio,
        reference,
        certification,
        modes: modes.to_vec(),
        tracks,
        guided,
    })
}

/// A tracked run as a trajectory (state and applied thrust), keeping at most `max_samples`
/// evenly spaced samples and always the last, for figures.
pub fn tracked_trajectory(run: &TrackResult, max_samples: usize) -> Trajectory {
    let n = run.samples.len();
    let every = n.div_ceil(max_samples.max(2)).max(1);
    let mut tr = Trajectory::default();
    for (k, s) in run.samples.iter().enumerate() {
        if k % every == 0 || k + 1 == n {
            tr.t_s.push(s.t_s);
            tr.states.push(s.state);
            tr.controls.push(s.thrust);
        }
    }
    tr
}

#[cfg(test)]
pub(crate) mod tests {
    use std::sync::OnceLock;

    use model::Formulation;

    use super::*;

    /// The paper scenario at 10 nodes in the paper's formulation, minimum time: plans in well
    /// under a second and cuts into an obstacle between its nodes.
    pub(crate) fn small_case() -> &'static CaseResult {
        static CASE: OnceLock<CaseResult> = OnceLock::new();
        CASE.get_or_init(|| {
            let opts = PlanOptions {
                objective: Some("min-time".into()),
                nodes: Some(10),
                formulation: Some(Formulation::Paper),
                ..Default::default()
            };
            let mut stages = Vec::new();
            let single = PortfolioOptions {
                starts: 1,
                ..Default::default()
            };
            let case = run_case(&Scenario::paper(), &opts, &single, &mut |s| stages.push(s))
                .expect("the small case runs");
            assert_eq!(
                stages,
                [
                    Stage::Plan,
                    Stage::Certify,
                    Stage::Track(Mode::OpenLoop),
                    Stage::Track(Mode::Pd)
                ]
            );
            case
        })
    }

    #[test]
    fn a_case_is_planned_certified_and_tracked_on_one_reference() {
        let case = small_case();
        assert!(case.converged(), "{:?}", case.plan.status);
        let r = &case.reference;
        // spacing and span of the reference
        assert!(r.len() >= REFERENCE_MIN_SAMPLES);
        let spacing = r.t_s[1] - r.t_s[0];
        assert!(spacing <= REFERENCE_SPACING_S + 1e-12, "{spacing}");
        assert!((r.t_end_s() - case.plan.tf_s).abs() <= 1e-9 * case.plan.tf_s);
        // the certifier saw the same path as the planner's own scan
        let cert = &case.certification;
        assert_eq!(cert.samples, r.len());
        let point = cert.point_min_clearance_m().expect("obstacles");
        assert!(
            (point - case.plan.min_clearance_path_m).abs() < 0.01,
            "{point}"
        );
        assert!(cert.path_cuts_obstacle());
        assert!(!cert.hull_clear());
        // the hull reaches further than its centre line: never clearer than the point
        assert!(cert.hull_min_clearance_m().expect("obstacles") < point);
        // both modes, each run covering the plan
        assert_eq!(case.tracks.len(), 2);
        for (run, mode) in case.tracks.iter().zip(Mode::ALL) {
            assert_eq!(run.metrics.mode, mode);
            assert!(case.track(mode).is_some());
            assert!(run.metrics.t_end_s >= case.plan.tf_s - 1e-9);
        }
    }

    /// The small case's path cuts in (paper formulation, no claim of safety); the same
    /// results labelled as a safe plan must be reported as contradicted, naming what touched.
    #[test]
    fn a_safe_plan_that_touches_is_a_contradiction_and_a_paper_plan_is_not() {
        let case = small_case();
        assert_eq!(case.safety_contradiction(), None);
        let mut safe = case.clone();
        safe.plan.formulation = model::Formulation::Safe;
        let said = safe
            .safety_contradiction()
            .expect("hull contact on the path");
        assert!(said.contains("certifier finds hull contact"), "{said}");
        assert!(said.starts_with("paper/min-time ("), "{said}");
        // collisions of the PD-tracked run alone are one too, the open-loop run's not
        safe.certification.hull.first_contact = None;
        let pd = safe
            .track(Mode::Pd)
            .expect("tracked")
            .metrics
            .n_collisions();
        assert_eq!(safe.safety_contradiction().is_some(), pd > 0);
        let contact = model::ContactEvent {
            time_s: 1.0,
            obstacle: 0,
        };
        for t in &mut safe.tracks {
            t.metrics.contacts = vec![contact];
        }
        let said = safe.safety_contradiction().expect("a PD collision");
        assert!(said.contains("the pd run has 1 collision"), "{said}");
        assert!(!said.contains("open-loop"), "{said}");
        // a plan that did not succeed claims nothing
        safe.plan.status = planner::PlanStatus::Unsafe;
        assert_eq!(safe.safety_contradiction(), None);
    }

    #[test]
    fn tracked_runs_are_thinned_for_figures_keeping_the_ends() {
        let run = &small_case().tracks[1];
        let n = run.samples.len();
        assert!(n > 2000, "{n}");
        let t = tracked_trajectory(run, 500);
        assert!(t.len() <= 501 && t.len() >= 250, "{}", t.len());
        assert!(t.check().is_ok());
        assert_eq!(t.t_s[0].to_bits(), run.samples[0].t_s.to_bits());
        assert_eq!(t.t_end_s().to_bits(), run.samples[n - 1].t_s.to_bits());
        let last = t.states[t.len() - 1].map(f64::to_bits);
        assert_eq!(last, run.samples[n - 1].state.map(f64::to_bits));
    }
}
