//! The solves of a plan on its own mesh: its earlier stage ([`earlier_stage`]) gives the
//! guess, then round after round is solved warm from the one before, each adding path
//! points where the continuous path of the round before was not proved clear, until a round
//! is clear, fails, or the rounds run out (one round in the paper formulation); the last
//! round becomes the [`Plan`].

use std::time::{Duration, Instant};

use model::{Formulation, Scenario, SolverKind};

use super::clearance::{Clearances, min_path_clearance, new_path_points, proved_clear, scan_path};
use super::resolve::{Resolved, resolve};
use super::setup::transcribe;
use super::solve::solve_nlp;
use super::stages::{Start, earlier_stage};
use super::{Plan, PlanOptions, PlanStatus, SafeRound, WarmStart};
use crate::clearance::PathScan;
use crate::error::PlannerError;
use crate::gpm::{AuvDynamics, ContinuousSolution, GpmTranscription, PathPoint, mesh_error};
use crate::guess::Guess;
use crate::nlp::Nlp;
use crate::sqp::SqpResult;

/// Solves of the safe formulation's loop in a plan, the first included.
pub const SAFE_ROUNDS_MAX: usize = 6;

/// [`plan`](super::plan()) with at most `safe_rounds` solves in the safe formulation's loop
/// (the intermediate plan of the mesh sequence, a warm start only, runs one), all of it by
/// `deadline` (default: the settings' time limit from now: the limit is the whole plan's).
/// With `need_clear_coarse`, a coarse stage whose path is not proved clear ends the plan:
/// the coarse plan is returned, with its status.
pub(super) fn plan_rounds(
    sc: &Scenario,
    opts: &PlanOptions,
    safe_rounds: usize,
    deadline: Option<Instant>,
    need_clear_coarse: bool,
) -> Result<Plan, PlannerError> {
    let t_start = Instant::now();
    let r = resolve(sc, opts)?;
    let deadline = deadline.unwrap_or(t_start + r.time_limit);
    let (g, warm_start, earlier_iterations) =
        match earlier_stage(sc, opts, &r, deadline, need_clear_coarse)? {
            Start::From(g, warm_start, iterations) => (g, warm_start, iterations),
            Start::GiveUp(p) => return Ok(*p),
        };
    rounds_from(
        sc,
        &r,
        &RoundsStart {
            g,
            warm_start,
            earlier_iterations,
            path_points: Vec::new(),
        },
        safe_rounds,
        deadline,
        t_start,
    )
}

/// What the rounds of a plan start from: the guess of the first round, what it is, the
/// iterations spent before, and path points to impose from the first round on (a refined
/// mesh keeps the constraints its plan needed between the nodes).
pub(super) struct RoundsStart {
    pub(super) g: Guess,
    pub(super) warm_start: WarmStart,
    pub(super) earlier_iterations: usize,
    pub(super) path_points: Vec<PathPoint>,
}

