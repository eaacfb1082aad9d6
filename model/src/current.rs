//! The water's velocity field V_c(x, y): world frame (east, north), m/s, steady in time.
//!
//! A [`CurrentField`] is the sum of optional parts:
//!
//! - a **uniform** stream `uniform_mps = [east, north]`;
//! - a **shear layer** ([`ShearLayer`]): across a straight centre line (a point and a
//!   direction), with s the signed distance to the line, positive on its left (the side the
//!   direction turned by +90° points to),
//!
//!   ```text
//!   V = speed · φ(s),   φ(s) = (1 + k)/2 + (1 − k)/2 · tanh(s / w)
//!   ```
//!
//!   so the water moves at `speed_mps` far on the left, at `k · speed_mps` far on the right
//!   (k = `other_side_ratio`: 0 still water, −1 the opposite stream, 1 no shear), and the
//!   change takes place over a few widths `w = width_m` (76 % of it within ±w of the line);
//! - a **vortex** ([`Vortex`]), a Lamb–Oseen vortex (the viscous vortex with a Gaussian
//!   vorticity core): with d the offset from its centre, r = |d|,
//!
//!   ```text
//!   v_θ(r) = (Γ / 2π r) · (1 − exp(−r² / a²))
//!   ```
//!
//!   counter-clockwise for `peak_speed_mps > 0`. Its parameters are what a user sees: the
//!   largest speed `peak_speed_mps`, reached at the radius `core_radius_m` = ξ*·a
//!   (ξ* ≈ 1.1209, the root of (1 + 2ξ²) e^{−ξ²} = 1); inside it the water turns almost
//!   rigidly, outside the speed decays as 1/r.
//!
//! Every part is smooth (C^∞), and [`CurrentField::velocity_mps`], [`CurrentField::jacobian`]
//! (∂V_c/∂(x, y), 1/s) and [`CurrentField::hessian`] (∂²V_c/∂(x, y)², 1/(m·s)) are
//! analytic (the tests check them against central differences).

use serde::{Deserialize, Serialize};

/// ξ*² of the Lamb–Oseen vortex: the squared ratio of the radius of peak speed to the core
/// parameter a (root of (1 + 2ξ²) e^{−ξ²} = 1).
pub const LAMB_OSEEN_XI2: f64 = 1.256_431_208_626_169_5;

/// (1 − e^{−ξ*²}) / ξ*: the peak speed of a Lamb–Oseen vortex in units of Γ / (2π a).
pub const LAMB_OSEEN_PEAK: f64 = 0.638_172_686_338_951_5;

/// A shear layer: a stream of `speed_mps` on the left of a line, `other_side_ratio` times it
/// on the right, changing over `width_m` (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ShearLayer {
    /// A point of the centre line `[x, y]`, m.
    #[serde(deserialize_with = "crate::de::point")]
    pub point_m: [f64; 2],
    /// Direction of the centre line `[east, north]` (any nonzero length, unitless).
    #[serde(deserialize_with = "crate::de::east_north")]
    pub direction: [f64; 2],
    /// The water's velocity far on the left of the line `[east, north]`, m/s.
    #[serde(deserialize_with = "crate::de::east_north")]
    pub speed_mps: [f64; 2],
    /// Width w of the tanh profile, m (> 0).
    pub width_m: f64,
    /// Ratio k of the velocity far on the right to `speed_mps` (in [−1, 1]; default 0,
    /// still water on the right; −1 the opposite stream).
    #[serde(default)]
    pub other_side_ratio: f64,
}

impl crate::de::Table for ShearLayer {
    const KEYS: &'static str = "point_m, direction, speed_mps, width_m, other_side_ratio";
}

impl ShearLayer {
    /// The unit normal n (the direction turned by +90°) and s = n · (p − point).
    #[inline]
    fn normal_and_offset(&self, x: f64, y: f64) -> ([f64; 2], f64) {
        let len = self.direction[0].hypot(self.direction[1]);
        let n = [-self.direction[1] / len, self.direction[0] / len];
        let s = n[0] * (x - self.point_m[0]) + n[1] * (y - self.point_m[1]);
        (n, s)
    }

