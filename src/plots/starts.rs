//! The x–y plane with every start of a multistart portfolio: converged, failed and the winner.

use std::path::{Path, PathBuf};

use model::{Scenario, Trajectory};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::error::PlotError;
use super::output::{DrawError, Figure, OutputPaths, titled_canvas};
use super::plane::{
    PlaneChart, PlaneLayout, Px, dashed_mark, draw_area_and_obstacles, draw_start_and_goal,
    solid_mark,
};
use super::style::*;
use super::validate::{check_plane_scenario, check_trajectories};

/// One start of a multistart portfolio, as drawn by [`starts_figure`].
#[derive(Debug, Clone, Copy)]
pub struct StartPath<'a> {
    /// The start's label (e.g. "linear", "spline", "class-3").
    pub label: &'a str,
    /// Its planned path (the plan's dense trajectory; only x, y are drawn); must pass
    /// [`Trajectory::check`].
    pub traj: &'a Trajectory,
    /// True when that start's plan succeeded.
    pub success: bool,
}

/// Draws the x–y plane (m, equal aspect) of scenario `sc` with the path of every start of a
/// multistart portfolio and writes `<stem>.png` and `<stem>.svg` (900 × 900 px).
///
/// As in [`trajectory_figure`](super::trajectory_figure), the figure shows the operating
/// area as a rectangle, the obstacle ellipses filled grey, the start (green disc) and the
/// goal (red triangle). Over them, each start's path is drawn: a thin solid muted-blue line
/// for a start that succeeded, a thin dashed lighter line for one that failed, and the
/// `winner` (an index into `starts`) as a thick orange line on top. The legend, placed in the
/// emptiest corner, has one entry `winner: <label>` (if there is a winner), one `converged
/// starts` and one `failed starts` (each only if there are such starts), not one per start.
///
/// A trailing `.png` or `.svg` on `stem` is dropped.
///
/// # Errors
/// [`PlotError::InvalidInput`] when `starts` is empty, a start's trajectory fails
/// [`Trajectory::check`] (empty, non-finite, times not increasing), `winner` is not an index
/// into `starts` or names a start that did not succeed, the scenario's bounds, obstacles,
/// start or goal are not finite (or a range is empty, or a semi-axis is not positive), or
/// `stem` names no file; [`PlotError::Io`] when the directory does not exist or a file
/// cannot be written; [`PlotError::Draw`] when rendering fails. Nothing is written then.
pub fn starts_figure(
    stem: &Path,
    title: &str,
    sc: &Scenario,
    starts: &[StartPath<'_>],
    winner: Option<usize>,
) -> Result<[PathBuf; 2], PlotError> {
    let (out, fig) = prepare(stem, title, sc, starts, winner)?;
    out.write(&fig)
}

/// The legend's words for [`paths_figure`].
#[derive(Debug, Clone, Copy)]
pub struct PathLegend<'a> {
    /// The highlighted path's entry.
    pub highlight: &'a str,
    /// The entry of the thin solid lines (paths with `success`).
    pub solid: &'a str,
    /// The entry of the thin dashed lines (the others).
    pub dashed: &'a str,
}

/// As [`starts_figure`], with the legend's words given: e.g. the replanned trajectories of
/// a replanning run as thin lines and the path flown (`highlight`, which must be a path
/// with `success`) thick on top.
///
/// # Errors
/// As [`starts_figure`].
pub fn paths_figure(
    stem: &Path,
    title: &str,
    sc: &Scenario,
    paths: &[StartPath<'_>],
    highlight: usize,
    legend: PathLegend<'_>,
) -> Result<[PathBuf; 2], PlotError> {
    let (out, mut fig) = prepare(stem, title, sc, paths, Some(highlight))?;
    fig.winner_label = Some(legend.highlight.to_string());
    fig.solid = legend.solid.to_string();
    fig.dashed = legend.dashed.to_string();
    out.write(&fig)
}

/// Checks the input and lays out the figure (everything but drawing).
fn prepare<'a>(
    stem: &Path,
    title: &'a str,
    sc: &'a Scenario,
    starts: &'a [StartPath<'a>],
    winner: Option<usize>,
) -> Result<(OutputPaths, StartsFigure<'a>), PlotError> {
    let out = OutputPaths::from_stem(stem)?;
    if starts.is_empty() {
        return Err(out.invalid("starts", "no starts to draw"));
    }
    check_trajectories(&out, "starts", starts.iter().map(|s| (s.label, s.traj)))?;
    let winner = match winner {
        None => None,
        Some(w) => match starts.get(w) {
            None => {
                return Err(out.invalid(
                    "winner",
                    format!("index {w} is out of range for {} starts", starts.len()),
                ));
            }
            Some(s) if !s.success => {
                return Err(out.invalid(
                    "winner",
                    format!(
                        "starts[{w}] ({:?}) did not succeed; the winner must be a converged start",
                        s.label
                    ),
                ));
            }
            Some(s) => Some((w, s)),
        },
    };
    check_plane_scenario(&out, sc)?;

    let path_points = starts
        .iter()
        .flat_map(|s| s.traj.states.iter().map(|x| (x[0], x[1])));
    let layout = PlaneLayout::new(&out, sc, path_points, std::iter::empty())?;
    let winner_label = winner.map(|(w, s)| {
        if s.label.is_empty() {
            format!("winner: start {w}")
        } else {
            format!("winner: {}", s.label)
        }
    });
    let fig = StartsFigure {
        title,
        sc,
        starts,
        winner: winner.map(|(_, s)| s),
        winner_label,
        solid: "converged starts".into(),
        dashed: "failed starts".into(),
        layout,
    };
    Ok((out, fig))
}

