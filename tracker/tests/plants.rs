//! Test plants (no rapier): an RK4 integration of the model, a scripted plant that ignores
//! thrust, and reference trajectories with known thrust.

use std::f64::consts::{FRAC_PI_3, FRAC_PI_6};

use model::{AuvModel, ContactEvent, Control, Obstacle, Plant, PlantError, State, Trajectory};

/// Bit patterns of an array, for exact comparisons.
pub fn bits<const N: usize>(a: [f64; N]) -> [u64; N] {
    a.map(f64::to_bits)
}

/// The model integrated with classic RK4 at a fixed step, thrust held over each step, plus
/// an optional constant world-frame force and circle-hull contact detection.
pub struct Rk4Plant {
    /// The plant's model (may differ from the planner's).
    pub model: AuvModel,
    /// Constant disturbance force in the world frame (east N, north N).
    pub force_world_n: [f64; 2],
    /// Obstacles for contact detection.
    pub obstacles: Vec<Obstacle>,
    /// Hull radius for contact detection, m.
    pub hull_radius_m: f64,
    x: State,
    t0_s: f64,
    dt_s: f64,
    n: u64,
    thrust: Control,
    inside: Vec<bool>,
    contacts: Vec<ContactEvent>,
    /// Every thrust set, for saturation checks.
    pub thrust_log: Vec<Control>,
}

impl Rk4Plant {
    pub fn new(model: AuvModel, x0: State, dt_s: f64) -> Self {
        Self {
            model,
            force_world_n: [0.0; 2],
            obstacles: Vec::new(),
            hull_radius_m: 0.0,
            x: x0,
            t0_s: 0.0,
            dt_s,
            n: 0,
            thrust: [0.0; 3],
            inside: Vec::new(),
            contacts: Vec::new(),
            thrust_log: Vec::new(),
        }
    }

    pub fn with_force(mut self, f: [f64; 2]) -> Self {
        self.force_world_n = f;
        self
    }

    pub fn with_obstacles(mut self, obstacles: Vec<Obstacle>, hull_radius_m: f64) -> Self {
        self.inside = vec![false; obstacles.len()];
        self.obstacles = obstacles;
        self.hull_radius_m = hull_radius_m;
        self
    }

    fn f(&self, x: &State, t: &Control) -> State {
        // the world force enters as extra body-frame thrust
        let (s, c) = x[2].sin_cos();
        let [fx, fy] = self.force_world_n;
        let tt = [t[0] + c * fx + s * fy, t[1] - s * fx + c * fy, t[2]];
        self.model.rhs(x, &tt)
    }
}

