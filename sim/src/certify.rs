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
//! # Exact clearance at a pose
//!
//! [`HullShape::clearance_m`]: capsule-to-ellipse signed distance in closed form (see
//! [`crate::obstacles`]); for circles it equals parry2d's `distance` between the capsule and
//! the ball (checked in the tests); for ellipses it is exact, not the conservative polygon
//! of the rapier world.
//!
//! # No contact between samples is missed
//!
//! On an interval of the motion parametrized by `τ ∈ [0, 1]`, every point of the hull's
//! core segment moves by at most `L = |Δp| + |Δψ|·h` (h: half-segment), and the clearance is
//! 1-Lipschitz in that displacement, so `c(τ)` is L-Lipschitz. With the end values `c_a`,
//! `c_b` of a sub-interval of width `w`,
//!
//! ```text
//! min c ≥ (c_a + c_b − L w) / 2      (or min(c_a, c_b) when |c_a − c_b| ≥ L w)
//! ```
//!
//! Per obstacle, intervals are visited in increasing order of a cheap version of this bound
//! (bounding circle of the ellipse); those whose bound cannot beat the best clearance found
//! so far minus `bound_tol_m` are skipped, the rest are bisected (branch and bound) until
//! every piece is bounded within `bound_tol_m` of the best value. The best piece is then
//! polished by golden-section search, so the reported clearance is a value attained on the
//! path (an upper bound on the true minimum) and *proved* to be within `bound_tol_m` of it
//! (in practice equal to it to rounding: the clearance is smooth and unimodal on the scale
//! of one sample interval). When the result is positive but smaller than `bound_tol_m`, the
//! bound is tightened to half the clearance (down to `min_tol_m`), so "no contact" is
//! always proved, not sampled.
//!
//! # First contact
//!
//! For an obstacle whose clearance is ≤ 0, the intervals are scanned in time order with
//! conservative advancement (`τ ← τ + c(τ)/L`, which can never step over a root) until the
//! clearance falls to `min_tol_m`: the first contact time is never later than the true one
//! and is within `min_tol_m / L` of it.

use model::{ContactEvent, Ellipse, Obstacle, Trajectory, wrap_angle};

use crate::error::SimError;
use crate::obstacles::HullShape;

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
    obstacle: Ellipse,
    n_eval: usize,
}

impl Evaluator<'_> {
    #[inline]
    fn c(&mut self, k: usize, tau: f64) -> f64 {
        self.n_eval += 1;
        let p = self.path.pose_at(k, tau);
        self.hull.clearance_m(
            p[0],
            p[1],
            p[2],
            &model::Shape::ellipse(self.obstacle.center, self.obstacle.radii),
        )
    }
}

/// Certifies `trajectory` for a vehicle with hull `hull` among `obstacles`: the minimum
/// clearance to each obstacle over the whole continuous path and the first contact (see the
/// module docs).
///
/// ```
/// use model::{Ellipse, Hull, Trajectory};
/// use sim::{CertifySettings, HullShape, certify};
/// // a straight pass along y = 0 from x = 0 to x = 10 in 10 s, past a circle of radius 1
/// // centred at (5, 1.21): the capsule (beam 0.4 m) clears it by 1 cm between the samples
/// let tr = Trajectory {
///     t_s: vec![0.0, 10.0],
///     states: vec![[0.0, 0.0, 0.0, 1.0, 0.0, 0.0], [10.0, 0.0, 0.0, 1.0, 0.0, 0.0]],
///     controls: vec![[0.0; 3]; 2],
/// };
/// let obstacles = [Ellipse::circle([5.0, 1.21], 1.0)];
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
        let e = crate::obstacles::legacy_ellipse(o);
        let ok = e.center.iter().chain(e.radii.iter()).all(|v| v.is_finite())
            && e.radii[0] > 0.0
            && e.radii[1] > 0.0;
        if !ok {
            return Err(SimError::InvalidObstacle {
                index,
                reason: format!("centre and semi-axes must be finite, semi-axes > 0, got {e:?}"),
            });
        }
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
        let mut ev = Evaluator {
            path: &path,
            hull: *hull,
            obstacle: crate::obstacles::legacy_ellipse(e),
            n_eval: 0,
        };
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
    let h = ev.hull.half_segment_m;
    // cheap lower bound at the samples: bounding circle of the obstacle, circumradius of the
    // core segment
    let e = ev.obstacle;
    let r_out = e.radii[0].max(e.radii[1]);
    let cheap: Vec<f64> = path
        .pose
        .iter()
        .map(|p| (p[0] - e.center[0]).hypot(p[1] - e.center[1]) - r_out - h - ev.hull.radius_m)
        .collect();
    let mut order: Vec<(f64, usize)> = (0..n - 1)
        .map(|k| {
            (
                lipschitz_lb(cheap[k], cheap[k + 1], path.lipschitz(k, h)),
                k,
            )
        })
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
            let l = path.lipschitz(k, h);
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
    let h = ev.hull.half_segment_m;
    let eps = settings.min_tol_m;
    if path.pose.len() == 1 {
        return (ev.c(0, 0.0) <= eps).then(|| path.t_s[0]);
    }
    for k in 0..path.n_intervals() {
        let l = path.lipschitz(k, h);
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
