//! Which figures the pipeline draws, through [`crate::plots`].
//!
//! Per case ([`case_figures`]): `trajectory` (obstacles, hull outlines along the plan, the
//! planned path and both tracked paths), `thrust` (planned and PD-applied Tu, Tv, Tr with
//! the bounds), `velocity` (planned and PD-tracked u, v, r) and `costates` (the Hamiltonian
//! with −w1, λx and λy at the LG points; not drawn for a plan without costates) and, when
//! the replanning loop flew it, `replans` (the path flown over the plan and every replan's
//! trajectory). Tracked
//! runs are thinned to at most [`MAX_TRACK_SAMPLES`] samples for drawing.

use std::path::{Path, PathBuf};

use anyhow::Context as _;
use model::{Scenario, Trajectory};
use tracker::Mode;

use crate::pipeline::{self, CaseResult, Guided};
use crate::plots::{self, Bar, PathLegend, Series, StartPath};

/// Most samples of a tracked run drawn in a figure.
pub const MAX_TRACK_SAMPLES: usize = 2000;

/// Interval between hull outlines on the trajectory figure: about 12 outlines per plan,
/// at least 2 s apart.
pub fn hull_every_s(tf_s: f64) -> f64 {
    (tf_s / 12.0).max(2.0)
}

/// The per-case file stems, without extension.
pub const CASE_FIGURES: [&str; 4] = ["trajectory", "thrust", "velocity", "costates"];

/// Draws the figures of one case into `dir`; returns the files written.
///
/// # Errors
/// The figure module's, with the file named.
pub fn case_figures(
    dir: &Path,
    sc: &Scenario,
    title: &str,
    case: &CaseResult,
) -> anyhow::Result<Vec<PathBuf>> {
    let planned = case.plan.dense(pipeline::DENSE_CSV_SAMPLES);
    let tracked: Vec<(Mode, Trajectory)> = case
        .tracks
        .iter()
        .map(|r| {
            (
                r.metrics.mode,
                pipeline::tracked_trajectory(r, MAX_TRACK_SAMPLES),
            )
        })
        .collect();
    let labels: Vec<String> = tracked
        .iter()
        .map(|(m, _)| format!("tracked ({m})"))
        .collect();
    let plan_series = [Series {
        label: "planned",
        traj: &planned,
    }];
    let tracked_series: Vec<Series<'_>> = tracked
        .iter()
        .zip(&labels)
        .map(|((_, t), l)| Series { label: l, traj: t })
        .collect();
    let mut written = Vec::new();
    written.extend(
        plots::trajectory_figure(
            &dir.join("trajectory"),
            &format!("{title}: trajectory"),
            sc,
            &plan_series,
            &tracked_series,
            hull_every_s(case.plan.tf_s),
        )
        .context("drawing the trajectory figure")?,
    );
    // planned and PD: the open-loop thrust is the plan's
    let mut ts = plan_series.to_vec();
    ts.extend(
        tracked
            .iter()
            .zip(&labels)
            .filter(|((m, _), _)| *m == Mode::Pd)
            .map(|((_, t), l)| Series { label: l, traj: t }),
    );
    written.extend(
        plots::thrust_figure(
            &dir.join("thrust"),
            &format!("{title}: thrust"),
            &ts,
            sc.bounds.thrust_lb,
            sc.bounds.thrust_ub,
        )
        .context("drawing the thrust figure")?,
    );
    written.extend(
        plots::velocity_figure(&dir.join("velocity"), &format!("{title}: velocities"), &ts)
            .context("drawing the velocity figure")?,
    );
    if let (Some(g), Some((_, flown))) = (
        &case.guided,
        tracked.iter().find(|(m, _)| *m == Mode::Replan),
    ) {
        written.extend(replans_figure(dir, sc, title, g, flown)?);
    }
    if let Some(c) = &case.plan.costates {
        let xy: Vec<[f64; 2]> = c.node_lambda.iter().map(|l| [l[0], l[1]]).collect();
        written.extend(
            plots::costate_figure(
                &dir.join("costates"),
                &format!("{title}: Hamiltonian and costates"),
                &case.plan.solution.node_t_s,
                &c.hamiltonian,
                &xy,
                case.plan.weights.0,
            )
            .context("drawing the costate figure")?,
        );
    }
    Ok(written)
}

