//! The earlier stage of a plan: a cheaper plan on fewer LG points whose solution is the
//! guess of the plan's own solve. With an energy term and at least 4× `intermediate_nodes`
//! points that is the mesh sequence (the plan on `intermediate_nodes` points); else, or when
//! that fails, the coarse stage (one segment of `coarse_nodes` points, for an energy term or
//! from the linear guess); else, and always from a guess file, none.

use std::time::Instant;

use model::Scenario;

use super::resolve::Resolved;
use super::rounds::plan_rounds;
use super::{GuessChoice, Plan, PlanOptions, PlanStatus, WarmStart};
use crate::error::PlannerError;
use crate::guess::Guess;

/// Solves of the safe formulation's loop in the coarse stage from the linear guess.
const COARSE_ROUNDS_MAX: usize = 3;

/// Where the fine solve of [`plan_rounds`] starts.
pub(super) enum Start {
    /// From this guess, what it is, and the SQP iterations the earlier stages spent.
    From(Guess, WarmStart, usize),
    /// With `need_clear_coarse`, the coarse stage could not clear its path: its plan.
    GiveUp(Box<Plan>),
}

/// The earlier stage of a plan, if it has one (the mesh sequence's plan on fewer points, or
/// the coarse single-segment plan), and the guess the fine solve starts from.
pub(super) fn earlier_stage(
    sc: &Scenario,
    opts: &PlanOptions,
    r: &Resolved<'_>,
    deadline: Instant,
    need_clear_coarse: bool,
) -> Result<Start, PlannerError> {
    let mut earlier_iterations = 0;
    let intermediate = opts
        .intermediate_nodes
        .unwrap_or(sc.planner.intermediate_nodes);
    if mesh_sequence_wanted(r, intermediate) {
        let p = intermediate_plan(sc, opts, intermediate, deadline)?;
        earlier_iterations = p.iterations;
        // a failed intermediate plan falls back to the coarse stage; one whose path is not yet
        // clear is a warm start all the same (the full plan's rounds clear it)
        if solver_succeeded(p.status) {
            let warm_start = WarmStart::MeshSequence {
                nodes: intermediate,
            };
            let g = stage_guess(&p, intermediate, &r.g);
            return Ok(Start::From(g, warm_start, earlier_iterations));
        }
    }
    let coarse = opts.coarse_nodes.unwrap_or(sc.planner.coarse_nodes);
    if coarse_wanted(r, coarse) {
        let p = coarse_plan(sc, opts, &r.choice, coarse, deadline)?;
        if need_clear_coarse && !p.status.is_success() {
            return Ok(Start::GiveUp(Box::new(p)));
        }
        // a failed coarse solve's iterations count too: the plan spent them
        earlier_iterations += p.iterations;
        // a coarse path proved clear is the warm start; one that is not, only in place of
        // the linear guess (which runs through the obstacles' centres: worse still)
        let usable = p.status.is_success()
            || (p.status == PlanStatus::Unsafe && matches!(r.choice, GuessChoice::Linear));
        let g = stage_guess(&p, coarse, &r.g);
        if usable && g.trajectory.check().is_ok() {
            let warm_start = WarmStart::Coarse { nodes: coarse };
            return Ok(Start::From(g, warm_start, earlier_iterations));
        }
    }
    Ok(Start::From(
        r.g.clone(),
        WarmStart::None,
        earlier_iterations,
    ))
}

/// Whether the plan `r` starts from its plan on `intermediate` LG points (the mesh
/// sequence).
///
/// With an energy term, a plan on 4x `intermediate_nodes` points or more starts from the
/// plan on `intermediate_nodes` points (one solve, see [`intermediate_plan`]) instead of the
/// coarse solve. Measured (AMD machine, one run each, the five scenarios x both
/// formulations x both guesses, joint objective, against the same build with the stage
/// off; docs/BENCHMARKS.md "What changed the speed"): at N = 200 2.0x less time in all
/// (24.2 -> 12.0 s), 0.77-7.5x per plan (slower on the crossing scenario), J the same except
/// moving_start's paper formulation (+1.4 %: the N = 50 plan's local optimum) and two
/// narrow-scenario plans `acceptable` instead of `converged`; at N = 120 slower in 12 of 20
/// (0.63-1.8x), hence the factor 4; minimum time is not staged (from the spline guess
/// 0.93-1.76x, from the linear guess as slow or slower at N = 200, every fine solve creeping
/// as from any start).
fn mesh_sequence_wanted(r: &Resolved<'_>, intermediate: usize) -> bool {
    r.w.1 > 0.0
        && intermediate >= 3
        && r.nodes >= 4 * intermediate
        && !matches!(r.choice, GuessChoice::File(_) | GuessChoice::Trajectory(_))
}

