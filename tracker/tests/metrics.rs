//! Metrics on hand-made cases with known answers, and the reports.

use approx::assert_relative_eq;
use model::{AuvModel, Hull, Obstacle, State, Trajectory};
use tracker::{CircumradiusClearance, Mode, NoObstacles, TrackSettings, track};

use crate::plants::{Rk4Plant, ScriptedPlant};

/// A straight plan along +x at 0.5 m/s for 20 s, sampled every 0.1 s, with constant thrust.
fn straight_plan(thrust: [f64; 3]) -> Trajectory {
    let mut tr = Trajectory::default();
    for k in 0..=200 {
        let t = k as f64 * 0.1;
        tr.t_s.push(t);
        tr.states.push([0.5 * t, 0.0, 0.0, 0.5, 0.0, 0.0]);
        tr.controls.push(thrust);
    }
    tr
}

#[test]
fn cross_track_of_a_parallel_offset_path_is_the_offset() {
    let plan = straight_plan([0.0; 3]);
    // the vehicle runs 0.3 m to the side and 1 s late: cross-track 0.3, along-track 0.5 m
    let mut plant = ScriptedPlant::new(
        |t: f64| [0.5 * (t - 1.0).max(0.0), 0.3, 0.0, 0.5, 0.0, 0.0],
        0.01,
    );
    let r = track(
        &mut plant,
        &plan,
        Mode::OpenLoop,
        &TrackSettings::default(),
        &NoObstacles,
    )
    .unwrap();
    let m = &r.metrics;
    assert_relative_eq!(m.rms_cross_track_m, 0.3, epsilon = 1e-12);
    assert_relative_eq!(m.max_cross_track_m, 0.3, epsilon = 1e-12);
    // after the first second the time-aligned error is (0.5 along, 0.3 across)
    for s in r.samples.iter().filter(|s| s.t_s > 1.0 + 1e-9) {
        assert_relative_eq!(s.along_track_m, 0.5, epsilon = 1e-9);
        assert_relative_eq!(s.pos_err_m(), 0.5f64.hypot(0.3), epsilon = 1e-9);
    }
    assert_relative_eq!(m.max_along_track_m, 0.5, epsilon = 1e-9);
    assert_relative_eq!(m.at_final.pos_err_m, 0.5f64.hypot(0.3), epsilon = 1e-9);
    assert_relative_eq!(m.at_final.t_s, 20.0);
}

#[test]
fn cross_track_uses_the_whole_path_not_the_time_aligned_point() {
    // an L-shaped plan; the vehicle sits at the corner throughout: on the path, so
    // cross-track is 0 while the time-aligned error is large
    let mut plan = Trajectory::default();
    for k in 0..=100 {
        let t = k as f64 * 0.1;
        let p = if t <= 5.0 { [t, 0.0] } else { [5.0, t - 5.0] };
        plan.t_s.push(t);
        plan.states.push([p[0], p[1], 0.0, 1.0, 0.0, 0.0]);
        plan.controls.push([0.0; 3]);
    }
    let mut plant = ScriptedPlant::new(|_| [5.0, 0.0, 0.0, 0.0, 0.0, 0.0], 0.05);
    let r = track(
        &mut plant,
        &plan,
        Mode::OpenLoop,
        &TrackSettings::default(),
        &NoObstacles,
    )
    .unwrap();
    assert!(r.metrics.max_cross_track_m < 1e-12);
    assert_relative_eq!(r.metrics.max_pos_err_m, 5.0, epsilon = 1e-9);
}

#[test]
fn energy_of_constant_thrust_is_thrust_squared_times_time() {
    let thrust = [10.0, -5.0, 2.0];
    let plan = straight_plan(thrust);
    let mut plant = Rk4Plant::new(AuvModel::default(), [0.0; 6], 0.01);
    let r = track(
        &mut plant,
        &plan,
        Mode::OpenLoop,
        &TrackSettings::default(),
        &NoObstacles,
    )
    .unwrap();
    let m = &r.metrics;
    let expected = (100.0 + 25.0 + 4.0) * 20.0;
    assert_relative_eq!(m.energy_planned, expected, max_relative = 1e-12);
    assert_relative_eq!(m.energy_used, expected, max_relative = 1e-9);
    assert_relative_eq!(m.energy_used_to_final, expected, max_relative = 1e-9);
    // with settling the feed-forward is zero afterwards: open loop adds no energy
    let s = TrackSettings::default().with_settle_s(5.0);
    let mut plant = Rk4Plant::new(AuvModel::default(), [0.0; 6], 0.01);
    let r = track(&mut plant, &plan, Mode::OpenLoop, &s, &NoObstacles).unwrap();
    assert_relative_eq!(r.metrics.energy_used, expected, max_relative = 1e-9);
    assert_eq!(r.metrics.n_steps, 2500);
}

