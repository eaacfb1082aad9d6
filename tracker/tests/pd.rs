//! PD tracking with model mismatch and disturbances, damping of the default gains, and
//! saturation.

use model::{AuvModel, State, TrackerSpec, Trajectory, VehicleParams};
use tracker::{Mode, NoObstacles, TrackResult, TrackSettings, track};

use crate::plants::{Rk4Plant, START, bang_bang_plan, bits, rest_to_rest_plan};

fn mismatched(scale: f64) -> AuvModel {
    AuvModel::new(VehicleParams::default().with_hydro_scaled(scale))
}

fn run(
    plant: &mut Rk4Plant,
    plan: &Trajectory,
    mode: Mode,
    settings: &TrackSettings,
) -> TrackResult {
    track(plant, plan, mode, settings, &NoObstacles).unwrap()
}

#[test]
fn pd_keeps_a_mismatched_or_disturbed_plant_on_the_plan() {
    let plan = rest_to_rest_plan(&AuvModel::default(), 160.0, 0.05);
    let settings = TrackSettings::default();
    for (case, model, force) in [
        ("hydro x1.3", mismatched(1.3), [0.0, 0.0]),
        ("hydro x0.7", mismatched(0.7), [0.0, 0.0]),
        ("5 N force", AuvModel::default(), [3.0, -4.0]),
    ] {
        let ol = run(
            &mut Rk4Plant::new(model, START, 0.01).with_force(force),
            &plan,
            Mode::OpenLoop,
            &settings,
        );
        let pd = run(
            &mut Rk4Plant::new(model, START, 0.01).with_force(force),
            &plan,
            Mode::Pd,
            &settings,
        );
        let (o, p) = (&ol.metrics, &pd.metrics);
        assert!(
            o.at_final.pos_err_m > 2.0,
            "{case}: open loop should drift, got {} m",
            o.at_final.pos_err_m
        );
        assert!(
            o.max_cross_track_m > 0.5,
            "{case}: open-loop cross-track {}",
            o.max_cross_track_m
        );
        assert!(
            p.at_final.pos_err_m <= 0.1,
            "{case}: PD terminal error {} m",
            p.at_final.pos_err_m
        );
        assert!(
            p.at_final.heading_err_rad <= 0.01,
            "{case}: PD heading error {}",
            p.at_final.heading_err_rad
        );
        assert!(
            p.max_cross_track_m <= 0.05,
            "{case}: PD max cross-track {} m",
            p.max_cross_track_m
        );
        assert!(
            p.max_pos_err_m <= 0.3,
            "{case}: PD max position error {} m",
            p.max_pos_err_m
        );
        assert!(
            p.saturation_fraction.abs() < 1e-15,
            "{case}: this plan leaves thrust margin"
        );
    }
}

#[test]
fn pd_matches_the_plan_on_the_nominal_model() {
    let plan = rest_to_rest_plan(&AuvModel::default(), 120.0, 0.05);
    let pd = run(
        &mut Rk4Plant::new(AuvModel::default(), START, 0.01),
        &plan,
        Mode::Pd,
        &TrackSettings::default(),
    );
    assert!(
        pd.metrics.at_final.pos_err_m < 0.01 && pd.metrics.max_cross_track_m < 0.01,
        "{}",
        pd.metrics
    );
}

/// Step response of the default gains from an offset pose, holding a fixed pose.
fn hold_response(offset: State) -> TrackResult {
    let goal: State = [5.0, 5.0, 0.5, 0.0, 0.0, 0.0];
    let plan = Trajectory {
        t_s: vec![0.0, 40.0],
        states: vec![goal; 2],
        controls: vec![[0.0; 3]; 2],
    };
    let x0: State = std::array::from_fn(|i| goal[i] + offset[i]);
    let mut plant = Rk4Plant::new(AuvModel::default(), x0, 0.01);
    run(&mut plant, &plan, Mode::Pd, &TrackSettings::default())
}

