//! Obstacle and hull geometry: the rapier colliders, and the exact hull–obstacle clearance.
//!
//! # Colliders (rapier world)
//!
//! - A circle becomes a ball: exact.
//! - A non-circular ellipse `(x/a)² + (y/b)² ≤ 1` becomes the convex polygon circumscribed
//!   about it: the image under `diag(a, b)` of the regular `n`-gon circumscribed about the
//!   unit circle (its edges are tangent to the ellipse at the angles `2πj/n`), scaled by
//!   `1 + 1e-9` so that rounding can never put a boundary point of the ellipse outside.
//!   It contains the ellipse, so it is never smaller; its worst over-size (the largest
//!   distance from the polygon to the ellipse, attained at a vertex since the distance to a
//!   convex set is convex along each edge) is at most `max(a, b)·(1/cos(π/n) − 1)` and is
//!   computed exactly per obstacle ([`EllipsePolygon::oversize_m`]): 0.60 mm for a = 2 m
//!   at the default n = 128.
//!
//! # Exact clearance (certification)
//!
//! The hull is a capsule: the segment `p + s·(cos ψ, sin ψ)`, `|s| ≤ h`, dilated by the
//! radius ρ. Its signed clearance to an obstacle E is
//!
//! ```text
//! c = min_{|s| ≤ h} d_E(p + s·e_ψ) − ρ
//! ```
//!
//! with `d_E` the exact signed distance to the ellipse ([`model::Ellipse::signed_distance`]).
//! `c > 0` is the true gap; `c ≤ 0` means contact (then `−c` measures the depth). The
//! minimum is found in closed form ([`segment_signed_distance_m`]): if the segment does not
//! enter E, either the segment's line misses E and the minimum is at the foot of E's
//! support point in the direction of the line (when inside the segment), or the minimum
//! is at the segment end nearest that foot (d_E is convex along a line); if the line cuts
//! E but the segment does not, at the end nearest the chord. Only a penetrating segment
//! needs an iterative search (golden section on the convex `d_E` along the segment).
//! Circles use the same closed forms with `a = b` (tests check them against parry2d's
//! `distance`).

use model::{Ellipse, Hull, Obstacle, Shape};

/// The obstacle as an axis-aligned ellipse at t = 0 (only exact for those).
pub(crate) fn legacy_ellipse(o: &Obstacle) -> Ellipse {
    Ellipse {
        center: o.center,
        radii: o.radii,
    }
}

/// The hull as a capsule: core segment of half-length `half_segment_m` along the surge
/// axis, centred on the body origin, dilated by `radius_m`. Both zero: a point vehicle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HullShape {
    /// Half-length of the core segment, m.
    pub half_segment_m: f64,
    /// Capsule radius (half the beam), m.
    pub radius_m: f64,
}

impl HullShape {
    /// The capsule of a scenario hull (`length_m` overall, `width_m` beam).
    pub fn from_hull(hull: &Hull) -> Self {
        Self {
            half_segment_m: hull.capsule_half_segment_m(),
            radius_m: hull.capsule_radius_m(),
        }
    }

    /// Distance from the body origin to the farthest hull point, m.
    pub fn circumradius_m(&self) -> f64 {
        self.half_segment_m + self.radius_m
    }

    /// Signed clearance to `obstacle` at pose `(x_m, y_m, psi_rad)` (see the module docs), m.
    #[inline]
    pub fn clearance_m(&self, x_m: f64, y_m: f64, psi_rad: f64, obstacle: &Shape) -> f64 {
        let (s, c) = psi_rad.sin_cos();
        shape_segment_signed_distance_m([x_m, y_m], [c, s], self.half_segment_m, obstacle)
            - self.radius_m
    }
}

/// The exact hull clearances (m) of a scenario's vehicle to each of its obstacles, at a
/// time (s, where moving obstacles are then) and a state: the closure a tracker takes as
/// its clearance.
pub fn clearances_of(sc: &model::Scenario) -> impl Fn(f64, &model::State) -> Vec<f64> + use<> {
    let hull = HullShape::from_hull(&sc.hull);
    let obstacles = sc.obstacles.clone();
    move |t_s: f64, x: &model::State| -> Vec<f64> {
        obstacles
            .iter()
            .map(|e| hull.clearance_m(x[0], x[1], x[2], &e.at(t_s)))
            .collect()
    }
}

/// `min_{|s| ≤ h} d_S(p + s·u)` for a unit vector `u`: the signed distance from the
/// segment to the shape, m. An ellipse (p = 2), rotated or not, is handled in its own
/// frame by the closed forms of [`segment_signed_distance_m`] (a rotation keeps distances);
/// for p > 2 the signed distance to the convex shape is convex along the segment, and its
/// minimum is found by golden section to rounding.
pub fn shape_segment_signed_distance_m(p: [f64; 2], u: [f64; 2], h: f64, s: &Shape) -> f64 {
    if s.p == 2 {
        if s.rotation_rad == 0.0 {
            let e = Ellipse {
                center: s.center,
                radii: s.radii,
            };
            return segment_signed_distance_m(p, u, h, &e);
        }
        let e = Ellipse {
            center: [0.0, 0.0],
            radii: s.radii,
        };
        let pl = s.to_local(p[0], p[1]);
        let (sn, cs) = s.rotation_rad.sin_cos();
        let ul = [cs * u[0] + sn * u[1], -sn * u[0] + cs * u[1]];
        return segment_signed_distance_m(pl, ul, h, &e);
    }
    let at = |t: f64| s.signed_distance(p[0] + t * u[0], p[1] + t * u[1]).0;
    if h <= 0.0 {
        return at(0.0);
    }
    golden_min(-h, h, at)
}

