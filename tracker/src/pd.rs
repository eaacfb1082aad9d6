//! The PD corrector and thrust saturation.
//!
//! ```text
//! e_pose = ( R(−ψ)·(p_ref − p), wrap(ψ_ref − ψ) )      p = (x, y); body frame: surge, sway, yaw
//! e_vel  = ( u_ref − u, v_ref − v, r_ref − r )
//! T      = sat( T_ff + K_p ∘ e_pose + K_d ∘ e_vel )    ∘ = per channel, sat = clip to bounds
//! ```
//!
//! R(−ψ) rotates the world-frame position error into the vehicle's body frame, so the surge
//! gain acts along the hull and the sway gain across it. Per channel, about rest, the
//! closed loop is m ë + (d + K_d) ė + K_p e = 0 (m = m_u, m_v or m_r, d the linear damping),
//! hence the default gains K_p = m ω², K_d = 2 ζ ω m − d (see [`model::TrackerSpec`]).

use model::{Control, State, TrackerSpec, wrap_angle};

/// Pose error (reference minus actual) in the body frame: (surge m, sway m, yaw rad).
pub fn pose_error_body(state: &State, reference: &State) -> [f64; 3] {
    let (s, c) = state[2].sin_cos();
    let ex = reference[0] - state[0];
    let ey = reference[1] - state[1];
    [
        c * ex + s * ey,
        -s * ex + c * ey,
        wrap_angle(reference[2] - state[2]),
    ]
}

/// Velocity error (reference minus actual): (surge m/s, sway m/s, yaw rate rad/s).
pub fn velocity_error(state: &State, reference: &State) -> [f64; 3] {
    [
        reference[3] - state[3],
        reference[4] - state[4],
        reference[5] - state[5],
    ]
}

/// Unsaturated PD demand: feed-forward plus the PD correction.
pub fn pd_demand(
    gains: &TrackerSpec,
    state: &State,
    reference: &State,
    feedforward: &Control,
) -> Control {
    let ep = pose_error_body(state, reference);
    let ev = velocity_error(state, reference);
    let mut t = [0.0; 3];
    for i in 0..3 {
        t[i] = feedforward[i] + gains.kp[i] * ep[i] + gains.kd[i] * ev[i];
    }
    t
}

/// The integral part of a PID corrector: the time integral of the pose error, the position
/// part in the world frame (so a world-fixed disturbance, a water current, keeps its
/// integral as the vehicle turns), rotated into the body frame when it is applied:
///
/// ```text
/// I_p = ∫ (p_ref − p) dt (world),  I_ψ = ∫ wrap(ψ_ref − ψ) dt
/// T  += K_i ∘ ( R(−ψ)·I_p, I_ψ )
/// ```
///
/// Anti-windup by conditional integration: the integral of the translation (of the yaw)
/// does not grow over a step whose surge or sway (yaw) demand was clipped at a bound.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Integral {
    /// ∫ (x_ref − x, y_ref − y) dt, m·s (world frame).
    pub position_ms: [f64; 2],
    /// ∫ wrap(ψ_ref − ψ) dt, rad·s.
    pub heading_rads: f64,
}

impl Integral {
    /// The thrust of the integral at `state` with gains `ki` (body frame).
    pub fn demand(&self, ki: &[f64; 3], state: &State) -> Control {
        let (s, c) = state[2].sin_cos();
        let [ix, iy] = self.position_ms;
        [
            ki[0] * (c * ix + s * iy),
            ki[1] * (-s * ix + c * iy),
            ki[2] * self.heading_rads,
        ]
    }

    /// Integrates the error of `state` against `reference` over `dt_s`, except where the
    /// demand of the step was clipped (`saturated`).
    pub fn integrate(&mut self, state: &State, reference: &State, dt_s: f64, saturated: [bool; 3]) {
        if !(saturated[0] || saturated[1]) {
            self.position_ms[0] += (reference[0] - state[0]) * dt_s;
            self.position_ms[1] += (reference[1] - state[1]) * dt_s;
        }
        if !saturated[2] {
            self.heading_rads += wrap_angle(reference[2] - state[2]) * dt_s;
        }
    }
}

/// Tolerance, relative to each channel's range `ub − lb`, for saturation: a demand counts as
/// clipped when it lies beyond a bound by more than this (0.0127 N for −53..74 N), so a plan
/// that sits on a bound up to the solver's tolerance is not flagged; a thrust within this of
/// a bound counts as at the limit.
pub const SATURATION_TOL: f64 = 1e-4;

/// True when `thrust` lies within [`SATURATION_TOL`] of `lb` or `ub`.
pub fn at_limit(thrust: f64, lb: f64, ub: f64) -> bool {
    let tol = SATURATION_TOL * (ub - lb);
    thrust >= ub - tol || thrust <= lb + tol
}

/// Clips a demand to `[lb, ub]` per channel; the flags tell which channels were clipped by
/// more than [`SATURATION_TOL`] of the channel's range.
pub fn saturate(demand: &Control, lb: &[f64; 3], ub: &[f64; 3]) -> (Control, [bool; 3]) {
    let mut t = [0.0; 3];
    let mut flags = [false; 3];
    for i in 0..3 {
        let tol = SATURATION_TOL * (ub[i] - lb[i]);
        t[i] = demand[i].clamp(lb[i], ub[i]);
        flags[i] = demand[i] > ub[i] + tol || demand[i] < lb[i] - tol;
    }
    (t, flags)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn pose_error_is_rotated_into_the_body_frame() {
        // heading +y: a reference 1 m further along +y is 1 m ahead (surge)
        let x = [0.0, 0.0, FRAC_PI_2, 0.0, 0.0, 0.0];
        let r = [0.0, 1.0, FRAC_PI_2, 0.0, 0.0, 0.0];
        let e = pose_error_body(&x, &r);
        assert!((e[0] - 1.0).abs() < 1e-12 && e[1].abs() < 1e-12 && e[2].abs() < 1e-12);
        // heading +y: port (positive sway) is −x
        let r = [-1.0, 0.0, FRAC_PI_2, 0.0, 0.0, 0.0];
        let e = pose_error_body(&x, &r);
        assert!(e[0].abs() < 1e-12 && (e[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn heading_error_is_wrapped() {
        let x = [0.0, 0.0, 3.1, 0.0, 0.0, 0.0];
        let r = [0.0, 0.0, -3.1, 0.0, 0.0, 0.0];
        let e = pose_error_body(&x, &r);
        assert!((e[2] - (2.0 * std::f64::consts::PI - 6.2)).abs() < 1e-12);
    }

    #[test]
    fn saturation_clips_and_flags() {
        let (t, f) = saturate(&[100.0, -60.0, 74.0], &[-53.0; 3], &[74.0; 3]);
        assert_eq!(f, [true, true, false]);
        assert!(
            (t[0] - 74.0).abs() < 1e-12
                && (t[1] + 53.0).abs() < 1e-12
                && (t[2] - 74.0).abs() < 1e-12
        );
    }
}
