//! Hydrodynamic forces: the wrench that makes a rapier rigid body follow the AUV model.
//!
//! # Derivation
//!
//! rapier integrates a rigid body with one scalar mass `M_b` and yaw inertia `I_b`:
//!
//! ```text
//! V̇ = F / M_b,   ω̇ = τ / I_b,   ṗ = V,   ψ̇ = ω          (world frame: p, V, F)
//! ```
//!
//! The model (crate `model`, one source of truth) is written in the body frame:
//! `(u̇, v̇, ṙ) = body_accel(u, v, r, T)`, with `ν = (u, v)` the body velocity relative to
//! the water. With a constant current `V_c` (world frame) the world velocity is
//! `V = R(ψ) ν + V_c`, `R(ψ) = [[cos ψ, −sin ψ], [sin ψ, cos ψ]]`. Since `Ṙ = R S(r)` with
//! `S(r) = [[0, −r], [r, 0]]` and `V̇_c = 0`,
//!
//! ```text
//! V̇ = R(ψ) (ν̇ + S(r) ν) = R(ψ) (u̇ − v r,  v̇ + u r)
//! ```
//!
//! so the world force and torque
//!
//! ```text
//! F = M_b · R(ψ) · (u̇ − v r,  v̇ + u r),     τ = I_b · ṙ
//! ```
//!
//! make the rigid-body equations *identical* to the model's: the kinematics `ṗ = V`,
//! `ψ̇ = ω = r` are the model's `ẋ = u cos ψ − v sin ψ + V_cx`, `ẏ = u sin ψ + v cos ψ + V_cy`,
//! `ψ̇ = r`, and the accelerations are the model's. `M_b` and `I_b` cancel; the model's
//! `m_u ≠ m_v` (added mass) enter through `u̇, v̇`. They only set how the body answers
//! contact impulses: we use the rigid-body values `M_b = m`, `I_b = I_z`. Thrust is part of
//! `body_accel`'s input, so it is included.
//!
//! # A current that varies in space
//!
//! The water's velocity is `V_w(p) = V_c(p) + V_e`: the scenario's `[current]` field
//! ([`model::CurrentField`], what the planner may know) plus the extra uniform
//! `sim.current_mps` (`V_e`, a disturbance the planner never knows). Now
//! `V = R(ψ) ν + V_w(p)` with `V̇_w = J_w(p) ṗ = J_w(p) V`, `J_w = ∂V_c/∂p`, so
//!
//! ```text
//! V̇ = R(ψ) (u̇ − v r,  v̇ + u r) + J_w(p) V,     F = M_b · V̇
//! ```
//!
//! and the relative state `(x, y, ψ, u_r, v_r, r)` follows exactly the model ODE that the
//! planner collocates ([`model::ModelInCurrent`]: the kinematics gain `V_w(x, y)`, the
//! kinetics are unchanged), plus `V_e` in the kinematics. The modelling assumption is the
//! usual one for a vehicle in a current: the equations of motion hold for the velocity
//! relative to the water, drag and added mass act on it, and the forces that a non-uniform
//! flow exerts by its own acceleration (the Froude–Krylov pressure-gradient force and the
//! added-mass force of the accelerating fluid) are neglected; this is exact for a uniform
//! current. Without a field `J_w = 0` and no term of it is evaluated.
//!
//! # Discretization
//!
//! rapier keeps the wrench constant over a step of length `h` and splits it into `k`
//! solver substeps of `δ = h/k` (symplectic Euler: `V += δ F/M_b`, then `p += δ V`), so one
//! step maps
//!
//! ```text
//! V' = V + h F/M_b,     p' = p + h (V + V')/2 + θ (V' − V),     θ = h/(2k)
//! ```
//!
//! (the same for `ω`, `ψ`, with the rotation linearized: `Δψ = atan(δ ω)` per substep).
//! Three schemes choose the wrench of a step ([`ForceScheme`]):
//!
//! - [`ForceScheme::Explicit`]: the formula above at the start of the step. First order.
//! - [`ForceScheme::Rk4Target`]: one RK4 step of the model ODE (state
//!   `(x, y, ψ, u_r, v_r, r)`, thrust held) gives the velocity at `t + h`; the wrench is the
//!   average acceleration that takes the body there, `F = M_b (V_rk4(t+h) − V(t)) / h`,
//!   `τ = I_b (r_rk4(t+h) − r(t)) / h` (its limit as `h → 0` is the formula above). The
//!   velocity is then RK4-accurate, but the term `θ (V' − V)` of the position update makes
//!   the pose first order: error ≈ θ·|ΔV| plus the drift of the same offset in heading.
//! - [`ForceScheme::Staggered`] (default): rapier's velocity is read as the model's
//!   velocity at `t − θ`. Then `h (V + V')/2 + θ (V' − V) = h V(t + h/2) + O(h³)`, the
//!   midpoint rule, and the pose is second order. Each step integrates the model by RK4
//!   from the state at `t − θ` (pose `p − θ V`, `ψ − θ ω`, rapier's velocity) over `θ` with
//!   the thrust of the previous step and over `h − θ` with the current thrust (the switch
//!   of a zero-order-hold thrust falls on the step boundary), and the wrench takes rapier's
//!   velocity to the model's velocity at `t + h − θ`. The state reported at `t` is rapier's
//!   pose with the velocity of the first of these two RK4 pieces. The initial rapier
//!   velocity is the start velocity integrated back by `θ` (zero thrust before the start).
//!
//! Measured order (max position error over 60 s with turns and speed reversals against a
//! fine RK4; `sim/tests/dynamics.rs`, `docs/BENCHMARKS.md`): Explicit and Rk4Target 1,
//! Staggered 2.

