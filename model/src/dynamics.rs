//! The 3-DOF horizontal-plane AUV model: the one source of truth for planner and simulation.
//!
//! ```text
//! state   X = (x, y, ψ, u, v, r)   world position m, heading rad, body surge/sway m/s, yaw rate rad/s
//! control T = (Tu, Tv, Tr)         surge N, sway N, yaw N·m
//!
//! ẋ = u cosψ − v sinψ
//! ẏ = u sinψ + v cosψ
//! ψ̇ = r
//! m_u u̇ = m_v v r + X_u u + X_|u|u g(u) + Tu
//! m_v v̇ = −m_u u r + Y_v v + Y_|v|v g(v) + Tv      (the paper prints m_u for m_v on the left)
//! m_r ṙ = m_uv u v + N_r r + N_|r|r g(r) + Tr
//! ```
//!
//! with g(z) = |z|·z ([`DragForm::Abs`], the paper's model) or g(z) = z·sqrt(z² + ε²)
//! ([`DragForm::Smooth`], twice continuously differentiable). World frame: x east, y north,
//! ψ counter-clockwise from the x axis; body frame: u forward, v to port (left).
//!
//! In a water current V_c(x, y) ([`CurrentField`]) the body velocity (u, v) is relative to
//! the water and the kinematics gain the drift ([`ModelInCurrent`]):
//!
//! ```text
//! ẋ = u cosψ − v sinψ + V_cx(x, y)
//! ẏ = u sinψ + v cosψ + V_cy(x, y)
//! ```
//!
//! the kinetic equations unchanged: the vehicle's equations of motion are written in the
//! velocity relative to the water, and a non-uniform flow's own forces on the hull (its
//! pressure gradient, the Froude–Krylov force, and the added mass of the accelerating fluid)
//! are neglected. This is exact for a uniform current and a common approximation for a
//! current that changes over lengths much larger than the vehicle.

use crate::current::CurrentField;
use crate::params::VehicleParams;

/// Number of states.
pub const NX: usize = 6;
/// Number of controls.
pub const NU: usize = 3;

/// State vector `(x_m, y_m, psi_rad, u_mps, v_mps, r_radps)`.
pub type State = [f64; NX];
/// Control vector `(tu_n, tv_n, tr_nm)`.
pub type Control = [f64; NU];

/// How the quadratic drag term |z|·z is evaluated.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum DragForm {
    /// Plain |z|·z, as in the paper (C¹; its second derivative jumps at z = 0).
    #[default]
    Abs,
    /// z·sqrt(z² + ε²) with ε > 0 (C^∞); ε ≤ 1e-3 changes the optimum negligibly.
    Smooth {
        /// Smoothing width ε, in the unit of z.
        eps: f64,
    },
}

impl DragForm {
    /// g(z), g'(z), g''(z).
    #[inline]
    pub fn eval(self, z: f64) -> (f64, f64, f64) {
        match self {
            DragForm::Abs => {
                let a = z.abs();
                let s = if z > 0.0 {
                    1.0
                } else if z < 0.0 {
                    -1.0
                } else {
                    0.0
                };
                (a * z, 2.0 * a, 2.0 * s)
            }
            DragForm::Smooth { eps } => {
                let s = (z * z + eps * eps).sqrt();
                let g = z * s;
                let g1 = s + z * z / s;
                let g2 = 3.0 * z / s - z * z * z / (s * s * s);
                (g, g1, g2)
            }
        }
    }
}

/// The AUV model: parameters plus the drag form.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AuvModel {
    /// Vehicle parameters.
    pub params: VehicleParams,
    /// Form of the quadratic drag terms.
    pub drag: DragForm,
}

/// Body-frame accelerations produced by the model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyAccel {
    /// Surge acceleration u̇, m/s².
    pub u_dot: f64,
    /// Sway acceleration v̇, m/s².
    pub v_dot: f64,
    /// Yaw acceleration ṙ, rad/s².
    pub r_dot: f64,
}