    /// φ(s), φ'(s), φ''(s) of the profile.
    #[inline]
    fn profile(&self, s: f64) -> (f64, f64, f64) {
        let k = self.other_side_ratio;
        let (alpha, beta) = (0.5 * (1.0 + k), 0.5 * (1.0 - k));
        let w = self.width_m;
        let t = (s / w).tanh();
        let sech2 = 1.0 - t * t;
        (
            alpha + beta * t,
            beta * sech2 / w,
            -2.0 * beta * t * sech2 / (w * w),
        )
    }

    /// Largest speed of the layer, m/s.
    pub fn max_speed_mps(&self) -> f64 {
        self.speed_mps[0].hypot(self.speed_mps[1]) * self.other_side_ratio.abs().max(1.0)
    }

    /// Largest norm of the layer's Jacobian, 1/s (at the centre line).
    pub fn max_gradient_per_s(&self) -> f64 {
        let beta = 0.5 * (1.0 - self.other_side_ratio);
        self.speed_mps[0].hypot(self.speed_mps[1]) * beta.abs() / self.width_m
    }
}

/// A Lamb–Oseen vortex of peak speed `peak_speed_mps` at the radius `core_radius_m` (see the
/// module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vortex {
    /// Centre `[x, y]`, m.
    #[serde(deserialize_with = "crate::de::point")]
    pub center_m: [f64; 2],
    /// Largest speed, m/s: positive turns counter-clockwise, negative clockwise.
    pub peak_speed_mps: f64,
    /// Radius at which the speed peaks, m (> 0).
    pub core_radius_m: f64,
}

impl crate::de::Table for Vortex {
    const KEYS: &'static str = "center_m, peak_speed_mps, core_radius_m";
}

/// h(s) = (1 − e^{−s}) / s and its first two derivatives, accurate at small s.
#[inline]
fn h_and_derivatives(s: f64) -> (f64, f64, f64) {
    if s < 0.1 {
        // h(s) = Σ_k (−s)^k / (k + 1)!, differentiated term by term
        let (mut h0, mut h1, mut h2) = (0.0, 0.0, 0.0);
        let mut fact = 1.0; // (k + 1)!
        let mut sign = -1.0; // (−1)^k
        for k in 0..16 {
            let kf = k as f64;
            fact *= kf + 1.0;
            sign = -sign;
            h0 += sign * s.powi(k) / fact;
            if k >= 1 {
                h1 += sign * kf * s.powi(k - 1) / fact;
            }
            if k >= 2 {
                h2 += sign * kf * (kf - 1.0) * s.powi(k - 2) / fact;
            }
        }
        (h0, h1, h2)
    } else {
        let e = (-s).exp();
        let n = e * (1.0 + s) - 1.0; // s² h'(s)
        (
            -(-s).exp_m1() / s,
            n / (s * s),
            -e / s - 2.0 * n / (s * s * s),
        )
    }
}

impl Vortex {
    /// The Lamb–Oseen core parameter a, m.
    fn a_m(&self) -> f64 {
        self.core_radius_m / LAMB_OSEEN_XI2.sqrt()
    }

    /// The vortex as V = G(s) · (−d_y, d_x) with s = |d|²/a²: the offset d, G, and the
    /// coefficients G1, G2 of ∂G/∂d = G1 d and ∂²G/∂d² = G2 d dᵀ + G1 I.
    #[inline]
    fn parts(&self, x: f64, y: f64) -> ([f64; 2], f64, f64, f64) {
        let a = self.a_m();
        let a2 = a * a;
        let c0 = self.peak_speed_mps / (LAMB_OSEEN_PEAK * a);
        let d = [x - self.center_m[0], y - self.center_m[1]];
        let s = (d[0] * d[0] + d[1] * d[1]) / a2;
        let (h0, h1, h2) = h_and_derivatives(s);
        (d, c0 * h0, c0 * h1 * 2.0 / a2, c0 * h2 * 4.0 / (a2 * a2))
    }

    /// Largest speed, m/s.
    pub fn max_speed_mps(&self) -> f64 {
        self.peak_speed_mps.abs()
    }