use model::{AuvModel, Control, CurrentField, ModelInCurrent, NX, State, VehicleParams};

use crate::settings::ForceScheme;

/// Planar rigid-body state in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyState {
    /// Position east, m.
    pub x_m: f64,
    /// Position north, m.
    pub y_m: f64,
    /// Heading, rad (counter-clockwise from east).
    pub psi_rad: f64,
    /// World velocity east, m/s.
    pub vx_mps: f64,
    /// World velocity north, m/s.
    pub vy_mps: f64,
    /// Yaw rate, rad/s.
    pub r_radps: f64,
}

impl BodyState {
    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        [
            self.x_m,
            self.y_m,
            self.psi_rad,
            self.vx_mps,
            self.vy_mps,
            self.r_radps,
        ]
        .iter()
        .all(|v| v.is_finite())
    }

    /// Body-frame velocity over ground `(u, v)`, m/s.
    pub fn body_velocity_mps(&self) -> [f64; 2] {
        let (s, c) = self.psi_rad.sin_cos();
        [
            c * self.vx_mps + s * self.vy_mps,
            -s * self.vx_mps + c * self.vy_mps,
        ]
    }

    /// The model state `(x, y, ψ, u, v, r)` with `u, v` over ground.
    pub fn to_model_state(&self) -> State {
        let [u, v] = self.body_velocity_mps();
        [self.x_m, self.y_m, self.psi_rad, u, v, self.r_radps]
    }

    /// From a model state with `u, v` over ground.
    pub fn from_model_state(x: &State) -> Self {
        let (s, c) = x[2].sin_cos();
        Self {
            x_m: x[0],
            y_m: x[1],
            psi_rad: x[2],
            vx_mps: c * x[3] - s * x[4],
            vy_mps: s * x[3] + c * x[4],
            r_radps: x[5],
        }
    }
}

/// World-frame force and torque on the body.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Force `[east, north]`, N.
    pub force_n: [f64; 2],
    /// Torque about the vertical axis, N·m.
    pub torque_nm: f64,
}

/// The hydrodynamic force model of the simulated vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hydro {
    /// The model whose accelerations the body follows (possibly with scaled coefficients).
    pub model: AuvModel,
    /// Extra constant water current `[east, north]`, m/s (`sim.current_mps`: unknown to the
    /// planner).
    pub current_mps: [f64; 2],
    /// The scenario's current field (`[current]`), or `None` for still water.
    pub field: Option<CurrentField>,
    /// rapier body mass `M_b`, kg.
    pub mass_kg: f64,
    /// rapier body yaw inertia `I_b`, kg·m².
    pub inertia_kgm2: f64,
}

