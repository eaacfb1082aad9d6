//! Planning a scenario end to end. [`plan()`] runs these stages in order:
//!
//! 1. Resolve (`resolve.rs`): the options over the scenario's defaults (objective,
//!    formulation, mesh by [`Mesh::for_nodes`](crate::gpm::Mesh::for_nodes), the solver
//!    (`planner.solver`, [`PlanOptions::solver`]) with its settings by [`sqp_settings_from`]
//!    and [`ipm_settings_from`], the clearance reserved for the vehicle) and the initial
//!    guess (linear, spline or a file).
//! 2. Earlier stage (`stages.rs`): a cheaper plan whose solution is the guess of the plan's
//!    own solve ([`Plan::warm_start`]): with an energy term on at least 4×
//!    `intermediate_nodes` points, the plan on `intermediate_nodes` points (the mesh
//!    sequence); otherwise, or when that fails, the coarse plan on one segment of
//!    `coarse_nodes` points (with an energy term or from the linear guess).
//! 3. Rounds (`rounds.rs`): a transcription (`setup.rs`: the obstacles inflated, the GPM on
//!    the mesh, path points, the initial point from the guess or from the round before), a
//!    solve by the plan's solver ([`solve_nlp`], `solve.rs`: the SQP or the interior-point
//!    method, in the time the plan has left), the continuous solution and the proof of its
//!    clearance (`clearance.rs`);
//!    in the safe formulation round after round until the path is proved clear (below).
//! 4. Fallback (safe formulation, linear guess): a plan that does not succeed within half
//!    the time limit, or whose coarse stage cannot clear its path, is planned again from the
//!    spline guess ([`Plan::fallback_from`]).
//!
//! 5. Refinement (`refine.rs`, `planner.mesh = "adaptive"`): a successful plan's mesh is
//!    refined where its ODE error estimate exceeds `planner.mesh_tol` and the plan solved
//!    again by steps 1 and 3 from the one before, until the estimate meets it
//!    ([`Refinement`]).
//!
//! An earlier stage is itself planned by steps 1-3, on its own fewer points.
//!
//! Clearance is measured from the vehicle's reference point: the signed Euclidean distance
//! to each obstacle minus the radius the formulation reserves for the vehicle (the hull's
//! circumradius in the safe formulation, 0 for the paper's point vehicle). The exact
//! hull-shape certification is the sim crate's job.
//!
//! Safe formulation: each obstacle is replaced by an ellipse that contains all points within
//! c = circumradius + margin of it ([`model::Ellipse::inflated`]), enforced at the LG points.
//! After each solve the clearance of the continuous state polynomial is proved
//! ([`crate::clearance::scan`]: a Lipschitz branch and bound with a Chebyshev bound of the
//! path's speed). Where the path comes closer than c to an obstacle, the next round adds the
//! obstacle constraint at those points of the polynomial and on both sides of them
//! ([`crate::gpm::PathPoint`], an exchange method for "clear at every t") and re-solves warm,
//! at most [`SAFE_ROUNDS_MAX`] solves in all. A plan is `converged` or `acceptable` only when
//! the proof shows the clearance (to [`SAFE_TOL_M`]); otherwise it ends
//! [`PlanStatus::Unsafe`]. From the linear guess the coarse stage runs its own rounds, so its
//! path does not squeeze through a gap too narrow for the hull; from the spline guess a
//! coarse path that is not clear at once is dropped for the spline itself.
//!
//! `planner.time_limit_s` bounds the whole plan (every stage, round and fallback).

mod clearance;
mod refine;
mod resolve;
mod rounds;
mod setup;
mod solve;
mod stages;

use std::path::PathBuf;
use std::time::Instant;

use model::{Formulation, MeshKind, Scenario, SolverKind, Trajectory};

use crate::error::PlannerError;
use crate::gpm::{ContinuousSolution, Costates, Mesh, PathPoint};
use crate::guess::Guess;
use crate::sqp::{IterRecord, SqpSettings, SqpStats, SqpStatus};

