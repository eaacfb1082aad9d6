//! The simulated vehicle in a water current: a uniform stream carries it as V_c·t, a
//! vortex turns it on its streamline, and with thrust in a field of every part the rapier
//! body follows the model ODE (`model::ModelInCurrent`) that the planner collocates.

use model::{
    BoundaryVelocities, Control, CurrentField, ModelInCurrent, NX, Plant, Scenario, ShearLayer,
    State, Vortex,
};
use sim::SimAuv;

/// The paper scenario without obstacles, its start and goal velocities relative to the
/// water (at rest is drifting with it: these tests follow a vehicle the water carries).
fn open_water() -> Scenario {
    let mut sc = Scenario::paper();
    sc.obstacles.clear();
    sc.current.boundary_velocities = BoundaryVelocities::Water;
    sc
}

/// By default a start at rest is at rest over ground: the plant reports it moving against
/// the known water, as the planner's boundary condition has it.
#[test]
fn a_start_at_rest_over_ground_moves_against_the_known_water() {
    let mut sc = Scenario::paper();
    sc.current.uniform_mps = [0.2, -0.1];
    assert_eq!(sc.current.boundary_velocities, BoundaryVelocities::Ground);
    let auv = SimAuv::from_scenario(&sc).expect("sim");
    let (s, want) = (auv.state(), sc.start_in_water());
    assert!(want[3].hypot(want[4]) > 0.2, "{want:?}");
    for i in 0..NX {
        assert!((s[i] - want[i]).abs() < 1e-12, "{i}: {s:?} vs {want:?}");
    }
}

/// Runs `auv` for `steps` steps with the thrust `thrust(t)` held over each step.
fn run(auv: &mut SimAuv, steps: usize, thrust: impl Fn(f64) -> Control) {
    for _ in 0..steps {
        let t = auv.time_s();
        auv.set_thrust(thrust(t + 0.5 * auv.dt_s()));
        auv.step().expect("steps");
    }
}

