//! Every shipped scenario in a 0.2 m/s cross current that the planner does not know, with
//! every hydrodynamic coefficient of the simulated vehicle 20 % low: the loop arrives
//! without a collision (moving obstacles included); open loop misses.

use std::path::Path;

use model::Scenario;
use tracker::Mode;

use crate::common::{disturbed, first_plan, guided, tracked};
use guidance::PlannerReplanner;

/// Arrival: position and heading error at the end of the run (after settling), m and rad.
const ARRIVE_M: f64 = 0.1;
const ARRIVE_RAD: f64 = 0.05;

/// The smallest hull clearance of a run, m.
fn min_clearance_m(m: &tracker::TrackMetrics) -> f64 {
    m.min_clearance_m
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
}

fn shipped(name: &str) -> Scenario {
    let path = format!("{}/../scenarios/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Scenario::from_file(Path::new(&path)).expect("a shipped scenario")
}

/// Plans `objective` on `sc` (still water), flies it open loop and by the loop in the
/// disturbed sea; asserts the loop's arrival and no contact, and that open loop misses.
fn arrives(sc: &Scenario, objective: &str) {
    let what = format!(
        "{} {objective} reserve {}",
        sc.name, sc.planner.thrust_reserve
    );
    let plan = first_plan(sc, Some(objective));
    let sea = disturbed(sc);
    let open = tracked(&sea, &plan, Mode::OpenLoop);
    let run = guided(&sea, &plan, &mut PlannerReplanner::new(&sea, objective));
    let m = &run.track.metrics;
    let end = m.terminal();
    let clearance = min_clearance_m(m);
    println!(
        "{what}: open loop misses by {:.2} m; loop {:.4} m {:.4} rad at the end ({:.3} m at \
         tf), {} collisions, clearance {clearance:.3} m, {} replans, {} failed",
        open.metrics.terminal().pos_err_m,
        end.pos_err_m,
        end.heading_err_rad,
        m.at_final.pos_err_m,
        m.n_collisions(),
        run.replans.len(),
        run.failures()
    );
    assert!(end.pos_err_m < ARRIVE_M, "{what}: {} m", end.pos_err_m);
    assert!(
        end.heading_err_rad < ARRIVE_RAD,
        "{what}: {} rad",
        end.heading_err_rad
    );
    assert_eq!(m.n_collisions(), 0, "{what}");
    assert!(clearance >= 0.0, "{what}: {clearance} m");
    assert!(
        open.metrics.terminal().pos_err_m > 1.0,
        "{what}: the disturbance is felt open loop"
    );
    assert!(
        run.replans.iter().filter(|r| r.accepted()).count() >= 3,
        "{what}"
    );
}

/// Every objective of `name`, and its minimum-time objectives with no thrust reserve.
fn every_objective(name: &str) {
    let sc = shipped(name);
    for o in &sc.objectives {
        arrives(&sc, &o.name);
    }
    // a minimum-time plan flown by the loop needs no thrust reserve
    let mut bare = sc.clone();
    bare.planner.thrust_reserve = 0.0;
    for o in sc.objectives.iter().filter(|o| o.w2 == 0.0) {
        arrives(&bare, &o.name);
    }
}

#[test]
fn paper() {
    every_objective("paper");
}

#[test]
fn cluttered() {
    every_objective("cluttered");
}

#[test]
fn crossing() {
    every_objective("crossing");
}

#[test]
fn moving_start() {
    every_objective("moving_start");
}

/// `narrow`'s minimum-time plan without thrust reserve rounds obstacles[1] on the inside of
/// the turn with the current pushing it in: the replans plan in the current the loop
/// estimates, so their thrust holds against it (with still-water replans it touched 8
/// times, docs/GUIDANCE.md).
#[test]
fn narrow() {
    every_objective("narrow");
}

/// Rotated P-criterion piers, a moored hull and a breakwater.
#[test]
fn harbour() {
    every_objective("harbour");
}

/// Two vessels moving across the line, in a current the planner knows (0.15 m/s) and the
/// disturbance it does not (together 0.35 m/s across the goal's heading: holding station
/// there takes 90 % of the sway thrust); every replan sees the vessels where they will be,
/// and the goal is at rest over ground.
#[test]
fn crossing_traffic() {
    every_objective("crossing_traffic");
}

#[test]
fn a_window_replans_its_length_and_flies_on_along_the_tail() {
    let mut sc = shipped("paper");
    let h = 30.0;
    sc.guidance.horizon_s = Some(h);
    let plan = first_plan(&sc, Some("joint"));
    let sea = disturbed(&sc);
    let run = guided(&sea, &plan, &mut PlannerReplanner::new(&sea, "joint"));
    let accepted: Vec<_> = run.replans.iter().filter(|r| r.accepted()).collect();
    assert_eq!(accepted.len() + 1, run.trajectories.len());
    let mut windows = 0;
    for (r, pair) in accepted.iter().zip(run.trajectories.windows(2)) {
        let (before, after) = (&pair[0], &pair[1]);
        if r.t_s + h >= before.t_end_s() - sc.guidance.replan_period_s {
            continue; // near the end: to the goal
        }
        windows += 1;
        // the replan ends on the plan before at the window's end, and that plan's tail
        // follows, moved by the difference in time
        let joint = after.sample(r.t_s + r.tf_s).0;
        let target = before.sample(r.t_s + h).0;
        for i in 0..6 {
            assert!(
                (joint[i] - target[i]).abs() < 1e-3,
                "t = {}: {joint:?} vs {target:?}",
                r.t_s
            );
        }
        let dt = r.tf_s - h;
        assert!((after.t_end_s() - (before.t_end_s() + dt)).abs() < 1e-6);
        let (x_after, x_before) = (after.states.last(), before.states.last());
        assert_eq!(x_after, x_before, "the same final state");
    }
    assert!(windows > 10, "{windows} window replans");
    let end = run.track.metrics.terminal();
    assert!(
        end.pos_err_m < ARRIVE_M && end.heading_err_rad < ARRIVE_RAD,
        "{end:?}"
    );
    assert_eq!(run.track.metrics.n_collisions(), 0);
}

#[test]
fn every_disturbance_at_once_on_the_paper_scenario() {
    // the current and the drag of `disturbed`, and a heavier vehicle, noisy thrusters and a
    // noisy navigation fix
    let mut sc = shipped("paper");
    sc.sim.mass_scale = 1.2;
    sc.sim.noise_thrust_n = 2.0;
    sc.sim.noise_position_m = 0.02;
    sc.sim.noise_heading_rad = 0.005;
    sc.sim.noise_velocity_mps = 0.01;
    sc.sim.noise_seed = 5;
    for objective in ["min-time", "joint"] {
        arrives(&sc, objective);
    }
}