struct StartsFigure<'a> {
    title: &'a str,
    sc: &'a Scenario,
    starts: &'a [StartPath<'a>],
    winner: Option<&'a StartPath<'a>>,
    /// `winner: <label>` when there is a winner.
    winner_label: Option<String>,
    /// The legend entry of the thin solid lines.
    solid: String,
    /// The legend entry of the thin dashed lines.
    dashed: String,
    layout: PlaneLayout,
}

/// Its x–y points, as drawn.
fn xy<'a>(s: &'a StartPath<'_>) -> impl Iterator<Item = (f64, f64)> + Clone + 'a {
    s.traj.states.iter().map(|x| (x[0], x[1]))
}

/// Reserves a legend entry `label` with a sample from `mark`, in legend order, without
/// drawing anything on the plane (the lines themselves are drawn unlabelled, in the order
/// that puts the winner on top).
fn legend_entry<'a, DB, E, F>(
    chart: &mut PlaneChart<'a, DB>,
    label: &str,
    mark: F,
) -> Result<(), DrawError>
where
    DB: DrawingBackend + 'a,
    E: IntoDynElement<'a, DB, Px>,
    F: Fn(Px) -> E + 'a,
{
    chart
        .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
        .label(label)
        .legend(mark);
    Ok(())
}

impl Figure for StartsFigure<'_> {
    fn size_px(&self) -> (u32, u32) {
        TRAJECTORY_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let area = titled_canvas(root, self.title)?;
        let mut chart = self.layout.chart(&area)?;
        // moving obstacles at 8 times over the winner's plan
        let times: Vec<f64> = self.winner.map_or(Vec::new(), |w| {
            let (t0, t1) = (w.traj.t_start_s(), w.traj.t_end_s());
            (0..8).map(|k| t0 + (t1 - t0) * k as f64 / 7.0).collect()
        });
        draw_area_and_obstacles(&mut chart, self.sc, &times)?;

        let winner_style = WINNER.stroke_width(WINNER_LINE_PX);
        let converged_style = CONVERGED.stroke_width(THIN_LINE_PX);
        let failed_style = FAILED.stroke_width(THIN_LINE_PX);
        let (converged, failed): (Vec<&StartPath<'_>>, Vec<&StartPath<'_>>) =
            self.starts.iter().partition(|s| s.success);

        if let Some(label) = &self.winner_label {
            legend_entry(&mut chart, label, move |p| solid_mark(p, winner_style))?;
        }
        if !converged.is_empty() {
            legend_entry(&mut chart, &self.solid, move |p| {
                solid_mark(p, converged_style)
            })?;
        }
        if !failed.is_empty() {
            legend_entry(&mut chart, &self.dashed, move |p| {
                dashed_mark(p, failed_style)
            })?;
        }

        // lightest underneath, the winner on top
        for s in &failed {
            chart.draw_series(DashedLineSeries::new(
                xy(s),
                DASH_PX.0,
                DASH_PX.1,
                failed_style,
            ))?;
        }
        for s in &converged {
            chart.draw_series(LineSeries::new(xy(s), converged_style))?;
        }
        if let Some(s) = self.winner {
            chart.draw_series(LineSeries::new(xy(s), winner_style))?;
        }

        draw_start_and_goal(&mut chart, self.sc)?;
        self.layout.draw_legend(&mut chart)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plots::test_util::{count_pixels, curve, render_rgb};

    /// The bitmap backend (what the PNG file gets) draws the winner in its colour, and only
    /// when there is one; the other starts in theirs.
    #[test]
    fn bitmap_shows_the_winner_only_when_there_is_one() {
        let sc = Scenario::paper();
        let a = curve(200, 20.0, 1.0, 40.0, 1.0);
        let b = curve(150, 18.0, 1.2, 30.0, 0.8);
        let c = curve(150, 18.0, 0.8, 30.0, 0.8);
        let starts = [
            StartPath {
                label: "linear",
                traj: &a,
                success: true,
            },
            StartPath {
                label: "spline",
                traj: &b,
                success: true,
            },
            StartPath {
                label: "class-3",
                traj: &c,
                success: false,
            },
        ];
        let (_, fig) = prepare(Path::new("mem"), "t", &sc, &starts, Some(0)).expect("valid input");
        let buf = render_rgb(&fig);
        // the winner is ~30 m long at ~24 px/m and 3 px wide: well over 500 px
        assert!(
            count_pixels(&buf, WINNER) > 500,
            "{}",
            count_pixels(&buf, WINNER)
        );
        assert!(count_pixels(&buf, CONVERGED) > 100);
        assert!(count_pixels(&buf, FAILED) > 100);
        assert!(count_pixels(&buf, GOAL) > 50);

        let (_, fig) = prepare(Path::new("mem"), "t", &sc, &starts, None).expect("valid input");
        let buf = render_rgb(&fig);
        assert_eq!(count_pixels(&buf, WINNER), 0, "no winner was drawn");
        assert!(count_pixels(&buf, CONVERGED) > 500);
    }
}
