//! Open loop reproduces a plan that the plant's own model generated.

use model::{AuvModel, Control, Trajectory};
use tracker::{Mode, NoObstacles, TrackSettings, track};

use crate::plants::{Rk4Plant, START, integrate_plan};

/// A smooth thrust profile well inside the bounds.
fn smooth_thrust(t: f64) -> Control {
    [
        30.0 + 20.0 * (0.2 * t).sin(),
        10.0 * (0.15 * t).cos(),
        5.0 * (0.1 * t).sin(),
    ]
}

/// The plan: the nominal model integrated at 1 ms under the continuous thrust, sampled at
/// 10 ms (the trajectory's thrust is the profile at the sample times).
fn smooth_plan() -> Trajectory {
    integrate_plan(&AuvModel::default(), START, &smooth_thrust, 40.0, 0.001, 10)
}

fn open_loop_terminal_error(plan: &Trajectory, dt_s: f64) -> f64 {
    let mut plant = Rk4Plant::new(AuvModel::default(), START, dt_s);
    let run = track(
        &mut plant,
        plan,
        Mode::OpenLoop,
        &TrackSettings::default(),
        &NoObstacles,
    )
    .unwrap();
    run.metrics.at_final.pos_err_m
}

#[test]
fn open_loop_reproduces_a_model_generated_plan() {
    let plan = smooth_plan();
    let mut plant = Rk4Plant::new(AuvModel::default(), START, 0.01);
    let run = track(
        &mut plant,
        &plan,
        Mode::OpenLoop,
        &TrackSettings::default(),
        &NoObstacles,
    )
    .unwrap();
    let m = &run.metrics;
    // the plan goes some 9 m away, turning; reproduced to well under a millimetre
    let last = plan.states[plan.len() - 1];
    assert!(
        last[0].hypot(last[1]) > 5.0,
        "plan too short to be a test: {last:?}"
    );
    assert!(
        m.at_final.pos_err_m < 1e-4,
        "terminal error {} m",
        m.at_final.pos_err_m
    );
    assert!(m.at_final.heading_err_rad < 1e-5);
    assert!(m.max_pos_err_m < 1e-4 && m.max_cross_track_m < 1e-4);
    assert!(m.saturation_fraction.abs() < 1e-15);
    // the applied thrust is the plan's: energies agree to the midpoint rule's accuracy
    assert!((m.energy_used - m.energy_planned).abs() < 1e-5 * m.energy_planned);
    // every applied thrust is the plan thrust at the step midpoint
    for (k, t) in plant.thrust_log.iter().enumerate() {
        let tm = plan.sample(k as f64 * 0.01 + 0.005).1;
        assert!((0..3).all(|i| (t[i] - tm[i]).abs() < 1e-12));
    }
}

#[test]
fn open_loop_error_converges_with_the_step() {
    // the midpoint feed-forward makes the hold second order: halving dt quarters the error
    let plan = smooth_plan();
    let e_coarse = open_loop_terminal_error(&plan, 0.04);
    let e_fine = open_loop_terminal_error(&plan, 0.02);
    assert!(
        e_coarse > 1e-7,
        "coarse error {e_coarse} too small to measure an order"
    );
    let ratio = e_coarse / e_fine;
    assert!(
        ratio > 3.0 && ratio < 5.5,
        "error ratio {ratio} (coarse {e_coarse}, fine {e_fine})"
    );
}