pub use clearance::{PATH_POINT_EXTRA_M, PROOF_TOL_M, SAFE_TOL_M};
pub(crate) use refine::refine_if_adaptive;
pub use refine::{
    MESH_ROUNDS_MAX, MeshRefiner, MeshRound, REFINE_POINTS, Refinement, RefinementEnd,
};
use resolve::plan_time_limit;
pub(crate) use resolve::{guess_choice, spline_margin};
pub use resolve::{ipm_settings_from, planning_thrust_bounds, sqp_settings_from};
pub use rounds::SAFE_ROUNDS_MAX;
use rounds::plan_rounds;
pub use setup::{PlanSetup, initial_node_values, plan_dynamics, plan_setup};
pub use solve::solve_nlp;
pub(crate) use stages::coarse_applies;

/// Which initial guess to start from.
#[derive(Debug, Clone, PartialEq)]
pub enum GuessChoice {
    /// Linear in time (eq. 18).
    Linear,
    /// Spline around the obstacles (eq. 19).
    Spline,
    /// Node values from a CSV file.
    File(PathBuf),
    /// The spline guess along a given route instead of the shortest one (a start of the
    /// multistart, [`crate::multistart`]), with its label.
    Route {
        /// The polyline from start to goal, m.
        waypoints: Vec<[f64; 2]>,
        /// The label in reports (e.g. `route-3`).
        label: String,
    },
    /// A guess given in memory (e.g. the previous plan shifted in time, when replanning
    /// from a measured state); like a file, it gets no earlier stage.
    Trajectory(Box<Guess>),
}

impl From<model::GuessKind> for GuessChoice {
    /// The built-in guess of a scenario's `initial_guess`.
    fn from(kind: model::GuessKind) -> Self {
        match kind {
            model::GuessKind::Linear => GuessChoice::Linear,
            model::GuessKind::Spline => GuessChoice::Spline,
        }
    }
}

impl GuessChoice {
    /// Parses `linear`, `spline`, or a path to a CSV file.
    pub fn parse(s: &str) -> Self {
        match s {
            "linear" => GuessChoice::Linear,
            "spline" => GuessChoice::Spline,
            other => GuessChoice::File(PathBuf::from(other)),
        }
    }
}

/// Options of one planning run; `None` fields take the scenario's value.
#[derive(Debug, Clone, Default)]
pub struct PlanOptions {
    /// Objective name (default: the scenario's first objective).
    pub objective: Option<String>,
    /// Initial guess (default: the scenario's `initial_guess`).
    pub guess: Option<GuessChoice>,
    /// Total number of LG points (default: the scenario's `nodes`).
    pub nodes: Option<usize>,
    /// Number of segments (default: `planner.segments`, 0 = automatic).
    pub segments: Option<usize>,
    /// LG points of the coarse warm-start solve (default: `planner.coarse_nodes`; 0 = off).
    pub coarse_nodes: Option<usize>,
    /// LG points of the intermediate plan of the mesh sequence (default:
    /// `planner.intermediate_nodes`; 0 = off).
    pub intermediate_nodes: Option<usize>,
    /// Formulation (default: `planner.formulation`).
    pub formulation: Option<Formulation>,
    /// The NLP solver of every solve (default: `planner.solver`).
    pub solver: Option<SolverKind>,
    /// SQP settings (default: from `[planner]`); read when the solver is the SQP.
    pub sqp: Option<SqpSettings>,
    /// Fixed or adaptive mesh (default: `planner.mesh`).
    pub mesh_kind: Option<MeshKind>,
    /// Adaptive mesh: the ODE error the refinement aims at (default: `planner.mesh_tol`).
    pub mesh_tol: Option<f64>,
    /// An explicit mesh of the plan's own solve, in place of `nodes` and `segments` (a
    /// refined mesh; earlier stages keep their own).
    pub mesh: Option<Mesh>,
}

/// One solve of the safe-formulation loop.
#[derive(Debug, Clone, PartialEq)]
pub struct SafeRound {
    /// Obstacle constraints between the LG points in this round (the path points).
    pub path_points: usize,
    /// Status of the solve.
    pub status: SqpStatus,
    /// Iterations of the solve (SQP or interior-point).
    pub iterations: usize,
    /// Minimum clearance over the continuous path after the solve, m.
    pub min_clearance_path_m: f64,
}