/// The rounds of the plan `r` on its mesh from `start` (module docs), at most `safe_rounds`
/// solves in the safe formulation, by `deadline`; `t_start` is when the plan began.
pub(super) fn rounds_from(
    sc: &Scenario,
    r: &Resolved<'_>,
    start: &RoundsStart,
    safe_rounds: usize,
    deadline: Instant,
    t_start: Instant,
) -> Result<Plan, PlannerError> {
    let (g, warm_start, earlier_iterations) =
        (&start.g, start.warm_start, start.earlier_iterations);
    let max_rounds = if r.formulation == Formulation::Safe {
        safe_rounds.max(1)
    } else {
        1
    };
    // every obstacle inflated by the clearance at the LG points; between them, constraints
    // at the path's dips of the rounds before (inflated a little more, PATH_POINT_EXTRA_M)
    let mut path_points: Vec<PathPoint> = start.path_points.clone();
    let mut rounds = Vec::new();
    let mut warm: Option<Warm> = None;
    let mut iterations = earlier_iterations;
    loop {
        let round = solve_round(sc, r, g, &path_points, warm.as_mut(), deadline)?;
        iterations += round.res.stats.n_iter;
        rounds.push(SafeRound {
            path_points: path_points.len(),
            status: round.res.status,
            iterations: round.res.stats.n_iter,
            min_clearance_path_m: min_path_clearance(&round.scan, r.vehicle_radius),
        });
        let solved = round.res.status.is_success();
        let safe = r.formulation == Formulation::Paper || round.proved_clear;
        if !solved || safe || rounds.len() >= max_rounds {
            let status = if solved && !safe {
                PlanStatus::Unsafe
            } else {
                PlanStatus::Solver(round.res.status)
            };
            let header = PlanHeader {
                objective: r.obj.name.clone(),
                weights: r.w,
                guess: g.label.clone(),
                formulation: r.formulation,
                solver: r.solver,
                nodes: r.nodes,
                segments: r.mesh.segments(),
                warm_start,
                status,
                iterations,
                warm_start_iterations: earlier_iterations,
                solve_time_s: t_start.elapsed().as_secs_f64(),
                vehicle_radius_m: r.vehicle_radius,
            };
            let plan = finish_plan(sc, round, header, rounds);
            check_finite(&plan)?;
            return Ok(plan);
        }
        path_points.extend(new_path_points(&round.scan, &sc.obstacles, r));
        warm = Some(Warm {
            z: round.res.z,
            y_eq: round.res.y_eq,
            y_ineq: round.res.y_ineq,
        });
    }
}

/// What a round starts from after the first: the solution of the round before and its
/// multipliers.
struct Warm {
    z: Vec<f64>,
    y_eq: Vec<f64>,
    y_ineq: Vec<f64>,
}

/// One solve of the loop and its path's clearance.
struct Round {
    tr: GpmTranscription<AuvDynamics>,
    res: SqpResult,
    sol: ContinuousSolution,
    scan: PathScan,
    /// The proof shows the clearance at every obstacle.
    proved_clear: bool,
}

/// Solves the plan `r` from the guess `g` (first round) or warm from the round before, with
/// obstacle constraints at `path_points` too, in the time left until `deadline`, and proves
/// its path's clearance.
fn solve_round(
    sc: &Scenario,
    r: &Resolved<'_>,
    g: &Guess,
    path_points: &[PathPoint],
    warm: Option<&mut Warm>,
    deadline: Instant,
) -> Result<Round, PlannerError> {
    let z_warm = warm.as_ref().map(|w| w.z.as_slice());
    let (tr, z0) = transcribe(sc, r, g, path_points.to_vec(), z_warm)?;
    // the multipliers of the round before, 0 for its new path points
    let y0 = warm.map(|w| {
        w.y_ineq.resize(tr.m_ineq(), 0.0);
        (w.y_eq.as_slice(), w.y_ineq.as_slice())
    });
    // the rest of the plan's time (at least a millisecond: the solver then stops at once)
    let time_limit = deadline
        .saturating_duration_since(Instant::now())
        .max(Duration::from_millis(1));
    let res = solve_nlp(
        r.solver,
        &tr,
        &z0,
        y0,
        &r.settings,
        &r.ipm_settings,
        time_limit,
    )?;
    let values = tr.unpack(&res.z);
    let sol = ContinuousSolution::on_mesh(&values, tr.mesh().clone())
        .with_control_bounds(&tr.problem().u_lb, &tr.problem().u_ub);
    let scan = scan_path(&sol, &sc.obstacles, r.clearance);
    let proved_clear = proved_clear(&scan, r.clearance);
    Ok(Round {
        tr,
        res,
        sol,
        scan,
        proved_clear,
    })
}

/// The parts of a [`Plan`] that the loop knows before the solution's numbers.
struct PlanHeader {
    objective: String,
    weights: (f64, f64),
    guess: String,
    formulation: Formulation,
    solver: SolverKind,
    nodes: usize,
    segments: usize,
    warm_start: WarmStart,
    status: PlanStatus,
    iterations: usize,
    warm_start_iterations: usize,
    solve_time_s: f64,
    vehicle_radius_m: f64,
}

