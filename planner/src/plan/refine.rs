//! Adaptive mesh refinement (`planner.mesh = "adaptive"`): the ph method of Patterson,
//! Hager and Rao (2014, *A ph mesh refinement method for optimal control*, Optim. Control
//! Appl. Meth. 36(4)) on the ODE error estimate of [`mesh_error`](crate::gpm::mesh_error).
//!
//! From the plan on its fixed mesh, round after round:
//!
//! 1. [`MeshRefiner::next`]: every segment k whose estimate e_k exceeds the tolerance ε needs
//!    P_k = ⌈log(e_k / ε) / log n_k⌉ more points (the estimate of a smooth solution falls
//!    like n_k^−P with P more points, their eq. 31). When n_k + P_k fits
//!    [`REFINE_POINTS`] it gets them (p: raise the degree); otherwise the degree does not
//!    resolve the segment (a kink where a constraint becomes active, a thrust that switches)
//!    and it is split (h): at the switch of a control when its nodes run from one bound to
//!    the other, else into B = max(2, ⌈(n_k + P_k) / n_min⌉) equal segments of
//!    n_min = [`REFINE_POINTS`]`.start()` points (their eq. 32). Segments within ε keep
//!    theirs (no coarsening).
//! 2. The plan is solved again on the new mesh (every safe round it needs) from the
//!    continuous solution before, with the path points of its last round carried over to
//!    the same times.
//!
//! It ends when every e_k ≤ ε ([`RefinementEnd::Met`]), after [`MESH_ROUNDS_MAX`]
//! re-solves, when the mesh would pass [`model::MAX_NODES`] points, when a re-solve fails
//! (the plan before is kept) or at the plan's time limit. The plan reports what happened
//! ([`Refinement`]); only a successful solve is ever the plan.

use std::time::{Duration, Instant};

use model::{MeshKind, Scenario};

use super::resolve::{plan_time_limit, planning_thrust_bounds, resolve};
use super::rounds::{RoundsStart, SAFE_ROUNDS_MAX, rounds_from};
use super::{Plan, PlanOptions, PlanStatus, WarmStart};
use crate::error::PlannerError;
use crate::gpm::{ContinuousSolution, Mesh, PathPoint};
use crate::guess::Guess;

/// Re-solves of the refinement at most (after the plan on the fixed mesh).
pub const MESH_ROUNDS_MAX: usize = 12;

/// LG points of a refined segment: splits give segments of the smallest, a segment gets
/// more points up to the largest (the sizes Patterson, Hager and Rao use, 3..=10, shifted
/// up by one: a segment of 4 points still interpolates a cubic state).
pub const REFINE_POINTS: std::ops::RangeInclusive<usize> = 4..=14;

/// The degree raise aims at the tolerance divided by this (the n^−P decay the rule assumes
/// is the best case: measured on the paper scenario's joint plan, one more point took a
/// segment of 10 to 12 points down 2-3x, not 10x).
const TARGET_MARGIN: f64 = 10.0;

/// A control's normalized value (0 at its lower bound, 1 at its upper) counts as at a bound
/// within this much of it, for the switch detection of [`refine_mesh`].
const AT_BOUND: f64 = 0.02;

/// A split at a switch closer than this fraction of the segment to either end splits the
/// segment equally instead (no slivers).
const SPLIT_END_FRACTION: f64 = 0.05;

/// One solve of the refinement: the plan on the fixed mesh, then each re-solve.
#[derive(Debug, Clone, PartialEq)]
pub struct MeshRound {
    /// LG points of the mesh.
    pub nodes: usize,
    /// Segments of the mesh.
    pub segments: usize,
    /// How the plan on it ended.
    pub status: PlanStatus,
    /// Solver iterations of the plan on it (its safe rounds included).
    pub iterations: usize,
    /// Its largest ODE error estimate (NaN when it could not be computed).
    pub max_ode_error: f64,
}

impl MeshRound {
    fn of(p: &Plan) -> Self {
        Self {
            nodes: p.nodes,
            segments: p.segments,
            status: p.status,
            iterations: p.iterations,
            max_ode_error: p.max_ode_error,
        }
    }
}

