//! Certification of a planned path: the minimum hull clearance to every obstacle over the
//! whole continuous path, and the first contact, if any.
//!
//! # The path between samples
//!
//! Between samples `k` and `k + 1` the pose moves as [`model::Trajectory::sample`]
//! interpolates it: position and heading linear in time, the heading change taken the
//! short way round (`wrap_angle(ψ_{k+1} − ψ_k)`). This is a rigid motion with constant
//! linear and angular velocity about the body origin (parry2d's `NonlinearRigidMotion`
//! with `local_center = 0`).
//!
//! # The obstacles over time
//!
//! Obstacle `i` at time `t` is the shape [`model::Obstacle::at`]`(t)`: the scenario's
//! superellipse (any even p, rotated) translated to [`model::Obstacle::center_at`]`(t)`
//! (piecewise linear in t, standing before t = 0 and after its last waypoint). The pose at
//! parameter τ of interval k is paired with the obstacle at the same time
//! `t = t_k + τ·(t_{k+1} − t_k)`.
//!
//! # Exact clearance at a pose
//!
//! [`HullShape::clearance_m`] against `obstacle.at(t)`: capsule-to-shape signed distance
//! (see [`crate::obstacles`]): in closed form for p = 2 (rotated or not; for circles it
//! equals parry2d's `distance` between the capsule and the ball, checked in the tests), by
//! golden section of the convex point distance along the core segment for p > 2. It is the
//! true shape, not the conservative polygon of the rapier world.
//!
//! # No contact between samples is missed
//!
//! On an interval of the motion parametrized by `τ ∈ [0, 1]`, every point of the hull's
//! core segment moves by at most `|Δp| + |Δψ|·h` (h: half-segment), and the obstacle's
//! centre by at most `v_max·Δt` (v_max: its largest speed over the interval's times, Δt the
//! interval's duration). The signed distance from a point to a translated set is
//! 1-Lipschitz in the point and in the translation, so `c(τ)` is L-Lipschitz with
//!
//! ```text
//! L = |Δp| + |Δψ|·h + v_max·Δt
//! ```
//!
//! and, when the obstacle's velocity does not change inside the interval (no waypoint time
//! strictly inside it, and it does not straddle t = 0), with the smaller
//! `L = |Δp − Δc| + |Δψ|·h` (Δc: the centre's displacement over the interval; the relative
//! translation is then linear in τ). With the end values `c_a`, `c_b` of a sub-interval of
//! width `w`,
//!
//! ```text
//! min c ≥ (c_a + c_b − L w) / 2      (or min(c_a, c_b) when |c_a − c_b| ≥ L w)
//! ```
//!
//! Per obstacle, intervals are visited in increasing order of a cheap version of this bound
//! (`|p − c(t)| − R − h − ρ` at the samples, R = [`model::Shape::circumradius_m`], a
//! rigorous bound of the shape's circumradius, and c(t) the centre at the sample's time;
//! it is a lower bound of the clearance and L-Lipschitz too); those whose bound cannot
//! beat the best clearance found so far minus `bound_tol_m` are skipped, the rest are
//! bisected (branch and bound) until every piece is bounded within `bound_tol_m` of the
//! best value. The best piece is then polished by golden-section search, so the reported
//! clearance is a value attained on the path (an upper bound on the true minimum) and
//! *proved* to be within `bound_tol_m` of it (in practice equal to it to rounding: the
//! clearance is smooth and unimodal on the scale of one sample interval). When the result
//! is positive but smaller than `bound_tol_m`, the bound is tightened to half the
//! clearance (down to `min_tol_m`), so "no contact" is always proved, not sampled.
//!
//! What is proved rests on the exact clearance at the evaluated poses: exact to rounding
//! for p = 2; for p > 2 as accurate as the model's distance search and the golden section
//! along the segment (both converge to rounding on these convex problems; the tests check
//! them against dense boundary sampling).
//!
//! # First contact
//!
//! For an obstacle whose clearance is ≤ 0, the intervals are scanned in time order with
//! conservative advancement (`τ ← τ + c(τ)/L`, with the same L, which can never step over
//! a root) until the clearance falls to `min_tol_m`: the first contact time is never later
//! than the true one and is within `min_tol_m / L` of it.