impl Hydro {
    /// The hydrodynamics of a vehicle with `params`, every hydrodynamic coefficient scaled
    /// by `hydro_scale` ([`VehicleParams::with_hydro_scaled`]), in a current `current_mps`.
    /// The rapier body gets the rigid-body mass `m` and inertia `I_z`.
    pub fn new(params: &VehicleParams, hydro_scale: f64, current_mps: [f64; 2]) -> Self {
        let scaled = params.with_hydro_scaled(hydro_scale);
        Self {
            model: AuvModel::new(scaled),
            current_mps,
            field: None,
            mass_kg: params.m,
            inertia_kgm2: params.iz,
        }
    }

    /// The same hydrodynamics in the current field `field` as well (see the module docs).
    pub fn with_field(self, field: Option<CurrentField>) -> Self {
        Self { field, ..self }
    }

    /// The water's velocity `[east, north]` at (x, y): the field plus the extra uniform
    /// current, m/s.
    #[inline]
    pub fn water_mps(&self, x_m: f64, y_m: f64) -> [f64; 2] {
        match &self.field {
            None => self.current_mps,
            Some(f) => {
                let v = f.velocity_mps(x_m, y_m);
                [v[0] + self.current_mps[0], v[1] + self.current_mps[1]]
            }
        }
    }

    /// The model state with velocities relative to the water, `(x, y, ψ, u_r, v_r, r)`.
    pub fn relative_state(&self, s: &BodyState) -> State {
        let (sn, c) = s.psi_rad.sin_cos();
        let water = self.water_mps(s.x_m, s.y_m);
        let wx = s.vx_mps - water[0];
        let wy = s.vy_mps - water[1];
        [
            s.x_m,
            s.y_m,
            s.psi_rad,
            c * wx + sn * wy,
            -sn * wx + c * wy,
            s.r_radps,
        ]
    }

    /// Time derivative of the relative state: the model's f in the field
    /// ([`ModelInCurrent`]) plus the extra current's drift.
    #[inline]
    pub fn rhs_relative(&self, x: &State, thrust: &Control, out: &mut State) {
        ModelInCurrent {
            model: self.model,
            current: self.field,
        }
        .f(x, thrust, out);
        out[0] += self.current_mps[0];
        out[1] += self.current_mps[1];
    }

    /// World-frame acceleration `(V̇x, V̇y)` and yaw acceleration `ṙ` of the model at `s`.
    pub fn world_accel(&self, s: &BodyState, thrust: &Control) -> ([f64; 2], f64) {
        let x = self.relative_state(s);
        let (u, v, r) = (x[3], x[4], x[5]);
        let a = self.model.body_accel(u, v, r, thrust);
        let (bx, by) = (a.u_dot - v * r, a.v_dot + u * r);
        let (sn, c) = s.psi_rad.sin_cos();
        let mut acc = [c * bx - sn * by, sn * bx + c * by];
        if let Some(f) = self.field.as_ref().filter(|f| !f.is_uniform()) {
            // the water the body moves through changes along its path: J_w V
            let j = f.jacobian(s.x_m, s.y_m);
            acc[0] += j[0][0] * s.vx_mps + j[0][1] * s.vy_mps;
            acc[1] += j[1][0] * s.vx_mps + j[1][1] * s.vy_mps;
        }
        (acc, a.r_dot)
    }