/// The plan of the last round.
fn finish_plan(sc: &Scenario, round: Round, h: PlanHeader, rounds: Vec<SafeRound>) -> Plan {
    let Round {
        tr, res, sol, scan, ..
    } = round;
    let (cost, energy) = tr.physical_cost(&res.z);
    let mean_tu_n = sol.node_u.iter().map(|u| u[0]).sum::<f64>() / sol.node_u.len() as f64;
    let r = h.vehicle_radius_m;
    let clear = Clearances::of(&scan, r);
    let costates = tr.costates(&res.z, &res.y_eq);
    let (max_ode_error, segment_ode_errors) = match mesh_error(&sol, &tr.problem().dynamics) {
        Some(e) => (e.max, e.per_segment),
        None => (f64::NAN, Vec::new()),
    };
    Plan {
        scenario: sc.name.clone(),
        objective: h.objective,
        weights: h.weights,
        guess: h.guess,
        formulation: h.formulation,
        solver: h.solver,
        nodes: h.nodes,
        segments: h.segments,
        warm_start: h.warm_start,
        status: h.status,
        iterations: h.iterations,
        warm_start_iterations: h.warm_start_iterations,
        solve_time_s: h.solve_time_s,
        tf_s: sol.tf_s,
        cost,
        energy,
        mean_tu_n,
        vehicle_radius_m: r,
        min_clearance_nodes_m: clear.nodes_m,
        min_clearance_path_m: clear.path_m,
        min_clearance_path_lower_m: clear.path_lower_m,
        clearance_per_obstacle_m: clear.per_obstacle_m,
        max_violation: res.infeasibility,
        max_ode_error,
        segment_ode_errors,
        solution: sol,
        stats: res.stats,
        history: res.history,
        rounds,
        fallback_from: None,
        costates,
        refinement: None,
        path_points: tr.path_points().to_vec(),
    }
}

/// An error if the plan holds a non-finite number (tf, J, energy, node values).
fn check_finite(p: &Plan) -> Result<(), PlannerError> {
    let ok = p.tf_s.is_finite()
        && p.cost.is_finite()
        && p.energy.is_finite()
        && p.solution.node_x.iter().flatten().all(|v| v.is_finite())
        && p.solution.node_u.iter().flatten().all(|v| v.is_finite());
    if ok {
        Ok(())
    } else {
        Err(PlannerError::NonFinite {
            what: "plan result",
            iter: p.iterations,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::{GuessChoice, SAFE_TOL_M, plan};
    use crate::sqp::SqpStatus;

    /// Safe formulation, the field of the original report (joint objective, linear guess)
    /// whose path cuts into obstacles between the nodes in its first round: a plan of one
    /// round must say `unsafe`, never `converged`; the full loop proves it clear.
    #[test]
    fn a_plan_whose_path_is_not_proved_clear_is_unsafe() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../tests/cases/converged-joint-negative-clearance.toml");
        let sc = Scenario::from_file(&path).expect("scenario");
        let opts = PlanOptions {
            objective: Some("joint".into()),
            guess: Some(GuessChoice::Spline),
            ..Default::default()
        };
        let one = plan_rounds(&sc, &opts, 1, None, false).expect("plan");
        assert_eq!(one.status, PlanStatus::Unsafe, "{:?}", one.rounds);
        assert!(one.min_clearance_path_m < sc.planner.margin_m);
        assert!(matches!(one.rounds[0].status, SqpStatus::Converged));
        let full = plan(&sc, &opts).expect("plan");
        assert!(full.status.is_success(), "{}", full.status);
        assert!(
            full.min_clearance_path_lower_m >= sc.planner.margin_m - SAFE_TOL_M,
            "{}",
            full.min_clearance_path_lower_m
        );
        assert!(full.rounds.len() > 1 && full.rounds.last().is_some_and(|r| r.path_points > 0));
    }
}