/// `replans.{png,svg}`: the path flown by the replanning loop, thick, over every trajectory
/// it flew (the plan and each accepted replan's) as thin lines.
fn replans_figure(
    dir: &Path,
    sc: &Scenario,
    title: &str,
    guided: &Guided,
    flown: &Trajectory,
) -> anyhow::Result<Vec<PathBuf>> {
    let mut paths: Vec<StartPath<'_>> = guided
        .trajectories
        .iter()
        .map(|traj| StartPath {
            label: "",
            traj,
            success: true,
        })
        .collect();
    paths.push(StartPath {
        label: "flown",
        traj: flown,
        success: true,
    });
    let n = guided.trajectories.len() - 1;
    let written = plots::paths_figure(
        &dir.join("replans"),
        &format!("{title}: replanning loop, {n} replans flown"),
        sc,
        &paths,
        paths.len() - 1,
        PathLegend {
            highlight: "path flown (replan)",
            solid: "the plan and its replans",
            dashed: "",
        },
    )
    .context("drawing the replans figure")?;
    Ok(written.to_vec())
}

/// Labelled trajectories as plot series.
fn as_series<'a>(plans: &'a [(&'a str, &'a Trajectory)]) -> Vec<Series<'a>> {
    plans
        .iter()
        .map(|&(label, traj)| Series { label, traj })
        .collect()
}

/// A trajectory figure of several plans on one plane (no hull outlines).
///
/// # Errors
/// The figure module's.
pub fn plans_figure(
    stem: &Path,
    title: &str,
    sc: &Scenario,
    plans: &[(&str, &Trajectory)],
) -> anyhow::Result<Vec<PathBuf>> {
    let series = as_series(plans);
    Ok(plots::trajectory_figure(stem, title, sc, &series, &[], 0.0)
        .with_context(|| format!("drawing {}", stem.display()))?
        .to_vec())
}

/// A figure of the starts of a multistart portfolio on one plane: every start's path, the
/// failed ones dashed, the `winner` (an index into `starts`) on top.
///
/// # Errors
/// The figure module's.
pub fn starts_figure(
    stem: &Path,
    title: &str,
    sc: &Scenario,
    starts: &[plots::StartPath<'_>],
    winner: Option<usize>,
) -> anyhow::Result<Vec<PathBuf>> {
    Ok(plots::starts_figure(stem, title, sc, starts, winner)
        .with_context(|| format!("drawing {}", stem.display()))?
        .to_vec())
}

/// A thrust figure of several plans.
///
/// # Errors
/// The figure module's.
pub fn thrust_compare(
    stem: &Path,
    title: &str,
    sc: &Scenario,
    plans: &[(&str, &Trajectory)],
) -> anyhow::Result<Vec<PathBuf>> {
    let series = as_series(plans);
    Ok(plots::thrust_figure(
        stem,
        title,
        &series,
        sc.bounds.thrust_lb,
        sc.bounds.thrust_ub,
    )
    .with_context(|| format!("drawing {}", stem.display()))?
    .to_vec())
}

/// A bar chart.
///
/// # Errors
/// The figure module's.
pub fn bars(
    stem: &Path,
    title: &str,
    y_label: &str,
    bars: &[(String, f64)],
) -> anyhow::Result<Vec<PathBuf>> {
    let b: Vec<Bar<'_>> = bars
        .iter()
        .map(|(label, value)| Bar {
            label,
            value: *value,
        })
        .collect();
    Ok(plots::bar_figure(stem, title, y_label, &b)
        .with_context(|| format!("drawing {}", stem.display()))?
        .to_vec())
}
