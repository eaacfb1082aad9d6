//! `auv run`: plan, certify and track every objective of one or more scenarios.

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use auv::artifacts;
use auv::error::invalid_input;
use auv::output::{Rules, StagedDir};
use auv::pipeline::{self, CaseResult};
use auv::progress::Progress;
use auv::report::{self, summary};
use auv::table;
use model::Scenario;
use planner::PlanOptions;

use super::args::{self, MeshArgs, PortfolioArgs, SolverArg, TrackerArg};
use crate::exit::{self, Status};

/// Arguments of `auv run`.
#[derive(Debug, clap::Args)]
#[command(
    about = "Plan, certify and track scenarios in the simulation; write CSVs, figures and a summary",
    long_about = long_about(),
    after_help = "Exit status: 0 every plan converged, 3 some did not (results written anyway), \
        4 a plan reported safe (safe formulation) touches an obstacle (certifier, PD or replan \
        run), 2 invalid input (scenario file, option, guess file, DIR in the way), 1 internal failure.\n\n\
        Example:\n    auv run scenarios/*.toml --out reports/run --force"
)]
pub struct Args {
    /// Scenario files (TOML; see docs/SCENARIOS.md for the format).
    #[arg(required = true, value_name = "SCENARIO.toml")]
    pub scenarios: Vec<PathBuf>,

    /// Plan only this objective (every scenario must have it; default: all objectives).
    #[arg(long, value_name = "NAME")]
    pub objective: Option<String>,

    /// Initial guess: `linear`, `spline`, or a CSV of node values with the columns of
    /// plan.csv (default: each scenario's `initial_guess`).
    #[arg(long, value_name = "linear|spline|FILE.csv")]
    pub guess: Option<String>,

    /// NLP solver of every plan (default: each scenario's `planner.solver`, ipm unless it
    /// says otherwise).
    #[arg(long, value_enum)]
    pub solver: Option<SolverArg>,

    #[command(flatten)]
    pub portfolio: PortfolioArgs,

    #[command(flatten)]
    pub mesh: MeshArgs,

    /// Trackers to fly each plan with, comma-separated: `open-loop`, `pd`, `replan` (the
    /// replanning loop with the scenario's `[guidance]` settings).
    #[arg(
        long,
        value_enum,
        value_delimiter = ',',
        value_name = "LIST",
        default_value = "open-loop,pd"
    )]
    pub tracker: Vec<TrackerArg>,

    /// Output directory [default: reports/run].
    #[arg(long, value_name = "DIR", default_value = "reports/run")]
    pub out: PathBuf,

    /// Replace an existing output directory whole, if an earlier auv command wrote it (it
    /// holds .auv-output).
    #[arg(long)]
    pub force: bool,
}

/// `auv run --help`'s text, with the tracker columns of `summary.csv`.
fn long_about() -> String {
    let tracker = table::header(&summary::tracker_columns());
    format!(
        "For each scenario file and each of its objectives (or only --objective): plan the \
        trajectory, certify the continuous planned path against the obstacles with the exact \
        hull geometry, and track the plan in the rapier2d simulation with each --tracker: open \
        loop (the planned thrust only) and with the PD corrector by default; `replan` adds the \
        replanning loop (the PD corrector with an integral, replanning from the measured \
        state every guidance.replan_period_s, each replan certified before it is flown; its \
        run settles 10 s at the goal).\n\n\
        Output, written under a temporary name next to DIR and renamed into place at the end \
        (all or nothing):\n\n  \
        DIR/summary.csv        one row per scenario x objective x tracker mode: the columns \
        of `auv plan`'s summary.csv, then {tracker}\n  \
        DIR/certificates.csv   per plan: the certifier's hull contact and clearances\n  \
        DIR/<scenario>/<objective>/  plan.csv, plan_dense.csv, costates.csv, \
        track_<tracker>.csv, with `replan` also replans.csv and the replans figure, \
        trajectory/thrust/velocity/costates figures (.png and .svg)\n\n\
        A plan that did not converge is reported with its status, certified but not tracked \
        (its tracker columns are empty), and the command exits with 3.\n\n\
        DIR gets a marker file .auv-output naming the command. An existing non-empty DIR is \
        refused unless it holds that marker (an earlier auv output) and --force is given; it \
        is then replaced whole. A directory auv did not write is never replaced, nor one that \
        contains a scenario file or the current directory. The leftovers of a killed run \
        (.DIR.partial-PID) are removed by the next run into the same place. What the columns \
        of every file mean: docs/OUTPUTS.md."
    )
}

/// Loads every file; reports every invalid one before giving up.
fn load_all(files: &[PathBuf]) -> anyhow::Result<Vec<Scenario>> {
    let mut scenarios = Vec::with_capacity(files.len());
    let mut errors = Vec::new();
    for f in files {
        match args::load(f) {
            Ok(sc) => scenarios.push(sc),
            Err(e) => errors.push(e),
        }
    }
    match errors.len() {
        0 => Ok(scenarios),
        1 => Err(errors.remove(0)),
        n => {
            for e in &errors {
                exit::print_error(exit::message(e));
            }
            Err(invalid_input(format!(
                "{n} of {} scenario files are invalid",
                files.len()
            )))
        }
    }
}

