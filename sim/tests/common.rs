//! Shared helpers: the reference integrator and scenarios built in code.

use model::{AuvModel, Control, Hull, NX, Obstacle, Scenario, State, VehicleParams};

/// The paper scenario with the given obstacles and hull.
pub fn scenario(obstacles: Vec<Obstacle>, hull: Hull) -> Scenario {
    let mut sc = Scenario::paper();
    sc.obstacles = obstacles;
    sc.hull = hull;
    sc
}

/// Thrust profile with turns and speed reversals, piecewise constant on whole seconds
/// (so every step that divides 1 s sees the same input).
pub fn thrust_profile(t_s: f64) -> Control {
    let k = (t_s + 1e-9).floor();
    let tau = std::f64::consts::TAU;
    let tu = 60.0 * (tau * k / 45.0).cos() + 10.0;
    let tv = 20.0 * (tau * k / 23.0).sin();
    let tr = 25.0 * (tau * k / 17.0).sin();
    [tu, tv, tr]
}

/// Classical RK4 of the model ODE with `thrust(t)` held over each step of `h_s`,
/// optionally with a constant current added to ẋ, ẏ (state velocities relative to water).
pub fn rk4_reference(
    params: &VehicleParams,
    x0: &State,
    t_end_s: f64,
    h_s: f64,
    current_mps: [f64; 2],
    thrust: impl Fn(f64) -> Control,
    mut each: impl FnMut(f64, &State),
) -> State {
    let m = AuvModel::new(*params);
    let f = |x: &State, u: &Control| {
        let mut d = m.rhs(x, u);
        d[0] += current_mps[0];
        d[1] += current_mps[1];
        d
    };
    let n = (t_end_s / h_s).round() as usize;
    let mut x = *x0;
    each(0.0, &x);
    for i in 0..n {
        let t = i as f64 * h_s;
        let u = thrust(t);
        let k1 = f(&x, &u);
        let mut tmp = [0.0; NX];
        for j in 0..NX {
            tmp[j] = x[j] + 0.5 * h_s * k1[j];
        }
        let k2 = f(&tmp, &u);
        for j in 0..NX {
            tmp[j] = x[j] + 0.5 * h_s * k2[j];
        }
        let k3 = f(&tmp, &u);
        for j in 0..NX {
            tmp[j] = x[j] + h_s * k3[j];
        }
        let k4 = f(&tmp, &u);
        for j in 0..NX {
            x[j] += h_s / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        each((i + 1) as f64 * h_s, &x);
    }
    x
}

/// The smallest `d(b)` over the boundary points b of `shape`: the nearest of `m` points (polar
/// angles of the scaled frame), then `m` more across the two grid intervals beside it. For
/// a distance to the boundary, never below the true distance.
pub fn dense_boundary_min(shape: &model::Shape, m: usize, d: impl Fn([f64; 2]) -> f64) -> f64 {
    let at = |th: f64| d(shape.boundary_point(th));
    let step = std::f64::consts::TAU / m as f64;
    let k_best = (0..m)
        .min_by(|&i, &j| at(step * i as f64).total_cmp(&at(step * j as f64)))
        .unwrap_or(0);
    let lo = step * (k_best as f64 - 1.0);
    (0..=m)
        .map(|i| at(lo + 2.0 * step * i as f64 / m as f64))
        .fold(f64::INFINITY, f64::min)
}