impl AuvModel {
    /// A model with the given parameters and the paper's plain |z|·z drag.
    pub fn new(params: VehicleParams) -> Self {
        Self {
            params,
            drag: DragForm::Abs,
        }
    }

    /// Body-frame accelerations for body velocities `(u, v, r)` relative to the water and
    /// thrust `t`. This is the kinetic part of the model that the simulation uses.
    #[inline]
    pub fn body_accel(&self, u: f64, v: f64, r: f64, t: &Control) -> BodyAccel {
        let p = &self.params;
        let (gu, _, _) = self.drag.eval(u);
        let (gv, _, _) = self.drag.eval(v);
        let (gr, _, _) = self.drag.eval(r);
        BodyAccel {
            u_dot: (p.m_v() * v * r + p.x_u * u + p.x_uu * gu + t[0]) / p.m_u(),
            v_dot: (-p.m_u() * u * r + p.y_v * v + p.y_vv * gv + t[1]) / p.m_v(),
            r_dot: (p.m_uv() * u * v + p.n_r * r + p.n_rr * gr + t[2]) / p.m_r(),
        }
    }

    /// Right-hand side f(X, T), written into `out`.
    #[inline]
    pub fn f(&self, x: &State, t: &Control, out: &mut State) {
        let (s, c) = x[2].sin_cos();
        let (u, v, r) = (x[3], x[4], x[5]);
        let a = self.body_accel(u, v, r, t);
        out[0] = u * c - v * s;
        out[1] = u * s + v * c;
        out[2] = r;
        out[3] = a.u_dot;
        out[4] = a.v_dot;
        out[5] = a.r_dot;
    }

    /// Returns f(X, T).
    pub fn rhs(&self, x: &State, t: &Control) -> State {
        let mut out = [0.0; NX];
        self.f(x, t, &mut out);
        out
    }

    /// Jacobians `dfdx[i][j] = ∂f_i/∂X_j` and `dfdu[i][j] = ∂f_i/∂T_j` (dense).
    pub fn jacobians(
        &self,
        x: &State,
        _t: &Control,
        dfdx: &mut [[f64; NX]; NX],
        dfdu: &mut [[f64; NU]; NX],
    ) {
        let p = &self.params;
        let (s, c) = x[2].sin_cos();
        let (u, v, r) = (x[3], x[4], x[5]);
        let (_, gu1, _) = self.drag.eval(u);
        let (_, gv1, _) = self.drag.eval(v);
        let (_, gr1, _) = self.drag.eval(r);
        let (mu, mv, mr, muv) = (p.m_u(), p.m_v(), p.m_r(), p.m_uv());
        *dfdx = [[0.0; NX]; NX];
        *dfdu = [[0.0; NU]; NX];
        dfdx[0][2] = -u * s - v * c;
        dfdx[0][3] = c;
        dfdx[0][4] = -s;
        dfdx[1][2] = u * c - v * s;
        dfdx[1][3] = s;
        dfdx[1][4] = c;
        dfdx[2][5] = 1.0;
        dfdx[3][3] = (p.x_u + p.x_uu * gu1) / mu;
        dfdx[3][4] = mv * r / mu;
        dfdx[3][5] = mv * v / mu;
        dfdx[4][3] = -mu * r / mv;
        dfdx[4][4] = (p.y_v + p.y_vv * gv1) / mv;
        dfdx[4][5] = -mu * u / mv;
        dfdx[5][3] = muv * v / mr;
        dfdx[5][4] = muv * u / mr;
        dfdx[5][5] = (p.n_r + p.n_rr * gr1) / mr;
        dfdu[3][0] = 1.0 / mu;
        dfdu[4][1] = 1.0 / mv;
        dfdu[5][2] = 1.0 / mr;
    }

