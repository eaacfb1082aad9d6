//! A P-criterion obstacle at one instant: a rotated superellipse (paper eq. 4).
//!
//! ```text
//! (u, v) = R(−θ)·((x, y) − c)        the point in the obstacle's own frame
//! X = u/a,  Y = v/b
//! h = X^p + Y^p − 1                  h ≥ 0 outside (allowed), h < 0 inside
//! ```
//!
//! p is even (so X^p = |X|^p is smooth): p = 2 is an ellipse, p = 4, 6, 8 approach the
//! rectangle 2a × 2b. Every p ≥ 2 gives a convex shape, symmetric about both of its axes.
//!
//! # The constraint the planner uses
//!
//! h's gradient vanishes at the centre and grows like |X|^(p−1), so its linearization deep
//! inside (a start through an obstacle) or far outside is uninformative. The planner uses
//! the smoothed gauge instead,
//!
//! ```text
//! q = (X^p + Y^p + ε^p)^(1/p) − (1 + ε^p)^(1/p)          ε = Q_EPS
//! ```
//!
//! which has h's zero set and sign, is homogeneous of degree one (its gradient has nearly
//! constant size everywhere but within ε of the centre), and is exactly the ellipse's
//! normalized form for p = 2.
//!
//! # Distance
//!
//! p = 2 uses the ellipse's exact distance (Eberly) in the obstacle's frame. For p > 2 there
//! is no closed form: the closest boundary point lies in the point's own quadrant (reflecting
//! a boundary point across an axis of the shape into that quadrant never moves it farther),
//! the quadrant's boundary is sampled at [`DISTANCE_SAMPLES`] polar angles of the scaled
//! frame, and every discrete local minimum of the squared distance is refined by golden
//! section on its two neighbouring intervals to the width of rounding. The tests check the
//! result against dense boundary sampling.

use std::f64::consts::FRAC_PI_2;

use super::ellipse::{Ellipse, Q_EPS};
use crate::golden::{GoldenStop, golden_section};

/// Largest exponent p of the P-criterion a scenario may give (even, 2..=`MAX_P`). Beyond 12
/// the shape is within 6 % of its rectangle's corner (2^(−1/p) of the diagonal), and the
/// corner's curvature radius (about p^(−1) of the semi-axes) makes the planner's
/// constraint as stiff as a corner.
pub const MAX_P: u32 = 12;

/// Samples of a quadrant's boundary in the distance search for p > 2.
pub const DISTANCE_SAMPLES: usize = 96;

/// A superellipse placed in the world: centre (m), semi-axes (m) along its own axes, even
/// exponent p and rotation θ (rad, counter-clockwise from the world's x axis to the
/// obstacle's first axis).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shape {
    /// Centre `[x_m, y_m]`.
    pub center: [f64; 2],
    /// Semi-axes `[a_m, b_m]` along the obstacle's own axes.
    pub radii: [f64; 2],
    /// Even exponent p ≥ 2 of the P-criterion.
    pub p: u32,
    /// Rotation θ of the obstacle's first axis from the world's x axis, rad.
    pub rotation_rad: f64,
}

impl Shape {
    /// An axis-aligned ellipse.
    pub fn ellipse(center: [f64; 2], radii: [f64; 2]) -> Self {
        Self {
            center,
            radii,
            p: 2,
            rotation_rad: 0.0,
        }
    }

    /// The axis-aligned ellipse with this centre and semi-axes (exact for p = 2, θ = 0).
    fn as_ellipse(&self) -> Ellipse {
        Ellipse {
            center: self.center,
            radii: self.radii,
        }
    }

    /// True for p = 2 and no rotation: the ellipse's closed forms apply as they are.
    #[inline]
    fn is_plain_ellipse(&self) -> bool {
        self.p == 2 && self.rotation_rad == 0.0
    }

    /// True when the shape is a circle (p = 2, equal semi-axes): rotation does not matter.
    pub fn is_circle(&self) -> bool {
        self.p == 2 && self.as_ellipse().is_circle()
    }