/// What the plan's solve on its own mesh started from (its first round; in the safe
/// formulation later rounds start from the round before): the initial guess itself, or the
/// solution of an earlier, cheaper stage on fewer LG points (see [`plan()`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum WarmStart {
    /// The initial guess (no earlier stage, every earlier stage failed, or, safe formulation,
    /// the coarse path from the spline guess was not proved clear).
    None,
    /// The solution of the coarse single-segment solve on `nodes` LG points.
    Coarse {
        /// LG points of the coarse solve.
        nodes: usize,
    },
    /// The plan on `nodes` LG points (the mesh sequence).
    MeshSequence {
        /// LG points of the intermediate plan.
        nodes: usize,
    },
    /// Adaptive mesh: the plan on the mesh before this one's refinement, of `nodes` LG
    /// points.
    Refinement {
        /// LG points of the mesh before.
        nodes: usize,
    },
}

impl WarmStart {
    /// The name written into reports: `none`, `coarse` or `mesh_sequence`.
    pub fn as_str(self) -> &'static str {
        match self {
            WarmStart::None => "none",
            WarmStart::Coarse { .. } => "coarse",
            WarmStart::MeshSequence { .. } => "mesh_sequence",
            WarmStart::Refinement { .. } => "refinement",
        }
    }

    /// LG points of the earlier stage, if there was one.
    pub fn nodes(self) -> Option<usize> {
        match self {
            WarmStart::None => None,
            WarmStart::Coarse { nodes }
            | WarmStart::MeshSequence { nodes }
            | WarmStart::Refinement { nodes } => Some(nodes),
        }
    }
}

/// How a plan ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PlanStatus {
    /// The status of the plan's last solve. In the safe formulation a successful one
    /// (`converged`, `acceptable`) also means the continuous path's clearance was proved.
    Solver(SqpStatus),
    /// Safe formulation: the last solve succeeded, but after every round the continuous path
    /// still comes closer to an obstacle than the safe clearance (not a plan).
    Unsafe,
}

impl PlanStatus {
    /// True for a usable plan: `converged` or `acceptable`, and in the safe formulation proved
    /// clear.
    pub fn is_success(self) -> bool {
        match self {
            PlanStatus::Solver(s) => s.is_success(),
            PlanStatus::Unsafe => false,
        }
    }

    /// The name in reports: the solver's ([`SqpStatus::as_str`]) or `unsafe`.
    pub fn as_str(self) -> &'static str {
        match self {
            PlanStatus::Solver(s) => s.as_str(),
            PlanStatus::Unsafe => "unsafe",
        }
    }
}

impl std::fmt::Display for PlanStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PlanStatus::Solver(s) => s.fmt(f),
            PlanStatus::Unsafe => f.write_str("unsafe"),
        }
    }
}