/// Why the refinement stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RefinementEnd {
    /// Every segment's estimate is within the tolerance.
    Met,
    /// [`MESH_ROUNDS_MAX`] re-solves were done.
    Rounds,
    /// The next mesh would pass [`model::MAX_NODES`] LG points.
    NodeLimit,
    /// A re-solve did not succeed; the plan is the one before.
    SolveFailed,
    /// The plan's time limit came.
    TimeLimit,
    /// The estimate could not be computed (a non-finite number).
    NoEstimate,
    /// The refined plan was refused (a multistart's acceptance test: the certifier); the
    /// plan is the one on the mesh before the refinement.
    Rejected,
}

impl RefinementEnd {
    /// The name in reports: `met`, `rounds`, `node_limit`, `solve_failed`, `time_limit`,
    /// `no_estimate`, `rejected`.
    pub fn as_str(self) -> &'static str {
        match self {
            RefinementEnd::Met => "met",
            RefinementEnd::Rounds => "rounds",
            RefinementEnd::NodeLimit => "node_limit",
            RefinementEnd::SolveFailed => "solve_failed",
            RefinementEnd::TimeLimit => "time_limit",
            RefinementEnd::NoEstimate => "no_estimate",
            RefinementEnd::Rejected => "rejected",
        }
    }
}

/// What the adaptive mesh did for a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct Refinement {
    /// The tolerance aimed at (`planner.mesh_tol`).
    pub tol: f64,
    /// Every solve: the fixed mesh's plan first, then the re-solves (a failed last one
    /// included).
    pub rounds: Vec<MeshRound>,
    /// Why it stopped.
    pub end: RefinementEnd,
}

impl Refinement {
    /// Re-solves on refined meshes (the summary's `mesh_rounds`).
    pub fn resolves(&self) -> usize {
        self.rounds.len().saturating_sub(1)
    }
}

/// The plan `p` of `opts` refined when the mesh is adaptive and `p` succeeded (module
/// docs), in what is left of the plan's time limit after `p.solve_time_s`; `p` itself
/// otherwise. The refined plan's `solve_time_s` and `iterations` include `p`'s and every
/// re-solve's.
///
/// # Errors
/// [`PlannerError::InvalidInput`] for a tolerance outside (0, 0.1]; otherwise as the
/// planning of a re-solve.
pub(crate) fn refine_if_adaptive(
    sc: &Scenario,
    opts: &PlanOptions,
    p: Plan,
) -> Result<Plan, PlannerError> {
    if opts.mesh_kind.unwrap_or(sc.planner.mesh) != MeshKind::Adaptive || !p.status.is_success() {
        return Ok(p);
    }
    let tol = opts.mesh_tol.unwrap_or(sc.planner.mesh_tol);
    if !(tol > 0.0 && tol <= 0.1) {
        return Err(PlannerError::invalid(
            "mesh_tol",
            format!("must be in (0, 0.1], got {tol}"),
        ));
    }
    let t_start = Instant::now();
    let spent = Duration::try_from_secs_f64(p.solve_time_s).unwrap_or(Duration::MAX);
    let deadline = t_start + plan_time_limit(sc, opts).saturating_sub(spent);
    refine(sc, opts, p, tol, deadline, t_start)
}

