//! Initial guesses (paper §3.2, eqs. 18-19): linear, natural cubic spline around the
//! obstacles, or node values read from a CSV file (warm start from an earlier plan).
//!
//! Every guess is a sampled [`Trajectory`] plus a final time; the transcription samples it
//! at its own node times.

pub mod csv;
pub mod routes;
pub mod spline;
pub mod waypoints;

use model::{AuvModel, Scenario, State, Trajectory};

use crate::error::PlannerError;

pub use self::csv::from_csv;
use self::spline::NaturalSpline;

/// An initial guess.
#[derive(Debug, Clone, PartialEq)]
pub struct Guess {
    /// Guess trajectory (states and thrust over [0, tf]).
    pub trajectory: Trajectory,
    /// Guessed final time, s.
    pub tf_s: f64,
    /// What it is (`linear`, `spline`, or the file name).
    pub label: String,
}

impl Guess {
    /// A guess from a trajectory over [0, tf] (tf its last time), labelled `label`.
    pub fn from_trajectory(trajectory: Trajectory, label: &str) -> Self {
        let tf_s = trajectory.t_end_s();
        Self {
            trajectory,
            tf_s,
            label: label.into(),
        }
    }

    /// Checks that the guess can be sampled: a valid trajectory
    /// ([`Trajectory::check`]) of at least two samples starting at t = 0, and a finite
    /// tf > 0.
    ///
    /// # Errors
    /// [`PlannerError::InvalidInput`] (`guess`) saying what is wrong.
    pub fn check(&self) -> Result<(), PlannerError> {
        let bad = |reason: String| Err(PlannerError::invalid("guess", reason));
        if let Err(reason) = self.trajectory.check() {
            return bad(format!("{}: {reason}", self.label));
        }
        if self.trajectory.len() < 2 || self.trajectory.t_start_s().abs() > 1e-9 {
            return bad(format!(
                "{}: needs at least two samples from t = 0 s",
                self.label
            ));
        }
        if !(self.tf_s.is_finite() && self.tf_s > 0.0) {
            return bad(format!(
                "{}: final time must be finite and > 0 s, got {}",
                self.label, self.tf_s
            ));
        }
        Ok(())
    }
}

/// Linear guess (eq. 18): every state linear in time from start to goal, zero thrust,
/// tf = straight-line distance / `planner.guess_speed_mps`.
pub fn linear(sc: &Scenario) -> Guess {
    let tf = (sc.straight_distance_m() / sc.planner.guess_speed_mps)
        .max(sc.planner.tf_bounds_s[0] * 1.01);
    let tf = tf.min(sc.planner.tf_bounds_s[1] * 0.99);
    let n = 101;
    let (x0, xf) = (sc.start_in_water(), sc.goal_in_water());
    let mut tr = Trajectory::default();
    for k in 0..n {
        let s = k as f64 / (n - 1) as f64;
        let mut x = [0.0; 6];
        for i in 0..6 {
            x[i] = x0[i] + s * (xf[i] - x0[i]);
        }
        tr.t_s.push(s * tf);
        tr.states.push(x);
        tr.controls.push([0.0; 3]);
    }
    Guess {
        trajectory: tr,
        tf_s: tf,
        label: "linear".into(),
    }
}

/// Spline guess (eq. 19): a natural cubic spline in time through waypoints of the shortest
/// path around the obstacles grown by `margin_m` (visibility graph), traversed at
/// `planner.guess_speed_mps`; heading from the path tangent, surge from its speed, sway 0,
/// yaw rate from its curvature, thrust from the model solved for T (clamped to the bounds).
pub fn spline(sc: &Scenario, margin_m: f64) -> Guess {
    let b = &sc.bounds;
    let path = waypoints::shortest_path(
        [sc.start[0], sc.start[1]],
        [sc.goal[0], sc.goal[1]],
        &sc.static_shapes(),
        margin_m,
        [b.x[0], b.y[0]],
        [b.x[1], b.y[1]],
    );
    spline_along(sc, &path, "spline")
}

