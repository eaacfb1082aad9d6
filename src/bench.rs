//! `auv bench`: how long the planner takes and where the time goes, over two sweeps.
//!
//! - **Node sweep**: the base scenario at every node count N of the sweep.
//! - **Obstacle sweep**: generated scenarios ([`obstacles`]) with the base scenario's vehicle,
//!   bounds, objectives and settings but a 60 m × 60 m area with a given number of random
//!   circles and ellipses, at one node count.
//!
//! Each sweep point is planned for every objective and initial guess of the run, `repeats`
//! times, with [`planner::plan()`] as `auv plan` would (so the time includes the guess, the
//! coarse warm start and the clearance check). A configuration's row gives the median,
//! minimum and maximum wall time over its runs and, from its *representative run* (the run
//! of median time; for an even count the faster of the two middle ones), the iteration
//! counts, tf, J and the time split:
//!
//! ```text
//! plan wall time = deriv + QP setup + QP solve + line search + other SQP + outside SQP
//!   deriv        derivatives, Hessian convexification and its positive-definiteness tests
//!   QP setup     QP assembly and Clarabel setup/update
//!   QP solve     Clarabel's interior-point iterations
//!   line search  the line search's own work (its second-order-correction QPs are counted
//!                under QP setup / QP solve)
//!   other SQP    the rest of the last SQP solve (KKT tests, filter, workspace, bookkeeping)
//!   outside SQP  the plan's time outside its last SQP solve: guess, coarse warm start,
//!                earlier safe-formulation rounds, transcription, clearance check
//! ```
//!
//! After each sweep's table, its growth table: per objective and guess, the exponent p of a
//! least-squares fit of the median time ≈ c·sizeᵖ (size N or the obstacle count), over every
//! size and between the two largest, and of the last SQP solve's time per iteration
//! ([`Growth`]); p = 1 is linear growth.
//!
//! The first five parts and the QP counters are those of the last SQP solve
//! ([`planner::Plan::stats`]). Any run that does not succeed (status other than `converged`
//! or `acceptable`, or a planner error) shows in the status column and fails the run (see
//! `auv bench --help` for the exit codes).

pub mod machine;
pub mod obstacles;

use std::fmt::Write as _;
use std::io;
use std::time::Instant;

use model::{Formulation, GuessKind, Scenario};
use planner::sqp::SqpStats;
use planner::{GuessChoice, Plan, PlanOptions};

use crate::error::{invalid_input, is_user_error};
use crate::pipeline;
use crate::report::cell;

/// Which sweep a configuration belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sweep {
    /// The base scenario at several node counts.
    Nodes,
    /// Generated scenarios with several obstacle counts.
    Obstacles,
}

impl Sweep {
    /// `nodes` or `obstacles`, as in the CSV.
    pub fn as_str(self) -> &'static str {
        match self {
            Sweep::Nodes => "nodes",
            Sweep::Obstacles => "obstacles",
        }
    }
}

/// What a benchmark runs. Lists are run in the order given.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchSettings {
    /// Node counts N of the node sweep (each 2..=400).
    pub nodes: Vec<usize>,
    /// Obstacle counts of the obstacle sweep.
    pub obstacle_counts: Vec<usize>,
    /// Node count N of the obstacle sweep (2..=400).
    pub obstacle_nodes: usize,
    /// Seed of the obstacle generator.
    pub seed: u64,
    /// Initial guesses.
    pub guesses: Vec<GuessKind>,
    /// Objective names; empty means every objective of the base scenario.
    pub objectives: Vec<String>,
    /// Obstacle formulation of every plan.
    pub formulation: Formulation,
    /// LG segments K; 0 takes the scenario's `planner.segments` (0 there: automatic).
    pub segments: usize,
    /// Plans per configuration (≥ 1).
    pub repeats: usize,
    /// SQP iteration limit replacing the scenario's `planner.max_iter`.
    pub max_iter: Option<usize>,
}

impl BenchSettings {
    /// Default node counts of the node sweep.
    pub const DEFAULT_NODES: [usize; 7] = [10, 20, 30, 50, 80, 120, 200];
    /// Default obstacle counts of the obstacle sweep.
    pub const DEFAULT_OBSTACLES: [usize; 5] = [4, 8, 16, 32, 64];
    /// Default node count of the obstacle sweep.
    pub const DEFAULT_OBSTACLE_NODES: usize = 30;
    /// Default repeats.
    pub const DEFAULT_REPEATS: usize = 5;
    /// Node counts of `--quick`.
    pub const QUICK_NODES: [usize; 2] = [10, 20];
    /// Obstacle counts of `--quick`.
    pub const QUICK_OBSTACLES: [usize; 2] = [4, 8];
}

impl Default for BenchSettings {
    /// The full default sweep: N = 10, 20, 30, 50, 80, 120, 200; 4, 8, 16, 32, 64 obstacles
    /// at N = 30, seed 1; both guesses, every objective, the paper formulation, automatic
    /// segments, 5 repeats, the scenario's iteration limit.
    fn default() -> Self {
        Self {
            nodes: Self::DEFAULT_NODES.to_vec(),
            obstacle_counts: Self::DEFAULT_OBSTACLES.to_vec(),
            obstacle_nodes: Self::DEFAULT_OBSTACLE_NODES,
            seed: 1,
            guesses: vec![GuessKind::Linear, GuessKind::Spline],
            objectives: Vec::new(),
            formulation: Formulation::Paper,
            segments: 0,
            repeats: Self::DEFAULT_REPEATS,
            max_iter: None,
        }
    }
}

/// One configuration: a scenario and the options of its plans.
#[derive(Debug, Clone)]
pub struct Case {
    /// The sweep it belongs to.
    pub sweep: Sweep,
    /// The scenario planned (the base one, or a generated one).
    pub scenario: Scenario,
    /// Total LG points N.
    pub nodes: usize,
    /// Objective name.
    pub objective: String,
    /// Initial guess.
    pub guess: GuessKind,
    /// Obstacle formulation.
    pub formulation: Formulation,
    /// The options passed to the planner.
    pub options: PlanOptions,
}