/// Fine RK4 of the relative state under `rhs`, the thrust held over each `dt_s` step as in
/// [`run`], `sub` sub-steps per step.
fn reference(
    rhs: impl Fn(&State, &Control) -> State,
    x0: State,
    dt_s: f64,
    steps: usize,
    sub: usize,
    thrust: impl Fn(f64) -> Control,
) -> State {
    let mut x = x0;
    let h = dt_s / sub as f64;
    for k in 0..steps {
        let u = thrust((k as f64 + 0.5) * dt_s);
        for _ in 0..sub {
            let add = |a: &State, b: &State, s: f64| {
                let mut o = [0.0; NX];
                for i in 0..NX {
                    o[i] = a[i] + s * b[i];
                }
                o
            };
            let k1 = rhs(&x, &u);
            let k2 = rhs(&add(&x, &k1, 0.5 * h), &u);
            let k3 = rhs(&add(&x, &k2, 0.5 * h), &u);
            let k4 = rhs(&add(&x, &k3, h), &u);
            for i in 0..NX {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
    x
}

#[test]
fn a_uniform_current_carries_the_vehicle_at_its_velocity() {
    let mut sc = open_water();
    let vc = [0.2, -0.1];
    sc.current.uniform_mps = vc;
    let mut auv = SimAuv::from_scenario(&sc).expect("sim");
    run(&mut auv, 2000, |_| [0.0; 3]);
    let s = auv.state();
    let t = auv.time_s();
    // at rest in the water: drifting with it exactly, no drag, no turn
    assert!((s[0] - (sc.start[0] + vc[0] * t)).abs() < 1e-9, "{s:?}");
    assert!((s[1] - (sc.start[1] + vc[1] * t)).abs() < 1e-9, "{s:?}");
    assert!((s[2] - sc.start[2]).abs() < 1e-12);
    // the velocities reported relative to the water the planner knows
    assert!(s[3].abs() < 1e-12 && s[4].abs() < 1e-12, "{s:?}");
    let ground = auv.body_state();
    assert!((ground.vx_mps - vc[0]).abs() < 1e-12 && (ground.vy_mps - vc[1]).abs() < 1e-12);
}

#[test]
fn an_unknown_field_is_a_disturbance_over_ground_like_sim_current() {
    let mut sc = open_water();
    let vc = [0.2, -0.1];
    sc.current.uniform_mps = vc;
    sc.current.known_to_planner = false;
    let mut field = SimAuv::from_scenario(&sc).expect("sim");
    let mut extra = open_water();
    extra.sim.current_mps = vc;
    let mut sim_current = SimAuv::from_scenario(&extra).expect("sim");
    let thrust = |t: f64| [30.0 * (0.1 * t).cos(), 10.0, 3.0 * (0.3 * t).sin()];
    run(&mut field, 1500, thrust);
    run(&mut sim_current, 1500, thrust);
    // starting at rest over ground, reported over ground: the same run as sim.current_mps
    let (a, b) = (field.state(), sim_current.state());
    for i in 0..NX {
        assert!((a[i] - b[i]).abs() < 1e-12, "{i}: {a:?} vs {b:?}");
    }
}

#[test]
fn a_vortex_turns_a_drifting_vehicle_on_its_streamline() {
    let mut sc = open_water();
    let (c, peak, core) = ([10.0, 10.0], 0.3, 4.0);
    sc.current.vortex = Some(Vortex {
        center_m: c,
        peak_speed_mps: peak,
        core_radius_m: core,
    });
    sc.start = [13.0, 10.0, 0.4, 0.0, 0.0, 0.0];
    let field = sc.current.field().expect("a field");
    let v0 = field.velocity_mps(13.0, 10.0);
    let omega = v0[1] / 3.0; // rad/s on the circle of radius 3
    let mut auv = SimAuv::from_scenario(&sc).expect("sim");
    let steps = 3000;
    run(&mut auv, steps, |_| [0.0; 3]);
    let s = auv.state();
    let t = auv.time_s();
    let r = (s[0] - c[0]).hypot(s[1] - c[1]);
    let angle = (s[1] - c[1]).atan2(s[0] - c[0]);
    // a passive tracer: on its circle, at the vortex's angular rate, heading unchanged
    assert!((r - 3.0).abs() < 1e-5, "radius {r}");
    let want = model::wrap_angle(omega * t);
    assert!(
        (angle - want).abs() < 1e-5,
        "angle {angle} vs {want} after {t} s"
    );
    assert!(
        (s[2] - 0.4).abs() < 1e-9 && s[3].abs() < 1e-7 && s[4].abs() < 1e-7 && s[5].abs() < 1e-9,
        "{s:?}"
    );
    assert!(
        omega * t > 1.0,
        "the test turns the vehicle by {} rad",
        omega * t
    );
}

#[test]
fn with_thrust_in_every_part_the_body_follows_the_model_ode() {
    let mut sc = open_water();
    sc.current.uniform_mps = [0.05, 0.02];
    sc.current.shear = Some(ShearLayer {
        point_m: [5.0, 8.0],
        direction: [1.0, 0.3],
        speed_mps: [0.25, 0.05],
        width_m: 2.0,
        other_side_ratio: -1.0,
    });
    sc.current.vortex = Some(Vortex {
        center_m: [8.0, 12.0],
        peak_speed_mps: -0.3,
        core_radius_m: 3.0,
    });
    sc.sim.current_mps = [0.03, -0.04]; // and an extra current the planner does not know
    let field: CurrentField = sc.current.field().expect("a field");
    let model = ModelInCurrent {
        model: model::AuvModel::new(sc.vehicle),
        current: Some(field),
    };
    let extra = sc.sim.current_mps;
    let rhs = |x: &State, u: &Control| {
        let mut f = model.rhs(x, u);
        f[0] += extra[0];
        f[1] += extra[1];
        f
    };
    let thrust = |t: f64| {
        [
            50.0 * (0.2 * t).sin().max(0.0) + 10.0,
            20.0 * (0.15 * t).cos(),
            4.0 * (0.25 * t).sin(),
        ]
    };
    let steps = 2000;
    let mut auv = SimAuv::from_scenario(&sc).expect("sim");
    run(&mut auv, steps, thrust);
    // the start is at rest in the known water: relative to the whole water (with the extra
    // current) its velocity is minus the extra current
    let mut x0 = sc.start;
    let (sn0, c0) = x0[2].sin_cos();
    x0[3] = -(c0 * extra[0] + sn0 * extra[1]);
    x0[4] = -(-sn0 * extra[0] + c0 * extra[1]);
    let want = reference(rhs, x0, 0.01, steps, 20, thrust);
    let got = auv.state();
    let moved = (got[0] - sc.start[0]).hypot(got[1] - sc.start[1]);
    assert!(moved > 5.0, "moved {moved} m");
    let err = (got[0] - want[0]).hypot(got[1] - want[1]);
    assert!(err < 2e-3, "position error {err} m: {got:?} vs {want:?}");
    assert!((got[2] - want[2]).abs() < 1e-3, "{got:?} vs {want:?}");
    // the reported (u, v) are relative to the known field, not to the extra current: the
    // extra current's share of the water velocity stays in them
    let w = field.velocity_mps(got[0], got[1]);
    let (sn, c) = got[2].sin_cos();
    let rel = [
        want[3] + c * extra[0] + sn * extra[1],
        want[4] - sn * extra[0] + c * extra[1],
    ];
    assert!(
        (got[3] - rel[0]).abs() < 1e-3 && (got[4] - rel[1]).abs() < 1e-3,
        "{got:?} {rel:?}"
    );
    let ground = auv.body_state();
    let vx = c * got[3] - sn * got[4] + w[0];
    assert!((ground.vx_mps - vx).abs() < 1e-12);
}
