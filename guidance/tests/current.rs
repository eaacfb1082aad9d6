//! Planner and simulation agree on a water current: a plan made knowing a uniform cross
//! current, replayed open loop in the simulated current, ends near its goal; the same
//! current unknown to the planner carries the replay far off (the paper's joint objective,
//! energy and time, on 24 points).

use model::{Plant, Scenario};
use planner::PlanOptions;
use sim::SimAuv;

/// The paper's start and goal in open water on a modest mesh, in a 0.15 m/s current across
/// the straight line from start to goal (to its left), known to the planner or not.
fn cross_current(known: bool) -> Scenario {
    let mut sc = Scenario::paper();
    sc.obstacles.clear();
    sc.nodes = 24;
    let (dx, dy) = (sc.goal[0] - sc.start[0], sc.goal[1] - sc.start[1]);
    let n = dx.hypot(dy);
    sc.current.uniform_mps = [-0.15 * dy / n, 0.15 * dx / n];
    sc.current.known_to_planner = known;
    sc.check(std::path::Path::new("cross")).expect("valid");
    sc
}

/// Plans `sc` and replays the plan's thrust open loop in `sc`'s simulation (held over each
/// step at its midpoint value); the position error at the plan's final time, m, and tf.
fn open_loop_terminal_error(sc: &Scenario) -> (f64, f64) {
    let opts = PlanOptions {
        objective: Some("joint".into()),
        ..PlanOptions::default()
    };
    let plan = planner::plan(sc, &opts).expect("plans");
    assert!(plan.status.is_success(), "{}", plan.status.as_str());
    let tr = plan.dense(((plan.tf_s / 0.02).ceil() as usize + 1).max(200));
    let mut auv = SimAuv::from_scenario(sc).expect("sim");
    let steps = (plan.tf_s / auv.dt_s()).round() as usize;
    for _ in 0..steps {
        let t = auv.time_s() + 0.5 * auv.dt_s();
        auv.set_thrust(tr.sample(t.min(plan.tf_s)).1);
        auv.step().expect("steps");
    }
    let s = auv.state();
    ((s[0] - sc.goal[0]).hypot(s[1] - sc.goal[1]), plan.tf_s)
}

#[test]
fn a_plan_that_knows_the_current_ends_at_its_goal_in_it() {
    let (known, tf_known) = open_loop_terminal_error(&cross_current(true));
    let (unknown, tf_unknown) = open_loop_terminal_error(&cross_current(false));
    let mut still = cross_current(true);
    still.current = model::CurrentSpec::default();
    let (e_still, _) = open_loop_terminal_error(&still);
    eprintln!("still water: {e_still:.4} m");
    assert!(e_still < 0.05, "still water: {e_still} m off the goal");
    eprintln!(
        "open-loop terminal error: known current {known:.4} m (tf {tf_known:.2} s), \
         unknown {unknown:.4} m (tf {tf_unknown:.2} s)"
    );
    // measured: 0.06 m after 177 s (start and goal at rest over ground) against 30 m
    assert!(known < 0.5, "known current: {known} m off the goal");
    assert!(
        unknown > 10.0,
        "unknown current: only {unknown} m off the goal"
    );
    assert!(unknown > 50.0 * known);
}

/// A goal at rest over ground in a known current: the plan ends moving against the water,
/// and the tracker's settling reference holds the goal at rest over ground (in the plant's
/// terms (u, v) = −Rᵀ(ψ)·V_c), so PD with the loop's integral keeps station there.
#[test]
fn a_goal_at_rest_over_ground_is_held_against_a_known_current() {
    let sc = cross_current(true);
    let opts = PlanOptions {
        objective: Some("joint".into()),
        ..PlanOptions::default()
    };
    let plan = planner::plan(&sc, &opts).expect("plans");
    assert!(plan.status.is_success(), "{}", plan.status.as_str());
    let w = sc.current.uniform_mps;
    let over_ground = |s: &model::State| {
        let (sin, cos) = s[2].sin_cos();
        [
            cos * s[3] - sin * s[4] + w[0],
            sin * s[3] + cos * s[4] + w[1],
        ]
    };
    let tr = plan.dense(((plan.tf_s / 0.05).ceil() as usize + 1).max(200));
    let g = over_ground(&tr.states[tr.len() - 1]);
    assert!(
        g[0].hypot(g[1]) < 1e-6,
        "the plan ends moving {g:?} m/s over ground"
    );
    let mut auv = SimAuv::from_scenario(&sc).expect("sim");
    let settings = tracker::TrackSettings {
        ki: sc.guidance.ki,
        ..tracker::TrackSettings::from_scenario(&sc).with_settle_s(20.0)
    };
    let run = tracker::track(
        &mut auv,
        &tr,
        tracker::Mode::Pd,
        &settings,
        &sim::clearances_of(&sc),
    )
    .expect("tracks");
    let settling: Vec<_> = run
        .samples
        .iter()
        .filter(|s| s.t_s > plan.tf_s + 1.0)
        .collect();
    assert!(settling.len() > 100);
    for s in &settling {
        let r = over_ground(&s.reference);
        assert!(r[0].hypot(r[1]) < 1e-12, "t = {} s: {r:?}", s.t_s);
    }
    let end = run.metrics.terminal();
    eprintln!(
        "held in the current: {:.4} m, {:.4} rad",
        end.pos_err_m, end.heading_err_rad
    );
    assert!(end.pos_err_m < 0.02, "{} m off the goal", end.pos_err_m);
}