    /// Contracted second derivative `H = Σ_i λ_i ∇²_XX f_i(X, T)` (symmetric 6 × 6).
    ///
    /// f is affine in T, so the T–T and X–T blocks are zero and are not returned.
    pub fn hessian_xx(&self, x: &State, _t: &Control, lambda: &State, h: &mut [[f64; NX]; NX]) {
        let p = &self.params;
        let (s, c) = x[2].sin_cos();
        let (u, v, r) = (x[3], x[4], x[5]);
        let (_, _, gu2) = self.drag.eval(u);
        let (_, _, gv2) = self.drag.eval(v);
        let (_, _, gr2) = self.drag.eval(r);
        let (mu, mv, mr, muv) = (p.m_u(), p.m_v(), p.m_r(), p.m_uv());
        *h = [[0.0; NX]; NX];
        // f0 = u c − v s ; f1 = u s + v c
        h[2][2] = lambda[0] * (-u * c + v * s) + lambda[1] * (-u * s - v * c);
        h[2][3] = lambda[0] * (-s) + lambda[1] * c;
        h[2][4] = lambda[0] * (-c) + lambda[1] * (-s);
        // f3
        h[3][3] = lambda[3] * p.x_uu * gu2 / mu;
        h[4][5] = lambda[3] * mv / mu;
        // f4
        h[4][4] = lambda[4] * p.y_vv * gv2 / mv;
        h[3][5] = lambda[4] * (-mu / mv);
        // f5
        h[5][5] = lambda[5] * p.n_rr * gr2 / mr;
        h[3][4] = lambda[5] * muv / mr;
        // symmetrize
        for i in 1..NX {
            let (upper, lower) = h.split_at_mut(i);
            for (j, row) in upper.iter().enumerate() {
                lower[0][j] = row[i];
            }
        }
    }

    /// Steady surge speed for constant surge thrust `tu_n` with v = r = 0, m/s
    /// (root of X_u u + X_|u|u g(u) + Tu = 0, by Newton from a safe start).
    pub fn steady_surge_mps(&self, tu_n: f64) -> f64 {
        steady_root(self.drag, self.params.x_u, self.params.x_uu, tu_n)
    }

    /// Steady sway speed for constant sway thrust `tv_n` with u = r = 0, m/s.
    pub fn steady_sway_mps(&self, tv_n: f64) -> f64 {
        steady_root(self.drag, self.params.y_v, self.params.y_vv, tv_n)
    }

    /// Steady yaw rate for constant yaw torque `tr_nm` with u = v = 0, rad/s.
    pub fn steady_yaw_rate_radps(&self, tr_nm: f64) -> f64 {
        steady_root(self.drag, self.params.n_r, self.params.n_rr, tr_nm)
    }
}

/// The AUV model in a water current: [`AuvModel`]'s equations with (u, v) relative to the
/// water and the field's drift added to the kinematics (see the module docs). The planner
/// collocates these equations and the simulation integrates them: one source of truth.
///
/// With `current: None` every method is exactly [`AuvModel`]'s (the same operations, bit for
/// bit).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ModelInCurrent {
    /// The vehicle model.
    pub model: AuvModel,
    /// The water's velocity field, or `None` for still water.
    pub current: Option<CurrentField>,
}

impl ModelInCurrent {
    /// Right-hand side f(X, T) + (V_c(x, y), 0, 0, 0, 0), written into `out`.
    #[inline]
    pub fn f(&self, x: &State, t: &Control, out: &mut State) {
        self.model.f(x, t, out);
        if let Some(c) = &self.current {
            let v = c.velocity_mps(x[0], x[1]);
            out[0] += v[0];
            out[1] += v[1];
        }
    }

    /// Returns f(X, T) with the drift.
    pub fn rhs(&self, x: &State, t: &Control) -> State {
        let mut out = [0.0; NX];
        self.f(x, t, &mut out);
        out
    }

    /// Jacobians as [`AuvModel::jacobians`], with ∂V_c/∂(x, y) added to the (x, y) block of
    /// rows 0 and 1 (zero for a uniform field).
    pub fn jacobians(
        &self,
        x: &State,
        t: &Control,
        dfdx: &mut [[f64; NX]; NX],
        dfdu: &mut [[f64; NU]; NX],
    ) {
        self.model.jacobians(x, t, dfdx, dfdu);
        if let Some(c) = self.current.as_ref().filter(|c| !c.is_uniform()) {
            let j = c.jacobian(x[0], x[1]);
            for i in 0..2 {
                for k in 0..2 {
                    dfdx[i][k] += j[i][k];
                }
            }
        }
    }

