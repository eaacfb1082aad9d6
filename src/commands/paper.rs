//! `auv paper`: the paper's three scenarios, in its formulation and in the safe default,
//! planned, certified and tracked, with figures of the paper's types and `paper.md`.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use auv::artifacts;
use auv::figures;
use auv::output::{Rules, StagedDir};
use auv::paper::{self, PaperRun, PortfolioRun};
use auv::pipeline;
use auv::progress::Progress;
use model::{Formulation, Scenario};
use planner::PlanOptions;
use planner::multistart::PortfolioOptions;
use tracker::Mode;

use super::args::{PortfolioArgs, SolverArg};
use crate::exit::Status;

/// Arguments of `auv paper`.
#[derive(Debug, clap::Args)]
#[command(
    about = "Reproduce the paper's three scenarios end to end (built-in scenario, no file needed)",
    long_about = "Reproduce the paper's three scenarios on the built-in paper scenario \
        (scenarios/paper.toml): scenario 1 minimum time from the cubic-spline guess, scenario 2 \
        minimum time from the linear guess, scenario 3 joint time + energy from the spline \
        guess. Each is planned in the paper's formulation (point vehicle, obstacles at the \
        nodes only) and in the safe default, its continuous path certified against the \
        obstacles with the real hull, and tracked in the simulation open loop and with PD.\n\n\
        Output (written under a temporary name next to DIR, renamed into place at the end):\n\n  \
        DIR/paper.md           our numbers beside the paper's and the IPOPT reference (tf, \
        solve time, mean Tu), the certifier's findings, the tracking results, the figures\n  \
        DIR/summary.csv        as `auv run`: one row per case x formulation x tracker mode\n  \
        DIR/certificates.csv   the certifier's findings per plan\n  \
        DIR/<formulation>/<case>/   plan.csv, plan_dense.csv, track_*.csv, trajectory, thrust \
        and velocity figures (the paper's Figures 1, 2 and 4)\n  \
        DIR/figures/           per formulation: the three trajectories, mean thrust and speed \
        of scenarios 1 and 2 (Figure 3), thrust of scenarios 1 and 3 (Figure 5)\n  \
        DIR/disturbed/<case>/  each case's safe plan in a 0.2 m/s cross current with drag 20 % \
        low, flown open loop, by PD and by the replanning loop (track_replan.csv, replans.csv, \
        the replans figure)\n\n\
        DIR gets a marker file .auv-output naming the command. An existing non-empty DIR is \
        refused unless it holds that marker (an earlier auv output) and --force is given; it \
        is then replaced whole. A directory auv did not write is never replaced, nor one that \
        contains the current directory.",
    after_help = "Exit status: 0 every plan converged, 3 some did not (everything written anyway), \
        4 a plan reported safe (safe formulation) touches an obstacle (certifier or PD-tracked \
        run), 2 invalid input (DIR in the way), 1 internal failure.\n\n\
        Example:\n    cargo run --release -- paper --force"
)]
pub struct Args {
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "reports/paper")]
    pub out: PathBuf,

    /// Replace an existing output directory whole, if an earlier auv command wrote it (it
    /// holds .auv-output).
    #[arg(long)]
    pub force: bool,

    /// NLP solver of every plan, the cases' and the portfolios' (default: the scenario's
    /// `planner.solver`, ipm; `sqp` is the paper's method).
    #[arg(long, value_enum)]
    pub solver: Option<SolverArg>,

    /// The portfolio beside the paper's single starts (the cases themselves are single
    /// plans from the paper's guesses, whatever --starts says).
    #[command(flatten)]
    pub portfolio: PortfolioArgs,
}

/// The formulations, in report order.
const FORMULATIONS: [Formulation; 2] = [Formulation::Paper, Formulation::Safe];