impl Case {
    /// `paper N=30 min-time spline`.
    pub fn label(&self) -> String {
        format!(
            "{} N={} {} {}",
            self.scenario.name,
            self.nodes,
            self.objective,
            self.guess.as_str()
        )
    }
}

/// The first element of `v` that appears twice.
fn duplicate<T: PartialEq>(v: &[T]) -> Option<&T> {
    v.iter()
        .enumerate()
        .find(|(i, x)| v[..*i].contains(x))
        .map(|(_, x)| x)
}

/// The configurations of a run, in run order: the node sweep (N × objective × guess), then
/// the obstacle sweep (count × objective × guess). Every argument is checked and every
/// scenario generated here, before anything is planned.
///
/// # Errors
/// Invalid input naming the option: an empty run, a repeated list entry, a node count out
/// of 2..=400, a segment count that does not divide a node count, an objective the base
/// scenario does not have, zero repeats or iterations, an obstacle count that does not fit
/// the area.
pub fn cases(base: &Scenario, s: &BenchSettings) -> anyhow::Result<Vec<Case>> {
    if s.repeats == 0 {
        return Err(invalid_input("--repeats: must be >= 1"));
    }
    if let Some(m) = s.max_iter
        && !(1..=model::scenario::MAX_ITER_LIMIT).contains(&m)
    {
        return Err(invalid_input(format!(
            "--max-iter: must be in 1..={}, got {m}",
            model::scenario::MAX_ITER_LIMIT
        )));
    }
    if s.nodes.is_empty() && s.obstacle_counts.is_empty() {
        return Err(invalid_input(
            "nothing to run: --nodes and --obstacles are both empty",
        ));
    }
    if s.guesses.is_empty() {
        return Err(invalid_input("--guesses: give at least one guess"));
    }
    if let Some(n) = duplicate(&s.nodes) {
        return Err(invalid_input(format!("--nodes: {n} is listed twice")));
    }
    if let Some(n) = duplicate(&s.obstacle_counts) {
        return Err(invalid_input(format!("--obstacles: {n} is listed twice")));
    }
    if let Some(g) = duplicate(&s.guesses) {
        return Err(invalid_input(format!(
            "--guesses: {} is listed twice",
            g.as_str()
        )));
    }
    if let Some(o) = duplicate(&s.objectives) {
        return Err(invalid_input(format!("--objectives: {o} is listed twice")));
    }
    let mut node_counts: Vec<(&str, usize)> = s.nodes.iter().map(|&n| ("--nodes", n)).collect();
    if !s.obstacle_counts.is_empty() {
        node_counts.push(("--obstacle-nodes", s.obstacle_nodes));
    }
    for &(option, n) in &node_counts {
        if !model::is_plan_nodes(n) {
            return Err(invalid_input(format!(
                "{option}: {n} is not in {}..={}",
                model::MIN_NODES,
                model::MAX_NODES
            )));
        }
        let k = s.segments;
        if k > 0 && n / k < 2 {
            return Err(invalid_input(format!(
                "--segments {k}: N = {n} ({option}) cannot be split into {k} segments of >= 2 \
                 LG points"
            )));
        }
    }
    let objectives: Vec<String> = if s.objectives.is_empty() {
        base.objectives.iter().map(|o| o.name.clone()).collect()
    } else {
        for o in &s.objectives {
            if base.objective(o).is_none() {
                return Err(invalid_input(format!(
                    "--objectives: the base scenario {:?} has no objective {o:?} (it has: {})",
                    base.name,
                    base.objectives
                        .iter()
                        .map(|o| o.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                )));
            }
        }
        s.objectives.clone()
    };
    let mut base = base.clone();
    if let Some(m) = s.max_iter {
        base.planner.max_iter = m;
    }
    let layout = obstacles::Layout::square_60m();
    let mut scenarios: Vec<(Sweep, Scenario, usize)> = s
        .nodes
        .iter()
        .map(|&n| (Sweep::Nodes, base.clone(), n))
        .collect();
    for &count in &s.obstacle_counts {
        let obs = obstacles::generate(&layout, count, s.seed).map_err(|e| {
            invalid_input(format!(
                "--obstacles {count}: {e} (60 m x 60 m area, seed {})",
                s.seed
            ))
        })?;
        let sc = obstacles::scenario(&base, &layout, obs, s.seed).map_err(|e| {
            invalid_input(format!(
                "--obstacles {count}: the generated scenario is invalid: {e}"
            ))
        })?;
        scenarios.push((Sweep::Obstacles, sc, s.obstacle_nodes));
    }
    let mut out = Vec::new();
    for (sweep, sc, nodes) in scenarios {
        for objective in &objectives {
            for &guess in &s.guesses {
                let options = PlanOptions {
                    objective: Some(objective.clone()),
                    guess: Some(match guess {
                        GuessKind::Linear => GuessChoice::Linear,
                        GuessKind::Spline => GuessChoice::Spline,
                    }),
                    nodes: Some(nodes),
                    segments: (s.segments > 0).then_some(s.segments),
                    formulation: Some(s.formulation),
                    ..Default::default()
                };
                out.push(Case {
                    sweep,
                    scenario: sc.clone(),
                    nodes,
                    objective: objective.clone(),
                    guess,
                    formulation: s.formulation,
                    options,
                });
            }
        }
    }
    Ok(out)
}

/// Where the wall time of one plan went, s (see the module docs); the parts add up to the
/// plan's wall time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeSplit {
    /// Derivatives, Hessian convexification and its PD tests, s.
    pub deriv_s: f64,
    /// QP assembly and Clarabel setup/update, s.
    pub qp_setup_s: f64,
    /// Clarabel solves, s.
    pub qp_solve_s: f64,
    /// The line search without its QPs, s.
    pub line_search_s: f64,
    /// The rest of the last SQP solve, s.
    pub other_sqp_s: f64,
    /// The plan outside its last SQP solve, s.
    pub outside_sqp_s: f64,
}