#[test]
fn default_gains_are_well_damped() {
    // small offsets (linear regime), one axis at a time, then all together
    for (axis, offset) in [
        (0usize, [0.2, 0.0, 0.0, 0.0, 0.0, 0.0]),
        (1, [0.0, 0.2, 0.0, 0.0, 0.0, 0.0]),
        (2, [0.0, 0.0, 0.1, 0.0, 0.0, 0.0]),
        (9, [0.3, -0.2, -0.15, 0.0, 0.0, 0.0]),
    ] {
        let r = hold_response(offset);
        let e0 = r.samples[0].pos_err_m().max(offset[2].abs());
        // error along the initial direction must not swing through by more than 3 %
        let mut overshoot: f64 = 0.0;
        for s in &r.samples {
            let d: [f64; 3] = std::array::from_fn(|i| s.state[i] - s.reference[i]);
            let along = (0..3).map(|i| d[i] * offset[i]).sum::<f64>()
                / (0..3).map(|i| offset[i] * offset[i]).sum::<f64>().sqrt();
            overshoot = overshoot.max(-along);
        }
        assert!(
            overshoot <= 0.03 * e0,
            "axis {axis}: overshoot {overshoot} of {e0}"
        );
        // settled within 10 s to 1 % (ω ≥ 0.8 rad/s, ζ ≈ 0.9)
        let at10 = r.samples.iter().find(|s| s.t_s >= 10.0).unwrap();
        let e10 = at10.pos_err_m() + model::wrap_angle(at10.reference[2] - at10.state[2]).abs();
        assert!(
            e10 <= 0.01 * e0,
            "axis {axis}: error {e10} at 10 s from {e0}"
        );
        assert!(
            r.metrics.saturation_fraction.abs() < 1e-15,
            "axis {axis}: small offsets must not saturate"
        );
    }
}

#[test]
fn pd_recovers_a_large_offset_through_saturation() {
    // 2 m off and 0.6 rad: thrust saturates, the loop still converges without oscillating
    let r = hold_response([2.0, -1.5, 0.6, 0.0, 0.0, 0.0]);
    assert!(r.metrics.saturation_fraction > 0.0);
    let m = &r.metrics;
    assert!(
        m.at_final.pos_err_m < 1e-3 && m.at_final.heading_err_rad < 1e-3,
        "{m}"
    );
    // the distance to the goal shrinks monotonically after the first second, up to 1 cm
    let mut worst = f64::INFINITY;
    for s in r.samples.iter().filter(|s| s.t_s >= 1.0) {
        assert!(
            s.pos_err_m() <= worst + 0.01,
            "distance grew to {} at {}",
            s.pos_err_m(),
            s.t_s
        );
        worst = worst.min(s.pos_err_m());
    }
}

#[test]
fn saturation_is_respected_and_reported() {
    // a bang-bang plan on a plant with 30 % more drag: PD demands more than the bounds allow
    let plan = bang_bang_plan(&AuvModel::default(), 40.0);
    let settings = TrackSettings::default();
    let mut plant = Rk4Plant::new(mismatched(1.3), START, 0.01);
    let r = run(&mut plant, &plan, Mode::Pd, &settings);
    let m = &r.metrics;
    // the plant only ever received thrust inside the bounds, and exactly the recorded one
    assert_eq!(plant.thrust_log.len(), m.n_steps);
    for (k, t) in plant.thrust_log.iter().enumerate() {
        for i in 0..3 {
            assert!(
                t[i] >= settings.thrust_lb[i] && t[i] <= settings.thrust_ub[i],
                "step {k}: {t:?}"
            );
        }
        assert_eq!(bits(*t), bits(r.samples[k].thrust));
    }
    // the reported fraction is the fraction of flagged steps, and it is substantial here
    let flagged = r.samples[..m.n_steps]
        .iter()
        .filter(|s| s.any_saturated())
        .count();
    assert!((m.saturation_fraction - flagged as f64 / m.n_steps as f64).abs() < 1e-12);
    assert!(
        m.saturation_fraction > 0.5,
        "saturation {}",
        m.saturation_fraction
    );
    for i in 0..3 {
        assert!(m.saturation_fraction_per_channel[i] <= m.saturation_fraction);
    }
    assert!(m.saturation_fraction_per_channel[0] > 0.5);
    assert!(m.at_limit_fraction >= m.saturation_fraction);
    // open loop sits on the bounds (the plan does) but never clips
    let ol = run(
        &mut Rk4Plant::new(mismatched(1.3), START, 0.01),
        &plan,
        Mode::OpenLoop,
        &settings,
    );
    assert!(ol.metrics.saturation_fraction.abs() < 1e-15);
    assert!(ol.metrics.at_limit_fraction > 0.9);
}