    /// (cos θ, sin θ).
    #[inline]
    fn rot(&self) -> (f64, f64) {
        if self.rotation_rad == 0.0 {
            (1.0, 0.0)
        } else {
            let (s, c) = self.rotation_rad.sin_cos();
            (c, s)
        }
    }

    /// The point in the obstacle's frame, (u, v), m.
    #[inline]
    pub fn to_local(&self, x: f64, y: f64) -> [f64; 2] {
        let (c, s) = self.rot();
        let (dx, dy) = (x - self.center[0], y - self.center[1]);
        [c * dx + s * dy, -s * dx + c * dy]
    }

    /// A point of the obstacle's frame in the world, m.
    #[inline]
    pub fn to_world(&self, u: f64, v: f64) -> [f64; 2] {
        let (c, s) = self.rot();
        [
            self.center[0] + c * u - s * v,
            self.center[1] + s * u + c * v,
        ]
    }

    /// A vector of the obstacle's frame in the world.
    #[inline]
    fn vec_to_world(&self, g: [f64; 2]) -> [f64; 2] {
        let (c, s) = self.rot();
        [c * g[0] - s * g[1], s * g[0] + c * g[1]]
    }

    /// The P-criterion h(x, y) = X^p + Y^p − 1 (dimensionless, paper eq. 4).
    #[inline]
    pub fn h(&self, x: f64, y: f64) -> f64 {
        if self.is_plain_ellipse() {
            return self.as_ellipse().h(x, y);
        }
        let [u, v] = self.to_local(x, y);
        let p = self.p as i32;
        (u / self.radii[0]).powi(p) + (v / self.radii[1]).powi(p) - 1.0
    }

    /// The gauge (X^p + Y^p + e^p)^(1/p) and its normalized coordinates (X/S, Y/S), computed
    /// without overflow for any p ≤ [`MAX_P`].
    #[inline]
    fn gauge(&self, xs: f64, ys: f64, e: f64) -> (f64, f64, f64) {
        let p = self.p as i32;
        let m = xs.abs().max(ys.abs()).max(e);
        if m == 0.0 {
            return (0.0, 0.0, 0.0);
        }
        let (x1, y1, e1) = (xs / m, ys / m, e / m);
        let s = m * (x1.powi(p) + y1.powi(p) + e1.powi(p)).powf(1.0 / self.p as f64);
        (s, xs / s, ys / s)
    }

    /// Normalized constraint q = (X^p + Y^p + ε^p)^(1/p) − (1 + ε^p)^(1/p) (dimensionless,
    /// ε = [`Q_EPS`]): h's zero set and sign with a gradient of nearly constant size. For
    /// p = 2 it is [`Ellipse::q`].
    #[inline]
    pub fn q(&self, x: f64, y: f64) -> f64 {
        if self.is_plain_ellipse() {
            return self.as_ellipse().q(x, y);
        }
        let [u, v] = self.to_local(x, y);
        let (s, _, _) = self.gauge(u / self.radii[0], v / self.radii[1], Q_EPS);
        s - self.gauge(1.0, 0.0, Q_EPS).0
    }

    /// Gradient (∂q/∂x, ∂q/∂y) of [`q`](Self::q), 1/m.
    #[inline]
    pub fn q_grad(&self, x: f64, y: f64) -> [f64; 2] {
        if self.is_plain_ellipse() {
            return self.as_ellipse().q_grad(x, y);
        }
        let [a, b] = self.radii;
        let [u, v] = self.to_local(x, y);
        let (_, xn, yn) = self.gauge(u / a, v / b, Q_EPS);
        let k = self.p as i32 - 1;
        self.vec_to_world([xn.powi(k) / a, yn.powi(k) / b])
    }