#[test]
fn terminal_errors_on_a_hand_made_case() {
    let plan = straight_plan([0.0; 3]);
    // ends 0.4 m short of (10, 0) and 0.2 m aside, heading off by −0.1 rad (wrapped)
    let script = |t: f64| -> State {
        let w = t / 20.0;
        [
            w * 9.6,
            w * 0.2,
            -0.1 * w + 2.0 * std::f64::consts::PI * w,
            0.0,
            0.0,
            0.0,
        ]
    };
    let mut plant = ScriptedPlant::new(script, 0.01);
    let r = track(
        &mut plant,
        &plan,
        Mode::Pd,
        &TrackSettings::default(),
        &NoObstacles,
    )
    .unwrap();
    let e = r.metrics.at_final;
    assert_relative_eq!(e.pos_err_m, 0.4f64.hypot(0.2), epsilon = 1e-9);
    assert_relative_eq!(e.heading_err_rad, 0.1, epsilon = 1e-9);
    assert!(r.metrics.at_end.is_none());
    assert_eq!(r.metrics.terminal(), &e);
}

#[test]
fn terminal_error_is_interpolated_at_the_final_time() {
    // t_f = 1.005 s is between steps of 0.01 s; the vehicle moves at 1 m/s along the plan
    let plan = Trajectory {
        t_s: vec![0.0, 1.005],
        states: vec![[0.0; 6], [1.005, 0.0, 0.0, 1.0, 0.0, 0.0]],
        controls: vec![[0.0; 3]; 2],
    };
    let mut plant = ScriptedPlant::new(|t: f64| [t, 0.0, 0.0, 1.0, 0.0, 0.0], 0.01);
    let r = track(
        &mut plant,
        &plan,
        Mode::OpenLoop,
        &TrackSettings::default(),
        &NoObstacles,
    )
    .unwrap();
    assert_eq!(r.metrics.n_steps, 101);
    assert!(
        r.metrics.at_final.pos_err_m < 1e-12,
        "{}",
        r.metrics.at_final.pos_err_m
    );
}

#[test]
fn clearance_and_collisions() {
    // straight run along y = 0; a circle of radius 1 at (5, 3) and one at (8, 0.2) on the path
    let obstacles = vec![
        Obstacle::circle([5.0, 3.0], 1.0),
        Obstacle::circle([8.0, 0.2], 0.5),
    ];
    let hull = Hull {
        length_m: 1.0,
        width_m: 0.4,
    };
    let plan = straight_plan([0.0; 3]);
    let mut plant = ScriptedPlant::new(|t: f64| [0.5 * t, 0.0, 0.0, 0.5, 0.0, 0.0], 0.01);
    let clearance = CircumradiusClearance::new(&obstacles, hull);
    let r = track(
        &mut plant,
        &plan,
        Mode::OpenLoop,
        &TrackSettings::default(),
        &clearance,
    )
    .unwrap();
    let m = &r.metrics;
    assert_eq!(m.min_clearance_m.len(), 2);
    assert_relative_eq!(m.min_clearance_m[0], 3.0 - 1.0 - 0.5, epsilon = 1e-9);
    assert_relative_eq!(m.min_clearance_t_s[0], 10.0, epsilon = 1e-9);
    assert_relative_eq!(m.min_clearance_m[1], -0.2 - 0.5 - 0.5 + 0.4, epsilon = 1e-9);
    assert_relative_eq!(m.min_clearance_overall_m().unwrap(), -0.8, epsilon = 1e-9);
    // the scripted plant records no contacts
    assert_eq!(m.n_collisions(), 0);

    // a closure clearance (as the sim would supply) is used verbatim
    let custom = |_: f64, s: &State| vec![s[0] - 4.0];
    let mut plant = ScriptedPlant::new(|t: f64| [0.5 * t, 0.0, 0.0, 0.5, 0.0, 0.0], 0.01);
    let r = track(
        &mut plant,
        &plan,
        Mode::OpenLoop,
        &TrackSettings::default(),
        &custom,
    )
    .unwrap();
    assert_relative_eq!(r.metrics.min_clearance_m[0], -4.0, epsilon = 1e-12);
    assert_eq!(r.samples[100].clearance_m, vec![0.5 - 4.0]);

    // the RK4 plant records contacts: driven by PD along the plan into the obstacle on the
    // path (60 N holds 0.5 m/s: 70·0.5 + 100·0.5² = 60)
    let plan = straight_plan([60.0, 0.0, 0.0]);
    let mut plant = Rk4Plant::new(AuvModel::default(), [0.0, 0.0, 0.0, 0.5, 0.0, 0.0], 0.01)
        .with_obstacles(obstacles.clone(), 0.5);
    let r = track(
        &mut plant,
        &plan,
        Mode::Pd,
        &TrackSettings::default(),
        &clearance,
    )
    .unwrap();
    let m = &r.metrics;
    assert_eq!(m.n_collisions(), 1);
    let first = m.first_collision().unwrap();
    assert_eq!(first.obstacle, 1);
    // contact when x reaches 8 − sqrt(1 − 0.2²) ≈ 7.02 m, i.e. at ≈ 14.04 s on the plan
    assert!(
        (first.time_s - 14.04).abs() < 0.02,
        "first contact at {}",
        first.time_s
    );
    // contacts from before the run are not counted
    let r2 = track(
        &mut plant,
        &plan,
        Mode::Pd,
        &TrackSettings::default(),
        &clearance,
    )
    .unwrap();
    assert!(r2.metrics.contacts.iter().all(|c| c.time_s > 20.0));
}