fn refine(
    sc: &Scenario,
    opts: &PlanOptions,
    first: Plan,
    tol: f64,
    deadline: Instant,
    t_start: Instant,
) -> Result<Plan, PlannerError> {
    let spent_s = first.solve_time_s;
    let (u_lb, u_ub) = planning_thrust_bounds(sc, first.formulation);
    let mut refiner = MeshRefiner::new(tol, &u_lb, &u_ub);
    let mut rounds = vec![MeshRound::of(&first)];
    let mut iterations = first.iterations;
    let mut plan = first;
    let end = loop {
        if plan.segment_ode_errors.is_empty() || !plan.max_ode_error.is_finite() {
            break RefinementEnd::NoEstimate;
        }
        if plan.max_ode_error <= tol {
            break RefinementEnd::Met;
        }
        if rounds.len() > MESH_ROUNDS_MAX {
            break RefinementEnd::Rounds;
        }
        let Some(mesh) = refiner.next(&plan.solution, &plan.segment_ode_errors) else {
            break RefinementEnd::NodeLimit;
        };
        if Instant::now() >= deadline {
            break RefinementEnd::TimeLimit;
        }
        let path_points = carried_path_points(&plan, &mesh);
        let o = PlanOptions {
            mesh: Some(mesh),
            ..opts.clone()
        };
        let r = resolve(sc, &o)?;
        let start = RoundsStart {
            g: Guess {
                trajectory: plan.solution.sample(20 * plan.nodes + 1),
                tf_s: plan.tf_s,
                label: plan.guess.clone(),
            },
            warm_start: WarmStart::Refinement { nodes: plan.nodes },
            earlier_iterations: 0,
            path_points,
        };
        let next = rounds_from(sc, &r, &start, SAFE_ROUNDS_MAX, deadline, t_start)?;
        rounds.push(MeshRound::of(&next));
        iterations += next.iterations;
        if !next.status.is_success() {
            break if Instant::now() >= deadline {
                RefinementEnd::TimeLimit
            } else {
                RefinementEnd::SolveFailed
            };
        }
        // the re-solve is the plan now; what it says of its start is the mesh before
        let fallback_from = plan.fallback_from;
        let guess = std::mem::take(&mut plan.guess);
        plan = Plan {
            guess,
            fallback_from,
            ..next
        };
    };
    plan.warm_start_iterations += iterations - plan.iterations;
    plan.iterations = iterations;
    plan.solve_time_s = spent_s + t_start.elapsed().as_secs_f64();
    plan.refinement = Some(Refinement { tol, rounds, end });
    Ok(plan)
}

/// The path points of `p`'s last round at the same times on `mesh`.
fn carried_path_points(p: &Plan, mesh: &Mesh) -> Vec<PathPoint> {
    let old = p.solution.mesh();
    p.path_points
        .iter()
        .map(|pt| {
            let t = old.time_s(p.tf_s, pt.segment, pt.tau);
            let (segment, tau) = mesh.locate(t, p.tf_s);
            PathPoint {
                segment,
                tau,
                obstacle: pt.obstacle.clone(),
            }
        })
        .collect()
}

/// The mesh refinement of an adaptive plan's rounds ([`Refinement`], module docs): it remembers which segments
/// it gave more points, so that one of them still above the tolerance on the next round is
/// split instead (the raise did not resolve it: the solution is not smooth there).
#[derive(Debug, Clone)]
pub struct MeshRefiner {
    tol: f64,
    u_lb: Vec<f64>,
    u_ub: Vec<f64>,
    /// The segments [b_k, b_{k+1}] (fractions of tf) raised by the last refinement.
    raised: Vec<[f64; 2]>,
}

impl MeshRefiner {
    /// A refiner aiming at the ODE error `tol` for a plan with these control bounds (the
    /// switch detection).
    pub fn new(tol: f64, u_lb: &[f64], u_ub: &[f64]) -> Self {
        Self {
            tol,
            u_lb: u_lb.to_vec(),
            u_ub: u_ub.to_vec(),
            raised: Vec::new(),
        }
    }

