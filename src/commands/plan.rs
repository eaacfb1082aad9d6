//! `auv plan`: plan one objective of one scenario and write the plan.

use std::io::Write as _;
use std::path::PathBuf;

use anyhow::Context as _;
use auv::report::{summary, trajectory};
use auv::{output, pipeline, report, table};
use planner::PlanOptions;

use super::args::{self, FormulationArg, MeshArgs, PortfolioArgs, SolverArg};
use crate::exit::{self, Status};

/// Arguments of `auv plan`.
#[derive(Debug, clap::Args)]
#[command(
    about = "Plan a trajectory for one scenario and objective, and write it as CSV",
    long_about = long_about(),
    after_help = "Exit status: 0 the plan converged (status converged or acceptable), 3 it did \
        not, or its path could not be proved clear (status unsafe; files written anyway), 2 invalid input (scenario file, option, guess file), \
        1 internal failure.\n\n\
        Examples:\n    auv plan scenarios/paper.toml\n    \
        auv plan scenarios/paper.toml --objective joint --guess linear --out /tmp/joint\n    \
        auv plan scenarios/paper.toml --guess reports/plan/paper/min-time/plan.csv\n    \
        auv plan scenarios/paper.toml --formulation paper --segments 1 --coarse-nodes 0 \
        --guess-out /tmp/guess.csv"
)]
pub struct Args {
    /// Scenario file (TOML; see docs/SCENARIOS.md for the format).
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: PathBuf,

    /// Objective to plan for, by name (default: the scenario's first objective).
    #[arg(long, value_name = "NAME")]
    pub objective: Option<String>,

    /// Initial guess: `linear`, `spline`, or a CSV of node values with the columns of
    /// plan.csv (default: the scenario's `initial_guess`).
    #[arg(long, value_name = "linear|spline|FILE.csv")]
    pub guess: Option<String>,

    /// Number of Legendre-Gauss points, 2..=400 (default: the scenario's `nodes`).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(model::MIN_NODES as i64..=model::MAX_NODES as i64))]
    pub nodes: Option<u16>,

    /// Number of LG segments of the multi-interval transcription, 1..=N/2 (sizes differ by at
    /// most one when K does not divide N); 0 = the scenario's `planner.segments` (whose 0 is
    /// automatic: the most segments of >= 10 points below 80 nodes, of >= 5 from 80 on)
    /// [default: 0].
    #[arg(long, value_name = "K")]
    pub segments: Option<usize>,

    /// LG points of the coarse single-segment warm-start solve (used for objectives with an
    /// energy term and for minimum time from the linear guess, not for a guess file; with an
    /// energy term the mesh sequence's plan replaces it where that runs): 0 = off, else
    /// 3..=400 [default: the scenario's `planner.coarse_nodes`].
    #[arg(long, value_name = "N")]
    pub coarse_nodes: Option<usize>,

    /// LG points of the intermediate plan of the mesh sequence, which warm-starts plans with
    /// an energy term on at least 4x as many points (not minimum time, not a guess file):
    /// 0 = off, else 3..=400 [default: the scenario's `planner.intermediate_nodes`].
    #[arg(long, value_name = "N")]
    pub intermediate_nodes: Option<usize>,

    /// Obstacle formulation (default: the scenario's `planner.formulation`).
    #[arg(long, value_enum)]
    pub formulation: Option<FormulationArg>,

    /// NLP solver of every solve of the plan (default: the scenario's `planner.solver`,
    /// ipm unless it says otherwise).
    #[arg(long, value_enum)]
    pub solver: Option<SolverArg>,

    #[command(flatten)]
    pub portfolio: PortfolioArgs,

    #[command(flatten)]
    pub mesh: MeshArgs,

    /// Write the initial guess at the transcription's nodes to this CSV (columns and rows
    /// as plan.csv: start, every LG point, goal) instead of planning: the point the solve
    /// starts from when no earlier stage runs (coarse solve, mesh sequence). Readable back
    /// with --guess.
    #[arg(long, value_name = "FILE.csv")]
    pub guess_out: Option<PathBuf>,

    /// Output directory, created if needed; an earlier `auv plan` output there is replaced
    /// whole [default: reports/plan/<scenario>/<objective>].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,

    /// Also replace an output directory that another auv command wrote (it holds
    /// .auv-output); a directory auv did not write is never replaced.
    #[arg(long)]
    pub force: bool,
}

