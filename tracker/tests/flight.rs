//! A flight whose reference is replaced while it runs, and the integral of the PID.

use model::{AuvModel, Trajectory};
use tracker::{Flight, Mode, NoObstacles, TrackError, TrackSettings, track};

use crate::plants::{Rk4Plant, START, rest_to_rest_plan};

fn plan() -> Trajectory {
    rest_to_rest_plan(&AuvModel::default(), 60.0, 0.05)
}

#[test]
fn a_flight_never_replaced_is_the_tracked_run() {
    let plan = plan();
    let settings = TrackSettings::default();
    for mode in Mode::ALL {
        let ran = track(
            &mut Rk4Plant::new(AuvModel::default(), START, 0.01),
            &plan,
            mode,
            &settings,
            &NoObstacles,
        )
        .unwrap();
        let mut plant = Rk4Plant::new(AuvModel::default(), START, 0.01);
        let mut flight = Flight::new(&mut plant, &plan, mode, &settings, &NoObstacles).unwrap();
        flight.run_to_end().unwrap();
        assert_eq!(flight.finish(), ran, "{mode}");
    }
}

#[test]
fn a_replacement_must_cover_the_present_and_then_sets_the_run_s_end() {
    let plan = plan();
    let settings = TrackSettings::default();
    let mut plant = Rk4Plant::new(AuvModel::default(), START, 0.01);
    let mut flight = Flight::new(&mut plant, &plan, Mode::Replan, &settings, &NoObstacles).unwrap();
    for _ in 0..1000 {
        flight.step().unwrap();
    }
    let now = flight.time_s();
    assert!((now - 10.0).abs() < 1e-9, "{now}");
    // a trajectory that starts in the future or ended in the past is refused, unchanged
    let mut late = plan.clone();
    late.t_s.iter_mut().for_each(|t| *t += 20.0);
    let mut early = plan.clone();
    early.t_s.iter_mut().for_each(|t| *t -= 70.0);
    for bad in [late, early] {
        let e = flight.replace_reference(bad).unwrap_err();
        assert!(matches!(e, TrackError::InvalidPlan { .. }), "{e}");
        assert_eq!(flight.reference(), &plan);
    }
    // the same plan 30 s longer, from now: the run goes on to its end
    let mut next = plan.clone();
    let t_end = plan.t_end_s();
    next.t_s
        .iter_mut()
        .for_each(|t| *t = now + (*t - 0.0) * (t_end + 30.0 - now) / t_end);
    next.t_s[0] = now;
    flight.replace_reference(next.clone()).unwrap();
    assert_eq!(flight.reference(), &next);
    // the flown reference: the first plan before now, the new one from now on
    let flown = flight.flown();
    let k = flown.t_s.partition_point(|&t| t < now);
    assert_eq!(&flown.t_s[..k], &plan.t_s[..k]);
    assert_eq!(&flown.t_s[k..], &next.t_s[..]);
    flight.run_to_end().unwrap();
    let run = flight.finish();
    let last = run.samples.last().unwrap();
    assert!((last.t_s - (t_end + 30.0)).abs() < 0.011, "{}", last.t_s);
    assert_eq!(run.metrics.mode, Mode::Replan);
}

#[test]
fn the_integral_removes_the_offset_a_steady_force_leaves_to_the_pd() {
    // hold the start pose against a 20 N force from the north-east
    let mut hold = plan();
    hold.states.iter_mut().for_each(|x| *x = START);
    hold.controls.iter_mut().for_each(|u| *u = [0.0; 3]);
    let force = [14.0, 14.0];
    let offset = |ki: [f64; 3]| {
        let settings = TrackSettings {
            ki,
            ..TrackSettings::default()
        };
        let mut plant = Rk4Plant::new(AuvModel::default(), START, 0.01).with_force(force);
        let mut flight =
            Flight::new(&mut plant, &hold, Mode::Replan, &settings, &NoObstacles).unwrap();
        flight.run_to_end().unwrap();
        flight.finish().metrics.at_final.pos_err_m
    };
    let pd = offset([0.0; 3]);
    let pid = offset([40.0, 50.0, 30.0]);
    // PD: the force over the position gain, about 20/155 m
    assert!((0.08..0.2).contains(&pd), "PD offset {pd} m");
    assert!(pid < 0.01 * pd, "PID offset {pid} m against PD {pd} m");
}