/// `min_{|s| ≤ h} d_E(p + s·u)` for a unit vector `u`: the signed distance from the
/// segment to the ellipse (exact; see the module docs), m.
pub fn segment_signed_distance_m(p: [f64; 2], u: [f64; 2], h: f64, e: &Ellipse) -> f64 {
    let c = e.center;
    let (dx, dy) = (p[0] - c[0], p[1] - c[1]);
    if h <= 0.0 {
        return e.signed_distance(p[0], p[1]).0;
    }
    if e.is_circle() {
        let r = e.radii[0];
        let s = (-(dx * u[0] + dy * u[1])).clamp(-h, h);
        return (dx + s * u[0]).hypot(dy + s * u[1]) - r;
    }
    let (a, b) = (e.radii[0], e.radii[1]);
    let (a2, b2) = (a * a, b * b);
    // H(s) = A s² + 2 B s + C = h_E(p + s u)
    let aa = u[0] * u[0] / a2 + u[1] * u[1] / b2;
    let bb = dx * u[0] / a2 + dy * u[1] / b2;
    let cc = dx * dx / a2 + dy * dy / b2 - 1.0;
    let s_h = (-bb / aa).clamp(-h, h);
    let h_min = (aa * s_h + 2.0 * bb) * s_h + cc;
    let at = |s: f64| e.signed_distance(p[0] + s * u[0], p[1] + s * u[1]).0;
    if h_min < 0.0 {
        // the segment enters the ellipse: d_E is convex along the segment
        return golden_min(-h, h, at);
    }
    // unit normal of the line, pointing from the centre towards the line
    let (mut nx, mut ny) = (-u[1], u[0]);
    if nx * dx + ny * dy < 0.0 {
        nx = -nx;
        ny = -ny;
    }
    let support = (a2 * nx * nx + b2 * ny * ny).sqrt();
    let line_d = nx * dx + ny * dy - support;
    if line_d > 0.0 {
        // closest point of E to the line: the support point in direction n
        let ex = c[0] + a2 * nx / support;
        let ey = c[1] + b2 * ny / support;
        let s_star = (ex - p[0]) * u[0] + (ey - p[1]) * u[1];
        if s_star.abs() <= h {
            return line_d;
        }
        return at(s_star.clamp(-h, h));
    }
    // the line cuts E, the segment does not: the end nearest the chord
    at(s_h)
}

/// Minimum of a convex function on `[lo, hi]` by golden-section search (to rounding).
fn golden_min(lo: f64, hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    let stop = model::GoldenStop::RelativeWidth {
        max_steps: 90,
        rel: 1e-15,
    };
    let r = model::golden_section(lo, hi, stop, true, &f);
    r.f1.min(r.f2).min(f(lo)).min(f(hi))
}

/// The convex polygon that stands in for a non-circular ellipse in the rapier world.
#[derive(Debug, Clone, PartialEq)]
pub struct EllipsePolygon {
    /// Vertices relative to the ellipse centre, counter-clockwise, m.
    pub vertices_m: Vec<[f64; 2]>,
    /// Largest distance from the polygon to the ellipse (the over-size), m.
    pub oversize_m: f64,
}

/// Relative inflation of the circumscribed polygon against rounding.
const POLYGON_ROUNDING_MARGIN: f64 = 1e-9;

impl EllipsePolygon {
    /// The circumscribed `n`-gon of `e` (see the module docs), `n ≥ 3`.
    pub fn circumscribed(e: &Ellipse, n: usize) -> Self {
        let n = n.max(3);
        let step = 2.0 * std::f64::consts::PI / n as f64;
        let scale = (1.0 + POLYGON_ROUNDING_MARGIN) / (0.5 * step).cos();
        let vertices_m: Vec<[f64; 2]> = (0..n)
            .map(|j| {
                let th = (j as f64 + 0.5) * step;
                let (s, c) = th.sin_cos();
                [scale * e.radii[0] * c, scale * e.radii[1] * s]
            })
            .collect();
        let oversize_m = vertices_m
            .iter()
            .map(|v| e.signed_distance(e.center[0] + v[0], e.center[1] + v[1]).0)
            .fold(0.0, f64::max);
        Self {
            vertices_m,
            oversize_m,
        }
    }

    /// The a-priori bound `max(a, b)·((1 + 1e-9)/cos(π/n) − 1)` on the over-size, m.
    pub fn oversize_bound_m(e: &Ellipse, n: usize) -> f64 {
        let n = n.max(3) as f64;
        e.radii[0].max(e.radii[1])
            * ((1.0 + POLYGON_ROUNDING_MARGIN) / (std::f64::consts::PI / n).cos() - 1.0)
    }
}