/// One RK4 step of `f` with thrust `t(τ)` evaluated at the stage times.
pub fn rk4_step(
    f: &dyn Fn(&State, &Control) -> State,
    x: &State,
    t_s: f64,
    h: f64,
    thrust: &dyn Fn(f64) -> Control,
) -> State {
    let add = |a: &State, k: &State, s: f64| {
        let mut o = *a;
        for i in 0..6 {
            o[i] += s * k[i];
        }
        o
    };
    let k1 = f(x, &thrust(t_s));
    let k2 = f(&add(x, &k1, 0.5 * h), &thrust(t_s + 0.5 * h));
    let k3 = f(&add(x, &k2, 0.5 * h), &thrust(t_s + 0.5 * h));
    let k4 = f(&add(x, &k3, h), &thrust(t_s + h));
    let mut o = *x;
    for i in 0..6 {
        o[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    o
}

impl Plant for Rk4Plant {
    fn time_s(&self) -> f64 {
        self.t0_s + self.n as f64 * self.dt_s
    }
    fn dt_s(&self) -> f64 {
        self.dt_s
    }
    fn state(&self) -> State {
        self.x
    }
    fn set_thrust(&mut self, thrust: Control) {
        self.thrust = thrust;
        self.thrust_log.push(thrust);
    }
    fn step(&mut self) -> Result<(), PlantError> {
        let t = self.thrust;
        let f = |x: &State, u: &Control| self.f(x, u);
        let x = rk4_step(&f, &self.x, self.time_s(), self.dt_s, &|_| t);
        if x.iter().any(|v| !v.is_finite()) {
            return Err(PlantError::NonFinite { step: self.n });
        }
        self.x = x;
        self.n += 1;
        let now = self.time_s();
        for (j, e) in self.obstacles.iter().enumerate() {
            let inside = e.signed_distance_at(x[0], x[1], 0.0) < self.hull_radius_m;
            if inside && !self.inside[j] {
                self.contacts.push(ContactEvent {
                    time_s: now,
                    obstacle: j,
                });
            }
            self.inside[j] = inside;
        }
        Ok(())
    }
    fn contacts(&self) -> &[ContactEvent] {
        &self.contacts
    }
}

/// A plant whose state is a given function of time; thrust is ignored (but logged).
pub struct ScriptedPlant<F: Fn(f64) -> State> {
    pub script: F,
    pub dt_s: f64,
    pub n: u64,
    pub fail_at: Option<u64>,
    pub thrust_log: Vec<Control>,
}

impl<F: Fn(f64) -> State> ScriptedPlant<F> {
    pub fn new(script: F, dt_s: f64) -> Self {
        Self {
            script,
            dt_s,
            n: 0,
            fail_at: None,
            thrust_log: Vec::new(),
        }
    }
}

impl<F: Fn(f64) -> State> Plant for ScriptedPlant<F> {
    fn time_s(&self) -> f64 {
        self.n as f64 * self.dt_s
    }
    fn dt_s(&self) -> f64 {
        self.dt_s
    }
    fn state(&self) -> State {
        (self.script)(self.time_s())
    }
    fn set_thrust(&mut self, thrust: Control) {
        self.thrust_log.push(thrust);
    }
    fn step(&mut self) -> Result<(), PlantError> {
        if self.fail_at == Some(self.n) {
            return Err(PlantError::Other("scripted failure".into()));
        }
        self.n += 1;
        Ok(())
    }
    fn contacts(&self) -> &[ContactEvent] {
        &[]
    }
}

/// Integrates `model` from `x0` under the continuous thrust `thrust(t)` with RK4 at `h_s`,
/// recording every `every`-th step; the trajectory's controls are `thrust` at the sample times.
pub fn integrate_plan(
    model: &AuvModel,
    x0: State,
    thrust: &dyn Fn(f64) -> Control,
    t_end_s: f64,
    h_s: f64,
    every: usize,
) -> Trajectory {
    let n = (t_end_s / h_s).round() as usize;
    let f = |x: &State, u: &Control| model.rhs(x, u);
    let mut tr = Trajectory::default();
    let mut x = x0;
    for k in 0..=n {
        let t = k as f64 * h_s;
        if k % every == 0 {
            tr.t_s.push(t);
            tr.states.push(x);
            tr.controls.push(thrust(t));
        }
        if k < n {
            x = rk4_step(&f, &x, t, h_s, thrust);
        }
    }
    tr
}

/// Start pose of the rest-to-rest plans (the paper's start).
pub const START: State = [0.0, 0.0, FRAC_PI_3, 0.0, 0.0, 0.0];

/// A rest-to-rest plan from the paper's start (0, 0, π/3) to its goal (25, 25, π/6): a cubic
/// Hermite curve traversed with a minimum-jerk timing in `t_end_s`, heading along the
/// tangent, no sway; thrust by inverse dynamics of `model`, so the plan solves the model
/// exactly. Sampled every `h_s`.
pub fn rest_to_rest_plan(model: &AuvModel, t_end_s: f64, h_s: f64) -> Trajectory {
    let p0 = [0.0, 0.0];
    let p1 = [25.0, 25.0];
    let l = 30.0;
    let d0 = [l * FRAC_PI_3.cos(), l * FRAC_PI_3.sin()];
    let d1 = [l * FRAC_PI_6.cos(), l * FRAC_PI_6.sin()];
    // curve derivatives in σ
    let dp = |s: f64| -> [f64; 2] {
        let h00 = 6.0 * s * s - 6.0 * s;
        let h10 = 3.0 * s * s - 4.0 * s + 1.0;
        let h01 = -6.0 * s * s + 6.0 * s;
        let h11 = 3.0 * s * s - 2.0 * s;
        [0, 1].map(|i| h00 * p0[i] + h10 * d0[i] + h01 * p1[i] + h11 * d1[i])
    };
    let ddp = |s: f64| -> [f64; 2] {
        let h00 = 12.0 * s - 6.0;
        let h10 = 6.0 * s - 4.0;
        let h01 = -12.0 * s + 6.0;
        let h11 = 6.0 * s - 2.0;
        [0, 1].map(|i| h00 * p0[i] + h10 * d0[i] + h01 * p1[i] + h11 * d1[i])
    };
    let pos = |s: f64| -> [f64; 2] {
        let (s2, s3) = (s * s, s * s * s);
        let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
        let h10 = s3 - 2.0 * s2 + s;
        let h01 = -2.0 * s3 + 3.0 * s2;
        let h11 = s3 - s2;
        [0, 1].map(|i| h00 * p0[i] + h10 * d0[i] + h01 * p1[i] + h11 * d1[i])
    };
    // minimum-jerk timing σ(t) and σ̇(t)
    let sig = |t: f64| {
        let tau = (t / t_end_s).clamp(0.0, 1.0);
        let s = tau * tau * tau * (10.0 - 15.0 * tau + 6.0 * tau * tau);
        let sd = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / t_end_s;
        (s, sd)
    };
    let state = |t: f64| -> State {
        let (s, sd) = sig(t);
        let p = pos(s);
        let d = dp(s);
        let dd = ddp(s);
        let n2 = d[0] * d[0] + d[1] * d[1];
        let psi = d[1].atan2(d[0]);
        let u = n2.sqrt() * sd;
        let r = (d[0] * dd[1] - d[1] * dd[0]) / n2 * sd;
        [p[0], p[1], psi, u, 0.0, r]
    };
    let thrust = |t: f64| -> Control {
        let x = state(t);
        let e = 1e-4;
        let (xp, xm) = (state(t + e), state(t - e));
        let u_dot = (xp[3] - xm[3]) / (2.0 * e);
        let r_dot = (xp[5] - xm[5]) / (2.0 * e);
        let a0 = model.body_accel(x[3], x[4], x[5], &[0.0; 3]);
        let p = &model.params;
        [
            p.m_u() * (u_dot - a0.u_dot),
            p.m_v() * (0.0 - a0.v_dot),
            p.m_r() * (r_dot - a0.r_dot),
        ]
    };
    let n = (t_end_s / h_s).round() as usize;
    let mut tr = Trajectory::default();
    for k in 0..=n {
        let t = (k as f64 * h_s).min(t_end_s);
        tr.t_s.push(t);
        tr.states.push(state(t));
        tr.controls.push(thrust(t));
    }
    tr
}

/// A bang-bang plan from [`START`] like a minimum-time solution: surge thrust at the upper
/// bound until `t1`, then at the lower bound until the surge speed reaches zero (where the
/// plan ends, nearly at rest); a sway push and pull; a small yaw doublet. Integrated with RK4
/// at 1 ms and sampled every 50 ms, so the linear control interpolant smooths each switch
/// as a planner's output would.
pub fn bang_bang_plan(model: &AuvModel, t1: f64) -> Trajectory {
    let thrust = move |t: f64| -> Control {
        let tu = if t < t1 { 74.0 } else { -53.0 };
        let tv = if t < 0.5 * t1 {
            74.0
        } else if t < 0.5 * t1 + 4.0 {
            -53.0
        } else {
            0.0
        };
        let tr = if t < 3.0 {
            20.0
        } else if t < 6.0 {
            -20.0
        } else {
            0.0
        };
        [tu, tv, tr]
    };
    let full = integrate_plan(model, START, &thrust, 3.0 * t1, 0.001, 50);
    let mut tr = Trajectory::default();
    for k in 0..full.len() {
        tr.t_s.push(full.t_s[k]);
        tr.states.push(full.states[k]);
        tr.controls.push(full.controls[k]);
        if full.t_s[k] > t1 && full.states[k][3] <= 0.0 {
            break;
        }
    }
    tr
}
