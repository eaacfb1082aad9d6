//! Obstacle and hull geometry: the rapier colliders, and the exact hull–obstacle clearance.
//!
//! # Colliders (rapier world)
//!
//! Every collider contains its obstacle's shape (it is never smaller) and carries the
//! obstacle's rotation:
//!
//! - A circle (p = 2, equal semi-axes) becomes a ball: exact.
//! - Every other shape becomes a circumscribing convex `n`-gon ([`ObstaclePolygon`], `n` =
//!   [`crate::SimSettings::ellipse_vertices`]). In the scaled frame `(X, Y) = (u/a, v/b)` the
//!   shape is the unit p-ball `|X|^p + |Y|^p ≤ 1`; the polygon there is the intersection of
//!   its `n` support half-planes with the normals at the angles `α_j = 2πj/n`,
//!   `{z : n_j·z ≤ h(n_j)}`, where `h(n) = (|n_x|^r + |n_y|^r)^(1/r)`, `r = p/(p − 1)`, is
//!   the support function of the unit p-ball (the dual norm). Its vertices are the
//!   intersections of consecutive support lines, scaled by `1 + 1e-9` so that rounding can
//!   never put a boundary point outside (every support value is ≥ 1, the unit p-ball
//!   containing the unit disc, and the rounding of a vertex is ~1e-16). `diag(a, b)` maps
//!   it onto a polygon circumscribing the obstacle (an affine map keeps support lines
//!   support lines), in the obstacle's own frame; the collider is placed at the centre
//!   with the obstacle's rotation. For p = 2 this is the image of the regular `n`-gon
//!   circumscribed about the unit circle (its edges tangent to the ellipse at the
//!   parameter angles `2πj/n`).
//! - Its worst over-size (the largest distance from a point of the polygon to the shape)
//!   is attained at a vertex, since the distance to a convex set is convex along each
//!   edge; it is computed per obstacle as the largest distance from a vertex to the shape
//!   ([`ObstaclePolygon::oversize_m`]: exact for p = 2, for p > 2 the distance to the
//!   nearest boundary point that [`model::Shape::signed_distance`]'s refined search finds,
//!   never below the true distance). A rigorous a-priori bound is `(ρ − 1)·R`, with `ρ` the
//!   largest gauge of a vertex (the polygon lies inside the shape scaled by `ρ` about its
//!   centre) and `R` = [`model::Shape::circumradius_m`] ([`ObstaclePolygon::oversize_bound_m`]);
//!   for p = 2, `ρ = (1 + 1e-9)/cos(π/n)` and the over-size is at most
//!   `max(a, b)·(ρ − 1)`: 0.60 mm for a = 2 m at the default n = 128.
//! - A moving obstacle's collider is attached to a kinematic (position-based) rigid body
//!   that the world moves to [`model::Obstacle::center_at`] the world's time at every step
//!   (see [`crate::world`]).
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
//! with `d_E` the signed distance to the obstacle's shape ([`model::Shape::signed_distance`]).
//! `c > 0` is the true gap; `c ≤ 0` means contact (then `−c` measures the depth).
//!
//! For p > 2 ([`shape_segment_signed_distance_m`]) `d_E` is convex along the segment (the
//! shape is convex) and its minimum is found by golden section (to a bracket of 1e-9 of
//! the segment: the value to ~1e-18 m outside, 1e-9 m inside), each value from the model's
//! refined distance search. For an ellipse (p = 2), rotated or not, the
//! segment is taken to the ellipse's own frame (a rotation keeps distances) and the
//! minimum is found in closed form ([`segment_signed_distance_m`]): if the segment does not
//! enter E, either the segment's line misses E and the minimum is at the foot of E's
//! support point in the direction of the line (when inside the segment), or the minimum
//! is at the segment end nearest that foot (d_E is convex along a line); if the line cuts
//! E but the segment does not, at the end nearest the chord. Only a penetrating segment
//! needs an iterative search (golden section on the convex `d_E` along the segment).
//! Circles use the same closed forms with `a = b` (tests check them against parry2d's
//! `distance`).