use model::{ContactEvent, Obstacle, Shape, Trajectory, wrap_angle};

use crate::error::SimError;
use crate::obstacles::{HullShape, max_speed_between_mps, validate_obstacle};

/// Tolerances of [`certify`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CertifySettings {
    /// Proven accuracy of each obstacle's minimum clearance, m (default 1e-4).
    pub bound_tol_m: f64,
    /// Finest tolerance, used to prove a small positive clearance and to locate a contact,
    /// m (default 1e-9).
    pub min_tol_m: f64,
    /// Iteration cap of the conservative advancement per interval (default 100 000); when
    /// reached, the clearance there is below `L·1e-5` and a contact is reported.
    pub max_advance_iter: usize,
}

impl Default for CertifySettings {
    fn default() -> Self {
        Self {
            bound_tol_m: 1e-4,
            min_tol_m: 1e-9,
            max_advance_iter: 100_000,
        }
    }
}

impl CertifySettings {
    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::InvalidSettings`] naming the first bad field.
    pub fn validate(&self) -> Result<(), SimError> {
        if !(self.min_tol_m.is_finite() && self.min_tol_m > 0.0) {
            return Err(SimError::InvalidSettings {
                field: "min_tol_m",
                reason: format!("must be finite and > 0, got {}", self.min_tol_m),
            });
        }
        if !(self.bound_tol_m.is_finite() && self.bound_tol_m >= self.min_tol_m) {
            return Err(SimError::InvalidSettings {
                field: "bound_tol_m",
                reason: format!("must be finite and >= min_tol_m, got {}", self.bound_tol_m),
            });
        }
        if self.max_advance_iter == 0 {
            return Err(SimError::InvalidSettings {
                field: "max_advance_iter",
                reason: "must be >= 1".into(),
            });
        }
        Ok(())
    }
}

/// The minimum clearance between the hull and one obstacle over the path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleClearance {
    /// Index of the obstacle.
    pub obstacle: usize,
    /// Minimum signed clearance, m (≤ 0: contact).
    pub clearance_m: f64,
    /// Time at which it is attained, s.
    pub time_s: f64,
}

/// The result of [`certify`].
#[derive(Debug, Clone, PartialEq)]
pub struct Certificate {
    /// Per obstacle, in scenario order.
    pub per_obstacle: Vec<ObstacleClearance>,
    /// The smallest of them (`None` without obstacles).
    pub min_clearance: Option<ObstacleClearance>,
    /// The first contact on the path, if any.
    pub first_contact: Option<ContactEvent>,
    /// Number of exact clearance evaluations used.
    pub n_clearance_eval: usize,
}

impl Certificate {
    /// True when no obstacle is touched anywhere on the path.
    pub fn is_clear(&self) -> bool {
        self.first_contact.is_none()
    }
}

/// The sampled path with unwrapped heading.
struct Path<'a> {
    t_s: &'a [f64],
    pose: Vec<[f64; 3]>,
}

impl Path<'_> {
    fn n_intervals(&self) -> usize {
        self.pose.len().saturating_sub(1)
    }

    #[inline]
    fn pose_at(&self, k: usize, tau: f64) -> [f64; 3] {
        let a = &self.pose[k];
        if tau <= 0.0 || k + 1 >= self.pose.len() {
            return *a;
        }
        let b = &self.pose[k + 1];
        [
            a[0] + tau * (b[0] - a[0]),
            a[1] + tau * (b[1] - a[1]),
            a[2] + tau * (b[2] - a[2]),
        ]
    }

    fn time_at(&self, k: usize, tau: f64) -> f64 {
        if k + 1 >= self.t_s.len() {
            return self.t_s[k];
        }
        self.t_s[k] + tau * (self.t_s[k + 1] - self.t_s[k])
    }

    /// Bound on the displacement of any core-segment point over interval k (per unit τ).
    fn lipschitz(&self, k: usize, half_segment_m: f64) -> f64 {
        let (a, b) = (&self.pose[k], &self.pose[k + 1]);
        (b[0] - a[0]).hypot(b[1] - a[1]) + (b[2] - a[2]).abs() * half_segment_m
    }
}

/// Lower bound of an L-Lipschitz function on an interval of width w from its end values.
#[inline]
fn lipschitz_lb(ca: f64, cb: f64, lw: f64) -> f64 {
    if (ca - cb).abs() >= lw {
        ca.min(cb)
    } else {
        0.5 * (ca + cb - lw)
    }
}

struct Evaluator<'a> {
    path: &'a Path<'a>,
    hull: HullShape,
    obstacle: &'a Obstacle,
    /// The shape, when the obstacle stands still.
    fixed: Option<Shape>,
    /// Circumradius bound of the shape, m.
    r_out_m: f64,
    /// Lipschitz constant of the clearance per unit τ on each interval, m.
    lipschitz: Vec<f64>,
    n_eval: usize,
}

impl<'a> Evaluator<'a> {
    fn new(path: &'a Path<'a>, hull: HullShape, obstacle: &'a Obstacle) -> Self {
        let fixed = (!obstacle.is_moving()).then(|| obstacle.shape());
        let h = hull.half_segment_m;
        let breaks = obstacle.motion_breaks_s();
        let lipschitz = (0..path.n_intervals())
            .map(|k| {
                let l_body = path.lipschitz(k, h);
                if fixed.is_some() {
                    return l_body;
                }
                let (t0, t1) = (path.t_s[k], path.t_s[k + 1]);
                let (a, b) = (&path.pose[k], &path.pose[k + 1]);
                if breaks.iter().any(|&tb| tb > t0 && tb < t1) {
                    l_body + max_speed_between_mps(obstacle, t0, t1) * (t1 - t0)
                } else {
                    // the centre moves linearly over the interval: relative translation
                    let (c0, c1) = (obstacle.center_at(t0), obstacle.center_at(t1));
                    let (dx, dy) = (b[0] - a[0] - (c1[0] - c0[0]), b[1] - a[1] - (c1[1] - c0[1]));
                    dx.hypot(dy) + (b[2] - a[2]).abs() * h
                }
            })
            .collect();
        Self {
            path,
            hull,
            obstacle,
            fixed,
            r_out_m: obstacle.shape().circumradius_m(),
            lipschitz,
            n_eval: 0,
        }
    }

    /// The shape at time `t_s`.
    #[inline]
    fn shape_at(&self, t_s: f64) -> Shape {
        match self.fixed {
            Some(s) => s,
            None => self.obstacle.at(t_s),
        }
    }

    #[inline]
    fn c(&mut self, k: usize, tau: f64) -> f64 {
        self.n_eval += 1;
        let p = self.path.pose_at(k, tau);
        let shape = self.shape_at(self.path.time_at(k, tau));
        self.hull.clearance_m(p[0], p[1], p[2], &shape)
    }

    /// The cheap lower bound of the clearance at sample `j` (bounding circles), m.
    fn cheap(&self, j: usize) -> f64 {
        let p = &self.path.pose[j];
        let c = self.shape_at(self.path.t_s[j]).center;
        (p[0] - c[0]).hypot(p[1] - c[1])
            - self.r_out_m
            - self.hull.half_segment_m
            - self.hull.radius_m
    }
}

/// Certifies `trajectory` for a vehicle with hull `hull` among `obstacles`: the minimum
/// clearance to each obstacle over the whole continuous path and the first contact (see the
/// module docs).
///
/// ```
/// use model::{Hull, Obstacle, Trajectory};
/// use sim::{CertifySettings, HullShape, certify};
/// // a straight pass along y = 0 from x = 0 to x = 10 in 10 s, past a circle of radius 1
/// // centred at (5, 1.21): the capsule (beam 0.4 m) clears it by 1 cm between the samples
/// let tr = Trajectory {
///     t_s: vec![0.0, 10.0],
///     states: vec![[0.0, 0.0, 0.0, 1.0, 0.0, 0.0], [10.0, 0.0, 0.0, 1.0, 0.0, 0.0]],
///     controls: vec![[0.0; 3]; 2],
/// };
/// let obstacles = [Obstacle::circle([5.0, 1.21], 1.0)];
/// let hull = HullShape::from_hull(&Hull::default());
/// let cert = certify(&tr, &hull, &obstacles, &CertifySettings::default()).unwrap();
/// assert!(cert.is_clear());
/// assert!((cert.per_obstacle[0].clearance_m - 0.01).abs() < 1e-9);
/// assert!((cert.per_obstacle[0].time_s - 5.0).abs() < 1e-3);
/// ```
///
/// # Errors
/// [`SimError::InvalidTrajectory`] for an empty, non-finite or non-monotone trajectory,
/// [`SimError::InvalidSettings`] for bad settings or a bad hull,
/// [`SimError::InvalidObstacle`] for a bad obstacle.
pub fn certify(
    trajectory: &Trajectory,
    hull: &HullShape,
    obstacles: &[Obstacle],
    settings: &CertifySettings,
) -> Result<Certificate, SimError> {
    settings.validate()?;
    trajectory.check().map_err(SimError::InvalidTrajectory)?;
    if !(hull.half_segment_m.is_finite()
        && hull.radius_m.is_finite()
        && hull.half_segment_m >= 0.0
        && hull.radius_m >= 0.0)
    {
        return Err(SimError::InvalidSettings {
            field: "hull",
            reason: format!("half-segment and radius must be finite and >= 0, got {hull:?}"),
        });
    }
    for (index, o) in obstacles.iter().enumerate() {
        validate_obstacle(index, o)?;
    }
    let mut pose = Vec::with_capacity(trajectory.len());
    for (k, x) in trajectory.states.iter().enumerate() {
        let psi = match pose.last() {
            Some(prev) => {
                let prev: &[f64; 3] = prev;
                prev[2] + wrap_angle(x[2] - trajectory.states[k - 1][2])
            }
            None => x[2],
        };
        pose.push([x[0], x[1], psi]);
    }
    let path = Path {
        t_s: &trajectory.t_s,
        pose,
    };
    let mut per_obstacle = Vec::with_capacity(obstacles.len());
    let mut first_contact: Option<ContactEvent> = None;
    let mut n_eval = 0;
    for (i, e) in obstacles.iter().enumerate() {
        let mut ev = Evaluator::new(&path, *hull, e);
        let (clearance_m, k, tau) = min_clearance(&mut ev, settings);
        per_obstacle.push(ObstacleClearance {
            obstacle: i,
            clearance_m,
            time_s: path.time_at(k, tau),
        });
        if clearance_m <= 0.0
            && let Some(t) = first_contact_time(&mut ev, settings)
            && first_contact.is_none_or(|f| t < f.time_s)
        {
            first_contact = Some(ContactEvent {
                time_s: t,
                obstacle: i,
            });
        }
        n_eval += ev.n_eval;
    }
    let min_clearance = per_obstacle
        .iter()
        .copied()
        .min_by(|a, b| a.clearance_m.total_cmp(&b.clearance_m));
    Ok(Certificate {
        per_obstacle,
        min_clearance,
        first_contact,
        n_clearance_eval: n_eval,
    })
}

/// Minimum clearance to one obstacle: (value, interval, τ).
fn min_clearance(ev: &mut Evaluator<'_>, settings: &CertifySettings) -> (f64, usize, f64) {
    let path = ev.path;
    let n = path.pose.len();
    if n == 1 {
        return (ev.c(0, 0.0), 0, 0.0);
    }
    // cheap lower bound at the samples: bounding circle of the obstacle at the sample's
    // time, circumradius of the core segment
    let cheap: Vec<f64> = (0..n).map(|j| ev.cheap(j)).collect();
    let mut order: Vec<(f64, usize)> = (0..n - 1)
        .map(|k| (lipschitz_lb(cheap[k], cheap[k + 1], ev.lipschitz[k]), k))
        .collect();
    order.sort_unstable_by(|a, b| a.0.total_cmp(&b.0));
    let mut exact: Vec<f64> = vec![f64::NAN; n];
    let mut best = (f64::INFINITY, 0usize, 0.0f64);
    let mut tol = settings.bound_tol_m;
    loop {
        let mut stack: Vec<(f64, f64, f64, f64)> = Vec::new();
        for &(lb, k) in &order {
            if lb >= best.0 - tol {
                break;
            }
            for j in [k, k + 1] {
                if exact[j].is_nan() {
                    exact[j] = ev.c(j.min(n - 2), if j == n - 1 { 1.0 } else { 0.0 });
                    if exact[j] < best.0 {
                        best = if j == n - 1 {
                            (exact[j], n - 2, 1.0)
                        } else {
                            (exact[j], j, 0.0)
                        };
                    }
                }
            }
            let l = ev.lipschitz[k];
            stack.clear();
            stack.push((0.0, 1.0, exact[k], exact[k + 1]));
            while let Some((ta, tb, ca, cb)) = stack.pop() {
                let w = tb - ta;
                if lipschitz_lb(ca, cb, l * w) >= best.0 - tol || w < 1e-14 {
                    continue;
                }
                let tm = 0.5 * (ta + tb);
                let cm = ev.c(k, tm);
                if cm < best.0 {
                    best = (cm, k, tm);
                }
                stack.push((ta, tm, ca, cm));
                stack.push((tm, tb, cm, cb));
            }
        }
        // polish the best interval
        let (k, _) = (best.1, best.2);
        let (tau, c) = golden_min(0.0, 1.0, |t| ev.c(k, t));
        if c < best.0 {
            best = (c, k, tau);
        }
        // prove a small positive clearance (never "no contact" by sampling)
        if best.0 > 0.0 && best.0 <= tol && tol > settings.min_tol_m {
            tol = (0.5 * best.0).max(settings.min_tol_m);
            continue;
        }
        break;
    }
    best
}

/// (τ, f(τ)) at the minimum of f on [lo, hi] by golden-section search (ends included).
fn golden_min(lo: f64, hi: f64, mut f: impl FnMut(f64) -> f64) -> (f64, f64) {
    let mut best =
        model::golden_section(lo, hi, model::GoldenStop::Width(1e-12), true, &mut f).best();
    for t in [lo, hi] {
        let v = f(t);
        if v < best.1 {
            best = (t, v);
        }
    }
    best
}

/// First time with clearance ≤ `min_tol_m`, by conservative advancement in time order.
fn first_contact_time(ev: &mut Evaluator<'_>, settings: &CertifySettings) -> Option<f64> {
    let path = ev.path;
    let eps = settings.min_tol_m;
    if path.pose.len() == 1 {
        return (ev.c(0, 0.0) <= eps).then(|| path.t_s[0]);
    }
    for k in 0..path.n_intervals() {
        let l = ev.lipschitz[k];
        let mut tau = 0.0;
        let mut c = ev.c(k, 0.0);
        if c <= eps {
            return Some(path.time_at(k, 0.0));
        }
        let c1 = ev.c(k, 1.0);
        if lipschitz_lb(c, c1, l) > eps {
            continue;
        }
        if l <= 0.0 {
            continue;
        }
        let mut it = 0;
        loop {
            tau += c / l;
            if tau > 1.0 {
                break;
            }
            c = ev.c(k, tau);
            it += 1;
            if c <= eps || it >= settings.max_advance_iter {
                return Some(path.time_at(k, tau));
            }
        }
    }
    None
}
