//! The rigid body follows the model: convergence to RK4, steady state, determinism.

use model::{Hull, Plant, State};
use sim::{ForceScheme, SimAuv, SimSettings};

use crate::common::{rk4_reference, scenario, thrust_profile};

/// Max position error over [0, t_end] of the sim against a fine RK4, m.
fn max_position_error(settings: SimSettings, t_end_s: f64) -> f64 {
    let sc = scenario(vec![], Hull::default());
    let x0: State = [1.0, 2.0, 0.3, 0.0, 0.0, 0.0];
    // reference on a 0.125 ms grid (RK4 error ~1e-15 m), recorded at every step
    let h_ref = 1.25e-4;
    let mut reference = Vec::new();
    rk4_reference(
        &sc.vehicle,
        &x0,
        t_end_s,
        h_ref,
        [0.0, 0.0],
        thrust_profile,
        |_, x| reference.push(*x),
    );
    let mut auv = SimAuv::with_start(&sc, &x0, settings).unwrap();
    let n = (t_end_s / settings.dt_s).round() as usize;
    let mut err: f64 = 0.0;
    for _ in 0..n {
        auv.set_thrust(thrust_profile(auv.time_s()));
        auv.step().unwrap();
        let k = (auv.time_s() / h_ref).round() as usize;
        let s = auv.state();
        let r = &reference[k];
        err = err.max((s[0] - r[0]).hypot(s[1] - r[1]));
    }
    err
}

#[test]
fn convergence_table() {
    for scheme in [
        ForceScheme::Explicit,
        ForceScheme::Rk4Target,
        ForceScheme::Staggered,
    ] {
        for iters in [1, 4, 8] {
            let mut prev: Option<f64> = None;
            for dt in [0.04, 0.02, 0.01, 0.005, 0.0025] {
                let st = SimSettings {
                    dt_s: dt,
                    scheme,
                    solver_iterations: iters,
                    ..Default::default()
                };
                let e = max_position_error(st, 60.0);
                let order = prev.map(|p| (p / e).log2());
                println!("{scheme:?} iters {iters} dt {dt}: max err {e:.3e} order {order:?}");
                prev = Some(e);
            }
        }
    }
}