/// `auv plan --help`'s text, with the column lists of its files' tables.
fn long_about() -> String {
    // summary.csv's line, then its column list (wrapped after a comma, the next lines
    // aligned with the other files' texts)
    const SUMMARY: &str = "  summary.csv     one row: ";
    let summary = table::name_list(&summary::plan_columns(), SUMMARY.len(), 18, 80);
    let trajectory = table::header(&trajectory::COLUMNS);
    const STARTS: &str = "  starts.csv      one row per start: ";
    let starts = table::name_list(&report::starts::columns(), STARTS.len(), 18, 80);
    const COSTATES: &str = "  costates.csv    one row per LG point: ";
    let costates = table::name_list(&report::costates::columns(), COSTATES.len(), 18, 80);
    format!(
        "Plan a trajectory for one scenario and objective.\n\n\
        By default the plan is the best of a multistart portfolio (--starts, the scenario's \
        planner.starts; 0 = automatic, 8): the plan's own guess, the spline and linear \
        guesses, then routes that pass the obstacles on other sides (further homotopy \
        classes), planned in parallel on --threads threads; the successful plan with the \
        smallest J wins (in the safe formulation only one the certifier finds clear). The \
        plans are the same on any number of threads; --budget-s bounds the whole portfolio. \
        --starts 1 plans the single plan from the guess.\n\n\
        Prints each start's status and J (the winner marked *), then the plan's solver status, \
        iterations, solve time, final time tf, the cost J, the \
        thrust energy, the mean surge thrust Tu, the minimum clearance at the nodes and over \
        the continuous path, the largest constraint violation, the ODE error estimate, the \
        Hamiltonian's spread and the minimum-principle gap (and with --mesh adaptive the \
        refinement's rounds). Writes five files into the output directory:\n\n  \
        plan.csv        node values (start, every Legendre-Gauss point, goal)\n  \
        plan_dense.csv  the continuous solution sampled at 1000 equally spaced times\n\
        {SUMMARY}{summary}\n\
        {STARTS}{starts}\n\
        {COSTATES}{costates}\n\n\
        The directory is written under a temporary name next to it and renamed into place \
        (the five files are replaced as one), with a marker file .auv-output. An existing \
        directory is replaced whole when it is empty or an earlier `auv plan` output (its \
        marker, or nothing but those files); an output of another auv command only with \
        --force; a directory auv did not write, or one containing the scenario file or the \
        current directory, never.\n\n\
        warm_start names what the solve on the plan's own mesh started from: none (the \
        initial guess), coarse (the coarse single-segment solve on warm_start_nodes LG \
        points), mesh_sequence (the plan on warm_start_nodes points) or refinement \
        (--mesh adaptive: the plan on the mesh before the last refinement); iterations count \
        every solve, the earlier stage's included.\n\n\
        The trajectory files have the columns {trajectory} (what the columns of every \
        file mean: docs/OUTPUTS.md). A plan that did not converge is still written, with its \
        status (max_iterations, max_time, infeasible, qp_failed, numerical_error, or unsafe: a safe \
        plan whose continuous path could not be proved clear) in summary.csv, \
        and the command exits with 3. Clearances are distances to the obstacles minus the \
        hull circumradius (formulation safe) or of the point vehicle (formulation paper).\n\n\
        With --guess-out FILE.csv nothing is solved: the command writes the initial guess at \
        the transcription's nodes (same columns and rows as plan.csv), the point the solve \
        starts from when no earlier stage runs (warm_start none: --coarse-nodes 0 and \
        --intermediate-nodes 0, a min-time objective from the spline guess, or a guess \
        file), and exits with 0."
    )
}

/// The files `auv plan` writes.
const PLAN_FILES: [&str; 5] = [
    "plan.csv",
    "plan_dense.csv",
    "summary.csv",
    "starts.csv",
    "costates.csv",
];

