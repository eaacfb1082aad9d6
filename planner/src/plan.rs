//! Planning a scenario end to end: guess → transcription → SQP → continuous solution →
//! clearance check (and, in the safe formulation, re-solves until the continuous path keeps
//! the clearance).
//!
//! Clearance is measured from the vehicle's reference point: the signed Euclidean distance
//! to each obstacle minus the radius the formulation reserves for the vehicle (the hull's
//! circumradius in the safe formulation, 0 for the paper's point vehicle). The exact
//! hull-shape certification is the sim crate's job.
//!
//! Safe formulation: each obstacle is replaced by an ellipse that contains all points within
//! c = circumradius + margin of it ([`model::Ellipse::inflated`]), enforced at the LG points.
//! After the solve the continuous state polynomial is scanned (20 samples per LG interval,
//! refined by golden-section search around each minimum); where it comes closer than c to
//! an obstacle, that obstacle's inflation is increased by the deficit plus 2 cm and the
//! problem is re-solved from the previous solution (at most 5 rounds).

use std::path::PathBuf;
use std::time::{Duration, Instant};

use model::{DragForm, Ellipse, Formulation, Scenario, Trajectory};

use crate::error::PlannerError;
use crate::gpm::{
    AuvDynamics, ContinuousSolution, FinalTime, GpmTranscription, NodeValues, OcpProblem,
};
use crate::guess::{self, Guess};
use crate::nlp::Nlp;
use crate::sqp::{self, IterRecord, SqpSettings, SqpStats, SqpStatus};

/// Which initial guess to start from.
#[derive(Debug, Clone, PartialEq)]
pub enum GuessChoice {
    /// Linear in time (eq. 18).
    Linear,
    /// Spline around the obstacles (eq. 19).
    Spline,
    /// Node values from a CSV file.
    File(PathBuf),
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
    /// SQP settings (default: from `[planner]`).
    pub sqp: Option<SqpSettings>,
}

/// One solve of the safe-formulation loop.
#[derive(Debug, Clone, PartialEq)]
pub struct SafeRound {
    /// Inflation (m) of each obstacle in this round.
    pub inflation_m: Vec<f64>,
    /// Status of the solve.
    pub status: SqpStatus,
    /// SQP iterations.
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
    /// The initial guess (no earlier stage, or every earlier stage failed).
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
}

