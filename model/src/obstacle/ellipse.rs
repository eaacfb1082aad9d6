//! The axis-aligned ellipse (paper eq. 4 with p = 2): the exact point distance (Eberly) and
//! the closed forms that [`Shape`](super::Shape) uses for p = 2.
//!
//! ```text
//! h(x, y) = ((x − x_c)/a)² + ((y − y_c)/b)² − 1      h ≥ 0 outside (allowed), h < 0 inside
//! ```

use serde::{Deserialize, Serialize};

/// Smoothing ε of the normalized obstacle constraint [`Ellipse::q`] (dimensionless).
pub const Q_EPS: f64 = 1e-3;

/// An axis-aligned ellipse: centre (m) and semi-axes a along x, b along y (m).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ellipse {
    /// Centre `[x_m, y_m]`.
    #[serde(deserialize_with = "crate::de::point")]
    pub center: [f64; 2],
    /// Semi-axes `[a_m, b_m]` along x and y.
    #[serde(deserialize_with = "crate::de::semi_axes")]
    pub radii: [f64; 2],
}

impl crate::de::Table for Ellipse {
    const KEYS: &'static str = "center, radii";
}

impl Ellipse {
    /// A circle of radius `r_m`.
    pub fn circle(center: [f64; 2], r_m: f64) -> Self {
        Self {
            center,
            radii: [r_m, r_m],
        }
    }

    /// True when both semi-axes are equal (a circle).
    pub fn is_circle(&self) -> bool {
        (self.radii[0] - self.radii[1]).abs()
            <= 1e-12 * self.radii[0].abs().max(self.radii[1].abs())
    }

    /// An ellipse with the same centre that contains every point within `margin_m` of this
    /// one (the offset curve), so a point kept outside it keeps a disc of radius `margin_m`
    /// clear of this ellipse.
    ///
    /// For a circle that is the circle of radius r + margin. For an ellipse, growing both
    /// semi-axes by the margin is *not* enough (near the ends of the major axis the offset
    /// curve is flatter than the grown ellipse), so the grown ellipse is scaled by the
    /// largest factor ρ ≥ 1 that the offset curve needs, found on 4096 offset points
    /// (plus a relative 1e-6 for the gaps between them).
    pub fn inflated(&self, margin_m: f64) -> Self {
        let (a, b) = (self.radii[0], self.radii[1]);
        let (a1, b1) = (a + margin_m, b + margin_m);
        if margin_m <= 0.0 || self.is_circle() {
            return Self {
                center: self.center,
                radii: [a1, b1],
            };
        }
        let n = 4096;
        let mut rho2: f64 = 1.0;
        for k in 0..n {
            let th = std::f64::consts::FRAC_PI_2 * k as f64 / (n - 1) as f64; // symmetric: one quadrant
            let (s, c) = th.sin_cos();
            let (nx, ny) = (c / a, s / b);
            let nn = nx.hypot(ny);
            let qx = a * c + margin_m * nx / nn;
            let qy = b * s + margin_m * ny / nn;
            rho2 = rho2.max((qx / a1).powi(2) + (qy / b1).powi(2));
        }
        let rho = rho2.sqrt() * (1.0 + 1e-6);
        Self {
            center: self.center,
            radii: [rho * a1, rho * b1],
        }
    }

    /// Constraint value h(x, y) (dimensionless).
    #[inline]
    pub fn h(&self, x: f64, y: f64) -> f64 {
        let dx = (x - self.center[0]) / self.radii[0];
        let dy = (y - self.center[1]) / self.radii[1];
        dx * dx + dy * dy - 1.0
    }

    /// Gradient (∂h/∂x, ∂h/∂y), 1/m.
    #[inline]
    pub fn grad(&self, x: f64, y: f64) -> [f64; 2] {
        let (a, b) = (self.radii[0], self.radii[1]);
        [
            2.0 * (x - self.center[0]) / (a * a),
            2.0 * (y - self.center[1]) / (b * b),
        ]
    }