#[test]
fn settling_recovers_what_saturation_lost() {
    // with 30 % more drag the saturated vehicle lags the bang-bang plan and is far off at t_f;
    // holding the goal for 10 s afterwards brings it in
    let plan = bang_bang_plan(&AuvModel::default(), 40.0);
    let settings = TrackSettings::default().with_settle_s(10.0);
    let r = run(
        &mut Rk4Plant::new(mismatched(1.3), START, 0.01),
        &plan,
        Mode::Pd,
        &settings,
    );
    let m = &r.metrics;
    assert!(
        m.at_final.pos_err_m > 0.5,
        "lag at t_f {}",
        m.at_final.pos_err_m
    );
    let end = m.at_end.expect("settling was requested");
    assert!(end.pos_err_m <= 0.1 && end.heading_err_rad <= 0.01, "{m}");
    assert!((end.t_s - (plan.t_end_s() + 10.0)).abs() < 0.011);
    assert_eq!(m.terminal(), &end);
    // during settling the reference is the final pose at rest and the feed-forward is zero
    let last = plan.states[plan.len() - 1];
    for s in r.samples.iter().filter(|s| s.t_s > plan.t_end_s() + 1e-9) {
        assert_eq!(
            bits(s.reference),
            bits([last[0], last[1], last[2], 0.0, 0.0, 0.0])
        );
    }
    let ol = run(
        &mut Rk4Plant::new(mismatched(1.3), START, 0.01),
        &plan,
        Mode::OpenLoop,
        &settings,
    );
    assert!(
        ol.samples
            .iter()
            .filter(|s| s.t_s > plan.t_end_s() + 1e-9)
            .all(|s| bits(s.thrust) == bits([0.0; 3]))
    );
}

#[test]
fn gains_are_configurable() {
    // zero gains make PD open loop
    let plan = rest_to_rest_plan(&AuvModel::default(), 160.0, 0.05);
    let zero = TrackSettings {
        gains: TrackerSpec {
            kp: [0.0; 3],
            kd: [0.0; 3],
        },
        ..TrackSettings::default()
    };
    let a = run(
        &mut Rk4Plant::new(mismatched(1.3), START, 0.01),
        &plan,
        Mode::Pd,
        &zero,
    );
    let b = run(
        &mut Rk4Plant::new(mismatched(1.3), START, 0.01),
        &plan,
        Mode::OpenLoop,
        &zero,
    );
    assert_eq!(a.metrics.at_final, b.metrics.at_final);
}

#[test]
fn heading_error_takes_the_short_way_across_pi() {
    // goal heading 3.0 rad, vehicle at −3.0 rad: 0.28 rad apart through ±π, not 6 rad
    let goal: State = [5.0, 5.0, 3.0, 0.0, 0.0, 0.0];
    let plan = Trajectory {
        t_s: vec![0.0, 20.0],
        states: vec![goal; 2],
        controls: vec![[0.0; 3]; 2],
    };
    let x0: State = [5.0, 5.0, -3.0, 0.0, 0.0, 0.0];
    let mut plant = Rk4Plant::new(AuvModel::default(), x0, 0.01);
    let r = run(&mut plant, &plan, Mode::Pd, &TrackSettings::default());
    assert!(r.metrics.at_final.heading_err_rad < 1e-3, "{}", r.metrics);
    // the (unwrapped) plant heading turned clockwise by 2π − 6 ≈ 0.283 rad, never the long way
    let turn = 2.0 * std::f64::consts::PI - 6.0;
    for s in &r.samples {
        assert!(
            s.state[2] <= -3.0 + 1e-9 && s.state[2] >= -3.0 - turn - 0.01,
            "ψ = {}",
            s.state[2]
        );
    }
}
