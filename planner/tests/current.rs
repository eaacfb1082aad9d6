//! The planner's model in a known water current: the transcription's derivatives with a
//! field that varies in space, and still water exactly as before.

use std::path::Path;

use model::{CurrentField, Scenario, ShearLayer, Vortex};
use planner::gpm::{AuvDynamics, Dynamics};
use planner::nlp::Nlp;
use planner::{PlanOptions, plan_dynamics, plan_setup};

/// The paper scenario on a small mesh in a shear layer and a vortex (and a uniform stream).
fn in_a_varying_current(known: bool) -> Scenario {
    let mut sc = Scenario::paper();
    sc.nodes = 12;
    sc.current.known_to_planner = known;
    sc.current.uniform_mps = [0.05, -0.02];
    sc.current.shear = Some(ShearLayer {
        point_m: [12.0, 14.0],
        direction: [1.0, 1.0],
        speed_mps: [0.15, -0.1],
        width_m: 3.0,
        other_side_ratio: -1.0,
    });
    sc.current.vortex = Some(Vortex {
        center_m: [8.0, 16.0],
        peak_speed_mps: 0.2,
        core_radius_m: 4.0,
    });
    sc.check(Path::new("current")).expect("valid");
    sc
}

/// A point near the initial guess, off it in every variable.
fn test_point(z0: &[f64]) -> Vec<f64> {
    z0.iter()
        .enumerate()
        .map(|(i, v)| v + 0.05 * ((i as f64) * 0.7).sin())
        .collect()
}

fn dense(pattern: &[(usize, usize)], vals: &[f64], rows: usize, cols: usize) -> Vec<f64> {
    let mut d = vec![0.0; rows * cols];
    for (&(r, c), v) in pattern.iter().zip(vals) {
        d[r * cols + c] += v;
    }
    d
}

#[test]
fn transcription_derivatives_in_a_varying_current_match_finite_differences() {
    let sc = in_a_varying_current(true);
    let dynamics = plan_dynamics(&sc);
    assert!(dynamics.current.is_some());
    for p in [(0, 0), (0, 1), (1, 0), (1, 1)] {
        assert!(dynamics.jx_pattern().contains(&p), "{p:?}");
    }
    let setup = plan_setup(&sc, &PlanOptions::default()).expect("setup");
    let t = &setup.transcription;
    let z = test_point(&setup.z0);
    let (n, me, mi) = (t.n(), t.m_eq(), t.m_ineq());
    let m = me + mi;
    let cons = |zz: &[f64]| {
        let mut c = vec![0.0; me];
        let mut g = vec![0.0; mi];
        t.constraints(zz, &mut c, &mut g);
        c.extend(g);
        c
    };
    let jp = t.jacobian_pattern();
    let mut jv = vec![0.0; jp.len()];
    t.jacobian_values(&z, &mut jv);
    let dj = dense(&jp, &jv, m, n);
    let h = 1e-6;
    for j in 0..n {
        let (mut zp, mut zm) = (z.clone(), z.clone());
        zp[j] += h;
        zm[j] -= h;
        let (cp, cm) = (cons(&zp), cons(&zm));
        for i in 0..m {
            let fd = (cp[i] - cm[i]) / (2.0 * h);
            let an = dj[i * n + j];
            assert!(
                (fd - an).abs() < 1e-5 * (1.0 + fd.abs()),
                "J[{i},{j}] {an} vs {fd}"
            );
        }
    }
    // the Hessian of the Lagrangian against differences of its analytic gradient
    let y: Vec<f64> = (0..m).map(|i| ((i as f64) * 1.3).cos()).collect();
    let grad_l = |zz: &[f64]| {
        let mut g = vec![0.0; n];
        t.gradient(zz, &mut g);
        let mut v = vec![0.0; jp.len()];
        t.jacobian_values(zz, &mut v);
        for (k, &(r, c)) in jp.iter().enumerate() {
            g[c] += v[k] * y[r];
        }
        g
    };
    let hp = t.hessian_pattern();
    let mut hv = vec![0.0; hp.len()];
    t.hessian_values(&z, 1.0, &y, &mut hv);
    let mut dh = vec![0.0; n * n];
    for (k, &(r, c)) in hp.iter().enumerate() {
        dh[r * n + c] += hv[k];
        if r != c {
            dh[c * n + r] += hv[k];
        }
    }
    let h2 = 1e-5;
    for j in 0..n {
        let (mut zp, mut zm) = (z.clone(), z.clone());
        zp[j] += h2;
        zm[j] -= h2;
        let (gp, gm) = (grad_l(&zp), grad_l(&zm));
        for i in 0..n {
            let fd = (gp[i] - gm[i]) / (2.0 * h2);
            let an = dh[i * n + j];
            assert!(
                (fd - an).abs() < 1e-5 * (1.0 + fd.abs()),
                "H[{i},{j}] {an} vs {fd}"
            );
        }
    }
}

#[test]
fn the_planner_sees_only_a_known_current_and_still_water_as_before() {
    let paper = Scenario::paper();
    let still = plan_dynamics(&paper);
    assert_eq!(still.current, None);
    assert_eq!(still, AuvDynamics(still.model));
    let unknown = plan_dynamics(&in_a_varying_current(false));
    assert_eq!(unknown, still);
    // the pattern gains the position block only for a field that varies in space
    let base = still.jx_pattern();
    let mut uniform_sc = paper.clone();
    uniform_sc.current.uniform_mps = [0.2, 0.1];
    let uniform = plan_dynamics(&uniform_sc);
    assert_eq!(uniform.current, Some(CurrentField::uniform([0.2, 0.1])));
    assert_eq!(uniform.jx_pattern(), base);
    let varying = plan_dynamics(&in_a_varying_current(true)).jx_pattern();
    assert_eq!(varying.len(), base.len() + 4);
    // a uniform stream adds to ẋ, ẏ and nothing else
    let (x, u) = ([3.0, 4.0, 0.5, 0.3, -0.1, 0.05], [20.0, -5.0, 1.0]);
    let (mut f0, mut f1) = ([0.0; 6], [0.0; 6]);
    still.f(&x, &u, &mut f0);
    uniform.f(&x, &u, &mut f1);
    assert!((f1[0] - f0[0] - 0.2).abs() < 1e-15 && (f1[1] - f0[1] - 0.1).abs() < 1e-15);
    assert_eq!(
        f0[2..].iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
        f1[2..].iter().map(|v| v.to_bits()).collect::<Vec<_>>()
    );
}