use model::{Ellipse, Hull, Obstacle, Shape};

use crate::error::SimError;

/// Checks that an obstacle can be simulated and certified: finite centre, semi-axes > 0,
/// even exponent 2..=[`model::MAX_P`], finite rotation, finite velocity, waypoints finite
/// with strictly increasing times after t = 0.
///
/// # Errors
/// [`SimError::InvalidObstacle`] with its index, naming the bad field.
pub fn validate_obstacle(index: usize, o: &Obstacle) -> Result<(), SimError> {
    let bad = |reason: String| Err(SimError::InvalidObstacle { index, reason });
    if !o.center.iter().all(|v| v.is_finite()) {
        return bad(format!("center must be finite, got {:?}", o.center));
    }
    if !o.radii.iter().all(|v| v.is_finite() && *v > 0.0) {
        return bad(format!(
            "radii (semi-axes) must be finite and > 0, got {:?}",
            o.radii
        ));
    }
    if !(2..=model::MAX_P).contains(&o.p) || !o.p.is_multiple_of(2) {
        return bad(format!(
            "p must be even in 2..={}, got {}",
            model::MAX_P,
            o.p
        ));
    }
    if !o.rotation_deg.is_finite() {
        return bad(format!(
            "rotation_deg must be finite, got {}",
            o.rotation_deg
        ));
    }
    if let Some(v) = o.velocity {
        if !v.iter().all(|x| x.is_finite()) {
            return bad(format!("velocity must be finite, got {v:?}"));
        }
        if !o.waypoints.is_empty() {
            return bad("give either velocity or waypoints, not both".into());
        }
    }
    let mut t_prev = 0.0;
    for (k, w) in o.waypoints.iter().enumerate() {
        if !w.iter().all(|x| x.is_finite()) || w[0] <= t_prev {
            return bad(format!(
                "waypoints[{k}] must be finite with its time after the previous one's \
                 ({t_prev} s), got {w:?}"
            ));
        }
        t_prev = w[0];
    }
    Ok(())
}

/// The largest speed of the obstacle's centre over the times `[t0_s, t1_s]`, m/s.
pub fn max_speed_between_mps(o: &Obstacle, t0_s: f64, t1_s: f64) -> f64 {
    if t1_s <= 0.0 || !o.is_moving() {
        return 0.0;
    }
    if let Some(v) = o.velocity {
        return v[0].hypot(v[1]);
    }
    let mut prev = [0.0, o.center[0], o.center[1]];
    let mut vmax: f64 = 0.0;
    for w in &o.waypoints {
        // the leg [prev_t, w_t] overlaps [t0, t1]
        if w[0] > t0_s && prev[0] < t1_s {
            vmax = vmax.max((w[1] - prev[1]).hypot(w[2] - prev[2]) / (w[0] - prev[0]));
        }
        prev = *w;
    }
    vmax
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
    if let Some(d) = support_distance_m(p, u, h, s) {
        return d;
    }
    let at = |t: f64| s.signed_distance(p[0] + t * u[0], p[1] + t * u[1]).0;
    if h <= 0.0 {
        return at(0.0);
    }
    golden_min_to(-h, h, SHAPE_SEGMENT_REL_WIDTH, at)
}

/// The distance between the segment `p + t·u`, |t| ≤ h, and a p > 2 shape `s` that it
/// stays clear of ([`Shape::separation_m`], the support-function separation); `None` when
/// no separating direction is found (the segment touches or enters the shape, or is too
/// close for the search to start).
fn support_distance_m(p: [f64; 2], u: [f64; 2], h: f64, s: &Shape) -> Option<f64> {
    s.separation_m(p, u, h).map(|(d, _)| d)
}

