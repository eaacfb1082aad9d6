//! The random obstacle fields of `auv bench`'s obstacle sweep (4-64 circles and ellipses in
//! 60 m × 60 m, seed 1, N = 30, paper formulation): every objective plans from both guesses.
//!
//! From the linear guess the straight start-goal line runs through the field, and minimum
//! time's first step wants to drop tf to its bound; before the filter's growth bound was
//! tightened (`SqpSettings::filter_theta_growth` 2, floor 0.1) the 16-obstacle field ended
//! at `max_iterations` with tf = 3.9 s (docs/BENCHMARKS.md, "Obstacle sweep").

use auv::bench::obstacles::{Layout, generate, scenario};
use model::{Formulation, Scenario};
use planner::{GuessChoice, PlanOptions, plan};

#[test]
fn every_obstacle_sweep_field_plans_both_objectives_from_both_guesses() {
    let layout = Layout::square_60m();
    let base = Scenario::paper();
    // the straight line start-goal, over the speed bound √2 m/s (|u|, |v| ≤ 1 m/s): no plan
    // can be faster
    let distance_m =
        (layout.goal_m[0] - layout.start_m[0]).hypot(layout.goal_m[1] - layout.start_m[1]);
    let tf_floor_s = distance_m / 2.0_f64.sqrt();
    let mut failures = Vec::new();
    for count in [4, 8, 16, 32, 64] {
        let obstacles = generate(&layout, count, 1).expect("the area holds 64 obstacles");
        let sc = scenario(&base, &layout, obstacles, 1).expect("a valid scenario");
        for objective in ["min-time", "joint"] {
            for guess in [GuessChoice::Linear, GuessChoice::Spline] {
                let label = format!("{count} obstacles, {objective}, {guess:?}");
                let options = PlanOptions {
                    objective: Some(objective.into()),
                    guess: Some(guess),
                    nodes: Some(30),
                    formulation: Some(Formulation::Paper),
                    ..Default::default()
                };
                let p = match plan(&sc, &options) {
                    Ok(p) => p,
                    Err(e) => {
                        failures.push(format!("{label}: error {e}"));
                        continue;
                    }
                };
                if !p.status.is_success() {
                    failures.push(format!(
                        "{label}: {:?} after {} iterations",
                        p.status, p.iterations
                    ));
                    continue;
                }
                assert!(
                    p.tf_s.is_finite() && p.tf_s >= tf_floor_s,
                    "{label}: tf {} s below the straight line at full speed, {tf_floor_s} s",
                    p.tf_s
                );
                assert!(
                    p.max_violation <= 1e-6,
                    "{label}: violation {} in a plan",
                    p.max_violation
                );
                // the paper formulation keeps the LG points clear of the obstacles' ellipses
                // (the vehicle radius is subtracted from the reported clearance)
                assert!(
                    p.min_clearance_nodes_m + p.vehicle_radius_m >= -1e-6,
                    "{label}: an LG point inside an obstacle ({} m)",
                    p.min_clearance_nodes_m
                );
            }
        }
    }
    assert!(
        failures.is_empty(),
        "plans that did not arrive: {failures:#?}"
    );
}