impl TimeSplit {
    /// The split of a plan of wall time `plan_s` whose last SQP solve has `stats`.
    pub fn new(stats: &SqpStats, plan_s: f64) -> Self {
        let line_search_s = (stats.line_search_time_s - stats.line_search_qp_time_s).max(0.0);
        let parts = stats.deriv_time_s + stats.qp_setup_time_s + stats.qp_solve_time_s;
        Self {
            deriv_s: stats.deriv_time_s,
            qp_setup_s: stats.qp_setup_time_s,
            qp_solve_s: stats.qp_solve_time_s,
            line_search_s,
            other_sqp_s: (stats.total_time_s - parts - line_search_s).max(0.0),
            outside_sqp_s: (plan_s - stats.total_time_s).max(0.0),
        }
    }

    /// The parts in column order.
    pub fn parts(&self) -> [f64; 6] {
        [
            self.deriv_s,
            self.qp_setup_s,
            self.qp_solve_s,
            self.line_search_s,
            self.other_sqp_s,
            self.outside_sqp_s,
        ]
    }
}

/// What one plan measured.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// Planner status (`converged`, `max_iterations`, ...).
    pub status: &'static str,
    /// True for `converged` and `acceptable`.
    pub success: bool,
    /// LG segments used.
    pub segments: usize,
    /// Wall time of the whole plan, s.
    pub solve_time_s: f64,
    /// SQP iterations of the whole plan (coarse solve and every round included).
    pub iterations: usize,
    /// Counters and timings of the last SQP solve.
    pub stats: SqpStats,
    /// Final time, s.
    pub tf_s: f64,
    /// J = w1·tf + w2·energy.
    pub cost: f64,
}

impl Measured {
    /// The measurements of a plan.
    pub fn from_plan(p: &Plan) -> Self {
        Self {
            status: p.status.as_str(),
            success: p.status.is_success(),
            segments: p.segments,
            solve_time_s: p.solve_time_s,
            iterations: p.iterations,
            stats: p.stats,
            tf_s: p.tf_s,
            cost: p.cost,
        }
    }

    /// SQP iterations of the solves before the last one (coarse warm start, earlier rounds).
    pub fn earlier_iterations(&self) -> usize {
        self.iterations.saturating_sub(self.stats.n_iter)
    }

    /// Where the time went.
    pub fn split(&self) -> TimeSplit {
        TimeSplit::new(&self.stats, self.solve_time_s)
    }
}

/// How one planning run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    /// The planner returned a plan (converged or not).
    Planned(Measured),
    /// The planner returned an error (not an input error: those abort the benchmark).
    Error(String),
}

/// One configuration and its runs.
#[derive(Debug, Clone)]
pub struct Row {
    /// The configuration.
    pub case: Case,
    /// Its runs, in order.
    pub outcomes: Vec<Outcome>,
}

impl Row {
    /// The runs that returned a plan.
    pub fn planned(&self) -> Vec<&Measured> {
        self.outcomes
            .iter()
            .filter_map(|o| match o {
                Outcome::Planned(m) => Some(m),
                Outcome::Error(_) => None,
            })
            .collect()
    }

    /// Runs that did not succeed (not converged, or an error).
    pub fn failed(&self) -> usize {
        self.outcomes
            .iter()
            .filter(|o| !matches!(o, Outcome::Planned(m) if m.success))
            .count()
    }

    /// Runs that ended in a planner error.
    pub fn errors(&self) -> usize {
        self.outcomes
            .iter()
            .filter(|o| matches!(o, Outcome::Error(_)))
            .count()
    }

    /// The statuses in order of first appearance with their counts.
    fn status_counts(&self) -> Vec<(&str, usize)> {
        let mut seen: Vec<(&str, usize)> = Vec::new();
        for o in &self.outcomes {
            let s = match o {
                Outcome::Planned(m) => m.status,
                Outcome::Error(_) => "error",
            };
            match seen.iter_mut().find(|(x, _)| *x == s) {
                Some((_, c)) => *c += 1,
                None => seen.push((s, 1)),
            }
        }
        seen
    }

    /// `converged`, or `converged ×4, max_time ×1` when the runs differ.
    pub fn status(&self) -> String {
        let counts = self.status_counts();
        match counts.as_slice() {
            [(s, _)] => (*s).to_string(),
            _ => counts
                .iter()
                .map(|(s, c)| format!("{s} ×{c}"))
                .collect::<Vec<_>>()
                .join(", "),
        }
    }

    /// The status for the CSV: `converged`, or `converged:4;max_time:1`.
    pub fn status_csv(&self) -> String {
        let counts = self.status_counts();
        match counts.as_slice() {
            [(s, _)] => (*s).to_string(),
            _ => counts
                .iter()
                .map(|(s, c)| format!("{s}:{c}"))
                .collect::<Vec<_>>()
                .join(";"),
        }
    }

    /// The planned runs sorted by wall time.
    fn by_time(&self) -> Vec<&Measured> {
        let mut v = self.planned();
        v.sort_by(|a, b| a.solve_time_s.total_cmp(&b.solve_time_s));
        v
    }

    /// The run of median wall time (the faster middle one for an even count).
    pub fn representative(&self) -> Option<&Measured> {
        let v = self.by_time();
        let k = v.len().saturating_sub(1) / 2;
        v.get(k).copied()
    }