#[test]
fn samples_carry_the_applied_thrust_the_errors_and_the_clearance() {
    let plan = straight_plan([80.0, 0.0, 0.0]); // above the 74 N bound: clipped in open loop
    let obstacles = [Obstacle::circle([5.0, 3.0], 1.0)];
    let mut plant = ScriptedPlant::new(|t: f64| [0.5 * t, 0.1, 0.0, 0.5, 0.0, 0.0], 0.1);
    let clearance = CircumradiusClearance::new(&obstacles, Hull::POINT);
    let r = track(
        &mut plant,
        &plan,
        Mode::OpenLoop,
        &TrackSettings::default(),
        &clearance,
    )
    .unwrap();
    let s = &r.samples[50];
    assert_eq!(
        s.thrust[0].to_bits(),
        74.0f64.to_bits(),
        "the applied, clipped thrust"
    );
    assert!(s.saturated[0] && s.any_saturated());
    assert_relative_eq!(s.cross_track_m, 0.1, epsilon = 1e-12);
    let p = [s.state[0], s.state[1]];
    assert_relative_eq!(
        s.min_clearance_m().unwrap(),
        (p[0] - 5.0).hypot(p[1] - 3.0) - 1.0,
        epsilon = 1e-9
    );
    assert_relative_eq!(r.metrics.saturation_fraction, 1.0);
    // no obstacles: no clearance
    let mut plant = ScriptedPlant::new(|t: f64| [0.5 * t, 0.1, 0.0, 0.5, 0.0, 0.0], 0.1);
    let r = track(
        &mut plant,
        &plan,
        Mode::OpenLoop,
        &TrackSettings::default(),
        &NoObstacles,
    )
    .unwrap();
    assert_eq!(r.samples[1].min_clearance_m(), None);
}

#[test]
fn display_and_summary() {
    let plan = straight_plan([1.0, 0.0, 0.0]);
    let mut plant = ScriptedPlant::new(|t: f64| [0.5 * t, 0.3, 0.0, 0.5, 0.0, 0.0], 0.01);
    let r = track(
        &mut plant,
        &plan,
        Mode::Pd,
        &TrackSettings::default(),
        &NoObstacles,
    )
    .unwrap();
    let text = r.metrics.to_string();
    for needle in [
        "tracker pd",
        "terminal error at t_f",
        "cross-track: rms 0.3000 m",
        "collisions: none",
        "energy",
        "saturation",
    ] {
        assert!(text.contains(needle), "missing {needle:?} in\n{text}");
    }
    assert_eq!(r.metrics.mode.as_str(), "pd");
    assert_eq!(r.metrics.min_clearance_overall_m(), None);
    assert_eq!(r.metrics.n_collisions(), 0);
    assert_relative_eq!(r.metrics.rms_cross_track_m, 0.3, epsilon = 1e-12);
}