impl WarmStart {
    /// The name written into reports: `none`, `coarse` or `mesh_sequence`.
    pub fn as_str(self) -> &'static str {
        match self {
            WarmStart::None => "none",
            WarmStart::Coarse { .. } => "coarse",
            WarmStart::MeshSequence { .. } => "mesh_sequence",
        }
    }

    /// LG points of the earlier stage, if there was one.
    pub fn nodes(self) -> Option<usize> {
        match self {
            WarmStart::None => None,
            WarmStart::Coarse { nodes } | WarmStart::MeshSequence { nodes } => Some(nodes),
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
    /// Total LG points.
    pub nodes: usize,
    /// Segments.
    pub segments: usize,
    /// What the solve on the plan's mesh started from (its first round).
    pub warm_start: WarmStart,
    /// Final status (of the last solve).
    pub status: SqpStatus,
    /// SQP iterations, summed over every solve of the plan: the earlier stages (failed ones
    /// included) and all rounds.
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
    /// Minimum clearance over the continuous state polynomial, m.
    pub min_clearance_path_m: f64,
    /// Per obstacle: minimum clearance over the continuous path, m.
    pub clearance_per_obstacle_m: Vec<f64>,
    /// Largest constraint violation of the NLP (scaled: state defects divided by the
    /// state's bound magnitude; obstacle h is dimensionless).
    pub max_violation: f64,
    /// Continuous solution.
    pub solution: ContinuousSolution,
    /// Statistics of the last solve.
    pub stats: SqpStats,
    /// Iteration history of the last solve.
    pub history: Vec<IterRecord>,
    /// The rounds of the safe loop (one round for the paper formulation).
    pub rounds: Vec<SafeRound>,
}

impl Plan {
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

/// The SQP settings of a scenario: its `[planner]` limits and tolerance over the solver's
/// defaults (what [`plan`] uses when [`PlanOptions::sqp`] is `None`).
pub fn sqp_settings_from(sc: &Scenario) -> SqpSettings {
    SqpSettings {
        max_iter: sc.planner.max_iter,
        time_limit: Duration::from_secs_f64(sc.planner.time_limit_s),
        tol: sc.planner.tol,
        tol_compl: sc.planner.tol,
        ..Default::default()
    }
}

/// Builds the OCP of a scenario for given obstacle inflations.
/// The thrust bounds the planner plans with, (lower, upper), N and N·m: the vehicle's in the
/// paper formulation; in the safe formulation each shrunk by `planner.thrust_reserve` (a
/// fraction), so a feedback tracker keeps authority where the plan saturates.
pub fn planning_thrust_bounds(sc: &Scenario, formulation: Formulation) -> ([f64; 3], [f64; 3]) {
    let keep = match formulation {
        Formulation::Safe => 1.0 - sc.planner.thrust_reserve,
        Formulation::Paper => 1.0,
    };
    (
        sc.bounds.thrust_lb.map(|b| keep * b),
        sc.bounds.thrust_ub.map(|b| keep * b),
    )
}

fn ocp(
    sc: &Scenario,
    w: (f64, f64),
    obstacles: Vec<Ellipse>,
    formulation: Formulation,
) -> OcpProblem<AuvDynamics> {
    let (u_lb, u_ub) = planning_thrust_bounds(sc, formulation);
    let drag = if sc.planner.drag_eps > 0.0 {
        DragForm::Smooth {
            eps: sc.planner.drag_eps,
        }
    } else {
        DragForm::Abs
    };
    let (x_lb, x_ub) = sc.bounds.state_bounds();
    OcpProblem {
        dynamics: AuvDynamics(model::AuvModel {
            params: sc.vehicle,
            drag,
        }),
        x0: sc.start.to_vec(),
        xf: sc.goal.to_vec(),
        x_lb: x_lb.to_vec(),
        x_ub: x_ub.to_vec(),
        u_lb: u_lb.to_vec(),
        u_ub: u_ub.to_vec(),
        final_time: FinalTime::Free {
            lb_s: sc.planner.tf_bounds_s[0],
            ub_s: sc.planner.tf_bounds_s[1],
        },
        w_time: w.0,
        w_energy: w.1,
        obstacles,
    }
}

/// Samples a guess trajectory at the transcription's node times.
fn node_values_from_guess(t: &GpmTranscription<AuvDynamics>, g: &Guess) -> NodeValues {
    let k = t.segments();
    let n = t.nodes_per_segment();
    let tf = g.tf_s;
    let mut seg_states = Vec::with_capacity(k);
    let mut seg_controls = Vec::with_capacity(k);
    for s in 0..k {
        let t0 = tf * s as f64 / k as f64;
        let mut xs = vec![g.trajectory.sample(t0).0.to_vec()];
        let mut us = Vec::with_capacity(n);
        for &ti in &t.node_times(tf, s) {
            let (x, u) = g.trajectory.sample(ti);
            xs.push(x.to_vec());
            us.push(u.to_vec());
        }
        seg_states.push(xs);
        seg_controls.push(us);
    }
    NodeValues {
        tf_s: tf,
        seg_states,
        seg_controls,
        x_final: t.problem().xf.clone(),
    }
}

/// Solves the problem on `nodes` LG points in one segment from `g`: the solution sampled as a
/// guess (same label) on success, None on failure, and the SQP iterations it took either way.
fn coarse_guess(
    sc: &Scenario,
    w: (f64, f64),
    obstacles: Vec<Ellipse>,
    formulation: Formulation,
    nodes: usize,
    g: &Guess,
    settings: &SqpSettings,
) -> Result<(Option<Guess>, usize), PlannerError> {
    let tr = GpmTranscription::new(
        ocp(sc, w, obstacles, formulation),
        1,
        nodes,
        g.tf_s,
        cost_ref(w, g),
    )?;
    let z0 = tr.pack(&node_values_from_guess(&tr, g))?;
    let res = sqp::solve(&tr, &z0, settings)?;
    let iterations = res.stats.n_iter;
    if !res.status.is_success() {
        return Ok((None, iterations));
    }
    let values = tr.unpack(&res.z);
    let sol = ContinuousSolution::new(tr.basis(), &values)
        .with_control_bounds(&tr.problem().u_lb, &tr.problem().u_ub);
    let traj = sol.sample(20 * nodes + 1);
    if traj.check().is_err() {
        return Ok((None, iterations));
    }
    Ok((
        Some(Guess {
            trajectory: traj,
            tf_s: values.tf_s,
            label: g.label.clone(),
        }),
        iterations,
    ))
}

fn guess_energy(g: &Guess) -> f64 {
    let tr = &g.trajectory;
    let mut e = 0.0;
    for k in 1..tr.len() {
        let dt = tr.t_s[k] - tr.t_s[k - 1];
        let a: f64 = tr.controls[k - 1].iter().map(|v| v * v).sum();
        let b: f64 = tr.controls[k].iter().map(|v| v * v).sum();
        e += 0.5 * dt * (a + b);
    }
    e
}

/// Minimum signed distance from the continuous path to each obstacle (m), by dense sampling
/// of the state polynomial refined with golden-section search; and the minimum at the nodes.
pub fn path_clearance(
    sol: &ContinuousSolution,
    obstacles: &[Ellipse],
    samples_per_interval: usize,
) -> (Vec<f64>, Vec<f64>) {
    let mut node_min = vec![f64::INFINITY; obstacles.len()];
    for x in &sol.node_x {
        for (o, e) in obstacles.iter().enumerate() {
            node_min[o] = node_min[o].min(e.signed_distance(x[0], x[1]).0);
        }
    }
    let ts = clearance_sample_times(sol, samples_per_interval);
    let mut x = vec![0.0; 6];
    // the samples' positions, shared by every obstacle
    let pos: Vec<[f64; 2]> = ts
        .iter()
        .map(|&t| {
            sol.state_at(t, &mut x);
            [x[0], x[1]]
        })
        .collect();
    let mut dist = |t: f64, e: &Ellipse| {
        sol.state_at(t, &mut x);
        e.signed_distance(x[0], x[1]).0
    };
    let mut path_min = vec![f64::INFINITY; obstacles.len()];
    let mut lower = vec![0.0; ts.len()];
    for (o, e) in obstacles.iter().enumerate() {
        // |p − c| − max radius is a lower bound of the signed distance (the ellipse lies in
        // that circle). A sample whose bound is at least the best sampled distance + 0.5 m
        // can neither be the minimum nor start a refinement (below), so its exact distance,
        // an iteration, is not computed (+∞ in its place changes no comparison below)
        let rmax = e.radii[0].max(e.radii[1]);
        for (l, p) in lower.iter_mut().zip(&pos) {
            *l = (p[0] - e.center[0]).hypot(p[1] - e.center[1]) - rmax;
        }
        let closest = (0..pos.len())
            .min_by(|&i, &j| lower[i].total_cmp(&lower[j]))
            .unwrap_or(0);
        let cutoff = pos
            .get(closest)
            .map_or(f64::INFINITY, |p| e.signed_distance(p[0], p[1]).0 + 0.5);
        // a margin for the rounding of the bound
        let cutoff = cutoff + 1e-9 * (1.0 + cutoff.abs());
        let d: Vec<f64> = pos
            .iter()
            .zip(&lower)
            .map(|(p, &l)| {
                if l >= cutoff {
                    f64::INFINITY
                } else {
                    e.signed_distance(p[0], p[1]).0
                }
            })
            .collect();
        path_min[o] = refined_minimum(&ts, &d, &mut |t| dist(t, e));
    }
    (node_min, path_min)
}

/// The clearance check's sample times: [0, t_1, …, t_N, tf] with every interval divided into
/// `samples_per_interval` steps.
fn clearance_sample_times(sol: &ContinuousSolution, samples_per_interval: usize) -> Vec<f64> {
    let mut knots = vec![0.0];
    knots.extend_from_slice(&sol.node_t_s);
    knots.push(sol.tf_s);
    let mut ts = Vec::with_capacity((knots.len() - 1) * samples_per_interval + 1);
    for w in knots.windows(2) {
        for j in 0..samples_per_interval {
            ts.push(w[0] + (w[1] - w[0]) * j as f64 / samples_per_interval as f64);
        }
    }
    ts.push(sol.tf_s);
    ts
}

/// The smallest of the sampled distances `d` (at times `ts`) and of the golden-section
/// minima of `dist` around every local minimum of the samples within 0.5 m of the best.
fn refined_minimum(ts: &[f64], d: &[f64], dist: &mut dyn FnMut(f64) -> f64) -> f64 {
    let mut best = d.iter().cloned().fold(f64::INFINITY, f64::min);
    for k in 0..d.len() {
        let left = if k > 0 { d[k - 1] } else { f64::INFINITY };
        let right = if k + 1 < d.len() {
            d[k + 1]
        } else {
            f64::INFINITY
        };
        if d[k] <= left && d[k] <= right && d[k] < best + 0.5 {
            let (a, b) = (ts[k.saturating_sub(1)], ts[(k + 1).min(ts.len() - 1)]);
            let r = model::golden_section(a, b, model::GoldenStop::Steps(40), false, &mut *dist);
            best = best.min(r.f1).min(r.f2);
        }
    }
    best
}

/// A plan's options resolved against its scenario, with the initial guess built.
struct Resolved<'a> {
    obj: &'a model::Objective,
    w: (f64, f64),
    formulation: Formulation,
    nodes: usize,
    segments: usize,
    settings: SqpSettings,
    vehicle_radius: f64,
    margin: f64,
    clearance: f64,
    choice: GuessChoice,
    g: Guess,
}

/// Resolves `opts` against `sc` (objective, formulation, mesh, settings) and builds the
/// initial guess.
fn resolve<'a>(sc: &'a Scenario, opts: &PlanOptions) -> Result<Resolved<'a>, PlannerError> {
    let obj = match &opts.objective {
        Some(name) => sc.objective(name).ok_or_else(|| {
            PlannerError::invalid(
                "objective",
                format!(
                    "no objective named {name:?} in scenario {:?} (has: {})",
                    sc.name,
                    sc.objectives
                        .iter()
                        .map(|o| o.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            )
        })?,
        None => &sc.objectives[0],
    };
    let w = (obj.w1, obj.w2);
    let formulation = opts.formulation.unwrap_or(sc.planner.formulation);
    let nodes = opts.nodes.unwrap_or(sc.nodes);
    let segments = match opts.segments.unwrap_or(sc.planner.segments) {
        0 => sc.planner.segments_for(nodes),
        k => k,
    };
    if segments == 0 || !nodes.is_multiple_of(segments) || nodes / segments < 2 {
        return Err(PlannerError::invalid(
            "segments",
            format!(
                "{nodes} nodes cannot be split into {segments} equal segments of >= 2 LG points"
            ),
        ));
    }
    if !(2..=400).contains(&nodes) {
        return Err(PlannerError::invalid(
            "nodes",
            format!("must be in 2..=400, got {nodes}"),
        ));
    }
    let mut settings = opts.sqp.clone().unwrap_or_else(|| sqp_settings_from(sc));
    // without an energy term the thrust enters the Lagrangian linearly: its reduced Hessian is
    // singular along singular arcs, and the inertia test's small shifts give long steps along
    // them that the linearization does not predict (measured with the test on, a temporary
    // switch, paper scenario, minimum time, spline guess: N = 50 in 35-53 SQP iterations
    // against 40 with the test of P, N = 80 and 200 `acceptable` in 62-172 iterations against
    // `converged` in 39-47)
    settings.inertia_test &= w.1 > 0.0;
    let (vehicle_radius, margin) = match formulation {
        Formulation::Safe => (sc.hull.circumradius_m(), sc.planner.margin_m),
        Formulation::Paper => (0.0, 0.0),
    };
    let clearance = vehicle_radius + margin;
    let choice = opts.guess.clone().unwrap_or(match sc.initial_guess {
        model::GuessKind::Linear => GuessChoice::Linear,
        model::GuessKind::Spline => GuessChoice::Spline,
    });
    let g = match &choice {
        GuessChoice::Linear => guess::linear(sc),
        // the spline's waypoints keep the safe clearance plus 0.5 m
        GuessChoice::Spline => guess::spline(sc, clearance + 0.5),
        GuessChoice::File(p) => guess::from_csv(p)?,
    };
    Ok(Resolved {
        obj,
        w,
        formulation,
        nodes,
        segments,
        settings,
        vehicle_radius,
        margin,
        clearance,
        choice,
        g,
    })
}

/// The cost scale of the transcription: J of the guess, at least 1e-3.
fn cost_ref(w: (f64, f64), g: &Guess) -> f64 {
    (w.0 * g.tf_s + w.1 * guess_energy(g)).max(1e-3)
}

/// What [`plan`] hands the SQP solver for its first full solve, for benchmarks and tests
/// that time the parts of a plan (`planner/benches/parts.rs`): the transcription with the
/// obstacles inflated by the formulation's clearance, the initial point packed from the
/// initial guess, and the SQP settings. The coarse warm start (objectives with w2 > 0) is
/// not run: `z0` comes from the guess itself.
#[derive(Debug, Clone)]
pub struct PlanSetup {
    /// The NLP.
    pub transcription: GpmTranscription<AuvDynamics>,
    /// The initial point (scaled decision vector).
    pub z0: Vec<f64>,
    /// The SQP settings of the plan.
    pub settings: SqpSettings,
}

/// The [`PlanSetup`] of a plan with these options.
///
/// # Errors
/// As [`plan`].
pub fn plan_setup(sc: &Scenario, opts: &PlanOptions) -> Result<PlanSetup, PlannerError> {
    let r = resolve(sc, opts)?;
    let obstacles: Vec<Ellipse> = sc
        .obstacles
        .iter()
        .map(|e| e.inflated(r.clearance))
        .collect();
    let tr = GpmTranscription::new(
        ocp(sc, r.w, obstacles, r.formulation),
        r.segments,
        r.nodes / r.segments,
        r.g.tf_s,
        cost_ref(r.w, &r.g),
    )?;
    let z0 = tr.pack(&node_values_from_guess(&tr, &r.g))?;
    Ok(PlanSetup {
        transcription: tr,
        z0,
        settings: r.settings,
    })
}

/// The initial guess of a plan at the nodes of its transcription: the guess `opts` choose
/// (linear, spline or a CSV file, over the scenario's defaults) sampled at the N LG points
/// of the `opts`/scenario mesh (nodes, segments), with t = 0 the scenario's start and
/// t = tf the goal, in the row layout of [`Plan::node_trajectory`] (the thrust of the
/// nearest LG point at the two ends).
///
/// This is the point the fine solve of [`plan()`] starts from when no earlier stage runs
/// ([`Plan::warm_start`] [`WarmStart::None`]: `coarse_nodes` and `intermediate_nodes` 0, a
/// min-time objective from the spline guess, or a guess file); otherwise the fine solve
/// starts from the coarse solution or the intermediate plan instead, which this function
/// does not compute. Read back as a guess file (same mesh), it reproduces the same LG-point
/// values; for K > 1 segments the inner segment start states, which the rows do not hold,
/// are then interpolated linearly between the neighbouring rows.
///
/// # Errors
/// As [`plan()`] for invalid options or an unreadable guess file.
pub fn initial_node_values(sc: &Scenario, opts: &PlanOptions) -> Result<Trajectory, PlannerError> {
    let r = resolve(sc, opts)?;
    let obstacles = sc
        .obstacles
        .iter()
        .map(|e| e.inflated(r.clearance))
        .collect();
    let tr = GpmTranscription::new(
        ocp(sc, r.w, obstacles, r.formulation),
        r.segments,
        r.nodes / r.segments,
        r.g.tf_s,
        1.0,
    )?;
    // pack/unpack: the values exactly as the solver sees them (start and goal fixed)
    let values = tr.unpack(&tr.pack(&node_values_from_guess(&tr, &r.g))?);
    Ok(node_rows(&ContinuousSolution::new(tr.basis(), &values)))
}

/// Plans one objective of a scenario.
///
/// # Errors
/// [`PlannerError`] for unknown objectives, unreadable guess files, invalid overrides or
/// settings. A solve that does not converge is **not** an error: check `status`.
pub fn plan(sc: &Scenario, opts: &PlanOptions) -> Result<Plan, PlannerError> {
    plan_rounds(sc, opts, SAFE_ROUNDS_MAX)
}

/// Solves of the safe formulation's loop in a plan, the first included.
const SAFE_ROUNDS_MAX: usize = 5;

/// [`plan`] with at most `safe_rounds` solves in the safe formulation's loop (the
/// intermediate plan of the mesh sequence, a warm start only, runs one).
fn plan_rounds(
    sc: &Scenario,
    opts: &PlanOptions,
    safe_rounds: usize,
) -> Result<Plan, PlannerError> {
    let t_start = Instant::now();
    let Resolved {
        obj,
        w,
        formulation,
        nodes,
        segments,
        settings,
        vehicle_radius,
        margin,
        clearance,
        choice,
        g,
    } = resolve(sc, opts)?;
    // two-level mesh: a cheap single-segment solve on few LG points moves the guess into the
    // basin of a good local optimum; its continuous solution is the full problem's guess
    let coarse = opts.coarse_nodes.unwrap_or(sc.planner.coarse_nodes);
    let mut earlier_iterations = 0;
    // For objectives with an energy term, and for minimum time from the linear guess only: a
    // min-time plan's bang-bang thrust is poorly represented on 10 LG points, and the coarse
    // path cuts obstacles by up to 1-2 m between nodes, so from the spline guess the fine
    // solve ends at a worse local optimum (measured, paper scenario: 55.0 s instead of 53.3 s
    // at N = 50; at N = 200 3.0 s instead of 1.3 s of solve time). The linear guess runs
    // through the obstacles' centres, where the fine solve alone creeps (elastic steps, see
    // docs/NUMERICS.md) and fails at N = 20 and 30 and in every random obstacle field of
    // `auv bench`; with the coarse start it converges at every N of the paper scenario's node
    // sweep and in 4 of the 5 fields, 1.3-16× faster, at a tf from 1.2 % below to 1.7 % above
    // the fine solve's own (N = 50: 55.89 s in 0.59 s against 54.95 s in 8.8 s)
    let coarse_wanted = w.1 > 0.0 || matches!(choice, GuessChoice::Linear);
    // Mesh sequence: with an energy term, a plan on 4x `intermediate_nodes` points or more
    // starts from the plan on `intermediate_nodes` points (one solve, see below) instead of
    // the coarse solve.
    // Measured (AMD machine, one run each, the five scenarios x both formulations x both
    // guesses, joint objective, against the same build with the stage off; docs/BENCHMARKS.md
    // "What changed the speed"): at N = 200 2.0x less time in all (24.2 -> 12.0 s), 0.77-7.5x
    // per plan (slower on the crossing scenario), J the same except moving_start's paper
    // formulation (+1.4 %: the N = 50 plan's local optimum) and two narrow-scenario plans
    // `acceptable` instead of `converged`; at N = 120 slower in 12 of 20 (0.63-1.8x), hence the
    // factor 4; minimum time is not staged (from the spline guess 0.93-1.76x, from the linear
    // guess as slow or slower at N = 200, every fine solve creeping as from any start)
    let intermediate = opts
        .intermediate_nodes
        .unwrap_or(sc.planner.intermediate_nodes);
    let staged = w.1 > 0.0
        && intermediate >= 3
        && nodes >= 4 * intermediate
        && !matches!(choice, GuessChoice::File(_));
    let staged_guess = if staged {
        let o = PlanOptions {
            nodes: Some(intermediate),
            segments: Some(model::auto_segments(intermediate)),
            intermediate_nodes: Some(0),
            ..opts.clone()
        };
        // one solve, no safe rounds: the full plan runs its own (measured, safe formulation,
        // joint, N = 200, the five scenarios x both guesses, interleaved: 7.55 -> 6.62 s in
        // all, fewer SQP iterations in 7 of 10, the same J and statuses)
        let p = plan_rounds(sc, &o, 1)?;
        earlier_iterations = p.iterations;
        // a failed intermediate plan falls back to the coarse stage
        p.status.is_success().then(|| Guess {
            trajectory: p.solution.sample(20 * intermediate + 1),
            tf_s: p.tf_s,
            label: g.label.clone(),
        })
    } else {
        None
    };
    let (g, warm_start) = if let Some(sg) = staged_guess {
        (
            sg,
            WarmStart::MeshSequence {
                nodes: intermediate,
            },
        )
    } else if coarse >= 3
        && coarse < nodes
        && coarse_wanted
        && !matches!(choice, GuessChoice::File(_))
    {
        let obstacles: Vec<Ellipse> = sc.obstacles.iter().map(|e| e.inflated(clearance)).collect();
        let (cg, it) = coarse_guess(sc, w, obstacles, formulation, coarse, &g, &settings)?;
        // a failed coarse solve's iterations count too: the plan spent them
        earlier_iterations += it;
        match cg {
            Some(cg) => (cg, WarmStart::Coarse { nodes: coarse }),
            None => (g, WarmStart::None),
        }
    } else {
        (g, WarmStart::None)
    };
    let tf_ref = g.tf_s;
    let cost_scale = cost_ref(w, &g);
    let mut inflation = vec![clearance; sc.obstacles.len()];
    let mut rounds = Vec::new();
    let mut z_prev: Option<Vec<f64>> = None;
    let mut y_prev: Option<(Vec<f64>, Vec<f64>)> = None;
    let mut iterations = earlier_iterations;
    let max_rounds = if formulation == Formulation::Safe {
        safe_rounds.max(1)
    } else {
        1
    };
    loop {
        let obstacles: Vec<Ellipse> = sc
            .obstacles
            .iter()
            .zip(&inflation)
            .map(|(e, &c)| e.inflated(c))
            .collect();
        let tr = GpmTranscription::new(
            ocp(sc, w, obstacles, formulation),
            segments,
            nodes / segments,
            tf_ref,
            cost_scale,
        )?;
        let z0 = match &z_prev {
            Some(z) => z.clone(),
            None => tr.pack(&node_values_from_guess(&tr, &g))?,
        };
        let y0 = y_prev.as_ref().map(|(a, b)| (a.as_slice(), b.as_slice()));
        let res = sqp::solve_warm(&tr, &z0, y0, &settings)?;
        iterations += res.stats.n_iter;
        let values = tr.unpack(&res.z);
        let sol = ContinuousSolution::new(tr.basis(), &values)
            .with_control_bounds(&tr.problem().u_lb, &tr.problem().u_ub);
        let (node_min, path_min) = path_clearance(&sol, &sc.obstacles, 20);
        let path_clear = path_min
            .iter()
            .map(|d| d - vehicle_radius)
            .fold(f64::INFINITY, f64::min);
        rounds.push(SafeRound {
            inflation_m: inflation.clone(),
            status: res.status,
            iterations: res.stats.n_iter,
            min_clearance_path_m: path_clear,
        });
        let violated: Vec<usize> = (0..sc.obstacles.len())
            .filter(|&o| path_min[o] - vehicle_radius < margin - 1e-9)
            .collect();
        let done = !res.status.is_success()
            || formulation == Formulation::Paper
            || violated.is_empty()
            || rounds.len() >= max_rounds;
        if done {
            let (cost, energy) = tr.physical_cost(&res.z);
            let mean_tu_n = sol.node_u.iter().map(|u| u[0]).sum::<f64>() / sol.node_u.len() as f64;
            let node_clear = node_min
                .iter()
                .map(|d| d - vehicle_radius)
                .fold(f64::INFINITY, f64::min);
            let plan = Plan {
                scenario: sc.name.clone(),
                objective: obj.name.clone(),
                weights: w,
                guess: g.label.clone(),
                formulation,
                nodes,
                segments,
                warm_start,
                status: res.status,
                iterations,
                warm_start_iterations: earlier_iterations,
                solve_time_s: t_start.elapsed().as_secs_f64(),
                tf_s: values.tf_s,
                cost,
                energy,
                mean_tu_n,
                vehicle_radius_m: vehicle_radius,
                min_clearance_nodes_m: if sc.obstacles.is_empty() {
                    f64::INFINITY
                } else {
                    node_clear
                },
                min_clearance_path_m: if sc.obstacles.is_empty() {
                    f64::INFINITY
                } else {
                    path_clear
                },
                clearance_per_obstacle_m: path_min.iter().map(|d| d - vehicle_radius).collect(),
                max_violation: res.infeasibility,
                solution: sol,
                stats: res.stats,
                history: res.history,
                rounds,
            };
            check_finite(&plan)?;
            return Ok(plan);
        }
        for &o in &violated {
            inflation[o] += margin - (path_min[o] - vehicle_radius) + 0.02;
        }
        z_prev = Some(res.z.clone());
        y_prev = Some((res.y_eq.clone(), res.y_ineq.clone()));
        let _ = tr.n();
    }
}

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

    /// Min-time (no coarse warm start) in the paper formulation at 10 LG points.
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

    /// `path_clearance` without its lower-bound skip: every sample's exact distance.
    fn path_clearance_every_sample(
        sol: &ContinuousSolution,
        obstacles: &[Ellipse],
        samples_per_interval: usize,
    ) -> Vec<f64> {
        let ts = clearance_sample_times(sol, samples_per_interval);
        let mut x = vec![0.0; 6];
        let mut dist = |t: f64, e: &Ellipse| {
            sol.state_at(t, &mut x);
            e.signed_distance(x[0], x[1]).0
        };
        obstacles
            .iter()
            .map(|e| {
                let d: Vec<f64> = ts.iter().map(|&t| dist(t, e)).collect();
                refined_minimum(&ts, &d, &mut |t| dist(t, e))
            })
            .collect()
    }

    #[test]
    fn path_clearance_skips_only_samples_that_cannot_matter() {
        let (sc, opts) = min_time_10();
        let p = plan(&sc, &opts).expect("plan");
        let sol = &p.solution;
        // elongated ellipses on both sides of the path at 0.2-6 m, both orientations, and the
        // scenario's own obstacles: the skip must not change a single distance
        let mut obstacles = sc.obstacles.clone();
        let mut x = vec![0.0; 6];
        for (i, frac) in [0.1, 0.3, 0.5, 0.7, 0.9].iter().enumerate() {
            sol.state_at(frac * sol.tf_s, &mut x);
            for (j, off) in [0.2, 1.0, 2.5, 6.0].iter().enumerate() {
                let radii: [f64; 2] = if (i + j) % 2 == 0 {
                    [3.0, 0.4]
                } else {
                    [0.4, 3.0]
                };
                let r = radii[0].max(radii[1]);
                obstacles.push(Ellipse {
                    center: [x[0] + off + r, x[1] - off - r],
                    radii,
                });
            }
        }
        let (_, fast) = path_clearance(sol, &obstacles, 20);
        let every = path_clearance_every_sample(sol, &obstacles, 20);
        assert_eq!(fast, every);
        // some of the added obstacles come close to the path, others do not
        assert!(every.iter().any(|&d| d < 1.0) && every.iter().any(|&d| d > 5.0));
    }

    #[test]
    fn plan_setup_is_what_plan_solves() {
        let (sc, opts) = min_time_10();
        let s = plan_setup(&sc, &opts).expect("setup");
        let res = sqp::solve(&s.transcription, &s.z0, &s.settings).expect("solve");
        let p = plan(&sc, &opts).expect("plan");
        assert_eq!(res.status, p.status);
        assert_eq!(res.stats.n_iter, p.stats.n_iter);
        assert_eq!(res.stats.n_qp, p.stats.n_qp);
        let tf = s.transcription.unpack(&res.z).tf_s;
        assert!((tf - p.tf_s).abs() <= 1e-12 * p.tf_s, "{tf} vs {}", p.tf_s);
    }

    #[test]
    fn first_qp_solves_like_the_first_iteration() {
        let (sc, opts) = min_time_10();
        let s = plan_setup(&sc, &opts).expect("setup");
        let mut qp = sqp::first_qp(&s.transcription, &s.z0, &s.settings).expect("first QP");
        assert_eq!(qp.n(), s.transcription.n());
        let a = qp.solve();
        assert!(a.status.is_usable(), "{:?}", a.status);
        // solving again (an update of the same solver, not a fresh setup) gives the same
        // step to the QP's accuracy
        let b = qp.solve();
        assert!(b.status.is_usable(), "{:?}", b.status);
        let dx =
            a.x.iter()
                .zip(&b.x)
                .map(|(u, v)| (u - v).abs())
                .fold(0.0, f64::max);
        let xmax = a.x.iter().fold(0.0, |m: f64, v| m.max(v.abs()));
        assert!(dx <= 1e-5 * (1.0 + xmax), "{dx} (|x| up to {xmax})");
        // the solver's first iteration solved this QP (perhaps among others)
        let one = SqpSettings {
            max_iter: 1,
            ..s.settings.clone()
        };
        let res = sqp::solve(&s.transcription, &s.z0, &one).expect("solve");
        assert!(res.history[0].qp_iterations >= a.iterations);
        assert_eq!(res.history[0].exact_hessian, qp.exact_hessian);
    }
}