/// A planning result. Only `status.is_success()` results are plans.
#[derive(Debug, Clone)]
pub struct Plan {
    /// Scenario name.
    pub scenario: String,
    /// Objective name.
    pub objective: String,
    /// Objective weights (w1, w2).
    pub weights: (f64, f64),
    /// Guess label (`linear`, `spline` or the file name).
    pub guess: String,
    /// Formulation used.
    pub formulation: Formulation,
    /// The NLP solver of every solve of the plan.
    pub solver: SolverKind,
    /// Total LG points.
    pub nodes: usize,
    /// Segments.
    pub segments: usize,
    /// What the solve on the plan's mesh started from (its first round).
    pub warm_start: WarmStart,
    /// Final status: the last solve's, or [`PlanStatus::Unsafe`].
    pub status: PlanStatus,
    /// Solver iterations (SQP or interior-point), summed over every solve of the plan: the
    /// earlier stages (failed ones included), all rounds and, with an adaptive mesh, every
    /// re-solve of the refinement.
    pub iterations: usize,
    /// The part of `iterations` spent before the first round on the plan's mesh: the coarse
    /// solve or the intermediate plan, failed ones included (so it can be positive with
    /// `warm_start` [`WarmStart::None`]).
    pub warm_start_iterations: usize,
    /// Wall time of the whole plan (guess, all solves, checks), s.
    pub solve_time_s: f64,
    /// Final time, s.
    pub tf_s: f64,
    /// J = w1 tf + w2 energy.
    pub cost: f64,
    /// ∫(Tu² + Tv² + Tr²) dt by Gauss quadrature, N²·s.
    pub energy: f64,
    /// Mean surge thrust over the LG points, N.
    pub mean_tu_n: f64,
    /// Radius reserved for the vehicle in the clearance numbers, m.
    pub vehicle_radius_m: f64,
    /// Minimum clearance at the LG points, m.
    pub min_clearance_nodes_m: f64,
    /// Minimum clearance over the continuous state polynomial, m (attained on the path).
    pub min_clearance_path_m: f64,
    /// A proved lower bound of the clearance over the whole continuous path, m, at most
    /// [`PROOF_TOL_M`] below `min_clearance_path_m` ([`crate::clearance`]).
    pub min_clearance_path_lower_m: f64,
    /// Per obstacle: minimum clearance over the continuous path, m.
    pub clearance_per_obstacle_m: Vec<f64>,
    /// Largest constraint violation of the NLP (scaled: state defects divided by the
    /// state's bound magnitude; obstacle h is dimensionless).
    pub max_violation: f64,
    /// Largest relative ODE residual of the continuous solution over the mesh segments
    /// (GPOPS-II's error estimate, [`crate::gpm::mesh_error`]: the state polynomial against
    /// the integral of the transcription's own dynamics along it); NaN when it could not be
    /// computed (a non-finite number on the way).
    pub max_ode_error: f64,
    /// The same estimate per segment (empty when `max_ode_error` is NaN).
    pub segment_ode_errors: Vec<f64>,
    /// Costates, Hamiltonian and minimum-principle gap at the LG points, from the last
    /// solve's multipliers ([`GpmTranscription::costates`](crate::gpm::GpmTranscription::costates));
    /// `None` when a number on the way is not finite.
    pub costates: Option<Costates>,
    /// Adaptive mesh: the refinement that led to this plan (`None` for a fixed mesh).
    pub refinement: Option<Refinement>,
    /// Safe formulation: the obstacle constraints between the LG points of the last round.
    pub path_points: Vec<PathPoint>,
    /// Continuous solution.
    pub solution: ContinuousSolution,
    /// Statistics of the last solve.
    pub stats: SqpStats,
    /// Iteration history of the last solve.
    pub history: Vec<IterRecord>,
    /// The rounds of the safe loop (one round for the paper formulation).
    pub rounds: Vec<SafeRound>,
    /// Safe formulation from the linear guess: the status that plan ended with when it did
    /// not succeed and this plan comes from the spline guess instead (`guess` is then
    /// `linear->spline`; `iterations` and `solve_time_s` include the first attempt).
    pub fallback_from: Option<PlanStatus>,
}

impl Plan {
    /// (max H − min H) / |mean H| over the LG points ([`Costates::hamiltonian_spread`]);
    /// NaN without costates.
    pub fn hamiltonian_spread(&self) -> f64 {
        self.costates
            .as_ref()
            .map_or(f64::NAN, Costates::hamiltonian_spread)
    }

    /// The largest minimum-principle gap relative to the scale of H
    /// ([`Costates::max_min_principle_gap`]); NaN without costates.
    pub fn min_principle_gap(&self) -> f64 {
        self.costates
            .as_ref()
            .map_or(f64::NAN, Costates::max_min_principle_gap)
    }

    /// The node values as a trajectory: t = 0 (start), every LG point, t = tf (goal). At the
    /// two ends the thrust of the nearest LG point is given.
    pub fn node_trajectory(&self) -> Trajectory {
        node_rows(&self.solution)
    }

    /// The continuous trajectory sampled at `n ≥ 2` equally spaced times over [0, tf]
    /// (state polynomial, control interpolant). The last sample is the enforced goal state.
    pub fn dense(&self, n: usize) -> Trajectory {
        self.solution.sample(n)
    }
}