    /// (median, min, max) wall time over the planned runs, s; the median of an even count
    /// is the mean of the two middle runs.
    pub fn times_s(&self) -> Option<(f64, f64, f64)> {
        let v = self.by_time();
        let (first, last) = (v.first()?, v.last()?);
        let m = v.len() / 2;
        let median = if v.len() % 2 == 1 {
            v[m].solve_time_s
        } else {
            0.5 * (v[m - 1].solve_time_s + v[m].solve_time_s)
        };
        Some((median, first.solve_time_s, last.solve_time_s))
    }
}

/// Plans one configuration `repeats` times.
///
/// # Errors
/// An input error of the planner (which [`cases`] should have caught); other planner errors
/// are recorded as [`Outcome::Error`].
pub fn run_case(case: &Case, repeats: usize) -> anyhow::Result<Row> {
    let mut outcomes = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        match pipeline::plan(&case.scenario, &case.options) {
            Ok(p) => outcomes.push(Outcome::Planned(Measured::from_plan(&p))),
            Err(e) if is_user_error(&e) => return Err(e),
            Err(e) => outcomes.push(Outcome::Error(error_text(&e))),
        }
    }
    Ok(Row {
        case: case.clone(),
        outcomes,
    })
}

/// `outer: cause: ...` of an error.
fn error_text(e: &anyhow::Error) -> String {
    e.chain()
        .map(|c| c.to_string())
        .collect::<Vec<_>>()
        .join(": ")
}

/// The progress line of a finished configuration.
pub fn progress_line(k: usize, total: usize, row: &Row, elapsed_s: f64) -> String {
    let mut s = format!(
        "[{k}/{total}] {} {}: {}",
        row.case.sweep.as_str(),
        row.case.label(),
        row.status()
    );
    if let Some((med, lo, hi)) = row.times_s() {
        let _ = write!(s, ", median {med:.3} s (min {lo:.3}, max {hi:.3})");
    }
    if let Some(m) = row.representative() {
        let _ = write!(s, ", {} SQP iterations", m.iterations);
    }
    let _ = write!(s, "; {elapsed_s:.1} s elapsed");
    s
}

/// Runs every configuration, reporting each finished one to `progress`.
///
/// # Errors
/// As [`run_case`].
pub fn run(
    cases: &[Case],
    repeats: usize,
    progress: &mut dyn FnMut(&str),
) -> anyhow::Result<Vec<Row>> {
    let t0 = Instant::now();
    let mut rows = Vec::with_capacity(cases.len());
    for (k, case) in cases.iter().enumerate() {
        let row = run_case(case, repeats)?;
        progress(&progress_line(
            k + 1,
            cases.len(),
            &row,
            t0.elapsed().as_secs_f64(),
        ));
        rows.push(row);
    }
    Ok(rows)
}

/// Columns of `bench.csv`, one row per configuration.
pub const CSV_COLUMNS: [&str; 30] = [
    "sweep",
    "scenario",
    "obstacles",
    "nodes",
    "segments",
    "objective",
    "guess",
    "formulation",
    "runs",
    "failed",
    "status",
    "solve_time_median_s",
    "solve_time_min_s",
    "solve_time_max_s",
    "sqp_iterations",
    "last_solve_sqp_iterations",
    "qp_solves",
    "qp_ip_iterations",
    "qp_by_active_set",
    "active_set_factorizations",
    "active_set_updates",
    "pd_tests",
    "deriv_time_s",
    "qp_setup_time_s",
    "qp_solve_time_s",
    "line_search_time_s",
    "other_sqp_time_s",
    "outside_sqp_time_s",
    "tf_s",
    "cost",
];

/// The [`CSV_COLUMNS`] cells of a row; the measurements of a row without any plan are empty.
pub fn csv_values(row: &Row) -> Vec<String> {
    let c = &row.case;
    let mut v = vec![
        c.sweep.as_str().to_string(),
        c.scenario.name.clone(),
        c.scenario.obstacles.len().to_string(),
        c.nodes.to_string(),
        row.representative()
            .map(|m| m.segments.to_string())
            .unwrap_or_default(),
        c.objective.clone(),
        c.guess.as_str().to_string(),
        c.formulation.as_str().to_string(),
        row.outcomes.len().to_string(),
        row.failed().to_string(),
        row.status_csv(),
    ];
    match row.times_s() {
        Some((med, lo, hi)) => v.extend([cell(med), cell(lo), cell(hi)]),
        None => v.extend(std::iter::repeat_n(String::new(), 3)),
    }
    match row.representative() {
        Some(m) => {
            v.extend([
                m.iterations.to_string(),
                m.stats.n_iter.to_string(),
                m.stats.n_qp.to_string(),
                m.stats.n_qp_iter.to_string(),
                m.stats.n_qp_active_set.to_string(),
                m.stats.n_kkt_factorizations.to_string(),
                m.stats.n_kkt_updates.to_string(),
                m.stats.n_pd_tests.to_string(),
            ]);
            v.extend(m.split().parts().iter().map(|&x| cell(x)));
            v.extend([cell(m.tf_s), cell(m.cost)]);
        }
        None => v.extend(std::iter::repeat_n(String::new(), 16)),
    }
    v
}

/// `bench.csv`.
///
/// # Errors
/// Only if the CSV writer fails (an internal error).
pub fn csv(rows: &[Row]) -> io::Result<Vec<u8>> {
    let cells: Vec<Vec<String>> = rows.iter().map(csv_values).collect();
    crate::report::table_csv(&CSV_COLUMNS, &cells)
}

/// What `bench.md` says about the run besides the tables.
#[derive(Debug, Clone)]
pub struct Header {
    /// The command line, as typed.
    pub command_line: String,
    /// Where the base scenario came from.
    pub base_label: String,
    /// The base scenario.
    pub base: Scenario,
    /// The host.
    pub machine: machine::Machine,
    /// The git commit of the measured build (or why it is unknown).
    pub commit: String,
    /// Start of the run (UTC).
    pub date: String,
    /// Load averages at the start and at the end.
    pub load: (String, String),
    /// Wall time of the whole run, s.
    pub wall_time_s: f64,
}

