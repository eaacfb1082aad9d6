//! Shared set-up of the loop tests: the simulated vehicle of a scenario in a disturbed sea.

use guidance::{GuidedRun, Replanner, fly};
use model::{Scenario, State, Trajectory};
use planner::PlanOptions;
use sim::SimAuv;
use tracker::{Mode, TrackResult, TrackSettings};

/// `sc` in a 0.2 m/s current across the straight line from start to goal (to its left),
/// with every hydrodynamic coefficient of the simulated vehicle 20 % low.
pub fn disturbed(sc: &Scenario) -> Scenario {
    let mut d = sc.clone();
    let (dx, dy) = (sc.goal[0] - sc.start[0], sc.goal[1] - sc.start[1]);
    let n = dx.hypot(dy);
    d.sim.current_mps = [-0.2 * dy / n, 0.2 * dx / n];
    d.sim.hydro_scale = 0.8;
    d
}

/// The plan of `sc`'s first objective (or `objective`), as the pipeline samples it.
pub fn first_plan(sc: &Scenario, objective: Option<&str>) -> Trajectory {
    let opts = PlanOptions {
        objective: objective.map(str::to_string),
        ..PlanOptions::default()
    };
    let plan = planner::plan(sc, &opts).expect("plans");
    assert!(plan.status.is_success(), "{}", plan.status.as_str());
    let n = (plan.tf_s / 0.05).ceil() as usize + 1;
    plan.dense(n.clamp(200, 20_000))
}

fn clearance(sc: &Scenario) -> impl Fn(f64, &State) -> Vec<f64> + use<> {
    sim::clearances_of(sc)
}

/// `plan` flown in `sc`'s simulation by the tracker alone.
pub fn tracked(sc: &Scenario, plan: &Trajectory, mode: Mode) -> TrackResult {
    let mut auv = SimAuv::from_scenario(sc).expect("sim");
    tracker::track(
        &mut auv,
        plan,
        mode,
        &TrackSettings::from_scenario(sc),
        &clearance(sc),
    )
    .expect("tracks")
}

/// Settling after the plan's end in the loop's runs, s: the loop holds the goal.
pub const SETTLE_S: f64 = 10.0;

/// `plan` flown in `sc`'s simulation by the replanning loop with `replanner`, settling
/// [`SETTLE_S`] at the goal.
pub fn guided(sc: &Scenario, plan: &Trajectory, replanner: &mut dyn Replanner) -> GuidedRun {
    guided_settle(sc, plan, replanner, SETTLE_S)
}

/// As [`guided`], settling `settle_s`.
pub fn guided_settle(
    sc: &Scenario,
    plan: &Trajectory,
    replanner: &mut dyn Replanner,
    settle_s: f64,
) -> GuidedRun {
    let mut auv = SimAuv::from_scenario(sc).expect("sim");
    fly(
        &mut auv,
        plan,
        replanner,
        &sc.guidance,
        &TrackSettings::from_scenario(sc).with_settle_s(settle_s),
        &clearance(sc),
    )
    .expect("flies")
}