    /// Hessian (∂²q/∂x², ∂²q/∂x∂y, ∂²q/∂y²) of [`q`](Self::q), 1/m²; positive
    /// semidefinite (q is convex: a gauge of a convex set).
    #[inline]
    pub fn q_hess(&self, x: f64, y: f64) -> [f64; 3] {
        if self.is_plain_ellipse() {
            return self.as_ellipse().q_hess(x, y);
        }
        let [a, b] = self.radii;
        let [u, v] = self.to_local(x, y);
        let (s, xn, yn) = self.gauge(u / a, v / b, Q_EPS);
        let p = self.p as i32;
        let pm1 = (self.p - 1) as f64;
        // in the scaled frame (X, Y)
        let hxx = pm1 / s * (xn.powi(p - 2) - xn.powi(2 * p - 2));
        let hyy = pm1 / s * (yn.powi(p - 2) - yn.powi(2 * p - 2));
        let hxy = -pm1 / s * xn.powi(p - 1) * yn.powi(p - 1);
        // to the local frame (u, v): divide by the semi-axes
        let (luu, luv, lvv) = (hxx / (a * a), hxy / (a * b), hyy / (b * b));
        // to the world frame: R · H · Rᵀ
        let (c, sn) = self.rot();
        let xx = c * c * luu - 2.0 * c * sn * luv + sn * sn * lvv;
        let xy = c * sn * (luu - lvv) + (c * c - sn * sn) * luv;
        let yy = sn * sn * luu + 2.0 * c * sn * luv + c * c * lvv;
        [xx, xy, yy]
    }

    /// Signed Euclidean distance (m) from the point to the boundary: positive outside,
    /// negative inside, and the closest boundary point. Exact to rounding for p = 2 (the
    /// ellipse's distance in the obstacle's frame), a refined search for p > 2 (module doc).
    pub fn signed_distance(&self, x: f64, y: f64) -> (f64, [f64; 2]) {
        if self.is_plain_ellipse() || self.is_circle() {
            return self.as_ellipse().signed_distance(x, y);
        }
        let [u, v] = self.to_local(x, y);
        let (d, [qu, qv]) = if self.p == 2 {
            Ellipse {
                center: [0.0, 0.0],
                radii: self.radii,
            }
            .signed_distance(u, v)
        } else {
            // outside: the support-function separation of the point (a segment of length
            // 0), its closest point along the best direction; inside (or too close for that
            // search): the quadrant search
            if let Some((d, n)) = self.separation_m([x, y], [1.0, 0.0], 0.0) {
                return (d, [x - d * n[0], y - d * n[1]]);
            }
            self.superellipse_distance(u, v)
        };
        (d, self.to_world(qu, qv))
    }

    /// The boundary point of the first quadrant at polar angle φ ∈ [0, π/2] of the scaled
    /// frame, in the local frame.
    #[inline]
    fn quadrant_point(&self, phi: f64) -> [f64; 2] {
        let (s, c) = phi.sin_cos();
        let (c, s) = (c.max(0.0), s.max(0.0));
        let p = self.p as i32;
        let n = (c.powi(p) + s.powi(p)).powf(1.0 / self.p as f64);
        [self.radii[0] * c / n, self.radii[1] * s / n]
    }

    /// [`signed_distance`](Self::signed_distance) for p > 2 in the local frame.
    fn superellipse_distance(&self, u: f64, v: f64) -> (f64, [f64; 2]) {
        let (x0, y0) = (u.abs(), v.abs());
        let d2 = |phi: f64| {
            let [bx, by] = self.quadrant_point(phi);
            (bx - x0).powi(2) + (by - y0).powi(2)
        };
        let n = DISTANCE_SAMPLES;
        let step = FRAC_PI_2 / n as f64;
        let vals: Vec<f64> = (0..=n).map(|k| d2(step * k as f64)).collect();
        let (mut best, mut best_phi) = (f64::INFINITY, 0.0);
        for k in 0..=n {
            let left = if k == 0 { f64::INFINITY } else { vals[k - 1] };
            let right = if k == n { f64::INFINITY } else { vals[k + 1] };
            if vals[k] > left || vals[k] > right {
                continue;
            }
            let lo = step * k.saturating_sub(1) as f64;
            let hi = (step * (k + 1) as f64).min(FRAC_PI_2);
            let (phi, val) = golden_section(lo, hi, GoldenStop::Steps(80), true, d2).best();
            let (phi, val) = if vals[k] < val {
                (step * k as f64, vals[k])
            } else {
                (phi, val)
            };
            if val < best {
                (best, best_phi) = (val, phi);
            }
        }
        let [bx, by] = self.quadrant_point(best_phi);
        let q = [
            bx.copysign(if u == 0.0 { 1.0 } else { u }),
            by.copysign(if v == 0.0 { 1.0 } else { v }),
        ];
        let p = self.p as i32;
        let inside = (u / self.radii[0]).powi(p) + (v / self.radii[1]).powi(p) < 1.0;
        let d = best.max(0.0).sqrt();
        (if inside { -d } else { d }, q)
    }