    /// Hessian diagonal (∂²h/∂x², ∂²h/∂y²), 1/m²; the mixed term is zero.
    #[inline]
    pub fn hess_diag(&self) -> [f64; 2] {
        let (a, b) = (self.radii[0], self.radii[1]);
        [2.0 / (a * a), 2.0 / (b * b)]
    }

    /// Normalized constraint q(x, y) = √(dx² + dy² + ε²) − √(1 + ε²) with dx = (x − x_c)/a,
    /// dy = (y − y_c)/b and ε = [`Q_EPS`] (dimensionless). It has the same zero set and sign as
    /// [`h`](Self::h) (q = 0 exactly on the boundary, q > 0 outside) but a gradient of nearly
    /// constant size, so its linearization stays informative deep inside the ellipse, where
    /// ∇h → 0 makes the linearized constraint nearly inconsistent (a start through an
    /// obstacle).
    #[inline]
    pub fn q(&self, x: f64, y: f64) -> f64 {
        let dx = (x - self.center[0]) / self.radii[0];
        let dy = (y - self.center[1]) / self.radii[1];
        (dx * dx + dy * dy + Q_EPS * Q_EPS).sqrt() - (1.0 + Q_EPS * Q_EPS).sqrt()
    }

    /// Gradient (∂q/∂x, ∂q/∂y) of [`q`](Self::q), 1/m.
    #[inline]
    pub fn q_grad(&self, x: f64, y: f64) -> [f64; 2] {
        let (a, b) = (self.radii[0], self.radii[1]);
        let dx = (x - self.center[0]) / a;
        let dy = (y - self.center[1]) / b;
        let s = (dx * dx + dy * dy + Q_EPS * Q_EPS).sqrt();
        [dx / (a * s), dy / (b * s)]
    }

    /// Hessian (∂²q/∂x², ∂²q/∂x∂y, ∂²q/∂y²) of [`q`](Self::q), 1/m²; positive semidefinite.
    #[inline]
    pub fn q_hess(&self, x: f64, y: f64) -> [f64; 3] {
        let (a, b) = (self.radii[0], self.radii[1]);
        let dx = (x - self.center[0]) / a;
        let dy = (y - self.center[1]) / b;
        let s2 = dx * dx + dy * dy + Q_EPS * Q_EPS;
        let s = s2.sqrt();
        let s3 = s2 * s;
        [
            (1.0 / s - dx * dx / s3) / (a * a),
            -dx * dy / (s3 * a * b),
            (1.0 / s - dy * dy / s3) / (b * b),
        ]
    }

    /// Signed Euclidean distance (m) from the point to the ellipse boundary: positive
    /// outside, negative inside, together with the closest boundary point.
    ///
    /// Eberly's method ("Distance from a point to an ellipse", Geometric Tools, 2013) with
    /// the root of the Lagrange condition found by monotone Newton iteration, and the
    /// closest point's minor coordinate taken from the better conditioned of two forms
    /// (exact to rounding next to the major axis inside the ellipse, where the plain formula
    /// loses centimetres). The one point distance of the workspace: the planner's clearance
    /// proof and the simulator's certification both use it.
    #[inline]
    pub fn signed_distance(&self, x: f64, y: f64) -> (f64, [f64; 2]) {
        let px = x - self.center[0];
        let py = y - self.center[1];
        if self.is_circle() {
            let r = self.radii[0];
            let d = px.hypot(py);
            let q = if d > 0.0 {
                [self.center[0] + r * px / d, self.center[1] + r * py / d]
            } else {
                [self.center[0] + r, self.center[1]]
            };
            return (d - r, q);
        }
        // Work in the first quadrant with the larger semi-axis first.
        let swap = self.radii[1] > self.radii[0];
        let (e0, e1, y0, y1) = if swap {
            (self.radii[1], self.radii[0], py.abs(), px.abs())
        } else {
            (self.radii[0], self.radii[1], px.abs(), py.abs())
        };
        let (q0, q1, dist) = closest_first_quadrant(e0, e1, y0, y1);
        let (cx, cy) = if swap { (q1, q0) } else { (q0, q1) };
        let cx = cx.copysign(if px == 0.0 { 1.0 } else { px }) + self.center[0];
        let cy = cy.copysign(if py == 0.0 { 1.0 } else { py }) + self.center[1];
        let sign = if self.h(x, y) < 0.0 { -1.0 } else { 1.0 };
        (sign * dist, [cx, cy])
    }