/// Node rows of a solution: t = 0 (start), every LG point, t = tf (goal); the thrust of the
/// nearest LG point at the two ends.
fn node_rows(s: &ContinuousSolution) -> Trajectory {
    let mut tr = Trajectory::default();
    let to6 = |v: &[f64]| [v[0], v[1], v[2], v[3], v[4], v[5]];
    let to3 = |v: &[f64]| [v[0], v[1], v[2]];
    tr.t_s.push(0.0);
    tr.states.push(to6(&s.seg_states[0][0]));
    tr.controls.push(to3(&s.node_u[0]));
    for k in 0..s.node_t_s.len() {
        tr.t_s.push(s.node_t_s[k]);
        tr.states.push(to6(&s.node_x[k]));
        tr.controls.push(to3(&s.node_u[k]));
    }
    tr.t_s.push(s.tf_s);
    tr.states.push(to6(&s.x_final));
    tr.controls.push(to3(&s.node_u[s.node_u.len() - 1]));
    tr
}

/// Plans one objective of a scenario.
///
/// # Errors
/// [`PlannerError`] for unknown objectives, unreadable guess files, invalid overrides or
/// settings. A solve that does not converge is **not** an error: check `status`.
pub fn plan(sc: &Scenario, opts: &PlanOptions) -> Result<Plan, PlannerError> {
    let p = plan_single(sc, opts, true)?;
    refine_if_adaptive(sc, opts, p)
}

/// [`plan()`], with the fallback from the linear guess to the spline guess (safe
/// formulation) only when `fallback` (a multistart has the spline guess as a start of its
/// own; without the fallback the linear plan still ends early when its coarse stage cannot
/// clear its path).
pub(crate) fn plan_single(
    sc: &Scenario,
    opts: &PlanOptions,
    fallback: bool,
) -> Result<Plan, PlannerError> {
    let t_start = Instant::now();
    let safe = opts.formulation.unwrap_or(sc.planner.formulation) == Formulation::Safe;
    if !(safe && guess_choice(sc, opts) == GuessChoice::Linear) {
        return plan_rounds(sc, opts, SAFE_ROUNDS_MAX, None, false);
    }
    if !fallback {
        return plan_rounds(sc, opts, SAFE_ROUNDS_MAX, None, true);
    }
    // Safe formulation from the linear guess: the straight line runs through the obstacles,
    // and a solve from it can settle where the nodes hop around an obstacle the path between
    // them cuts, or in a gap too narrow for the hull; no round frees it from there. Such a
    // plan gets half the time limit, and ends at once when its coarse stage cannot clear its
    // path; then the rest goes to a plan from the spline guess (a path around the inflated
    // obstacles). Measured on the 40 fields of tests/safety.rs: without the early end, 17 of
    // the 80 plans from the linear guess ran 10-22 s, most of it before the fallback.
    let limit = plan_time_limit(sc, opts);
    let first = plan_rounds(sc, opts, SAFE_ROUNDS_MAX, Some(t_start + limit / 2), true)?;
    if first.status.is_success() {
        return Ok(first);
    }
    let spline = PlanOptions {
        guess: Some(GuessChoice::Spline),
        ..opts.clone()
    };
    let mut second = plan_rounds(sc, &spline, SAFE_ROUNDS_MAX, Some(t_start + limit), false)?;
    second.iterations += first.iterations;
    second.warm_start_iterations += first.iterations;
    second.solve_time_s = t_start.elapsed().as_secs_f64();
    second.guess = format!("{}->spline", first.guess);
    second.fallback_from = Some(first.status);
    Ok(second)
}

/// Min-time (no coarse warm start) in the paper formulation at 10 LG points (a test plan).
#[cfg(test)]
fn min_time_10() -> (Scenario, PlanOptions) {
    let opts = PlanOptions {
        objective: Some("min-time".into()),
        guess: Some(GuessChoice::Spline),
        nodes: Some(10),
        formulation: Some(Formulation::Paper),
        ..Default::default()
    };
    (Scenario::paper(), opts)
}