    /// The distance between the segment `p + t·u` (|t| ≤ h, `u` a unit vector) and this shape
    /// when the segment stays clear of it, and the unit direction n that separates them best
    /// (from the shape towards the segment); `None` when no separating direction is found (the
    /// segment touches or enters the shape, or is too close for the search to start).
    ///
    /// For a direction n, `g(n) = min_{x ∈ segment} n·x − max_{y ∈ shape} n·y` separates the
    /// two along n: every g(n) is a lower bound of their distance, and the largest is the
    /// distance (convex sets; the dual of the closest-pair problem). Both terms have closed
    /// forms: the segment's is `n·p − h |n·u|`, the shape's its support function
    /// `n·c + ‖(a m_u, b m_v)‖_q` (m = R(−θ) n, q = p/(p − 1) the dual exponent of the
    /// P-criterion's norm). g is −h_K(n) for the convex K = shape − segment, so every set
    /// {n : g(n) ≥ t}, t > 0, is an arc of the circle: g is unimodal where it is positive, and
    /// a search that keeps its best point (with g > 0) and compares every new point against it
    /// cannot lose the maximum. The search starts at the shape's outward normal through the
    /// segment point of smallest gauge, brackets by doubling steps, and narrows the bracket by
    /// golden-section steps to 1e-12 rad. A few hundred closed-form evaluations instead of
    /// tens of thousands of point-to-shape searches; whatever the search returns is a lower
    /// bound of the distance (so the certifier's bounds stay valid), and at its end the
    /// maximum to rounding.
    pub fn separation_m(&self, p: [f64; 2], u: [f64; 2], h: f64) -> Option<(f64, [f64; 2])> {
        let s = self;
        let [a, b] = s.radii;
        let pe = f64::from(s.p);
        let q = pe / (pe - 1.0);
        let (sn, cs) = s.rotation_rad.sin_cos();
        let (dx, dy) = (p[0] - s.center[0], p[1] - s.center[1]);
        let g = |th: f64| {
            let (ny, nx) = th.sin_cos();
            let seg = dx * nx + dy * ny - h * (u[0] * nx + u[1] * ny).abs();
            let (mu, mv) = (
                (a * (cs * nx + sn * ny)).abs(),
                (b * (-sn * nx + cs * ny)).abs(),
            );
            let m = mu.max(mv);
            let support = if m > 0.0 {
                m * ((mu / m).powf(q) + (mv / m).powf(q)).powf(1.0 / q)
            } else {
                0.0
            };
            seg - support
        };
        // the start: the outward normal of the gauge's level set through the segment point
        // of smallest gauge (the gauge is convex along the segment)
        let gauge_at = |t: f64| {
            let l = s.to_local(p[0] + t * u[0], p[1] + t * u[1]);
            let (x, y) = ((l[0] / a).abs(), (l[1] / b).abs());
            let m = x.max(y);
            if m > 0.0 {
                m * ((x / m).powi(s.p as i32) + (y / m).powi(s.p as i32)).powf(1.0 / pe)
            } else {
                0.0
            }
        };
        let t0 = if h > 0.0 {
            let r = golden_section(-h, h, GoldenStop::Steps(40), true, gauge_at);
            let (t, v) = r.best();
            [(-h, gauge_at(-h)), (h, gauge_at(h))]
                .into_iter()
                .fold((t, v), |best, c| if c.1 < best.1 { c } else { best })
                .0
        } else {
            0.0
        };
        let l = s.to_local(p[0] + t0 * u[0], p[1] + t0 * u[1]);
        let k = s.p as i32 - 1;
        let (gu, gv) = ((l[0] / a).powi(k) / a, (l[1] / b).powi(k) / b);
        let (gx, gy) = (cs * gu - sn * gv, sn * gu + cs * gv);
        if !(gx.is_finite() && gy.is_finite()) || (gx == 0.0 && gy == 0.0) {
            return None;
        }
        let mut best = (gy.atan2(gx), 0.0);
        best.1 = g(best.0);
        if best.1.is_nan() || best.1 <= 0.0 {
            return None;
        }
        // bracket: step away from the best point, doubling, on the side where g grows
        let mut step = 1e-3;
        let (lo_v, hi_v) = (g(best.0 - step), g(best.0 + step));
        let (mut lo, mut hi);
        if lo_v <= best.1 && hi_v <= best.1 {
            (lo, hi) = (best.0 - step, best.0 + step);
        } else {
            let dir = if hi_v > lo_v { 1.0 } else { -1.0 };
            let mut prev = best.0 - dir * step;
            loop {
                let x = best.0 + dir * step;
                let v = g(x);
                if v > best.1 && step < std::f64::consts::PI {
                    prev = best.0;
                    best = (x, v);
                    step *= 2.0;
                } else {
                    (lo, hi) = if dir > 0.0 { (prev, x) } else { (x, prev) };
                    break;
                }
            }
        }
        // narrow by golden-section steps into the larger side of the best point
        const SHRINK: f64 = 0.381_966_011_250_105_1;
        for _ in 0..200 {
            if hi - lo <= 1e-12 {
                break;
            }
            let x = if hi - best.0 > best.0 - lo {
                best.0 + SHRINK * (hi - best.0)
            } else {
                best.0 - SHRINK * (best.0 - lo)
            };
            let v = g(x);
            if v > best.1 {
                if x > best.0 {
                    lo = best.0;
                } else {
                    hi = best.0;
                }
                best = (x, v);
            } else if x > best.0 {
                hi = x;
            } else {
                lo = x;
            }
        }
        let (ny, nx) = best.0.sin_cos();
        Some((best.1, [nx, ny]))
    }