/// The intermediate plan of the mesh sequence: the plan on `intermediate` LG points on its
/// own automatic mesh (with its own coarse stage), one solve, by `deadline`.
fn intermediate_plan(
    sc: &Scenario,
    opts: &PlanOptions,
    intermediate: usize,
    deadline: Instant,
) -> Result<Plan, PlannerError> {
    let o = stage_options(opts, intermediate, 0);
    // one solve, no safe rounds: the full plan runs its own (measured, safe formulation,
    // joint, N = 200, the five scenarios x both guesses, interleaved: 7.55 -> 6.62 s in
    // all, fewer SQP iterations in 7 of 10, the same J and statuses)
    plan_rounds(sc, &o, 1, Some(deadline), false)
}

/// Whether the plan `r` starts from a coarse solve on `coarse` LG points (two-level mesh: a
/// cheap single-segment solve on few LG points moves the guess into the basin of a good
/// local optimum; its continuous solution is the full problem's guess).
///
/// For objectives with an energy term, and for minimum time from the linear guess only: a
/// min-time plan's bang-bang thrust is poorly represented on 10 LG points, and the coarse
/// path cuts obstacles by up to 1-2 m between nodes, so from the spline guess the fine
/// solve ends at a worse local optimum (measured, paper scenario: 55.0 s instead of 53.3 s
/// at N = 50; at N = 200 3.0 s instead of 1.3 s of solve time). The linear guess runs
/// through the obstacles' centres, where the fine solve alone creeps (elastic steps, see
/// docs/NUMERICS.md) and fails at N = 20 and 30 and in every random obstacle field of
/// `auv bench`; with the coarse start it converges at every N of the paper scenario's node
/// sweep and in 4 of the 5 fields, 1.3-16× faster, at a tf from 1.2 % below to 1.7 % above
/// the fine solve's own (N = 50: 55.89 s in 0.59 s against 54.95 s in 8.8 s).
fn coarse_wanted(r: &Resolved<'_>, coarse: usize) -> bool {
    coarse_applies(r.w.1, &r.choice, coarse, r.nodes)
}

/// The rule of [`coarse_wanted`] on its inputs: the energy weight `w2`, the guess, the coarse
/// stage's LG points and the plan's.
pub(crate) fn coarse_applies(w2: f64, choice: &GuessChoice, coarse: usize, nodes: usize) -> bool {
    let objective_wants = w2 > 0.0 || matches!(choice, GuessChoice::Linear);
    coarse >= 3
        && coarse < nodes
        && objective_wants
        && !matches!(choice, GuessChoice::File(_) | GuessChoice::Trajectory(_))
}

/// The coarse plan: one segment of `coarse` LG points, its own safe rounds (a coarse path
/// that squeezes through a gap too narrow for the hull between its few nodes would lead the
/// fine solve there too) from the initial guess `choice`, by an eighth of the time left until
/// `deadline`.
fn coarse_plan(
    sc: &Scenario,
    opts: &PlanOptions,
    choice: &GuessChoice,
    coarse: usize,
    deadline: Instant,
) -> Result<Plan, PlannerError> {
    let o = PlanOptions {
        coarse_nodes: Some(0),
        ..stage_options(opts, coarse, 1)
    };
    // at most an eighth of the time left: the coarse stage is a warm start only (it
    // takes 0.02-0.3 s where it clears its path)
    let now = Instant::now();
    let coarse_deadline = now + deadline.saturating_duration_since(now) / 8;
    // from the spline guess one solve: a coarse path not clear at once is dropped for the
    // spline itself (a path around the inflated obstacles already)
    let rounds = if matches!(choice, GuessChoice::Linear) {
        COARSE_ROUNDS_MAX
    } else {
        1
    };
    plan_rounds(sc, &o, rounds, Some(coarse_deadline), false)
}

/// The options of an earlier stage's plan: `nodes` LG points in `segments` segments (0:
/// automatic), without a mesh sequence of its own.
fn stage_options(opts: &PlanOptions, nodes: usize, segments: usize) -> PlanOptions {
    PlanOptions {
        nodes: Some(nodes),
        segments: Some(segments),
        intermediate_nodes: Some(0),
        ..opts.clone()
    }
}

/// The guess from an earlier stage's plan `p` on `nodes` LG points: its continuous solution
/// sampled 20 times per LG point, labelled as the initial guess `g0` it came from.
fn stage_guess(p: &Plan, nodes: usize, g0: &Guess) -> Guess {
    Guess {
        trajectory: p.solution.sample(20 * nodes + 1),
        tf_s: p.tf_s,
        label: g0.label.clone(),
    }
}

/// True when the solver succeeded, whether or not the path was proved clear.
fn solver_succeeded(s: PlanStatus) -> bool {
    match s {
        PlanStatus::Solver(s) => s.is_success(),
        PlanStatus::Unsafe => true,
    }
}