const TABLE_HEAD: &str = "| obstacles | N | segments | objective | guess | runs | status | \
tf (s) | J | SQP iterations | QP solves | by active set | QP IP iterations | active-set \
factorizations | active-set updates | PD tests | median time (s) | min (s) | max (s) | ms / factorization | deriv % | \
QP setup % | QP solve % | line search % | other SQP % | outside SQP % |\n\
|---:|---:|---:|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";

/// One markdown table row.
fn table_row(row: &Row) -> String {
    let c = &row.case;
    let rep = row.representative();
    let opt = |f: &dyn Fn(&Measured) -> String| rep.map(f).unwrap_or_default();
    let times = row.times_s();
    let time = |k: usize| {
        times
            .map(|t| format!("{:.3}", [t.0, t.1, t.2][k]))
            .unwrap_or_default()
    };
    let sqp = opt(&|m| {
        if m.earlier_iterations() > 0 {
            format!(
                "{} ({} + {})",
                m.iterations,
                m.earlier_iterations(),
                m.stats.n_iter
            )
        } else {
            m.iterations.to_string()
        }
    });
    let ms_per_factorization = opt(&|m| {
        let factorizations = m.stats.n_qp_iter + m.stats.n_kkt_factorizations;
        if factorizations > 0 {
            format!(
                "{:.3}",
                1e3 * m.stats.qp_solve_time_s / factorizations as f64
            )
        } else {
            String::new()
        }
    });
    let split: Vec<String> = match rep {
        Some(m) if m.solve_time_s > 0.0 => m
            .split()
            .parts()
            .iter()
            .map(|p| format!("{:.1}", 100.0 * p / m.solve_time_s))
            .collect(),
        _ => vec![String::new(); 6],
    };
    let status = if row.failed() > 0 {
        format!("**{}**", row.status())
    } else {
        row.status()
    };
    let cells = [
        c.scenario.obstacles.len().to_string(),
        c.nodes.to_string(),
        opt(&|m| m.segments.to_string()),
        c.objective.clone(),
        c.guess.as_str().to_string(),
        row.outcomes.len().to_string(),
        status,
        opt(&|m| format!("{:.3}", m.tf_s)),
        opt(&|m| format!("{:.3}", m.cost)),
        sqp,
        opt(&|m| m.stats.n_qp.to_string()),
        opt(&|m| m.stats.n_qp_active_set.to_string()),
        opt(&|m| m.stats.n_qp_iter.to_string()),
        opt(&|m| m.stats.n_kkt_factorizations.to_string()),
        opt(&|m| m.stats.n_kkt_updates.to_string()),
        opt(&|m| m.stats.n_pd_tests.to_string()),
        time(0),
        time(1),
        time(2),
        ms_per_factorization,
    ];
    format!("| {} | {} |\n", cells.join(" | "), split.join(" | "))
}

/// The exponent p of the power law y ≈ c·xᵖ fitted by least squares to log y against log x
/// (p = 1: linear growth). None with fewer than two distinct x or any point not positive
/// and finite.
pub fn power_law_exponent(points: &[(f64, f64)]) -> Option<f64> {
    if points
        .iter()
        .any(|&(x, y)| !(x.is_finite() && y.is_finite() && x > 0.0 && y > 0.0))
    {
        return None;
    }
    let n = points.len() as f64;
    let logs: Vec<(f64, f64)> = points.iter().map(|&(x, y)| (x.ln(), y.ln())).collect();
    let mean_x = logs.iter().map(|p| p.0).sum::<f64>() / n;
    let mean_y = logs.iter().map(|p| p.1).sum::<f64>() / n;
    let sxx: f64 = logs.iter().map(|p| (p.0 - mean_x).powi(2)).sum();
    let sxy: f64 = logs.iter().map(|p| (p.0 - mean_x) * (p.1 - mean_y)).sum();
    // x values that differ by less than rounding are one point
    (sxx > 1e-12).then(|| sxy / sxx)
}

/// How the median time of a sweep grows with its size: one series per objective and guess,
/// over the rows whose every run succeeded.
#[derive(Debug, Clone, PartialEq)]
pub struct Growth {
    /// Objective name.
    pub objective: String,
    /// Initial guess.
    pub guess: GuessKind,
    /// (size, median time s, time per SQP iteration of the last SQP solve s) of each row in
    /// the fit, by increasing size; the size is N (node sweep) or the obstacle count. The last
    /// solve is the one on the plan's own mesh, so its iterations are comparable across
    /// sizes where the plan's total also counts a coarse stage's cheaper ones.
    pub points: Vec<(usize, f64, f64)>,
    /// Rows of the series left out because a run did not succeed.
    pub left_out: usize,
}

impl Growth {
    /// The series of one sweep's rows.
    pub fn of(rows: &[&Row], sweep: Sweep) -> Vec<Growth> {
        let mut out: Vec<Growth> = Vec::new();
        for r in rows {
            let c = &r.case;
            let idx = match out
                .iter()
                .position(|g| g.objective == c.objective && g.guess == c.guess)
            {
                Some(i) => i,
                None => {
                    out.push(Growth {
                        objective: c.objective.clone(),
                        guess: c.guess,
                        points: Vec::new(),
                        left_out: 0,
                    });
                    out.len() - 1
                }
            };
            let size = match sweep {
                Sweep::Nodes => c.nodes,
                Sweep::Obstacles => c.scenario.obstacles.len(),
            };
            match (r.failed(), r.times_s(), r.representative()) {
                (0, Some((median, _, _)), Some(m)) if m.stats.n_iter > 0 => {
                    let per_iteration = m.stats.total_time_s / m.stats.n_iter as f64;
                    out[idx].points.push((size, median, per_iteration));
                }
                _ => out[idx].left_out += 1,
            }
        }
        for g in &mut out {
            g.points.sort_by_key(|p| p.0);
        }
        out
    }