/// The spline guess along the polyline `path` (start to goal, e.g. a [`routes::Route`]'s
/// waypoints) instead of the shortest path, labelled `label`; see [`spline()`].
pub fn spline_along(sc: &Scenario, path: &[[f64; 2]], label: &str) -> Guess {
    let b = &sc.bounds;
    // densify the polyline (a knot every ≤ 2 m) so the spline follows it
    let mut pts = vec![path[0]];
    for w in path.windows(2) {
        let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        let k = (len / 2.0).ceil().max(1.0) as usize;
        for j in 1..=k {
            let s = j as f64 / k as f64;
            pts.push([
                w[0][0] + s * (w[1][0] - w[0][0]),
                w[0][1] + s * (w[1][1] - w[0][1]),
            ]);
        }
    }
    let speed = sc.planner.guess_speed_mps;
    let mut t = vec![0.0];
    for w in pts.windows(2) {
        let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        let last = t[t.len() - 1];
        t.push(last + len.max(1e-6) / speed);
    }
    let tf = t[t.len() - 1].clamp(
        sc.planner.tf_bounds_s[0] * 1.01,
        sc.planner.tf_bounds_s[1] * 0.99,
    );
    let scale = tf / t[t.len() - 1];
    t.iter_mut().for_each(|v| *v *= scale);
    let xs: Vec<f64> = pts.iter().map(|p| p[0]).collect();
    let ys: Vec<f64> = pts.iter().map(|p| p[1]).collect();
    let sx = NaturalSpline::new(&t, &xs);
    let sy = NaturalSpline::new(&t, &ys);
    let n = 401;
    let model = AuvModel::new(sc.vehicle);
    let (lb, ub) = b.state_bounds();
    let mut tr = Trajectory::default();
    let mut psi_prev = sc.start[2];
    let mut heading = Vec::with_capacity(n);
    for k in 0..n {
        let tk = tf * k as f64 / (n - 1) as f64;
        let (x, dx, ddx) = sx.eval(tk);
        let (y, dy, ddy) = sy.eval(tk);
        let v2 = dx * dx + dy * dy;
        let u = v2.sqrt();
        let mut psi = if u > 1e-9 { dy.atan2(dx) } else { psi_prev };
        // unwrap relative to the previous sample
        while psi - psi_prev > std::f64::consts::PI {
            psi -= 2.0 * std::f64::consts::PI;
        }
        while psi - psi_prev < -std::f64::consts::PI {
            psi += 2.0 * std::f64::consts::PI;
        }
        psi_prev = psi;
        let r = if v2 > 1e-12 {
            (dx * ddy - dy * ddx) / v2
        } else {
            0.0
        };
        let udot = if u > 1e-9 {
            (dx * ddx + dy * ddy) / u
        } else {
            0.0
        };
        heading.push(psi);
        let st: State = [
            x.clamp(lb[0], ub[0]),
            y.clamp(lb[1], ub[1]),
            psi.clamp(lb[2], ub[2]),
            u.clamp(lb[3], ub[3]),
            0.0_f64.clamp(lb[4], ub[4]),
            r.clamp(lb[5], ub[5]),
        ];
        tr.t_s.push(tk);
        tr.states.push(st);
        tr.controls.push([udot, 0.0, 0.0]); // filled below
    }
    // thrust from the model: T = M ν̇ − (Coriolis + drag), with ṙ by central differences
    for k in 0..n {
        let (km, kp) = (k.saturating_sub(1), (k + 1).min(n - 1));
        let dt = tr.t_s[kp] - tr.t_s[km];
        let rdot = if dt > 0.0 {
            (tr.states[kp][5] - tr.states[km][5]) / dt
        } else {
            0.0
        };
        let st = tr.states[k];
        let udot = tr.controls[k][0];
        let a0 = model.body_accel(st[3], st[4], st[5], &[0.0; 3]);
        let p = &sc.vehicle;
        let th = [
            p.m_u() * (udot - a0.u_dot),
            p.m_v() * (0.0 - a0.v_dot),
            p.m_r() * (rdot - a0.r_dot),
        ];
        for i in 0..3 {
            tr.controls[k][i] = th[i].clamp(b.thrust_lb[i], b.thrust_ub[i]);
        }
    }
    Guess {
        trajectory: tr,
        tf_s: tf,
        label: label.into(),
    }
}