    /// The refined mesh of a solution whose segments have the ODE error estimates `errors`;
    /// `None` when no segment exceeds the tolerance or the mesh would pass
    /// [`model::MAX_NODES`] LG points.
    pub fn next(&mut self, sol: &ContinuousSolution, errors: &[f64]) -> Option<Mesh> {
        let mesh = sol.mesh();
        let breaks = mesh.breaks();
        let (n_min, n_max) = (*REFINE_POINTS.start(), *REFINE_POINTS.end());
        let mut points = Vec::new();
        let mut new_breaks = vec![0.0];
        let mut raised = Vec::new();
        for (k, (&n, &e)) in mesh.points().iter().zip(errors).enumerate() {
            let (b0, b1) = (breaks[k], breaks[k + 1]);
            if e <= self.tol {
                points.push(n);
                new_breaks.push(b1);
                continue;
            }
            // P more points to bring n^-P (e/tol) below 1/10; a segment of 1 point counts
            // as 2
            let p = ((TARGET_MARGIN * e / self.tol).ln() / (n.max(2) as f64).ln())
                .ceil()
                .max(1.0) as usize;
            let raised_before = self.raised.contains(&[b0, b1]);
            if n + p <= n_max && !raised_before {
                points.push(n + p);
                new_breaks.push(b1);
                raised.push([b0, b1]);
                continue;
            }
            let cut = switch_fraction(sol, k, &self.u_lb, &self.u_ub);
            let pieces = if cut.is_some() {
                2
            } else {
                (n + p).div_ceil(n_max).max(2)
            };
            let each = (n + p).div_ceil(pieces).clamp(n_min, n_max);
            for j in 1..=pieces {
                points.push(each);
                new_breaks.push(match (j, cut) {
                    (j, _) if j == pieces => b1,
                    (_, Some(f)) => b0 + f * (b1 - b0),
                    (j, None) => b0 + (b1 - b0) * j as f64 / pieces as f64,
                });
            }
        }
        if points.len() == mesh.segments() && points == mesh.points()
            || points.iter().sum::<usize>() > model::MAX_NODES
        {
            return None;
        }
        if let Some(last) = new_breaks.last_mut() {
            *last = 1.0;
        }
        let refined = Mesh::with_breaks(points, new_breaks).ok()?;
        self.raised = raised;
        Some(refined)
    }
}