/// Runs `auv run`.
///
/// # Errors
/// Invalid input before any work starts; internal failures abort the run and leave DIR
/// untouched.
pub fn run(a: &Args) -> anyhow::Result<Status> {
    let scenarios = load_all(&a.scenarios)?;
    let mut seen = HashSet::new();
    let mut cases: Vec<(usize, String)> = Vec::new();
    for (k, sc) in scenarios.iter().enumerate() {
        if !seen.insert(sc.name.as_str()) {
            return Err(invalid_input(format!(
                "{}: name: scenario name {:?} is used by another file on the command line; \
                 outputs go to DIR/<scenario>/, so names must differ",
                a.scenarios[k].display(),
                sc.name
            )));
        }
        match &a.objective {
            Some(name) => {
                args::objective(sc, &a.scenarios[k], Some(name))?;
                cases.push((k, name.clone()));
            }
            None => cases.extend(sc.objectives.iter().map(|o| (k, o.name.clone()))),
        }
    }
    let files: Vec<(&Path, &Scenario)> = a
        .scenarios
        .iter()
        .map(PathBuf::as_path)
        .zip(scenarios.iter())
        .collect();
    let guess = args::guess(a.guess.as_deref(), &files)?;
    let staged = StagedDir::new(&a.out, Rules::new("run", a.force).protecting(&a.scenarios))?;
    let modes = args::modes(&a.tracker);
    let mut progress = Progress::new(cases.len());
    let mut results: Vec<CaseResult> = Vec::with_capacity(cases.len());
    for (k, objective) in &cases {
        let sc = &scenarios[*k];
        let name = format!("{}/{objective}", sc.name);
        let opts = PlanOptions {
            objective: Some(objective.clone()),
            guess: guess.clone(),
            solver: a.solver.map(Into::into),
            mesh_kind: a.mesh.mesh.map(Into::into),
            mesh_tol: a.mesh.mesh_tol,
            ..Default::default()
        };
        let po = a.portfolio.options(sc);
        let case = pipeline::run_case_in(sc, &opts, &po, &modes, &mut |stage| {
            progress.stage(&name, stage)
        })?;
        let dir = args::case_dir(staged.path(), &sc.name, objective);
        artifacts::write_case(&dir, sc, &name, &case)?;
        progress.line(&artifacts::case_line(&name, &case));
        progress.inc();
        results.push(case);
    }
    progress.finish();
    write_tables(staged.path(), &results)?;
    let out = staged.commit()?;
    finish(&out, &results)
}

/// `summary.csv` and `certificates.csv` of a set of cases.
///
/// # Errors
/// I/O errors.
pub fn write_tables(dir: &Path, results: &[CaseResult]) -> anyhow::Result<()> {
    let summary = report::summary::run_csv(results).context("formatting summary.csv")?;
    let path = dir.join("summary.csv");
    std::fs::write(&path, summary).with_context(|| format!("{}: cannot write", path.display()))?;
    let certs = report::certificates::csv(results).context("formatting certificates.csv")?;
    let path = dir.join("certificates.csv");
    std::fs::write(&path, certs).with_context(|| format!("{}: cannot write", path.display()))?;
    Ok(())
}

/// The closing line and the exit status: 4 when a plan reported safe touches an obstacle
/// ([`CaseResult::safety_contradiction`]), else 3 when a plan did not converge.
pub fn finish(out: &Path, results: &[CaseResult]) -> anyhow::Result<Status> {
    let failed: Vec<String> = results
        .iter()
        .filter(|c| !c.converged())
        .map(|c| {
            format!(
                "{}/{} ({})",
                c.plan.scenario,
                c.plan.objective,
                c.plan.status.as_str()
            )
        })
        .collect();
    println!(
        "wrote {} ({} plans, {} converged; summary.csv, certificates.csv)",
        out.display(),
        results.len(),
        results.len() - failed.len()
    );
    let contradicted: Vec<String> = results
        .iter()
        .filter_map(CaseResult::safety_contradiction)
        .collect();
    if !contradicted.is_empty() {
        exit::print_error(format_args!(
            "{} of {} plans reported safe touch an obstacle: {}",
            contradicted.len(),
            results.len(),
            contradicted.join("; ")
        ));
    }
    if !failed.is_empty() {
        exit::print_error(format_args!(
            "{} of {} plans did not converge: {}",
            failed.len(),
            results.len(),
            failed.join(", ")
        ));
    }
    Ok(if !contradicted.is_empty() {
        Status::Unsafe
    } else if !failed.is_empty() {
        Status::NotConverged
    } else {
        Status::Success
    })
}