    /// A shape with the same centre, exponent and rotation that contains every point within
    /// `margin_m` of this one (so a point kept outside it keeps a disc of radius `margin_m`
    /// clear of this shape). For p = 2 it is [`Ellipse::inflated`]; for p > 2 the semi-axes
    /// grown by the margin, scaled by the largest gauge of the offset curve at 4096 points of
    /// a quadrant (plus a relative 1e-6 for the gaps between them). Containing the offset
    /// curve, the convex shape contains the whole offset region.
    pub fn inflated(&self, margin_m: f64) -> Self {
        if self.p == 2 {
            let e = self.as_ellipse().inflated(margin_m);
            return Self {
                radii: e.radii,
                ..*self
            };
        }
        let [a, b] = self.radii;
        let (a1, b1) = (a + margin_m, b + margin_m);
        if margin_m <= 0.0 {
            return Self {
                radii: [a1, b1],
                ..*self
            };
        }
        let grown = Self {
            radii: [a1, b1],
            center: [0.0, 0.0],
            rotation_rad: 0.0,
            ..*self
        };
        let n = 4096;
        let k = self.p as i32 - 1;
        let mut rho: f64 = 0.0;
        for j in 0..=n {
            let [bx, by] = self.quadrant_point(FRAC_PI_2 * j as f64 / n as f64);
            let (nx, ny) = ((bx / a).powi(k) / a, (by / b).powi(k) / b);
            let nn = nx.hypot(ny);
            let (qx, qy) = (bx + margin_m * nx / nn, by + margin_m * ny / nn);
            rho = rho.max(grown.gauge(qx / a1, qy / b1, 0.0).0);
        }
        let rho = rho * (1.0 + 1e-6);
        Self {
            radii: [rho * a1, rho * b1],
            ..*self
        }
    }