    /// Contracted second derivative as [`AuvModel::hessian_xx`], with
    /// λ_0 ∇²V_cx + λ_1 ∇²V_cy added to the (x, y) block.
    pub fn hessian_xx(&self, x: &State, t: &Control, lambda: &State, h: &mut [[f64; NX]; NX]) {
        self.model.hessian_xx(x, t, lambda, h);
        if let Some(c) = self.current.as_ref().filter(|c| !c.is_uniform()) {
            let hc = c.hessian(x[0], x[1]);
            for j in 0..2 {
                for k in 0..2 {
                    h[j][k] += lambda[0] * hc[0][j][k] + lambda[1] * hc[1][j][k];
                }
            }
        }
    }
}

/// Root z of `lin z + quad g(z) + thrust = 0` (lin, quad ≤ 0, not both zero).
fn steady_root(drag: DragForm, lin: f64, quad: f64, thrust: f64) -> f64 {
    if thrust == 0.0 {
        return 0.0;
    }
    // closed form for the plain form, Newton polish for the smooth one
    let (a, b) = (-quad, -lin); // a z|z| + b z = thrust, a, b ≥ 0
    let mut z = if a > 0.0 {
        let t = thrust.abs();
        let zz = (-b + (b * b + 4.0 * a * t).sqrt()) / (2.0 * a);
        zz * thrust.signum()
    } else if b > 0.0 {
        thrust / b
    } else {
        return f64::NAN;
    };
    if let DragForm::Smooth { .. } = drag {
        for _ in 0..50 {
            let (g, g1, _) = drag.eval(z);
            let res = lin * z + quad * g + thrust;
            let d = lin + quad * g1;
            if d == 0.0 {
                break;
            }
            let step = res / d;
            z -= step;
            if step.abs() < 1e-15 * (1.0 + z.abs()) {
                break;
            }
        }
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn model(drag: DragForm) -> AuvModel {
        AuvModel {
            params: VehicleParams::default(),
            drag,
        }
    }

    #[test]
    fn derived_coefficients_match_table_1() {
        let p = VehicleParams::default();
        assert_relative_eq!(p.m_u(), 215.0);
        assert_relative_eq!(p.m_v(), 265.0);
        assert_relative_eq!(p.m_r(), 80.0);
        assert_relative_eq!(p.m_uv(), -50.0);
    }

    #[test]
    fn rhs_at_hand_computed_point() {
        // X = (1, 2, π/6, 0.5, -0.3, 0.2), T = (10, -20, 5)
        let m = model(DragForm::Abs);
        let x = [1.0, 2.0, std::f64::consts::FRAC_PI_6, 0.5, -0.3, 0.2];
        let t = [10.0, -20.0, 5.0];
        let f = m.rhs(&x, &t);
        let (s, c) = (0.5_f64, 3.0_f64.sqrt() / 2.0);
        assert_relative_eq!(f[0], 0.5 * c + 0.3 * s, epsilon = 1e-14);
        assert_relative_eq!(f[1], 0.5 * s - 0.3 * c, epsilon = 1e-14);
        assert_relative_eq!(f[2], 0.2);
        // 215 u̇ = 265·(−0.3)(0.2) − 70·0.5 − 100·0.25 + 10 = −15.9 − 35 − 25 + 10 = −65.9
        assert_relative_eq!(f[3], -65.9 / 215.0, epsilon = 1e-14);
        // 265 v̇ = −215·0.5·0.2 − 100·(−0.3) − 200·(0.3·(−0.3)) − 20 = −21.5 + 30 + 18 − 20 = 6.5
        // (the sway inertia is m_v = 265; the paper's misprint would divide by m_u = 215)
        assert_relative_eq!(f[4], 6.5 / 265.0, epsilon = 1e-14);
        // 80 ṙ = −50·0.5·(−0.3) − 50·0.2 − 100·0.04 + 5 = 7.5 − 10 − 4 + 5 = −1.5
        assert_relative_eq!(f[5], -1.5 / 80.0, epsilon = 1e-14);
    }

    #[test]
    fn steady_surge_for_max_thrust() {
        let m = model(DragForm::Abs);
        let u = m.steady_surge_mps(74.0);
        // 100 u² + 70 u − 74 = 0
        assert_relative_eq!(
            u,
            (-70.0 + (4900.0_f64 + 400.0 * 74.0).sqrt()) / 200.0,
            epsilon = 1e-14
        );
        assert!((u - 0.579).abs() < 1e-3);
        let f = m.rhs(&[0.0, 0.0, 0.0, u, 0.0, 0.0], &[74.0, 0.0, 0.0]);
        assert!(f[3].abs() < 1e-13);
        let ms = model(DragForm::Smooth { eps: 1e-3 });
        let us = ms.steady_surge_mps(74.0);
        assert!(ms.rhs(&[0.0, 0.0, 0.0, us, 0.0, 0.0], &[74.0, 0.0, 0.0])[3].abs() < 1e-12);
        assert!(m.steady_surge_mps(-53.0) < 0.0);
    }

    fn fd_check(m: &AuvModel, x: State, t: Control) -> Result<(), TestCaseError> {
        fd_check_in(
            &ModelInCurrent {
                model: *m,
                current: None,
            },
            x,
            t,
        )
    }

    fn fd_check_in(m: &ModelInCurrent, x: State, t: Control) -> Result<(), TestCaseError> {
        let mut jx = [[0.0; NX]; NX];
        let mut ju = [[0.0; NU]; NX];
        m.jacobians(&x, &t, &mut jx, &mut ju);
        let h = 1e-6;
        for j in 0..NX {
            let (mut xp, mut xm) = (x, x);
            xp[j] += h;
            xm[j] -= h;
            let (fp, fm) = (m.rhs(&xp, &t), m.rhs(&xm, &t));
            for i in 0..NX {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                prop_assert!(
                    (fd - jx[i][j]).abs() < 1e-6 * (1.0 + fd.abs()),
                    "dfdx[{}][{}] {} vs fd {}",
                    i,
                    j,
                    jx[i][j],
                    fd
                );
            }
        }
        for j in 0..NU {
            let (mut tp, mut tm) = (t, t);
            tp[j] += h;
            tm[j] -= h;
            let (fp, fm) = (m.rhs(&x, &tp), m.rhs(&x, &tm));
            for i in 0..NX {
                let fd = (fp[i] - fm[i]) / (2.0 * h);
                prop_assert!((fd - ju[i][j]).abs() < 1e-7, "dfdu[{}][{}]", i, j);
            }
        }
        // second derivatives: FD of λᵀ J_x
        let lam = [0.7, -1.3, 0.4, 2.1, -0.9, 1.7];
        let mut hh = [[0.0; NX]; NX];
        m.hessian_xx(&x, &t, &lam, &mut hh);
        for j in 0..NX {
            let (mut xp, mut xm) = (x, x);
            xp[j] += h;
            xm[j] -= h;
            let (mut jp, mut jm) = ([[0.0; NX]; NX], [[0.0; NX]; NX]);
            m.jacobians(&xp, &t, &mut jp, &mut ju);
            m.jacobians(&xm, &t, &mut jm, &mut ju);
            for k in 0..NX {
                let mut fd = 0.0;
                for i in 0..NX {
                    fd += lam[i] * (jp[i][k] - jm[i][k]) / (2.0 * h);
                }
                prop_assert!(
                    (fd - hh[k][j]).abs() < 1e-5 * (1.0 + fd.abs()),
                    "H[{}][{}] {} vs fd {}",
                    k,
                    j,
                    hh[k][j],
                    fd
                );
            }
        }
        Ok(())
    }

    #[test]
    fn the_model_in_still_water_is_the_model_bit_for_bit() {
        let m = model(DragForm::Smooth { eps: 0.05 });
        let still = ModelInCurrent {
            model: m,
            current: None,
        };
        let x = [1.0, 2.0, 0.7, 0.4, -0.2, 0.15];
        let t = [30.0, -10.0, 5.0];
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&m.rhs(&x, &t)), bits(&still.rhs(&x, &t)));
        let (mut a, mut b) = ([[0.0; NX]; NX], [[0.0; NU]; NX]);
        let (mut a2, mut b2) = ([[0.0; NX]; NX], [[0.0; NU]; NX]);
        m.jacobians(&x, &t, &mut a, &mut b);
        still.jacobians(&x, &t, &mut a2, &mut b2);
        assert_eq!(bits(a.as_flattened()), bits(a2.as_flattened()));
        assert_eq!(bits(b.as_flattened()), bits(b2.as_flattened()));
        let lam = [0.7, -1.3, 0.4, 2.1, -0.9, 1.7];
        let (mut h, mut h2) = ([[0.0; NX]; NX], [[0.0; NX]; NX]);
        m.hessian_xx(&x, &t, &lam, &mut h);
        still.hessian_xx(&x, &t, &lam, &mut h2);
        assert_eq!(bits(h.as_flattened()), bits(h2.as_flattened()));
        // a uniform current only drifts the position
        let c = ModelInCurrent {
            model: m,
            current: Some(CurrentField::uniform([0.3, -0.2])),
        };
        let (f0, f1) = (m.rhs(&x, &t), c.rhs(&x, &t));
        assert!((f1[0] - f0[0] - 0.3).abs() < 1e-15 && (f1[1] - f0[1] + 0.2).abs() < 1e-15);
        assert_eq!(bits(&f0[2..]), bits(&f1[2..]));
    }

    /// A field with every part, for the derivative tests.
    fn every_part() -> CurrentField {
        CurrentField {
            uniform_mps: [0.1, -0.05],
            shear: Some(crate::current::ShearLayer {
                point_m: [10.0, 12.0],
                direction: [1.0, 2.0],
                speed_mps: [0.3, 0.1],
                width_m: 4.0,
                other_side_ratio: -0.5,
            }),
            vortex: Some(crate::current::Vortex {
                center_m: [5.0, 20.0],
                peak_speed_mps: 0.4,
                core_radius_m: 6.0,
            }),
        }
    }

    /// Random states kept away from 0 in u, v, r so the Abs form's g'' jump is not straddled.
    fn away_from_zero() -> impl Strategy<Value = f64> {
        prop_oneof![-1.0f64..-0.01, 0.01f64..1.0]
    }

    proptest! {
        #[test]
        fn jacobians_match_fd_abs(x in -30.0f64..30.0, y in -30.0f64..30.0, psi in -4.0f64..4.0,
                u in away_from_zero(), v in away_from_zero(), r in away_from_zero(),
                tu in -53.0f64..74.0, tv in -53.0f64..74.0, tr in -53.0f64..74.0) {
            fd_check(&model(DragForm::Abs), [x, y, psi, u, v, r], [tu, tv, tr])?;
        }

        #[test]
        fn jacobians_match_fd_smooth(x in -30.0f64..30.0, y in -30.0f64..30.0, psi in -4.0f64..4.0,
                u in -1.0f64..1.0, v in -1.0f64..1.0, r in -1.0f64..1.0,
                tu in -53.0f64..74.0, tv in -53.0f64..74.0, tr in -53.0f64..74.0) {
            fd_check(&model(DragForm::Smooth { eps: 0.05 }), [x, y, psi, u, v, r], [tu, tv, tr])?;
        }

        #[test]
        fn jacobians_match_fd_in_a_current(x in -10.0f64..40.0, y in -10.0f64..40.0,
                psi in -4.0f64..4.0, u in -1.0f64..1.0, v in -1.0f64..1.0, r in -1.0f64..1.0,
                tu in -53.0f64..74.0, tv in -53.0f64..74.0, tr in -53.0f64..74.0) {
            let m = ModelInCurrent {
                model: model(DragForm::Smooth { eps: 0.05 }),
                current: Some(every_part()),
            };
            fd_check_in(&m, [x, y, psi, u, v, r], [tu, tv, tr])?;
        }
    }
}