    /// An upper bound of the norm of the vortex's Jacobian, 1/s: twice the rotation rate of
    /// its core, 2|peak| / (LAMB_OSEEN_PEAK · a).
    pub fn max_gradient_per_s(&self) -> f64 {
        2.0 * self.peak_speed_mps.abs() / (LAMB_OSEEN_PEAK * self.a_m())
    }
}

/// The rotation by +90° as a matrix: ∂(−d_y, d_x)/∂d.
const W: [[f64; 2]; 2] = [[0.0, -1.0], [1.0, 0.0]];

/// The water's velocity field: a uniform stream, a shear layer and a vortex, each optional
/// (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CurrentField {
    /// Uniform stream `[east, north]`, m/s.
    pub uniform_mps: [f64; 2],
    /// A shear layer, if any.
    pub shear: Option<ShearLayer>,
    /// A vortex, if any.
    pub vortex: Option<Vortex>,
}

/// `state` (x, y, ψ, u, v, r) with its body velocity taken relative to water moving at
/// `water_mps` (world frame `[east, north]`, m/s): (u, v) − Rᵀ(ψ)·water. With `−water` it
/// goes back.
pub fn relative_to_water(state: &[f64; 6], water_mps: [f64; 2]) -> [f64; 6] {
    let w = water_mps;
    let (sin, cos) = state[2].sin_cos();
    let mut s = *state;
    s[3] -= cos * w[0] + sin * w[1];
    s[4] -= -sin * w[0] + cos * w[1];
    s
}

/// Second derivatives `h[i][j][k] = ∂²V_i/∂p_j∂p_k`, 1/(m·s).
pub type CurrentHessian = [[[f64; 2]; 2]; 2];

impl CurrentField {
    /// A uniform stream `[east, north]`, m/s.
    pub fn uniform(uniform_mps: [f64; 2]) -> Self {
        Self {
            uniform_mps,
            ..Self::default()
        }
    }

    /// True when the field is the same everywhere (no shear layer, no vortex): its Jacobian
    /// is then zero.
    pub fn is_uniform(&self) -> bool {
        self.shear.is_none() && self.vortex.is_none()
    }

    /// V_c(x, y) `[east, north]`, m/s.
    #[inline]
    pub fn velocity_mps(&self, x_m: f64, y_m: f64) -> [f64; 2] {
        let mut v = self.uniform_mps;
        if let Some(sh) = &self.shear {
            let (_, s) = sh.normal_and_offset(x_m, y_m);
            let (phi, _, _) = sh.profile(s);
            v[0] += sh.speed_mps[0] * phi;
            v[1] += sh.speed_mps[1] * phi;
        }
        if let Some(vx) = &self.vortex {
            let (d, g, _, _) = vx.parts(x_m, y_m);
            v[0] -= g * d[1];
            v[1] += g * d[0];
        }
        v
    }

    /// The Jacobian `j[i][k] = ∂V_i/∂p_k` at (x, y), p = (x, y), 1/s.
    #[inline]
    pub fn jacobian(&self, x_m: f64, y_m: f64) -> [[f64; 2]; 2] {
        let mut j = [[0.0; 2]; 2];
        if let Some(sh) = &self.shear {
            let (n, s) = sh.normal_and_offset(x_m, y_m);
            let (_, dphi, _) = sh.profile(s);
            for (i, row) in j.iter_mut().enumerate() {
                for (k, v) in row.iter_mut().enumerate() {
                    *v += sh.speed_mps[i] * dphi * n[k];
                }
            }
        }
        if let Some(vx) = &self.vortex {
            let (d, g, g1, _) = vx.parts(x_m, y_m);
            let w = [-d[1], d[0]];
            for (i, row) in j.iter_mut().enumerate() {
                for (k, v) in row.iter_mut().enumerate() {
                    *v += g1 * d[k] * w[i] + g * W[i][k];
                }
            }
        }
        j
    }