/// Runs `auv paper`.
///
/// # Errors
/// Invalid input when DIR is in the way; internal failures abort and leave DIR untouched.
pub fn run(a: &Args) -> anyhow::Result<Status> {
    let sc = Scenario::paper();
    let staged = StagedDir::new(&a.out, Rules::new("paper", a.force))?;
    let cases = paper::cases();
    let mut progress = Progress::new(
        (cases.len() + PORTFOLIO_OBJECTIVES.len()) * FORMULATIONS.len() + cases.len(),
    );
    let mut runs: Vec<PaperRun> = Vec::new();
    for f in FORMULATIONS {
        for case in &cases {
            let name = format!("{} ({})", case.label, f.as_str());
            let opts = PlanOptions {
                objective: Some(case.objective.to_string()),
                guess: Some(case.guess.clone()),
                formulation: Some(f),
                solver: a.solver.map(Into::into),
                ..Default::default()
            };
            let single = PortfolioOptions {
                starts: 1,
                ..Default::default()
            };
            let result = pipeline::run_case(&sc, &opts, &single, &mut |stage| {
                progress.stage(&name, stage)
            })?;
            let dir = format!("{}/{}", f.as_str(), case.dir);
            let title = format!("{} ({} formulation)", case.label, f.as_str());
            artifacts::write_case(&staged.path().join(&dir), &sc, &title, &result)?;
            progress.line(&artifacts::case_line(&name, &result));
            progress.inc();
            runs.push(PaperRun {
                case: case.clone(),
                formulation: f,
                dir,
                result,
            });
        }
    }
    let disturbed = disturbed_runs(staged.path(), &sc, a.solver, &mut progress)?;
    let portfolios = portfolio_runs(
        staged.path(),
        &sc,
        a.solver.map(Into::into),
        &a.portfolio.options(&sc),
        &mut progress,
    )?;
    progress.finish();
    let figs = comparison_figures(staged.path(), &sc, &runs)?;
    let results: Vec<pipeline::CaseResult> = runs.iter().map(|r| r.result.clone()).collect();
    let mut tables = results.clone();
    tables.extend(disturbed.iter().map(|r| r.result.clone()));
    super::run::write_tables(staged.path(), &tables)?;
    let md = paper::markdown(&runs, &disturbed, &portfolios, &figs, "auv paper");
    let md_path = staged.path().join("paper.md");
    std::fs::write(&md_path, md).with_context(|| format!("{}: cannot write", md_path.display()))?;
    let out = staged.commit()?;
    println!("report: {}", out.join("paper.md").display());
    super::run::finish(&out, &results)
}

/// Each paper case's plan (safe formulation, one start) flown open loop, by PD and by the
/// replanning loop in the disturbed sea of [`paper::disturbed`]; writes
/// `disturbed/<case>/` into `dir`. Their collisions make no claim on the plans (which were
/// made for still water), so [`super::run::finish`] does not see them.
fn disturbed_runs(
    dir: &Path,
    sc: &Scenario,
    solver: Option<SolverArg>,
    progress: &mut Progress,
) -> anyhow::Result<Vec<PaperRun>> {
    let sea = paper::disturbed(sc);
    let mut runs = Vec::new();
    for case in paper::cases() {
        let name = format!("{} (disturbed)", case.label);
        let opts = PlanOptions {
            objective: Some(case.objective.to_string()),
            guess: Some(case.guess.clone()),
            formulation: Some(Formulation::Safe),
            solver: solver.map(Into::into),
            ..Default::default()
        };
        let single = PortfolioOptions {
            starts: 1,
            ..Default::default()
        };
        let result =
            pipeline::run_case_in(&sea, &opts, &single, &Mode::WITH_REPLAN, &mut |stage| {
                progress.stage(&name, stage)
            })?;
        let case_dir = format!("disturbed/{}", case.dir);
        let title = format!("{} (disturbed sea)", case.label);
        artifacts::write_case(&dir.join(&case_dir), &sea, &title, &result)?;
        progress.line(&artifacts::case_line(&name, &result));
        progress.inc();
        runs.push(PaperRun {
            case,
            formulation: Formulation::Safe,
            dir: case_dir,
            result,
        });
    }
    Ok(runs)
}

/// The objectives the portfolio plans, beside the paper's cases.
const PORTFOLIO_OBJECTIVES: [&str; 2] = ["min-time", "joint"];

/// Each objective in each formulation planned by the portfolio `po` with `solver` (`None`:
/// the scenario's); writes
/// `<formulation>/portfolio-<objective>/{starts.csv, starts.png, starts.svg}` into `dir`.
fn portfolio_runs(
    dir: &Path,
    sc: &Scenario,
    solver: Option<model::SolverKind>,
    po: &PortfolioOptions,
    progress: &mut Progress,
) -> anyhow::Result<Vec<PortfolioRun>> {
    let mut out = Vec::new();
    for f in FORMULATIONS {
        for objective in PORTFOLIO_OBJECTIVES {
            let name = format!("portfolio {objective} ({})", f.as_str());
            progress.stage(&name, pipeline::Stage::Plan);
            let opts = PlanOptions {
                objective: Some(objective.to_string()),
                formulation: Some(f),
                solver,
                ..Default::default()
            };
            let planned = pipeline::plan_portfolio(sc, &opts, po)?;
            let rel = format!("{}/portfolio-{objective}", f.as_str());
            let case_dir = dir.join(&rel);
            std::fs::create_dir_all(&case_dir)
                .with_context(|| format!("{}: cannot create directory", case_dir.display()))?;
            artifacts::write_starts(&case_dir, sc, &name, &planned.portfolio)?;
            progress.line(&format!(
                "{name}: {} starts, winner {}, J {:.4}",
                planned.portfolio.runs.len(),
                planned.portfolio.winner_label().unwrap_or("none"),
                planned.plan.cost
            ));
            progress.inc();
            out.push(PortfolioRun {
                objective,
                formulation: f,
                dir: rel,
                planned,
            });
        }
    }
    Ok(out)
}

