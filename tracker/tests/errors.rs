//! Bad input comes back as `Err`, never as a panic.

use model::{AuvModel, State, Trajectory};
use tracker::{Mode, NoObstacles, TrackError, TrackSettings, track};

use crate::plants::{Rk4Plant, ScriptedPlant};

fn good_plan() -> Trajectory {
    Trajectory {
        t_s: vec![0.0, 1.0, 2.0],
        states: vec![
            [0.0; 6],
            [0.5, 0.0, 0.0, 0.5, 0.0, 0.0],
            [1.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        ],
        controls: vec![[10.0, 0.0, 0.0]; 3],
    }
}

fn run(plan: &Trajectory, settings: &TrackSettings) -> Result<tracker::TrackResult, TrackError> {
    let mut plant = Rk4Plant::new(AuvModel::default(), [0.0; 6], 0.01);
    track(&mut plant, plan, Mode::Pd, settings, &NoObstacles)
}

#[test]
fn bad_plans_are_rejected() {
    let s = TrackSettings::default();
    assert!(matches!(
        run(&Trajectory::default(), &s),
        Err(TrackError::InvalidPlan { .. })
    ));
    let one = Trajectory {
        t_s: vec![0.0],
        states: vec![[0.0; 6]],
        controls: vec![[0.0; 3]],
    };
    assert!(matches!(run(&one, &s), Err(TrackError::InvalidPlan { .. })));
    let mut p = good_plan();
    p.states[1][2] = f64::NAN;
    assert!(matches!(run(&p, &s), Err(TrackError::InvalidPlan { .. })));
    let mut p = good_plan();
    p.controls[2][1] = f64::INFINITY;
    assert!(matches!(run(&p, &s), Err(TrackError::InvalidPlan { .. })));
    let mut p = good_plan();
    p.t_s[2] = 1.0;
    assert!(matches!(run(&p, &s), Err(TrackError::InvalidPlan { .. })));
    let mut p = good_plan();
    p.t_s[0] = f64::NAN;
    assert!(matches!(run(&p, &s), Err(TrackError::InvalidPlan { .. })));
    let mut p = good_plan();
    p.controls.pop();
    assert!(matches!(run(&p, &s), Err(TrackError::InvalidPlan { .. })));
}

#[test]
fn bad_settings_are_rejected() {
    let plan = good_plan();
    let d = TrackSettings::default();
    let mut cases = Vec::new();
    let mut s = d;
    s.gains.kp[1] = f64::NAN;
    cases.push(("gains.kp", s));
    let mut s = d;
    s.gains.kd[0] = -1.0;
    cases.push(("gains.kd", s));
    let mut s = d;
    s.thrust_lb[2] = 80.0;
    cases.push(("thrust_lb/thrust_ub", s));
    let mut s = d;
    s.thrust_ub[0] = f64::INFINITY;
    cases.push(("thrust_lb/thrust_ub", s));
    cases.push(("settle_s", d.with_settle_s(f64::NAN)));
    cases.push(("settle_s", d.with_settle_s(-1.0)));
    cases.push(("max_steps", TrackSettings { max_steps: 0, ..d }));
    // the run would need 200 steps
    cases.push((
        "max_steps",
        TrackSettings {
            max_steps: 199,
            ..d
        },
    ));
    for (field, s) in cases {
        match run(&plan, &s) {
            Err(TrackError::InvalidSettings { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: expected InvalidSettings, got {:?}", other.err()),
        }
    }
    assert!(
        run(
            &plan,
            &TrackSettings {
                max_steps: 200,
                ..d
            }
        )
        .is_ok()
    );
    assert!("pd".parse::<Mode>().is_ok() && "open-loop".parse::<Mode>().is_ok());
    assert!(matches!(
        "closed".parse::<Mode>(),
        Err(TrackError::InvalidSettings { field: "mode", .. })
    ));
}

#[test]
fn bad_plants_are_rejected() {
    let plan = good_plan();
    let s = TrackSettings::default();
    for dt in [0.0, -0.01, f64::NAN, f64::INFINITY] {
        let mut plant = ScriptedPlant::new(|_| [0.0; 6], dt);
        let r = track(&mut plant, &plan, Mode::OpenLoop, &s, &NoObstacles);
        assert!(
            matches!(r, Err(TrackError::InvalidPlant { .. })),
            "dt {dt}: {:?}",
            r.err()
        );
    }
    // a state that turns non-finite mid-run
    let mut plant = ScriptedPlant::new(
        |t: f64| -> State { if t > 1.0 { [f64::NAN; 6] } else { [0.0; 6] } },
        0.01,
    );
    match track(&mut plant, &plan, Mode::Pd, &s, &NoObstacles) {
        Err(TrackError::NonFinite {
            what: "plant state",
            step,
        }) => assert_eq!(step, 101),
        other => panic!("expected NonFinite, got {:?}", other.err()),
    }
    // a plant whose step fails
    let mut plant = ScriptedPlant::new(|_| [0.0; 6], 0.01);
    plant.fail_at = Some(7);
    match track(&mut plant, &plan, Mode::Pd, &s, &NoObstacles) {
        Err(TrackError::Plant { step: 7, .. }) => {}
        other => panic!("expected Plant error, got {:?}", other.err()),
    }
    // an RK4 plant that blows up reports its own error through TrackError::Plant
    let huge = TrackSettings {
        gains: model::TrackerSpec {
            kp: [1e12; 3],
            kd: [1e12; 3],
        },
        thrust_lb: [-1e300; 3],
        thrust_ub: [1e300; 3],
        ..s
    };
    let mut plant = Rk4Plant::new(AuvModel::default(), [0.3, 0.0, 0.0, 0.0, 0.0, 0.0], 0.01);
    let r = track(&mut plant, &plan, Mode::Pd, &huge, &NoObstacles);
    assert!(
        matches!(
            r,
            Err(TrackError::Plant { .. }) | Err(TrackError::NonFinite { .. })
        ),
        "{:?}",
        r.err()
    );
}

#[test]
fn bad_clearance_callbacks_are_rejected() {
    let plan = good_plan();
    let s = TrackSettings::default();
    let nan = |_: f64, st: &State| vec![1.0, if st[0] > 0.01 { f64::NAN } else { 1.0 }];
    let mut plant = Rk4Plant::new(AuvModel::default(), [0.0; 6], 0.01);
    let r = track(&mut plant, &plan, Mode::OpenLoop, &s, &nan);
    assert!(
        matches!(
            r,
            Err(TrackError::NonFinite {
                what: "clearance",
                ..
            })
        ),
        "{:?}",
        r.err()
    );
    let varying = |_: f64, st: &State| {
        if st[0] > 0.01 {
            vec![1.0]
        } else {
            vec![1.0, 2.0]
        }
    };
    let mut plant = Rk4Plant::new(AuvModel::default(), [0.0; 6], 0.01);
    let r = track(&mut plant, &plan, Mode::OpenLoop, &s, &varying);
    assert!(
        matches!(
            r,
            Err(TrackError::ClearanceLength {
                expected: 2,
                got: 1,
                ..
            })
        ),
        "{:?}",
        r.err()
    );
}

#[test]
fn track_refuses_the_replanning_mode_and_negative_integral_gains() {
    let mut plant = Rk4Plant::new(AuvModel::default(), [0.0; 6], 0.01);
    let e = track(
        &mut plant,
        &good_plan(),
        Mode::Replan,
        &TrackSettings::default(),
        &NoObstacles,
    )
    .unwrap_err();
    assert!(
        matches!(e, TrackError::InvalidSettings { field: "mode", .. }),
        "{e}"
    );
    let s = TrackSettings {
        ki: [1.0, -1.0, 0.0],
        ..TrackSettings::default()
    };
    assert!(matches!(
        run(&good_plan(), &s),
        Err(TrackError::InvalidSettings { field: "ki", .. })
    ));
}