    /// The second derivatives `h[i][j][k] = ∂²V_i/∂p_j∂p_k` at (x, y), 1/(m·s).
    pub fn hessian(&self, x_m: f64, y_m: f64) -> CurrentHessian {
        let mut h = [[[0.0; 2]; 2]; 2];
        if let Some(sh) = &self.shear {
            let (n, s) = sh.normal_and_offset(x_m, y_m);
            let (_, _, d2phi) = sh.profile(s);
            for (i, hi) in h.iter_mut().enumerate() {
                for (j, row) in hi.iter_mut().enumerate() {
                    for (k, v) in row.iter_mut().enumerate() {
                        *v += sh.speed_mps[i] * d2phi * n[j] * n[k];
                    }
                }
            }
        }
        if let Some(vx) = &self.vortex {
            let (d, _, g1, g2) = vx.parts(x_m, y_m);
            let w = [-d[1], d[0]];
            for (i, hi) in h.iter_mut().enumerate() {
                for (j, row) in hi.iter_mut().enumerate() {
                    for (k, v) in row.iter_mut().enumerate() {
                        let djk = if j == k { 1.0 } else { 0.0 };
                        *v += (g2 * d[j] * d[k] + g1 * djk) * w[i]
                            + g1 * d[j] * W[i][k]
                            + g1 * d[k] * W[i][j];
                    }
                }
            }
        }
        h
    }

    /// An upper bound of the field's speed anywhere, m/s (the sum of its parts' largest).
    pub fn max_speed_mps(&self) -> f64 {
        self.uniform_mps[0].hypot(self.uniform_mps[1])
            + self.shear.map_or(0.0, |s| s.max_speed_mps())
            + self.vortex.map_or(0.0, |v| v.max_speed_mps())
    }