/// Runs `auv plan`.
///
/// # Errors
/// Invalid input (scenario, objective, guess file, output path) and internal failures; a
/// plan that did not converge is `Ok(Status::NotConverged)`.
pub fn run(a: &Args) -> anyhow::Result<Status> {
    let sc = args::load(&a.scenario)?;
    let objective = args::objective(&sc, &a.scenario, a.objective.as_deref())?.to_string();
    let guess = args::guess(a.guess.as_deref(), &[(&a.scenario, &sc)])?;
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| args::case_dir(&PathBuf::from("reports/plan"), &sc.name, &objective));
    let rules = output::Rules {
        replace_own: true,
        own_files: &PLAN_FILES,
        ..output::Rules::new("plan", a.force).protecting(std::slice::from_ref(&a.scenario))
    };
    if a.guess_out.is_none() {
        // fail before planning, not after (checked again when the files are written)
        output::check_target(&out, &rules)?;
    }
    for (flag, n) in [
        ("--coarse-nodes", a.coarse_nodes),
        ("--intermediate-nodes", a.intermediate_nodes),
    ] {
        if let Some(c) = n
            && !model::is_stage_nodes(c)
        {
            return Err(auv::error::invalid_input(format!(
                "{flag} {c}: {}",
                model::STAGE_NODES_RULE
            )));
        }
    }
    let opts = PlanOptions {
        objective: Some(objective),
        guess,
        nodes: a.nodes.map(usize::from),
        segments: a.segments.filter(|&k| k > 0),
        coarse_nodes: a.coarse_nodes,
        intermediate_nodes: a.intermediate_nodes,
        formulation: a.formulation.map(Into::into),
        solver: a.solver.map(Into::into),
        mesh_kind: a.mesh.mesh.map(Into::into),
        mesh_tol: a.mesh.mesh_tol,
        ..Default::default()
    };
    if let Some(file) = &a.guess_out {
        let rows = planner::initial_node_values(&sc, &opts)
            .with_context(|| format!("--guess-out: the initial guess of scenario {:?}", sc.name))?;
        let name = file.file_name().filter(|_| !file.is_dir()).ok_or_else(|| {
            auv::error::invalid_input(format!("--guess-out {}: not a file name", file.display()))
        })?;
        let dir = file.parent().unwrap_or(std::path::Path::new(""));
        let name = name.to_string_lossy();
        let csv = report::trajectory::csv(&rows).context("formatting the guess")?;
        output::write_files(dir, &[(&name, &csv)])?;
        let mut stdout = std::io::stdout().lock();
        writeln!(
            stdout,
            "wrote the initial guess (start, {} LG points, goal; tf {} s) to {}; nothing solved",
            rows.len() - 2,
            rows.t_end_s(),
            file.display()
        )
        .context("writing to stdout")?;
        return Ok(Status::Success);
    }
    let pipeline::Planned { plan, portfolio } =
        pipeline::plan_portfolio(&sc, &opts, &a.portfolio.options(&sc))?;
    let nodes = report::trajectory::csv(&plan.node_trajectory()).context("formatting plan.csv")?;
    let dense = report::trajectory::csv(&plan.dense(pipeline::DENSE_CSV_SAMPLES))
        .context("formatting plan_dense.csv")?;
    let summary = report::summary::plan_csv(&plan, &portfolio).context("formatting summary.csv")?;
    let starts = report::starts::csv(&portfolio).context("formatting starts.csv")?;
    let costates = report::costates::csv(&plan).context("formatting costates.csv")?;
    let staged = output::StagedDir::new(&out, rules)?;
    for (name, content) in [
        (PLAN_FILES[0], &nodes[..]),
        (PLAN_FILES[1], &dense[..]),
        (PLAN_FILES[2], &summary[..]),
        (PLAN_FILES[3], &starts[..]),
        (PLAN_FILES[4], &costates[..]),
    ] {
        let path = staged.path().join(name);
        std::fs::write(&path, content)
            .with_context(|| format!("{}: cannot write", path.display()))?;
    }
    staged.commit()?;
    let mut stdout = std::io::stdout().lock();
    write!(stdout, "{}", report::portfolio_text(&portfolio)).context("writing to stdout")?;
    write!(stdout, "{}", report::plan_text(&plan)).context("writing to stdout")?;
    writeln!(
        stdout,
        "  wrote             {}/{{plan.csv, plan_dense.csv, summary.csv, starts.csv, costates.csv}}",
        out.display()
    )
    .context("writing to stdout")?;
    stdout.flush().context("writing to stdout")?;
    if plan.status.is_success() {
        Ok(Status::Success)
    } else {
        exit::print_error(format_args!(
            "the plan did not converge (status {}); the files were written with that status",
            plan.status.as_str()
        ));
        Ok(Status::NotConverged)
    }
}