/// Final bracket of the golden section along the segment for p > 2, relative to
/// `1 + h`: outside the shape the signed distance is smooth along the segment with
/// curvature at most 1/R_min (R_min the boundary's smallest radius of curvature), so
/// stopping at a width w leaves the value within w²/(8 R_min) of the minimum (~1e-18 m);
/// inside (a contact already) the medial axis's kinks leave it within w (~1e-9 m). Half
/// the distance evaluations of a search to rounding in the argument.
const SHAPE_SEGMENT_REL_WIDTH: f64 = 1e-9;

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
    golden_min_to(lo, hi, 1e-15, f)
}

/// [`golden_min`] stopped at a bracket `rel·(1 + max(|lo|, |hi|))` wide.
fn golden_min_to(lo: f64, hi: f64, rel: f64, f: impl Fn(f64) -> f64) -> f64 {
    let stop = model::GoldenStop::RelativeWidth { max_steps: 90, rel };
    let r = model::golden_section(lo, hi, stop, true, &f);
    r.f1.min(r.f2).min(f(lo)).min(f(hi))
}

/// The convex polygon that stands in for a non-circular obstacle in the rapier world
/// (module doc).
#[derive(Debug, Clone, PartialEq)]
pub struct ObstaclePolygon {
    /// Vertices relative to the centre in the obstacle's own frame (rotate them by the
    /// obstacle's rotation for the world, [`ObstaclePolygon::world_vertices_m`]),
    /// counter-clockwise, m.
    pub vertices_m: Vec<[f64; 2]>,
    /// Largest distance from the polygon to the shape (the over-size, attained at a
    /// vertex), m.
    pub oversize_m: f64,
    /// Largest gauge `(|X|^p + |Y|^p)^(1/p)` of a vertex: the polygon lies inside the shape
    /// scaled by this factor about its centre (dimensionless, > 1).
    pub gauge_scale: f64,
}

/// Relative inflation of the circumscribed polygon against rounding.
const POLYGON_ROUNDING_MARGIN: f64 = 1e-9;

impl ObstaclePolygon {
    /// The circumscribing `n`-gon of `shape` (see the module docs), `n ≥ 3`; the shape's
    /// centre and rotation do not matter (the vertices are in its own frame).
    pub fn circumscribing(shape: &Shape, n: usize) -> Self {
        let n = n.max(3);
        let p = shape.p.max(2);
        let pf = f64::from(p);
        let r = pf / (pf - 1.0);
        let step = std::f64::consts::TAU / n as f64;
        // unit normals and support values of the unit p-ball
        let normals: Vec<([f64; 2], f64)> = (0..n)
            .map(|j| {
                let (s, c) = (step * j as f64).sin_cos();
                let h = if p == 2 {
                    1.0
                } else {
                    let m = c.abs().max(s.abs());
                    m * ((c.abs() / m).powf(r) + (s.abs() / m).powf(r)).powf(1.0 / r)
                };
                ([c, s], h)
            })
            .collect();
        let [a, b] = shape.radii;
        let local = Shape {
            center: [0.0, 0.0],
            rotation_rad: 0.0,
            ..*shape
        };
        let mut gauge_scale: f64 = 0.0;
        let vertices_m: Vec<[f64; 2]> = (0..n)
            .map(|j| {
                let ([c0, s0], h0) = normals[j];
                let ([c1, s1], h1) = normals[(j + 1) % n];
                let det = c0 * s1 - s0 * c1;
                let (x, y) = if p == 2 {
                    // the regular n-gon's vertex, in closed form
                    let (s, c) = ((j as f64 + 0.5) * step).sin_cos();
                    let k = 1.0 / (0.5 * step).cos();
                    (k * c, k * s)
                } else {
                    ((h0 * s1 - h1 * s0) / det, (c0 * h1 - c1 * h0) / det)
                };
                let (x, y) = (
                    (1.0 + POLYGON_ROUNDING_MARGIN) * x,
                    (1.0 + POLYGON_ROUNDING_MARGIN) * y,
                );
                gauge_scale = gauge_scale.max(unit_gauge(x, y, p));
                [a * x, b * y]
            })
            .collect();
        let oversize_m = vertices_m
            .iter()
            .map(|v| local.signed_distance(v[0], v[1]).0)
            .fold(0.0, f64::max);
        Self {
            vertices_m,
            oversize_m,
            gauge_scale,
        }
    }