    /// One RK4 step of length `dt_s` of the model from `s` with `thrust` held.
    pub fn rk4_step(&self, s: &BodyState, thrust: &Control, dt_s: f64) -> BodyState {
        let x0 = self.relative_state(s);
        let mut k1 = [0.0; NX];
        let mut k2 = [0.0; NX];
        let mut k3 = [0.0; NX];
        let mut k4 = [0.0; NX];
        let mut tmp = [0.0; NX];
        self.rhs_relative(&x0, thrust, &mut k1);
        for i in 0..NX {
            tmp[i] = x0[i] + 0.5 * dt_s * k1[i];
        }
        self.rhs_relative(&tmp, thrust, &mut k2);
        for i in 0..NX {
            tmp[i] = x0[i] + 0.5 * dt_s * k2[i];
        }
        self.rhs_relative(&tmp, thrust, &mut k3);
        for i in 0..NX {
            tmp[i] = x0[i] + dt_s * k3[i];
        }
        self.rhs_relative(&tmp, thrust, &mut k4);
        let mut x1 = [0.0; NX];
        for i in 0..NX {
            x1[i] = x0[i] + dt_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        let (sn, c) = x1[2].sin_cos();
        let water = self.water_mps(x1[0], x1[1]);
        BodyState {
            x_m: x1[0],
            y_m: x1[1],
            psi_rad: x1[2],
            vx_mps: c * x1[3] - sn * x1[4] + water[0],
            vy_mps: sn * x1[3] + c * x1[4] + water[1],
            r_radps: x1[5],
        }
    }

    /// The wrench for one rapier step of length `dt_s` from `s` (see the module docs).
    pub fn wrench(
        &self,
        scheme: ForceScheme,
        s: &BodyState,
        thrust: &Control,
        dt_s: f64,
    ) -> Wrench {
        match scheme {
            ForceScheme::Explicit => {
                let (a, r_dot) = self.world_accel(s, thrust);
                Wrench {
                    force_n: [self.mass_kg * a[0], self.mass_kg * a[1]],
                    torque_nm: self.inertia_kgm2 * r_dot,
                }
            }
            ForceScheme::Rk4Target | ForceScheme::Staggered => {
                let s1 = self.rk4_step(s, thrust, dt_s);
                Wrench {
                    force_n: [
                        self.mass_kg * (s1.vx_mps - s.vx_mps) / dt_s,
                        self.mass_kg * (s1.vy_mps - s.vy_mps) / dt_s,
                    ],
                    torque_nm: self.inertia_kgm2 * (s1.r_radps - s.r_radps) / dt_s,
                }
            }
        }
    }
}

impl Hydro {
    /// The model's state at `t − lag_s` from rapier's state at `t` in the staggered scheme:
    /// rapier's velocity, the pose moved back along it.
    fn lagged(s: &BodyState, lag_s: f64) -> BodyState {
        BodyState {
            x_m: s.x_m - lag_s * s.vx_mps,
            y_m: s.y_m - lag_s * s.vy_mps,
            psi_rad: s.psi_rad - lag_s * s.r_radps,
            ..*s
        }
    }

    /// Staggered scheme: the model's state at the body's time `t` from rapier's state
    /// (rapier's pose, rapier's velocity advanced by `lag_s` under `thrust_before`).
    pub fn staggered_state(
        &self,
        rapier: &BodyState,
        thrust_before: &Control,
        lag_s: f64,
    ) -> BodyState {
        if lag_s <= 0.0 {
            return *rapier;
        }
        let m = self.rk4_step(&Self::lagged(rapier, lag_s), thrust_before, lag_s);
        BodyState {
            x_m: rapier.x_m,
            y_m: rapier.y_m,
            psi_rad: rapier.psi_rad,
            ..m
        }
    }

    /// Staggered scheme: the wrench of one rapier step of `dt_s` from rapier's state, with
    /// `thrust_before` the thrust of the previous step and `thrust` that of this one.
    pub fn staggered_wrench(
        &self,
        rapier: &BodyState,
        thrust_before: &Control,
        thrust: &Control,
        dt_s: f64,
        lag_s: f64,
    ) -> Wrench {
        let mid = self.staggered_state(rapier, thrust_before, lag_s);
        let end = self.rk4_step(&mid, thrust, dt_s - lag_s);
        Wrench {
            force_n: [
                self.mass_kg * (end.vx_mps - rapier.vx_mps) / dt_s,
                self.mass_kg * (end.vy_mps - rapier.vy_mps) / dt_s,
            ],
            torque_nm: self.inertia_kgm2 * (end.r_radps - rapier.r_radps) / dt_s,
        }
    }