    /// An upper bound of the norm of the field's Jacobian anywhere, 1/s.
    pub fn max_gradient_per_s(&self) -> f64 {
        self.shear.map_or(0.0, |s| s.max_gradient_per_s())
            + self.vortex.map_or(0.0, |v| v.max_gradient_per_s())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn field(k: f64) -> CurrentField {
        CurrentField {
            uniform_mps: [0.1, -0.05],
            shear: Some(ShearLayer {
                point_m: [10.0, 12.0],
                direction: [3.0, 1.0],
                speed_mps: [0.3, 0.1],
                width_m: 2.5,
                other_side_ratio: k,
            }),
            vortex: Some(Vortex {
                center_m: [15.0, 8.0],
                peak_speed_mps: -0.4,
                core_radius_m: 3.0,
            }),
        }
    }

    #[test]
    fn lamb_oseen_constants_are_the_peak() {
        let xi = LAMB_OSEEN_XI2.sqrt();
        let f = |x: f64| (1.0 - (-x * x).exp()) / x;
        assert!(((1.0 + 2.0 * LAMB_OSEEN_XI2) * (-LAMB_OSEEN_XI2).exp() - 1.0).abs() < 1e-15);
        assert!((f(xi) - LAMB_OSEEN_PEAK).abs() < 1e-15);
        assert!(f(xi) > f(xi * 1.001) && f(xi) > f(xi * 0.999));
    }

    #[test]
    fn the_vortex_peaks_at_its_core_radius_and_turns_as_signed() {
        let v = Vortex {
            center_m: [5.0, 5.0],
            peak_speed_mps: 0.5,
            core_radius_m: 2.0,
        };
        let f = CurrentField {
            vortex: Some(v),
            ..CurrentField::default()
        };
        // east of the centre a counter-clockwise vortex flows north
        let at = f.velocity_mps(7.0, 5.0);
        assert!(at[0].abs() < 1e-15 && (at[1] - 0.5).abs() < 1e-14, "{at:?}");
        for r in [0.5, 1.0, 1.9, 2.1, 4.0, 10.0] {
            let s = f.velocity_mps(5.0 + r, 5.0)[1];
            assert!(s > 0.0 && s < 0.5, "{r} {s}");
        }
        let centre = f.velocity_mps(5.0, 5.0);
        assert!(
            centre[0].abs() < 1e-300 && centre[1].abs() < 1e-300,
            "{centre:?}"
        );
        // far away it decays as 1/r: Γ/(2π r) with Γ/(2π) = peak a / LAMB_OSEEN_PEAK
        let a = 2.0 / LAMB_OSEEN_XI2.sqrt();
        let far = f.velocity_mps(5.0, 105.0);
        assert!(
            (far[0] + 0.5 * a / LAMB_OSEEN_PEAK / 100.0).abs() < 1e-12,
            "{far:?}"
        );
    }

    #[test]
    fn the_shear_layer_has_its_speeds_far_on_either_side() {
        let sh = ShearLayer {
            point_m: [0.0, 10.0],
            direction: [2.0, 0.0],
            speed_mps: [0.4, 0.0],
            width_m: 1.0,
            other_side_ratio: -1.0,
        };
        let f = CurrentField {
            shear: Some(sh),
            ..CurrentField::default()
        };
        // the line runs east: left is north
        assert!((f.velocity_mps(3.0, 30.0)[0] - 0.4).abs() < 1e-12);
        assert!((f.velocity_mps(3.0, -10.0)[0] + 0.4).abs() < 1e-12);
        assert!(f.velocity_mps(3.0, 10.0)[0].abs() < 1e-15);
        let still = CurrentField {
            shear: Some(ShearLayer {
                other_side_ratio: 0.0,
                ..sh
            }),
            ..CurrentField::default()
        };
        assert!(still.velocity_mps(3.0, -10.0)[0].abs() < 1e-12);
        assert!((still.velocity_mps(3.0, 10.0)[0] - 0.2).abs() < 1e-15);
        assert!((still.max_gradient_per_s() - 0.2).abs() < 1e-15);
    }

    #[test]
    fn small_and_large_arguments_of_h_agree_at_the_switch() {
        let (a, b) = (
            h_and_derivatives(0.1 - 1e-12),
            h_and_derivatives(0.1 + 1e-12),
        );
        // the functions move by about 2e-12 × their slope between the two arguments
        assert!((a.0 - b.0).abs() < 1e-11, "{a:?} {b:?}");
        assert!((a.1 - b.1).abs() < 1e-11, "{a:?} {b:?}");
        assert!((a.2 - b.2).abs() < 1e-10, "{a:?} {b:?}");
    }

    fn fd_check(f: &CurrentField, x: f64, y: f64) -> Result<(), TestCaseError> {
        let e = 1e-5;
        let j = f.jacobian(x, y);
        let h = f.hessian(x, y);
        for k in 0..2 {
            let (dx, dy) = if k == 0 { (e, 0.0) } else { (0.0, e) };
            let vp = f.velocity_mps(x + dx, y + dy);
            let vm = f.velocity_mps(x - dx, y - dy);
            let jp = f.jacobian(x + dx, y + dy);
            let jm = f.jacobian(x - dx, y - dy);
            for i in 0..2 {
                let fd = (vp[i] - vm[i]) / (2.0 * e);
                prop_assert!(
                    (fd - j[i][k]).abs() < 1e-8,
                    "J[{i}][{k}] {} vs {fd}",
                    j[i][k]
                );
                for m in 0..2 {
                    let fd2 = (jp[i][m] - jm[i][m]) / (2.0 * e);
                    prop_assert!(
                        (fd2 - h[i][m][k]).abs() < 1e-7,
                        "H[{i}][{m}][{k}] {} vs {fd2}",
                        h[i][m][k]
                    );
                    prop_assert!((h[i][m][k] - h[i][k][m]).abs() < 1e-15);
                }
            }
        }
        Ok(())
    }

    proptest! {
        #[test]
        fn derivatives_match_finite_differences(x in -10.0f64..40.0, y in -10.0f64..40.0,
                k in -1.0f64..1.0) {
            fd_check(&field(k), x, y)?;
        }

        #[test]
        fn derivatives_match_near_the_vortex_centre(dx in -0.3f64..0.3, dy in -0.3f64..0.3) {
            fd_check(&field(0.0), 15.0 + dx, 8.0 + dy)?;
        }

        #[test]
        fn the_speed_and_gradient_bounds_hold(x in -10.0f64..40.0, y in -10.0f64..40.0,
                k in -1.0f64..1.0) {
            let f = field(k);
            let v = f.velocity_mps(x, y);
            prop_assert!(v[0].hypot(v[1]) <= f.max_speed_mps());
            let j = f.jacobian(x, y);
            let frob = (j[0][0].powi(2) + j[0][1].powi(2) + j[1][0].powi(2) + j[1][1].powi(2)).sqrt();
            prop_assert!(frob <= f.max_gradient_per_s() * 2f64.sqrt());
        }
    }
}