    /// The vertices in the world for the obstacle placed as `shape` (its centre and
    /// rotation), m.
    pub fn world_vertices_m(&self, shape: &Shape) -> Vec<[f64; 2]> {
        self.vertices_m
            .iter()
            .map(|v| shape.to_world(v[0], v[1]))
            .collect()
    }

    /// The rigorous bound `(ρ − 1)·R` on the over-size of this polygon for `shape`, m: ρ
    /// its [`gauge_scale`](Self::gauge_scale), R the shape's circumradius bound.
    pub fn oversize_bound_m(&self, shape: &Shape) -> f64 {
        (self.gauge_scale - 1.0).max(0.0) * shape.circumradius_m()
    }

    /// The a-priori bound `max(a, b)·((1 + 1e-9)/cos(π/n) − 1)` on the over-size of the
    /// `n`-gon of an ellipse (p = 2) with semi-axes `radii`, m.
    pub fn ellipse_oversize_bound_m(radii: [f64; 2], n: usize) -> f64 {
        let n = n.max(3) as f64;
        radii[0].max(radii[1])
            * ((1.0 + POLYGON_ROUNDING_MARGIN) / (std::f64::consts::PI / n).cos() - 1.0)
    }
}

/// The gauge `(|x|^p + |y|^p)^(1/p)` of the unit p-ball, without overflow.
fn unit_gauge(x: f64, y: f64, p: u32) -> f64 {
    let m = x.abs().max(y.abs());
    if m == 0.0 {
        return 0.0;
    }
    let k = p as i32;
    m * ((x / m).powi(k) + (y / m).powi(k)).powf(1.0 / f64::from(p))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The support-function distance of a segment clear of a p > 2 shape is found (the
    /// search starts on the positive arc) and equals the golden-section search along the
    /// segment of the exact point distance, for near and far segments in every direction.
    #[test]
    fn support_distance_matches_the_point_distance_search() {
        let mut seed = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = |lo: f64, hi: f64| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
        };
        let mut found = 0;
        for case in 0..400 {
            let s = Shape {
                center: [uniform(-5.0, 5.0), uniform(-5.0, 5.0)],
                radii: [uniform(0.3, 12.0), uniform(0.3, 3.0)],
                p: [4, 6, 8, 12][case % 4],
                rotation_rad: uniform(-3.2, 3.2),
            };
            // a segment whose nearest point is `gap` outside the boundary point at `phi`
            let phi = uniform(0.0, std::f64::consts::TAU);
            let gap = 10f64.powf(uniform(-2.0, 0.5));
            let b = s.boundary_point(phi);
            let (dx, dy) = (b[0] - s.center[0], b[1] - s.center[1]);
            let r = dx.hypot(dy);
            let p = [b[0] + gap * dx / r, b[1] + gap * dy / r];
            let th = uniform(0.0, std::f64::consts::TAU);
            let u = [th.cos(), th.sin()];
            let h = uniform(0.0, 0.6);
            let slow = golden_min_to(-h, h, 1e-12, |t| {
                s.signed_distance(p[0] + t * u[0], p[1] + t * u[1]).0
            });
            if slow <= 1e-3 {
                continue;
            }
            let fast = support_distance_m(p, u, h, &s);
            let fast = fast.unwrap_or_else(|| panic!("case {case}: no separation found, {slow}"));
            assert!(fast <= slow + 1e-9, "case {case}: {fast} above {slow}");
            assert!(fast >= slow - 1e-9, "case {case}: {fast} below {slow}");
            found += 1;
        }
        // (about half the segments, of random direction, cut into the shape)
        assert!(found > 150, "{found} separated cases");
        // a segment through the shape has no separating direction
        let s = Shape {
            center: [0.0, 0.0],
            radii: [2.0, 1.0],
            p: 4,
            rotation_rad: 0.3,
        };
        assert!(support_distance_m([0.0, 0.0], [1.0, 0.0], 0.5, &s).is_none());
    }
}