    /// Point on the boundary at parameter angle `theta_rad`.
    pub fn boundary_point(&self, theta_rad: f64) -> [f64; 2] {
        let (s, c) = theta_rad.sin_cos();
        [
            self.center[0] + self.radii[0] * c,
            self.center[1] + self.radii[1] * s,
        ]
    }
}

/// Closest point on the ellipse (x/e0)² + (y/e1)² = 1 (e0 ≥ e1 > 0) to (y0, y1), y0, y1 ≥ 0,
/// and the distance to it: `(x0, x1, d)`.
///
/// Eberly's method (D. Eberly, "Distance from a point to an ellipse", Geometric Tools,
/// 2013): the closest point satisfies x_i = e_i² y_i / (t + e_i²) for the root t of
/// F(t) = Σ (e_i y_i / (t + e_i²))² − 1 (Lagrange condition), here in the scaled form
/// [`root_newton`] solves; points on an axis have closed forms. Two refinements:
///
/// - the root is found by monotone Newton iteration instead of bisection (about 6
///   iterations for a point near an obstacle, a call about 3.5 times faster, as accurate);
/// - for interior points near the major axis the root s̄ tends to −1, and the closest
///   point's minor coordinate `y1 / (s̄ + 1)` loses all precision (errors of centimetres
///   within 1e-14 m of the axis); there it is taken from the ellipse equation instead,
///   whichever of the two forms is better conditioned.
fn closest_first_quadrant(e0: f64, e1: f64, y0: f64, y1: f64) -> (f64, f64, f64) {
    if y1 > 0.0 {
        if y0 > 0.0 {
            let z0 = y0 / e0;
            let z1 = y1 / e1;
            let g = z0 * z0 + z1 * z1 - 1.0;
            if g == 0.0 {
                return (y0, y1, 0.0);
            }
            let r0 = (e0 / e1) * (e0 / e1);
            let sbar = root_newton(r0, z0, z1, g);
            let x0 = r0 * y0 / (sbar + r0);
            let q = 1.0 - (x0 / e0) * (x0 / e0);
            // relative rounding error of y1/(s̄+1) ~ ε/(s̄+1), of e1·sqrt(q) ~ ε/q
            let x1 = if sbar + 1.0 >= q {
                y1 / (sbar + 1.0)
            } else {
                e1 * q.max(0.0).sqrt()
            };
            (x0, x1, (x0 - y0).hypot(x1 - y1))
        } else {
            (0.0, e1, (y1 - e1).abs())
        }
    } else {
        let numer0 = e0 * y0;
        let denom0 = e0 * e0 - e1 * e1;
        if numer0 < denom0 {
            let xde0 = numer0 / denom0;
            let x0 = e0 * xde0;
            let x1 = e1 * (1.0 - xde0 * xde0).max(0.0).sqrt();
            (x0, x1, (x0 - y0).hypot(x1))
        } else {
            (e0, 0.0, (y0 - e0).abs())
        }
    }
}