/// Where in segment `k` (a fraction of its width, away from its ends) a control's LG-point
/// values run from one bound to the other: the first crossing of the middle of the bounds
/// between two neighbouring LG points, interpolated linearly, of the first control that is
/// at both bounds in the segment; `None` when no control is.
fn switch_fraction(sol: &ContinuousSolution, k: usize, u_lb: &[f64], u_ub: &[f64]) -> Option<f64> {
    let first = sol.mesh().first(k);
    let n = sol.mesh().points()[k];
    let (t0, t1) = (sol.seg_bounds_s[k], sol.seg_bounds_s[k + 1]);
    for j in 0..u_lb.len().min(u_ub.len()) {
        let range = u_ub[j] - u_lb[j];
        if range <= 0.0 {
            continue;
        }
        let v: Vec<f64> = (first..first + n)
            .map(|i| (sol.node_u[i][j] - u_lb[j]) / range)
            .collect();
        let low = v.iter().any(|&x| x <= AT_BOUND);
        let high = v.iter().any(|&x| x >= 1.0 - AT_BOUND);
        if !(low && high) {
            continue;
        }
        for i in 0..n - 1 {
            let (a, b) = (v[i] - 0.5, v[i + 1] - 0.5);
            if a * b <= 0.0 && (a - b).abs() > 0.0 {
                let s = a / (a - b);
                let (ta, tb) = (sol.node_t_s[first + i], sol.node_t_s[first + i + 1]);
                let f = (ta + s * (tb - ta) - t0) / (t1 - t0);
                if (SPLIT_END_FRACTION..=1.0 - SPLIT_END_FRACTION).contains(&f) {
                    return Some(f);
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gpm::NodeValues;

    /// A solution on `mesh` (tf = 10 s) with one state and one control u(t) in [−1, 1].
    fn solution(mesh: &Mesh, u: impl Fn(f64) -> f64) -> ContinuousSolution {
        let tf = 10.0;
        let b = mesh.bounds_s(tf);
        let mut seg_states = Vec::new();
        let mut seg_controls = Vec::new();
        for (k, &n) in mesh.points().iter().enumerate() {
            let basis = crate::gpm::LgBasis::new(n);
            let times: Vec<f64> = basis.support[1..]
                .iter()
                .map(|&tau| mesh.time_s(tf, k, tau))
                .collect();
            seg_states.push(vec![vec![b[k]]; n + 1]);
            seg_controls.push(times.iter().map(|&t| vec![u(t)]).collect());
        }
        let v = NodeValues {
            tf_s: tf,
            seg_states,
            seg_controls,
            x_final: vec![tf],
        };
        ContinuousSolution::on_mesh(&v, mesh.clone())
    }

    fn refiner() -> MeshRefiner {
        MeshRefiner::new(1e-6, &[-1.0], &[1.0])
    }

    #[test]
    fn segments_within_the_tolerance_keep_their_points_and_others_get_more() {
        let mesh = Mesh::split(30, 3).unwrap();
        let sol = solution(&mesh, |t| (0.1 * t).sin());
        let mut r = refiner();
        assert!(r.next(&sol, &[1e-7, 1e-7, 1e-7]).is_none(), "nothing to do");
        let m = r.next(&sol, &[1e-7, 1e-5, 1e-7]).expect("refined");
        // 10 points, e/tol = 10: 10^-P · 100 <= 1 with the margin of 10 gives P = 2
        assert_eq!(m.points(), &[10, 12, 10]);
        let b = m.breaks();
        assert_eq!(b.len(), 4);
        assert!((b[1] - 1.0 / 3.0).abs() < 1e-15 && (b[2] - 2.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn a_raised_segment_still_above_the_tolerance_is_split() {
        let mesh = Mesh::split(30, 3).unwrap();
        let sol = solution(&mesh, |t| (0.1 * t).sin());
        let mut r = refiner();
        let m1 = r.next(&sol, &[1e-7, 1e-5, 1e-7]).expect("raised");
        let sol1 = solution(&m1, |t| (0.1 * t).sin());
        let m2 = r.next(&sol1, &[1e-7, 1e-5, 1e-7]).expect("split");
        assert_eq!(m2.segments(), 4, "{:?}", m2.points());
        let b = m2.breaks();
        // the middle third cut in two equal halves; 12 points needing P = 2 more share the
        // 14 between them
        assert!((b[2] - 0.5).abs() < 1e-12, "{b:?}");
        assert_eq!(&m2.points()[1..3], &[7, 7]);
    }

    #[test]
    fn a_segment_that_needs_more_than_the_largest_size_is_split_at_a_control_switch() {
        let mesh = Mesh::new(vec![14]).unwrap();
        // bang-bang: +1 until t = 3.7 s, then −1
        let sol = solution(&mesh, |t| if t < 3.7 { 1.0 } else { -1.0 });
        let m = refiner().next(&sol, &[1e-2]).expect("split");
        assert_eq!(m.segments(), 2);
        let cut = m.breaks()[1] * 10.0;
        // between the two LG points around the switch
        let times = sol.node_t_s.clone();
        let after = times.iter().position(|&t| t >= 3.7).unwrap();
        assert!(
            times[after - 1] < cut && cut < times[after],
            "cut at {cut} s, LG points {times:?}"
        );
        // a smooth control is split equally instead
        let smooth = solution(&mesh, |t| (0.1 * t).sin());
        let m = refiner().next(&smooth, &[1e-2]).expect("split");
        assert!(m.segments() >= 2);
        let b = m.breaks();
        let w = b[1] - b[0];
        assert!(
            b.windows(2).all(|p| (p[1] - p[0] - w).abs() < 1e-12),
            "{b:?}"
        );
    }

    #[test]
    fn no_mesh_beyond_the_node_limit() {
        let mesh = Mesh::split(400, 40).unwrap();
        let sol = solution(&mesh, |t| (0.1 * t).sin());
        let mut errors = vec![1e-7; 40];
        errors[7] = 1e-3;
        assert!(refiner().next(&sol, &errors).is_none());
    }

    #[test]
    fn carried_path_points_keep_their_times() {
        let old = Mesh::split(30, 3).unwrap();
        let new = Mesh::with_breaks(
            vec![10, 6, 6, 10],
            vec![0.0, 1.0 / 3.0, 0.5, 2.0 / 3.0, 1.0],
        )
        .unwrap();
        let tf = 10.0;
        for (seg, tau) in [(0, 0.3), (1, -0.5), (1, 0.5), (2, 0.9)] {
            let t = old.time_s(tf, seg, tau);
            let (k, s) = new.locate(t, tf);
            assert!((new.time_s(tf, k, s) - t).abs() < 1e-12, "{seg} {tau}");
        }
    }
}