    /// Staggered scheme: rapier's initial velocity for a start state `start` (the model's
    /// velocity `lag_s` before the start, under zero thrust).
    pub fn staggered_initial(&self, start: &BodyState, lag_s: f64) -> BodyState {
        if lag_s <= 0.0 {
            return *start;
        }
        let back = self.rk4_step(start, &[0.0; 3], -lag_s);
        BodyState {
            x_m: start.x_m,
            y_m: start.y_m,
            psi_rad: start.psi_rad,
            ..back
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The world-frame acceleration is the derivative of R(ψ)ν along the model.
    #[test]
    fn world_accel_is_derivative_of_world_velocity() {
        let h = Hydro::new(&VehicleParams::default(), 1.0, [0.1, -0.05]);
        let x: State = [1.0, 2.0, 0.7, 0.4, -0.2, 0.15];
        let t = [30.0, -10.0, 5.0];
        // model state relative to water -> body state
        let s0 = {
            let mut b = BodyState::from_model_state(&x);
            b.vx_mps += 0.1;
            b.vy_mps -= 0.05;
            b
        };
        let (a, r_dot) = h.world_accel(&s0, &t);
        let eps = 1e-6;
        let sp = h.rk4_step(&s0, &t, eps);
        let sm = h.rk4_step(&s0, &t, -eps);
        assert_relative_eq!(a[0], (sp.vx_mps - sm.vx_mps) / (2.0 * eps), epsilon = 1e-7);
        assert_relative_eq!(a[1], (sp.vy_mps - sm.vy_mps) / (2.0 * eps), epsilon = 1e-7);
        assert_relative_eq!(
            r_dot,
            (sp.r_radps - sm.r_radps) / (2.0 * eps),
            epsilon = 1e-7
        );
    }

    /// In a field that varies in space the world acceleration gains J_w V, and it is still
    /// the derivative of the world velocity along the model.
    #[test]
    fn world_accel_in_a_varying_field_is_derivative_of_world_velocity() {
        let field = model::CurrentField {
            uniform_mps: [0.05, 0.0],
            shear: Some(model::ShearLayer {
                point_m: [1.0, 1.0],
                direction: [1.0, 0.5],
                speed_mps: [0.3, -0.1],
                width_m: 1.5,
                other_side_ratio: -1.0,
            }),
            vortex: Some(model::Vortex {
                center_m: [2.0, 3.0],
                peak_speed_mps: 0.4,
                core_radius_m: 1.0,
            }),
        };
        let h = Hydro::new(&VehicleParams::default(), 1.0, [0.1, -0.05]).with_field(Some(field));
        let s0 = BodyState {
            x_m: 1.3,
            y_m: 2.1,
            psi_rad: 0.7,
            vx_mps: 0.4,
            vy_mps: -0.3,
            r_radps: 0.15,
        };
        let t = [30.0, -10.0, 5.0];
        let (a, r_dot) = h.world_accel(&s0, &t);
        let eps = 1e-5;
        let sp = h.rk4_step(&s0, &t, eps);
        let sm = h.rk4_step(&s0, &t, -eps);
        let fd = [
            (sp.vx_mps - sm.vx_mps) / (2.0 * eps),
            (sp.vy_mps - sm.vy_mps) / (2.0 * eps),
        ];
        // the field's term is not small here, and it is needed
        let (a_still, _) = Hydro { field: None, ..h }.world_accel(&s0, &t);
        assert!((a[0] - a_still[0]).abs() + (a[1] - a_still[1]).abs() > 0.05);
        assert_relative_eq!(a[0], fd[0], epsilon = 1e-7);
        assert_relative_eq!(a[1], fd[1], epsilon = 1e-7);
        assert_relative_eq!(
            r_dot,
            (sp.r_radps - sm.r_radps) / (2.0 * eps),
            epsilon = 1e-7
        );
        // and the relative state round-trips through the world state
        let x = h.relative_state(&s0);
        let water = h.water_mps(s0.x_m, s0.y_m);
        let back = BodyState::from_model_state(&x);
        assert_relative_eq!(back.vx_mps + water[0], s0.vx_mps, epsilon = 1e-15);
        assert_relative_eq!(back.vy_mps + water[1], s0.vy_mps, epsilon = 1e-15);
    }
}