/// Root s of `G(s) = (r0 z0/(s + r0))² + (z1/(s + 1))² − 1` (with `g = G(0)`). G is
/// decreasing and convex for s > −1, so Newton's method from a point left of the root
/// increases monotonically to it without overshooting; a step that would leave the
/// bracket (rounding) falls back to bisection.
///
/// The bracket is Eberly's `[z1 − 1, s1]` with its left end raised to `r0 (z0 − 1)` (where
/// the first term is 1, as the second is at z1 − 1, so G ≥ 0 at both) and, outside the
/// ellipse (g > 0, so the root is positive), to 0. That matters next to the major axis,
/// where z1 is tiny and G is steep at z1 − 1 ≈ −1: started there, Newton's first steps
/// are below the stopping tolerance although the root is far (outside the ellipse beyond
/// a vertex, and inside between the vertex and the evolute's cusp), and the distance came
/// out up to metres wrong.
fn root_newton(r0: f64, z0: f64, z1: f64, g: f64) -> f64 {
    let n0 = r0 * z0;
    let mut lo = (z1 - 1.0).max(n0 - r0);
    if g > 0.0 {
        lo = lo.max(0.0);
    }
    let mut hi = if g < 0.0 { 0.0 } else { n0.hypot(z1) - 1.0 };
    let mut s = lo;
    for _ in 0..200 {
        let a = n0 / (s + r0);
        let b = z1 / (s + 1.0);
        let gs = a * a + b * b - 1.0;
        if gs > 0.0 {
            lo = s;
        } else if gs < 0.0 {
            hi = s;
        } else {
            return s;
        }
        let dg = -2.0 * (a * a / (s + r0) + b * b / (s + 1.0));
        let mut t = s - gs / dg;
        // s enters only through s + 1 and s + r0 (r0 > 1): absolute precision ε is all
        // there is
        if !(t > lo && t < hi) {
            // at the root the step can round to nothing (t = s, the bracket end just set):
            // that is convergence, not a step to replace by bisection
            if (t - s).abs() <= f64::EPSILON {
                return t;
            }
            t = 0.5 * (lo + hi);
        }
        if (t - s).abs() <= f64::EPSILON || hi - lo <= f64::EPSILON {
            return t;
        }
        s = t;
    }
    s
}