    /// True when the straight segment from `p0` to `p1` enters the interior. Exact for
    /// p = 2 (a quadratic); for p > 2 the gauge, convex along the segment, is minimized by
    /// golden section.
    pub fn segment_enters(&self, p0: [f64; 2], p1: [f64; 2]) -> bool {
        if self.is_plain_ellipse() {
            return self.as_ellipse().segment_enters(p0, p1);
        }
        let r = self.circumradius_m();
        let [cx, cy] = self.center;
        if p0[0].max(p1[0]) < cx - r
            || p0[0].min(p1[0]) > cx + r
            || p0[1].max(p1[1]) < cy - r
            || p0[1].min(p1[1]) > cy + r
        {
            return false;
        }
        let l0 = self.to_local(p0[0], p0[1]);
        let l1 = self.to_local(p1[0], p1[1]);
        if self.p == 2 {
            return Ellipse {
                center: [0.0, 0.0],
                radii: self.radii,
            }
            .segment_enters(l0, l1);
        }
        let local = Self {
            center: [0.0, 0.0],
            rotation_rad: 0.0,
            ..*self
        };
        let g = |s: f64| {
            let u = l0[0] + s * (l1[0] - l0[0]);
            let v = l0[1] + s * (l1[1] - l0[1]);
            local.gauge(u / self.radii[0], v / self.radii[1], 0.0).0
        };
        let (_, gmin) = golden_section(0.0, 1.0, GoldenStop::Steps(80), true, g).best();
        gmin.min(g(0.0)).min(g(1.0)) < 1.0
    }

    /// The boundary point at polar angle `phi_rad` of the scaled frame (the parameter angle
    /// of an ellipse for p = 2).
    pub fn boundary_point(&self, phi_rad: f64) -> [f64; 2] {
        let (s, c) = phi_rad.sin_cos();
        let p = self.p as i32;
        let n = if self.p == 2 {
            1.0
        } else {
            (c.powi(p) + s.powi(p)).powf(1.0 / self.p as f64)
        };
        let (u, v) = (self.radii[0] * c / n, self.radii[1] * s / n);
        if self.rotation_rad == 0.0 {
            [self.center[0] + u, self.center[1] + v]
        } else {
            self.to_world(u, v)
        }
    }

    /// The point `scale` times as far from the centre as the boundary point at polar angle
    /// `phi_rad` (outside the shape for `scale` > 1: it is star-shaped about its centre).
    pub fn scaled_boundary_point(&self, phi_rad: f64, scale: f64) -> [f64; 2] {
        let (s, c) = phi_rad.sin_cos();
        let (u, v) = if self.p == 2 {
            (scale * self.radii[0] * c, scale * self.radii[1] * s)
        } else {
            let p = self.p as i32;
            let n = (c.powi(p) + s.powi(p)).powf(1.0 / self.p as f64);
            (scale * self.radii[0] * c / n, scale * self.radii[1] * s / n)
        };
        if self.rotation_rad == 0.0 {
            [self.center[0] + u, self.center[1] + v]
        } else {
            self.to_world(u, v)
        }
    }

    /// `n` boundary points, counter-clockwise, for drawing (a closed outline without the
    /// repeated first point).
    pub fn outline(&self, n: usize) -> Vec<[f64; 2]> {
        (0..n)
            .map(|k| self.boundary_point(std::f64::consts::TAU * k as f64 / n as f64))
            .collect()
    }

    /// An upper bound of the distance from the centre to the farthest boundary point, m:
    /// max(a, b) for p = 2; for p > 2 the smaller of √(a² + b²) and max(a, b)·2^(1/2 − 1/p)
    /// (|B(φ)|² = (a² cos² φ + b² sin² φ) / (cos^p φ + sin^p φ)^(2/p), numerator at most
    /// max(a, b)², denominator at least 2^(2/p − 1)).
    pub fn circumradius_m(&self) -> f64 {
        let [a, b] = self.radii;
        if self.p == 2 {
            return a.max(b);
        }
        a.hypot(b)
            .min(a.max(b) * 2f64.powf(0.5 - 1.0 / self.p as f64))
    }

    /// Half-widths (m) of the world-axis-aligned box around the shape: exact for p = 2, the
    /// box of the rotated rectangle 2a × 2b for p > 2.
    pub fn half_extents_m(&self) -> [f64; 2] {
        let [a, b] = self.radii;
        let (c, s) = self.rot();
        if self.p == 2 {
            [(a * c).hypot(b * s), (a * s).hypot(b * c)]
        } else {
            [a * c.abs() + b * s.abs(), a * s.abs() + b * c.abs()]
        }
    }
}