/// The figures comparing cases (the paper's Figures 3 and 5, and all trajectories on one
/// plane), per formulation, into `dir/figures/`; returns (relative PNG path, caption) for
/// `paper.md`, the per-case trajectory figures included.
fn comparison_figures(
    dir: &Path,
    sc: &Scenario,
    runs: &[PaperRun],
) -> anyhow::Result<Vec<(String, String)>> {
    let fig_dir = dir.join("figures");
    std::fs::create_dir_all(&fig_dir)
        .with_context(|| format!("{}: cannot create directory", fig_dir.display()))?;
    let mut listed = Vec::new();
    for f in FORMULATIONS {
        let fr: Vec<&PaperRun> = runs.iter().filter(|r| r.formulation == f).collect();
        let get = |id: &str| fr.iter().copied().find(|r| r.case.id == id);
        let fs = f.as_str();
        let dense: Vec<(String, model::Trajectory)> = fr
            .iter()
            .map(|r| {
                (
                    format!("{}: {}", r.case.id, r.case.objective),
                    r.result.plan.dense(pipeline::DENSE_CSV_SAMPLES),
                )
            })
            .collect();
        let all: Vec<(&str, &model::Trajectory)> =
            dense.iter().map(|(l, t)| (l.as_str(), t)).collect();
        let stem = format!("{fs}-trajectories");
        figures::plans_figure(
            &fig_dir.join(&stem),
            &format!("Planned trajectories, {fs} formulation"),
            sc,
            &all,
        )?;
        listed.push((
            format!("figures/{stem}.png"),
            format!("planned trajectories of scenarios 1-3, {fs} formulation"),
        ));
        for r in &fr {
            listed.push((
                format!("{}/trajectory.png", r.dir),
                format!("{}, {fs} formulation: planned and tracked", r.case.label),
            ));
        }
        if let (Some(s1), Some(s2)) = (get("s1"), get("s2")) {
            let (m1, m2) = (
                paper::node_means(&s1.result.plan),
                paper::node_means(&s2.result.plan),
            );
            let thrust: Vec<(String, f64)> = [("Tu", 0), ("Tv", 1), ("Tr", 2)]
                .iter()
                .flat_map(|&(q, i)| [(format!("S1 {q}"), m1[i]), (format!("S2 {q}"), m2[i])])
                .collect();
            let stem = format!("{fs}-fig3a-mean-thrust");
            figures::bars(
                &fig_dir.join(&stem),
                &format!("Mean thrust, scenarios 1 and 2 ({fs})"),
                "mean over the nodes (N, N·m)",
                &thrust,
            )?;
            listed.push((
                format!("figures/{stem}.png"),
                format!("mean Tu, Tv, Tr of scenarios 1 and 2 ({fs}; the paper's Figure 3a)"),
            ));
            let speed: Vec<(String, f64)> = [("u", 3), ("v", 4)]
                .iter()
                .flat_map(|&(q, i)| [(format!("S1 {q}"), m1[i]), (format!("S2 {q}"), m2[i])])
                .collect();
            let stem = format!("{fs}-fig3b-mean-speed");
            figures::bars(
                &fig_dir.join(&stem),
                &format!("Mean speed, scenarios 1 and 2 ({fs})"),
                "mean over the nodes (m/s)",
                &speed,
            )?;
            listed.push((
                format!("figures/{stem}.png"),
                format!("mean u, v of scenarios 1 and 2 ({fs}; the paper's Figure 3b)"),
            ));
        }
        if let (Some(s1), Some(s3)) = (get("s1"), get("s3")) {
            let t1 = s1.result.plan.dense(pipeline::DENSE_CSV_SAMPLES);
            let t3 = s3.result.plan.dense(pipeline::DENSE_CSV_SAMPLES);
            let stem = format!("{fs}-fig5-thrust-s1-s3");
            figures::thrust_compare(
                &fig_dir.join(&stem),
                &format!("Thrust, scenario 1 vs scenario 3 ({fs})"),
                sc,
                &[("S1 min-time", &t1), ("S3 joint", &t3)],
            )?;
            listed.push((
                format!("figures/{stem}.png"),
                format!("thrust of scenarios 1 and 3 ({fs}; the paper's Figure 5)"),
            ));
        }
    }
    Ok(listed)
}