impl Ellipse {
    /// True when the straight segment from `p0` to `p1` enters the ellipse's interior.
    ///
    /// h along the segment is a quadratic in the segment parameter s ∈ [0, 1], so the test is
    /// exact: its minimum over [0, 1] is negative.
    pub fn segment_enters(&self, p0: [f64; 2], p1: [f64; 2]) -> bool {
        let (a, b) = (self.radii[0], self.radii[1]);
        // a segment whose bounding box misses the ellipse's cannot enter it (the common case
        // in a visibility graph among many obstacles: four comparisons instead of the
        // quadratic's minimum)
        let [cx, cy] = self.center;
        if p0[0].max(p1[0]) < cx - a
            || p0[0].min(p1[0]) > cx + a
            || p0[1].max(p1[1]) < cy - b
            || p0[1].min(p1[1]) > cy + b
        {
            return false;
        }
        let qx = (p0[0] - cx) / a;
        let qy = (p0[1] - cy) / b;
        let dx = (p1[0] - p0[0]) / a;
        let dy = (p1[1] - p0[1]) / b;
        // h(s) = |q + s d|² − 1
        let dd = dx * dx + dy * dy;
        let s = if dd > 0.0 {
            (-(qx * dx + qy * dy) / dd).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (ex, ey) = (qx + s * dx, qy + s * dy);
        ex * ex + ey * ey - 1.0 < 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn normalized_constraint_matches_h_sign_and_finite_differences() {
        let e = Ellipse {
            center: [12.0, 15.0],
            radii: [3.0, 1.5],
        };
        for &(x, y) in &[
            (12.0, 15.0),
            (13.0, 15.2),
            (15.0, 15.0),
            (16.5, 17.0),
            (9.1, 14.0),
        ] {
            assert_eq!(e.q(x, y) > 0.0, e.h(x, y) > 0.0, "sign at ({x}, {y})");
            let g = e.q_grad(x, y);
            let hh = e.q_hess(x, y);
            let d = 1e-6;
            let gx = (e.q(x + d, y) - e.q(x - d, y)) / (2.0 * d);
            let gy = (e.q(x, y + d) - e.q(x, y - d)) / (2.0 * d);
            assert_relative_eq!(g[0], gx, epsilon = 1e-6);
            assert_relative_eq!(g[1], gy, epsilon = 1e-6);
            let hxx = (e.q_grad(x + d, y)[0] - e.q_grad(x - d, y)[0]) / (2.0 * d);
            let hxy = (e.q_grad(x, y + d)[0] - e.q_grad(x, y - d)[0]) / (2.0 * d);
            let hyy = (e.q_grad(x, y + d)[1] - e.q_grad(x, y - d)[1]) / (2.0 * d);
            assert_relative_eq!(hh[0], hxx, epsilon = 1e-4, max_relative = 1e-5);
            assert_relative_eq!(hh[1], hxy, epsilon = 1e-4, max_relative = 1e-5);
            assert_relative_eq!(hh[2], hyy, epsilon = 1e-4, max_relative = 1e-5);
        }
        // exactly zero on the boundary
        let p = e.boundary_point(0.7);
        assert!(e.q(p[0], p[1]).abs() < 1e-12);
        // the gradient does not vanish inside (unlike ∇h): at half the semi-axis it is ~1/a
        let g = e.q_grad(13.5, 15.0);
        assert!(g[0] > 0.9 / 3.0, "{g:?}");
    }

    /// The distance from (x, y) to the ellipse's boundary by dense sampling of the angle, then
    /// a golden-section refinement between the best sample's neighbours (near the boundary
    /// the samples' spacing alone, about 1e-4 m, would over-estimate a distance of 3e-4 m by
    /// 6e-6 m).
    fn dense_distance(e: &Ellipse, x: f64, y: f64) -> f64 {
        let n = 200_000;
        let step = 2.0 * std::f64::consts::PI / n as f64;
        let dist = |th: f64| {
            let p = e.boundary_point(th);
            ((p[0] - x).powi(2) + (p[1] - y).powi(2)).sqrt()
        };
        let (mut best, mut best_th) = (f64::INFINITY, 0.0);
        for k in 0..n {
            let th = step * k as f64;
            let d = dist(th);
            if d < best {
                (best, best_th) = (d, th);
            }
        }
        let (mut lo, mut hi) = (best_th - step, best_th + step);
        let g = 0.5 * (5.0_f64.sqrt() - 1.0);
        for _ in 0..60 {
            let (t1, t2) = (hi - g * (hi - lo), lo + g * (hi - lo));
            if dist(t1) < dist(t2) {
                hi = t2;
            } else {
                lo = t1;
            }
        }
        best.min(dist(0.5 * (lo + hi)))
    }

    /// The distance from (x, y) to the ellipse's boundary, robust to rounding: 4096 samples
    /// of the angle in the centred frame, then a golden-section refinement of *every*
    /// discrete local minimum (so the right one of two nearly equal minima next to the
    /// medial axis is never missed). Exact to a few rounding errors of the coordinates.
    fn reference_distance(e: &Ellipse, x: f64, y: f64) -> f64 {
        let (px, py) = (x - e.center[0], y - e.center[1]);
        let [a, b] = e.radii;
        let dist = |th: f64| {
            let (s, c) = th.sin_cos();
            (a * c - px).hypot(b * s - py)
        };
        let n = 4096;
        let step = std::f64::consts::TAU / n as f64;
        let v: Vec<f64> = (0..n).map(|k| dist(step * k as f64)).collect();
        let g = 0.5 * (5.0_f64.sqrt() - 1.0);
        let mut best = f64::INFINITY;
        for k in 0..n {
            if v[k] > v[(k + n - 1) % n] || v[k] > v[(k + 1) % n] {
                continue;
            }
            let th = step * k as f64;
            let (mut lo, mut hi) = (th - step, th + step);
            for _ in 0..80 {
                let (t1, t2) = (hi - g * (hi - lo), lo + g * (hi - lo));
                if dist(t1) < dist(t2) {
                    hi = t2;
                } else {
                    lo = t1;
                }
            }
            best = best.min(v[k]).min(dist(0.5 * (lo + hi)));
        }
        best
    }

    /// Inside, on the major axis between the centre and the evolute's cusp, the closest point
    /// is off the axis; there the Lagrange root s̄ tends to −1 and the plain minor coordinate
    /// y1/(s̄ + 1) loses all precision next to the axis (moved from the sim crate, whose copy
    /// of the distance had the fix first).
    #[test]
    fn point_distance_is_exact_near_the_major_axis() {
        let e = Ellipse {
            center: [-5.5, -3.1],
            radii: [0.7, 2.0],
        };
        let on_axis = e.signed_distance(e.center[0], e.center[1] + 0.3).0;
        for off in [1e-6, 1e-10, 1e-13, 1e-14, 1e-15, 1e-16] {
            let (d, q) = e.signed_distance(e.center[0] + off, e.center[1] + 0.3);
            assert!(
                (d - on_axis).abs() <= off + 1e-12,
                "offset {off}: {d} vs {on_axis}"
            );
            assert!(e.h(q[0], q[1]).abs() < 1e-12, "closest point {q:?}");
        }
    }

    /// Next to the axes, inside and outside, on round and flat ellipses, the distance is
    /// exact to rounding: the cases where a Newton iteration started at Eberly's left bracket
    /// end z1 − 1 ≈ −1 stopped after one tiny step (outside beyond a vertex, and inside
    /// between the cusp and the vertex: metres wrong), and where the bisection divided by
    /// s̄ + 1 = 0 (an infinite distance within 1e-16 of the major axis); and a nearly
    /// circular case where the converged iteration restarted.
    #[test]
    fn point_distance_is_exact_next_to_the_axes() {
        // the reported cases: outside beyond the vertex, inside between cusp and vertex
        let e = Ellipse {
            center: [0.9224582951699922, -0.6915337517420355],
            radii: [2.6457552549563266, 14.747020909751887],
        };
        let d = e
            .signed_distance(e.center[0] - 5e-16, e.center[1] - 17.42)
            .0;
        assert!((d - (17.42 - 14.747020909751887)).abs() < 1e-12, "{d}");
        // the cusp is at (a² − b²)/a = 14.27 m from the centre
        let d = e.signed_distance(e.center[0] + 1e-16, e.center[1] + 14.5).0;
        assert!((d + (14.747020909751887 - 14.5)).abs() < 1e-12, "{d}");
        // nearly a circle, inside: at the root the Newton step rounded to nothing and the
        // iteration restarted by bisection from the middle of the bracket (100 steps, and
        // 1.8e-14 m off); the exact value is from 50-digit arithmetic
        let e = Ellipse {
            center: [19.627811573524966, -0.02992333667053515],
            radii: [2.6476556138972382, 2.6476559161049487],
        };
        let d = e.signed_distance(19.61988906802815, -0.10828282905287523).0;
        assert!((d + 2.568_896_938_067_833).abs() < 2e-15, "{d}");
        let mut s = 0x9e37_79b9_7f4a_7c15_u64;
        let mut uniform = |lo: f64, hi: f64| {
            // xorshift64*
            s ^= s >> 12;
            s ^= s << 25;
            s ^= s >> 27;
            let v = s.wrapping_mul(0x2545_f491_4f6c_dd1d);
            lo + (hi - lo) * ((v >> 11) as f64 / (1u64 << 53) as f64)
        };
        for case in 0..3000 {
            let a = uniform(0.1, 3.0);
            let long = (a * uniform(0.0, 1000.0_f64.ln()).exp()).min(30.0);
            let radii = if case % 2 == 0 { [a, long] } else { [long, a] };
            let e = Ellipse {
                center: [uniform(-20.0, 20.0), uniform(-20.0, 20.0)],
                radii,
            };
            let r = radii[0].max(radii[1]);
            let along = uniform(-1.5 * r, 1.5 * r);
            let off = 10f64.powf(-uniform(0.0, 17.0)) * if case % 3 == 0 { -1.0 } else { 1.0 };
            let (x, y) = if case % 4 < 2 {
                (e.center[0] + along, e.center[1] + off)
            } else {
                (e.center[0] + off, e.center[1] + along)
            };
            let (d, q) = e.signed_distance(x, y);
            let want = reference_distance(&e, x, y);
            // a few rounding errors of coordinates up to 50 m
            assert!(
                (d.abs() - want).abs() < 4e-14,
                "case {case}: {e:?} at ({x}, {y}): {d} vs {want}"
            );
            assert_eq!(d < 0.0, e.h(x, y) < 0.0, "case {case}: sign");
            assert!(((q[0] - x).hypot(q[1] - y) - d.abs()).abs() < 1e-12);
        }
    }

    #[test]
    fn circle_distance_is_exact() {
        let c = Ellipse::circle([10.0, 10.0], 2.0);
        assert_relative_eq!(c.signed_distance(13.0, 14.0).0, 3.0, epsilon = 1e-12);
        assert_relative_eq!(c.signed_distance(10.5, 10.0).0, -1.5, epsilon = 1e-12);
        assert_relative_eq!(c.signed_distance(10.0, 10.0).0, -2.0, epsilon = 1e-12);
    }

    #[test]
    fn h_gradient_and_hessian() {
        let e = Ellipse {
            center: [1.0, 2.0],
            radii: [2.0, 0.5],
        };
        assert_relative_eq!(e.h(3.0, 2.0), 0.0);
        assert_relative_eq!(e.h(1.0, 2.0), -1.0);
        let (x, y, h) = (2.3, 1.1, 1e-6);
        let g = e.grad(x, y);
        assert_relative_eq!(
            g[0],
            (e.h(x + h, y) - e.h(x - h, y)) / (2.0 * h),
            epsilon = 1e-7
        );
        assert_relative_eq!(
            g[1],
            (e.h(x, y + h) - e.h(x, y - h)) / (2.0 * h),
            epsilon = 1e-6
        );
        let hd = e.hess_diag();
        assert_relative_eq!(hd[0], 0.5);
        assert_relative_eq!(hd[1], 8.0);
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(256))]
        #[test]
        fn ellipse_distance_matches_dense_sampling(a in 0.2f64..4.0, b in 0.2f64..4.0,
                x in -8.0f64..8.0, y in -8.0f64..8.0) {
            let e = Ellipse { center: [0.5, -0.25], radii: [a, b] };
            let (d, q) = e.signed_distance(x, y);
            let dd = dense_distance(&e, x, y);
            // the refined sampling is exact to rounding
            prop_assert!((d.abs() - dd).abs() < 1e-6, "d {} dense {}", d, dd);
            prop_assert!(e.h(q[0], q[1]).abs() < 1e-9);
            prop_assert_eq!(d < 0.0, e.h(x, y) < 0.0);
        }

        #[test]
        fn segment_enters_matches_dense_sampling(a in 0.2f64..4.0, b in 0.2f64..4.0,
                rho in 0.7f64..1.3, th in 0.0f64..6.3, phi in 0.0f64..6.3,
                l0 in 0.0f64..3.0, l1 in 0.0f64..3.0) {
            // segments through a point near the boundary, in every direction
            let e = Ellipse { center: [0.5, -0.25], radii: [a, b] };
            let m = [0.5 + rho * a * th.cos(), -0.25 + rho * b * th.sin()];
            let (x0, y0) = (m[0] - l0 * phi.cos(), m[1] - l0 * phi.sin());
            let (x1, y1) = (m[0] + l1 * phi.cos(), m[1] + l1 * phi.sin());
            let hmin = (0..=4000)
                .map(|k| {
                    let s = k as f64 / 4000.0;
                    e.h(x0 + s * (x1 - x0), y0 + s * (y1 - y0))
                })
                .fold(f64::INFINITY, f64::min);
            let enters = e.segment_enters([x0, y0], [x1, y1]);
            // a sampled point well inside means it enters; one that enters dips below 0
            // somewhere, which the samples see up to the curvature over half a step
            if hmin < -1e-3 {
                prop_assert!(enters, "h {} but no entry", hmin);
            }
            if enters {
                prop_assert!(hmin < 1e-3, "entry but h >= {}", hmin);
            }
        }

        #[test]
        fn inflated_ellipse_keeps_margin(a in 0.1f64..4.0, b in 0.1f64..4.0, c in 0.0f64..1.5,
                th in 0.0f64..6.3) {
            let e = Ellipse { center: [0.0, 0.0], radii: [a, b] };
            let p = e.inflated(c).boundary_point(th);
            prop_assert!(e.signed_distance(p[0], p[1]).0 >= c - 1e-9);
        }
    }
}