    /// Exponent of the median time over every point.
    pub fn exponent(&self) -> Option<f64> {
        let pts: Vec<(f64, f64)> = self.points.iter().map(|p| (p.0 as f64, p.1)).collect();
        power_law_exponent(&pts)
    }

    /// Exponent of the median time between the two largest sizes.
    pub fn last_exponent(&self) -> Option<f64> {
        let last = self.points.get(self.points.len().checked_sub(2)?..)?;
        let pts: Vec<(f64, f64)> = last.iter().map(|p| (p.0 as f64, p.1)).collect();
        power_law_exponent(&pts)
    }

    /// Exponent of the last SQP solve's time per iteration over every point.
    pub fn per_iteration_exponent(&self) -> Option<f64> {
        let pts: Vec<(f64, f64)> = self.points.iter().map(|p| (p.0 as f64, p.2)).collect();
        power_law_exponent(&pts)
    }
}

/// The growth table of one sweep (empty when no series has two sizes).
fn growth_table(rows: &[&Row], sweep: Sweep) -> String {
    let series = Growth::of(rows, sweep);
    if series.iter().all(|g| g.exponent().is_none()) {
        return String::new();
    }
    let size = match sweep {
        Sweep::Nodes => "N",
        Sweep::Obstacles => "obstacles",
    };
    let fmt = |p: Option<f64>| p.map(|p| format!("{p:.2}")).unwrap_or_else(|| "–".into());
    let mut s = format!(
        "Growth with {size} (exponent p of a least-squares fit of median time ≈ c·{size}ᵖ on \
         log-log axes; p = 1 is linear; rows with a failed run left out):\n\n\
         | objective | guess | {size} (rows in the fit) | median time (s) | p | p between the \
         two largest | p of the last solve's time per SQP iteration |\n|---|---|---|---|---:|---:|---:|\n"
    );
    for g in &series {
        let (first, last) = (g.points.first(), g.points.last());
        let range = match (first, last) {
            (Some(a), Some(b)) => format!("{} … {} ({})", a.0, b.0, g.points.len()),
            _ => "none".into(),
        };
        let range = if g.left_out > 0 {
            format!("{range}, {} left out", g.left_out)
        } else {
            range
        };
        let times = match (first, last) {
            (Some(a), Some(b)) => format!("{:.3} → {:.3}", a.1, b.1),
            _ => String::new(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {range} | {times} | {} | {} | {} |",
            g.objective,
            g.guess.as_str(),
            fmt(g.exponent()),
            fmt(g.last_exponent()),
            fmt(g.per_iteration_exponent())
        );
    }
    s.push('\n');
    s
}

/// The markdown tables of `rows` (one per sweep present, each with its growth table),
/// without the header.
pub fn tables(rows: &[Row], settings: &BenchSettings) -> String {
    let mut s = String::new();
    for sweep in [Sweep::Nodes, Sweep::Obstacles] {
        let part: Vec<&Row> = rows.iter().filter(|r| r.case.sweep == sweep).collect();
        let Some(first) = part.first() else { continue };
        match sweep {
            Sweep::Nodes => {
                let _ = writeln!(
                    s,
                    "## Node sweep: scenario `{}` ({} obstacles)\n",
                    first.case.scenario.name,
                    first.case.scenario.obstacles.len()
                );
            }
            Sweep::Obstacles => {
                let _ = writeln!(
                    s,
                    "## Obstacle sweep: random circles and ellipses in 60 m × 60 m, seed {}, \
                     N = {}\n",
                    settings.seed, first.case.nodes
                );
            }
        }
        s.push_str(TABLE_HEAD);
        for r in &part {
            s.push_str(&table_row(r));
        }
        s.push('\n');
        s.push_str(&growth_table(&part, sweep));
    }
    s
}

/// `bench.md`: the header, the tables and what the columns mean.
pub fn markdown(header: &Header, settings: &BenchSettings, rows: &[Row]) -> String {
    let base = &header.base;
    let mut s = String::from("# auv bench\n\n");
    let _ = writeln!(s, "- date: {}", header.date);
    let _ = writeln!(s, "- command: `{}`", header.command_line);
    let _ = writeln!(s, "- commit: {}", header.commit);
    let _ = writeln!(s, "- machine: {}", header.machine.describe());
    let _ = writeln!(
        s,
        "- load average (1, 5, 15 min): {} at the start, {} at the end",
        header.load.0, header.load.1
    );
    let _ = writeln!(
        s,
        "- build: {}",
        if cfg!(debug_assertions) {
            "debug (timings are not representative; use `cargo run --release -- bench`)"
        } else {
            "release"
        }
    );
    let _ = writeln!(
        s,
        "- base scenario: {} (`{}`, {} obstacles, {} m × {} m)",
        header.base_label,
        base.name,
        base.obstacles.len(),
        base.bounds.x[1] - base.bounds.x[0],
        base.bounds.y[1] - base.bounds.y[0]
    );
    let _ = writeln!(
        s,
        "- planner: formulation {}, segments {}, SQP max_iter {}, time limit {} s per solve, \
         tol {:e}, coarse_nodes {}, intermediate_nodes {}; {} run(s) per configuration",
        settings.formulation.as_str(),
        if settings.segments > 0 {
            settings.segments.to_string()
        } else if base.planner.segments > 0 {
            format!("{} (scenario)", base.planner.segments)
        } else {
            "automatic (K = N/10 rounded down; N/5 from N = 80)".to_string()
        },
        settings.max_iter.unwrap_or(base.planner.max_iter),
        base.planner.time_limit_s,
        base.planner.tol,
        base.planner.coarse_nodes,
        base.planner.intermediate_nodes,
        settings.repeats
    );
    let total = rows.len();
    let failed = rows.iter().filter(|r| r.failed() > 0).count();
    let _ = writeln!(
        s,
        "- result: {total} configurations, {failed} with a run that did not succeed; \
         {:.1} s wall time in all\n",
        header.wall_time_s
    );
    s.push_str(&tables(rows, settings));
    s.push_str(COLUMNS_DOC);
    s
}

const COLUMNS_DOC: &str = "## Columns\n\n\
Every configuration is planned `runs` times with `planner::plan` (as `auv plan` does). \
**median / min / max time** are the plans' wall times over the runs. Every other column is \
from the run of median time (the faster middle one for an even count). **status** lists \
every run's status (in bold when one did not succeed: not `converged` or `acceptable`). \
**SQP iterations** is the plan's total, written total (earlier + last) when the plan ran \
more than one SQP solve (the coarse warm start of objectives with an energy term and of \
minimum time from the linear guess, or for an energy term on N >= 4 x \
`planner.intermediate_nodes` the whole plan on that many points, the mesh sequence; earlier \
rounds of the safe formulation). **QP solves**, **by active set** (QPs answered by \
the active-set shortcut, a single KKT solve verified at Clarabel's tolerances), **QP IP \
iterations** (Clarabel interior-point iterations), **active-set factorizations** (KKT \
factorizations of the shortcut, successful or not), **active-set updates** (passes of the \
shortcut solved by a low-rank update of its last factorization instead of a new one), **PD \
tests** (positive-definiteness tests of the QP's Hessian P in the shift search, one sparse \
Cholesky factorization of P each, passed or not, a failed one stopped at its first \
non-positive pivot) and **ms / factorization** (QP solve time over \
QP IP iterations plus active-set factorizations: each is about one sparse LDL \
factorization; the updates' time is in it too) are of the last SQP solve. The split is in \
% of the plan's wall time and adds up to 100: **deriv** derivatives, Hessian \
convexification and its positive-definiteness tests; **QP setup** QP assembly and Clarabel \
setup/update; **QP solve** Clarabel; **line search** its function evaluations (its \
second-order-correction QPs are under QP setup / solve); **other SQP** the rest of the last \
SQP solve; **outside SQP** guess, coarse solve or intermediate plan, earlier rounds, \
transcription and clearance check. For min-time J = tf.\n";

#[cfg(test)]
mod tests {
    use super::*;

    fn measured(status: &'static str, success: bool, t: f64) -> Outcome {
        Outcome::Planned(Measured {
            status,
            success,
            segments: 1,
            solve_time_s: t,
            iterations: 12,
            stats: SqpStats {
                n_iter: 10,
                n_qp: 11,
                n_qp_iter: 100,
                deriv_time_s: 0.1 * t,
                qp_setup_time_s: 0.05 * t,
                qp_solve_time_s: 0.5 * t,
                line_search_time_s: 0.2 * t,
                line_search_qp_time_s: 0.1 * t,
                total_time_s: 0.9 * t,
                ..SqpStats::default()
            },
            tf_s: 50.0,
            cost: 50.0,
        })
    }

    fn one_case() -> Case {
        let settings = BenchSettings {
            nodes: vec![10],
            obstacle_counts: Vec::new(),
            objectives: vec!["min-time".into()],
            guesses: vec![GuessKind::Spline],
            ..Default::default()
        };
        cases(&Scenario::paper(), &settings)
            .expect("cases")
            .remove(0)
    }

    #[test]
    fn the_split_adds_up_to_the_plan_time() {
        let Outcome::Planned(m) = measured("converged", true, 2.0) else {
            unreachable!()
        };
        let parts = m.split().parts();
        let sum: f64 = parts.iter().sum();
        assert!((sum - 2.0).abs() < 1e-12, "{parts:?}");
        // the line search's own time excludes its QPs
        assert!((m.split().line_search_s - 0.2).abs() < 1e-12);
        assert!((m.split().outside_sqp_s - 0.2).abs() < 1e-12);
    }

    #[test]
    fn rows_report_medians_failures_and_mixed_statuses() {
        let row = Row {
            case: one_case(),
            outcomes: vec![
                measured("converged", true, 3.0),
                measured("max_time", false, 9.0),
                measured("converged", true, 1.0),
                Outcome::Error("boom".into()),
            ],
        };
        assert_eq!(row.failed(), 2);
        assert_eq!(row.errors(), 1);
        assert_eq!(row.status(), "converged ×2, max_time ×1, error ×1");
        assert_eq!(row.status_csv(), "converged:2;max_time:1;error:1");
        let (med, lo, hi) = row.times_s().expect("times");
        assert!((med - 3.0).abs() < 1e-12 && (lo - 1.0).abs() < 1e-12);
        assert!((hi - 9.0).abs() < 1e-12);
        let rep = row.representative().expect("a representative");
        assert!((rep.solve_time_s - 3.0).abs() < 1e-12);
        let v = csv_values(&row);
        assert_eq!(v.len(), CSV_COLUMNS.len());
        let table = table_row(&row);
        assert_eq!(table.matches('|').count(), 27, "{table}");
        assert!(table.contains("**converged ×2"), "{table}");
        // no plan at all: empty measurements, still the right width
        let none = Row {
            case: one_case(),
            outcomes: vec![Outcome::Error("boom".into())],
        };
        assert_eq!(csv_values(&none).len(), CSV_COLUMNS.len());
        assert_eq!(table_row(&none).matches('|').count(), 27);
        assert!(none.representative().is_none());
    }

    #[test]
    fn power_law_exponents_are_exact_on_power_laws() {
        let pts: Vec<(f64, f64)> = [10.0, 20.0, 50.0, 200.0]
            .iter()
            .map(|&x: &f64| (x, 3.0 * x.powf(1.5)))
            .collect();
        let p = power_law_exponent(&pts).expect("a fit");
        assert!((p - 1.5).abs() < 1e-12, "{p}");
        // off a power law: the least-squares slope (1.0789, numpy's polyfit), not the end
        // points' (1.0877)
        let pts = [(1.0, 1.0), (2.0, 2.0), (4.0, 4.0), (8.0, 9.6)];
        let p = power_law_exponent(&pts).expect("a fit");
        assert!((p - 1.07891).abs() < 1e-4, "{p}");
        assert!(power_law_exponent(&[(10.0, 1.0)]).is_none());
        assert!(power_law_exponent(&[(10.0, 1.0), (10.0, 2.0)]).is_none());
        assert!(power_law_exponent(&[(10.0, 1.0), (20.0, 0.0)]).is_none());
        assert!(power_law_exponent(&[(10.0, 1.0), (20.0, f64::NAN)]).is_none());
    }

    #[test]
    fn growth_fits_each_series_and_leaves_failed_rows_out() {
        let settings = BenchSettings {
            // out of order: the series are sorted by size
            nodes: vec![40, 10, 80, 20],
            obstacle_counts: Vec::new(),
            objectives: vec!["min-time".into()],
            guesses: vec![GuessKind::Linear, GuessKind::Spline],
            ..Default::default()
        };
        let cs = cases(&Scenario::paper(), &settings).expect("cases");
        // linear guess: t = 1e-4 N² up to N = 40, then N³ (8x from 40 to 80; least squares
        // over the four: p = 2.3, numpy's polyfit); spline: t = 1e-3 N, its N = 80 row failed
        let rows: Vec<Row> = cs
            .iter()
            .map(|c| {
                let n = c.nodes as f64;
                let (t, ok) = match c.guess {
                    GuessKind::Linear if c.nodes == 80 => (1e-4 * 1600.0 * 8.0, true),
                    GuessKind::Linear => (1e-4 * n * n, true),
                    _ => (1e-3 * n, c.nodes != 80),
                };
                let status = if ok { "converged" } else { "max_iterations" };
                Row {
                    case: c.clone(),
                    outcomes: vec![measured(status, ok, t)],
                }
            })
            .collect();
        let refs: Vec<&Row> = rows.iter().collect();
        let g = Growth::of(&refs, Sweep::Nodes);
        assert_eq!(g.len(), 2);
        let (lin, spl) = (&g[0], &g[1]);
        assert_eq!(lin.guess, GuessKind::Linear);
        assert_eq!(lin.points.len(), 4);
        assert_eq!(
            lin.points.iter().map(|p| p.0).collect::<Vec<_>>(),
            [10, 20, 40, 80]
        );
        assert!((lin.exponent().expect("p") - 2.3).abs() < 1e-9);
        assert!((lin.last_exponent().expect("p") - 3.0).abs() < 1e-9);
        // the helper's last solve takes 0.9 t in 10 iterations
        assert!((lin.per_iteration_exponent().expect("p") - 2.3).abs() < 1e-9);
        assert_eq!((spl.points.len(), spl.left_out), (3, 1));
        assert!((spl.exponent().expect("p") - 1.0).abs() < 1e-9);
        let table = growth_table(&refs, Sweep::Nodes);
        assert!(
            table.contains("| min-time | linear | 10 … 80 (4) |"),
            "{table}"
        );
        assert!(table.contains("10 … 40 (3), 1 left out"), "{table}");
        assert!(
            table.contains("| 0.010 → 1.280 | 2.30 | 3.00 | 2.30 |"),
            "{table}"
        );
        // a single size: no fit, no table
        assert!(growth_table(&refs[..2], Sweep::Nodes).is_empty());
    }

    #[test]
    fn cases_cover_the_sweeps_in_order() {
        let settings = BenchSettings {
            nodes: vec![10, 20],
            obstacle_counts: vec![4],
            obstacle_nodes: 20,
            guesses: vec![GuessKind::Linear, GuessKind::Spline],
            max_iter: Some(7),
            ..Default::default()
        };
        let cs = cases(&Scenario::paper(), &settings).expect("cases");
        // 2 node counts + 1 obstacle count, x 2 objectives x 2 guesses
        assert_eq!(cs.len(), 12);
        assert!(cs[..8].iter().all(|c| c.sweep == Sweep::Nodes));
        assert!(cs[8..].iter().all(|c| c.sweep == Sweep::Obstacles));
        assert_eq!(cs[0].label(), "paper N=10 min-time linear");
        assert_eq!(cs[8].scenario.obstacles.len(), 4);
        assert_eq!(cs[8].nodes, 20);
        assert!(cs.iter().all(|c| c.scenario.planner.max_iter == 7));
        assert!(
            cs.iter()
                .all(|c| c.options.formulation == Some(Formulation::Paper))
        );
    }

    #[test]
    fn bad_settings_name_their_option() {
        let sc = Scenario::paper();
        let bad = |s: BenchSettings, option: &str| {
            let err = cases(&sc, &s).expect_err("invalid");
            assert!(is_user_error(&err), "{err}");
            assert!(err.to_string().contains(option), "{err} lacks {option}");
        };
        let d = BenchSettings::default;
        bad(
            BenchSettings {
                objectives: vec!["fastest".into()],
                ..d()
            },
            "--objectives",
        );
        bad(BenchSettings { segments: 6, ..d() }, "--segments 6");
        bad(
            BenchSettings {
                nodes: vec![10, 10],
                ..d()
            },
            "--nodes",
        );
        bad(
            BenchSettings {
                nodes: vec![1],
                ..d()
            },
            "--nodes",
        );
        bad(
            BenchSettings {
                obstacle_counts: vec![1000],
                ..d()
            },
            "--obstacles 1000",
        );
        bad(BenchSettings { repeats: 0, ..d() }, "--repeats");
        bad(
            BenchSettings {
                nodes: Vec::new(),
                obstacle_counts: Vec::new(),
                ..d()
            },
            "nothing to run",
        );
    }
}
