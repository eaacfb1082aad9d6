//! The files of one case in an output directory, and the one-line account of a case.
//!
//! ```text
//! <dir>/plan.csv              node values               (report::trajectory::COLUMNS)
//! <dir>/plan_dense.csv        Plan::dense(1000)         (same columns)
//! <dir>/costates.csv          costates, H, σ at the LG points (report::costates::columns)
//! <dir>/track_open-loop.csv   tracked run, open loop    (report::track::COLUMNS)
//! <dir>/track_pd.csv          tracked run, PD           (report::track::COLUMNS)
//! <dir>/track_replan.csv      the replanning loop's run (--tracker replan; same columns)
//! <dir>/replans.csv           its replans               (report::replans::columns)
//! <dir>/replanned.csv         the trajectories it flew  (report::replanned::COLUMNS)
//! <dir>/replans.{png,svg}     the path it flew over every replanned trajectory
//! <dir>/trajectory.{png,svg}  plane with obstacles, hull outlines, planned and tracked paths
//! <dir>/thrust.{png,svg}      planned and PD-applied thrust against time
//! <dir>/velocity.{png,svg}    planned and PD-tracked u, v, r against time
//! <dir>/costates.{png,svg}    H (with −w1), λx, λy at the LG points
//! <dir>/starts.csv            the portfolio's starts    (report::starts::columns)
//! <dir>/starts.{png,svg}      every start's planned path, the winner highlighted
//! ```
//!
//! A plan that did not converge gets `plan.csv`, `plan_dense.csv`, `costates.csv` and the
//! figures of the plan only (it is not tracked).

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use model::{Scenario, Trajectory};
use planner::multistart::Portfolio;
use tracker::Mode;

use crate::plots::StartPath;

use crate::figures;
use crate::pipeline::{self, CaseResult};
use crate::report;
use crate::report::{track, trajectory};

/// File name of the tracked run of `mode`: `track_open-loop.csv`, `track_pd.csv`,
/// `track_replan.csv`.
pub fn track_file(mode: Mode) -> String {
    format!("track_{}.csv", mode.as_str())
}

/// The CSV files a converged case writes, in order.
pub fn csv_files() -> Vec<String> {
    let mut v = vec!["plan.csv".to_string(), "plan_dense.csv".to_string()];
    v.extend(Mode::ALL.iter().map(|&m| track_file(m)));
    v
}

fn write(path: &Path, content: &[u8]) -> anyhow::Result<PathBuf> {
    fs::write(path, content).with_context(|| format!("{}: cannot write", path.display()))?;
    Ok(path.to_path_buf())
}

/// Writes a case's files into `dir` (created), titled `title` in the figures; returns the
/// paths written.
///
/// # Errors
/// I/O errors, and figure errors.
pub fn write_case(
    dir: &Path,
    sc: &Scenario,
    title: &str,
    case: &CaseResult,
) -> anyhow::Result<Vec<PathBuf>> {
    fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create directory", dir.display()))?;
    let nodes = trajectory::csv(&case.plan.node_trajectory()).context("formatting plan.csv")?;
    let dense = trajectory::csv(&case.plan.dense(pipeline::DENSE_CSV_SAMPLES))
        .context("formatting plan_dense.csv")?;
    let costates = report::costates::csv(&case.plan).context("formatting costates.csv")?;
    let mut written = vec![
        write(&dir.join("plan.csv"), &nodes)?,
        write(&dir.join("plan_dense.csv"), &dense)?,
        write(&dir.join("costates.csv"), &costates)?,
    ];
    for run in &case.tracks {
        let buf = track::csv(&run.samples).context("formatting a tracked run")?;
        written.push(write(&dir.join(track_file(run.metrics.mode)), &buf)?);
    }
    if let Some(g) = &case.guided {
        let buf = report::replans::csv(&g.replans).context("formatting replans.csv")?;
        written.push(write(&dir.join("replans.csv"), &buf)?);
        let buf = report::replanned::csv(&g.trajectories).context("formatting replanned.csv")?;
        written.push(write(&dir.join("replanned.csv"), &buf)?);
    }
    written.extend(figures::case_figures(dir, sc, title, case)?);
    written.extend(write_starts(dir, sc, title, &case.portfolio)?);
    Ok(written)
}

/// Writes a portfolio's `starts.csv` and its figure `starts.{png,svg}` (every start's
/// planned path over the obstacles, the winner highlighted) into `dir`; returns the paths.
///
/// # Errors
/// I/O errors, and figure errors.
pub fn write_starts(
    dir: &Path,
    sc: &Scenario,
    title: &str,
    portfolio: &Portfolio,
) -> anyhow::Result<Vec<PathBuf>> {
    let csv = report::starts::csv(portfolio).context("formatting starts.csv")?;
    let mut written = vec![write(&dir.join("starts.csv"), &csv)?];
    let planned: Vec<(usize, &str, Trajectory, bool)> = portfolio
        .runs
        .iter()
        .enumerate()
        .filter_map(|(k, r)| {
            let p = r.plan.as_ref()?;
            Some((
                k,
                r.start.label.as_str(),
                p.dense(pipeline::DENSE_CSV_SAMPLES),
                r.is_candidate(),
            ))
        })
        .collect();
    let paths: Vec<StartPath<'_>> = planned
        .iter()
        .map(|(_, label, traj, success)| StartPath {
            label,
            traj,
            success: *success,
        })
        .collect();
    let winner = portfolio
        .winner
        .and_then(|w| planned.iter().position(|(k, ..)| *k == w));
    if !paths.is_empty() {
        written.extend(figures::starts_figure(
            &dir.join("starts"),
            &format!("{title}: {} starts", portfolio.runs.len()),
            sc,
            &paths,
            winner,
        )?);
    }
    Ok(written)
}

/// One line on a case: plan, certifier, tracking.
pub fn case_line(name: &str, case: &CaseResult) -> String {
    let p = &case.plan;
    let mut s = format!(
        "{name}: {} after {} iterations in {:.2} s, tf {:.3} s, J {:.4}; certifier: {}",
        p.status.as_str(),
        p.iterations,
        p.solve_time_s,
        p.tf_s,
        p.cost,
        report::certification_text(&case.certification)
    );
    if case.tracks.is_empty() {
        s.push_str("; not tracked (the plan did not converge)");
    }
    for run in &case.tracks {
        let m = &run.metrics;
        s.push_str(&format!(
            "; {}: terminal error {:.4} m, {} collisions",
            m.mode,
            m.terminal().pos_err_m,
            m.n_collisions()
        ));
    }
    s
}
