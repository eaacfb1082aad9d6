//! The x–y plane: area, obstacles, start and goal, planned and tracked paths, hull outlines.

use std::path::{Path, PathBuf};

use model::Scenario;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::Series;
use super::error::PlotError;
use super::geometry::capsule_outline;
use super::output::{DrawError, Figure, OutputPaths, titled_canvas};
use super::plane::{
    PlaneLayout, dashed_mark, draw_area_and_obstacles, draw_start_and_goal, solid_mark,
};
use super::style::*;
use super::validate::{check_finite, check_plane_scenario, check_series};

/// Most hull outlines one figure draws; a smaller `hull_every_s` is an error.
pub const MAX_HULL_OUTLINES: usize = 1000;

/// Draws the x–y plane (m, equal aspect) of scenario `sc` with its paths and writes
/// `<stem>.png` and `<stem>.svg` (900 × 900 px).
///
/// The figure shows the operating area (`sc.bounds.x` × `sc.bounds.y`) as a rectangle, every
/// obstacle ellipse filled grey, the start (green disc) and goal (red triangle), each
/// `planned` series as a solid line and each `tracked` series as a dashed line (tracked
/// series `k` has the colour of planned series `k`, so a plan and its run pair up), and the
/// hull outline (a capsule of `sc.hull.length_m` × `sc.hull.width_m` turned by ψ) along the
/// first planned series at `t_start + k·hull_every_s`, `k = 0, 1, ...` up to its end. A
/// legend, placed in the emptiest corner, names everything drawn.
///
/// `hull_every_s = 0` (or a point hull, or no planned series) draws no hull outlines.
/// A trailing `.png` or `.svg` on `stem` is dropped.
///
/// # Errors
/// [`PlotError::InvalidInput`] when there is no series at all, a series fails
/// [`model::Trajectory::check`] (empty, non-finite, times not increasing), the scenario's
/// bounds, obstacles, hull, start or goal are not finite (or a range is empty, or a semi-axis
/// is not positive), `hull_every_s` is negative or NaN or would draw more than
/// [`MAX_HULL_OUTLINES`] outlines, or `stem` names no file; [`PlotError::Io`] when the
/// directory does not exist or a file cannot be written; [`PlotError::Draw`] when rendering
/// fails.
pub fn trajectory_figure(
    stem: &Path,
    title: &str,
    sc: &Scenario,
    planned: &[Series<'_>],
    tracked: &[Series<'_>],
    hull_every_s: f64,
) -> Result<[PathBuf; 2], PlotError> {
    let (out, fig) = prepare(stem, title, sc, planned, tracked, hull_every_s)?;
    out.write(&fig)
}

/// Checks the input and lays out the figure (everything but drawing).
fn prepare<'a>(
    stem: &Path,
    title: &'a str,
    sc: &'a Scenario,
    planned: &'a [Series<'a>],
    tracked: &'a [Series<'a>],
    hull_every_s: f64,
) -> Result<(OutputPaths, TrajectoryFigure<'a>), PlotError> {
    let out = OutputPaths::from_stem(stem)?;
    if planned.is_empty() && tracked.is_empty() {
        return Err(out.invalid("series", "no planned or tracked series to draw"));
    }
    check_series(&out, "planned", planned)?;
    check_series(&out, "tracked", tracked)?;
    check_plane_scenario(&out, sc)?;
    check_finite(&out, "hull.length_m", &[sc.hull.length_m])?;
    check_finite(&out, "hull.width_m", &[sc.hull.width_m])?;
    if sc.hull.length_m < 0.0 || sc.hull.width_m < 0.0 {
        return Err(out.invalid(
            "hull",
            format!(
                "length and width must be >= 0 m, got {} × {}",
                sc.hull.length_m, sc.hull.width_m
            ),
        ));
    }
    if hull_every_s.is_nan() || hull_every_s < 0.0 {
        return Err(out.invalid(
            "hull_every_s",
            format!("must be >= 0 s (0 draws no hulls), got {hull_every_s}"),
        ));
    }

    let hulls = hull_poses(&out, planned.first(), sc, hull_every_s)?;
    let path_points = planned
        .iter()
        .chain(tracked)
        .flat_map(|s| s.traj.states.iter().map(|x| (x[0], x[1])));
    let reach = 0.5 * sc.hull.length_m.max(sc.hull.width_m);
    let hull_box = hulls
        .iter()
        .flat_map(|h| [(h.0 - reach, h.1 - reach), (h.0 + reach, h.1 + reach)]);
    let layout = PlaneLayout::new(&out, sc, path_points, hull_box)?;

    let hull_times_s = match planned.first() {
        Some(first) => {
            let (t0, t1) = (first.traj.t_start_s(), first.traj.t_end_s());
            if hulls.is_empty() {
                (0..8).map(|k| t0 + (t1 - t0) * k as f64 / 7.0).collect()
            } else {
                (0..hulls.len())
                    .map(|k| t0 + k as f64 * hull_every_s)
                    .collect()
            }
        }
        None => Vec::new(),
    };
    let fig = TrajectoryFigure {
        title,
        sc,
        planned,
        tracked,
        hulls,
        hull_every_s,
        hull_times_s,
        layout,
    };
    Ok((out, fig))
}

/// Poses `(x_m, y_m, psi_rad)` of the hull outlines along `first`.
fn hull_poses(
    out: &OutputPaths,
    first: Option<&Series<'_>>,
    sc: &Scenario,
    every_s: f64,
) -> Result<Vec<(f64, f64, f64)>, PlotError> {
    let Some(first) = first else {
        return Ok(Vec::new());
    };
    let point_hull = sc.hull.length_m <= 0.0 && sc.hull.width_m <= 0.0;
    if every_s <= 0.0 || point_hull {
        return Ok(Vec::new());
    }
    let (t0, t1) = (first.traj.t_start_s(), first.traj.t_end_s());
    // tolerate round-off so that a duration of exactly k·every_s draws k + 1 outlines
    let steps = ((t1 - t0) / every_s * (1.0 + 1e-12)).floor();
    if steps.is_nan() || steps >= MAX_HULL_OUTLINES as f64 {
        return Err(out.invalid(
            "hull_every_s",
            format!(
                "{every_s} s over {:.3} s would draw {steps} hull outlines, more than {MAX_HULL_OUTLINES}",
                t1 - t0
            ),
        ));
    }
    let n = steps as usize + 1;
    Ok((0..n)
        .map(|k| {
            let (s, _) = first.traj.sample(t0 + k as f64 * every_s);
            (s[0], s[1], s[2])
        })
        .collect())
}

/// `v` with at most three decimals and no trailing zeros (`4`, `0.3`, `2.125`).
fn short_number(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_string() }
}

struct TrajectoryFigure<'a> {
    title: &'a str,
    sc: &'a Scenario,
    planned: &'a [Series<'a>],
    tracked: &'a [Series<'a>],
    hulls: Vec<(f64, f64, f64)>,
    hull_every_s: f64,
    /// The hull outlines' times (moving obstacles are drawn then), s; without hull
    /// outlines, 8 times evenly over the first planned series.
    hull_times_s: Vec<f64>,
    layout: PlaneLayout,
}

impl Figure for TrajectoryFigure<'_> {
    fn size_px(&self) -> (u32, u32) {
        TRAJECTORY_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let area = titled_canvas(root, self.title)?;
        let mut chart = self.layout.chart(&area)?;
        let sc = self.sc;
        draw_area_and_obstacles(&mut chart, sc, &self.hull_times_s)?;

        if !self.hulls.is_empty() {
            let (len, wid) = (sc.hull.length_m, sc.hull.width_m);
            chart
                .draw_series(self.hulls.iter().map(|&(hx, hy, psi)| {
                    PathElement::new(capsule_outline(hx, hy, psi, len, wid), HULL.stroke_width(1))
                }))?
                .label(format!("hull every {} s", short_number(self.hull_every_s)))
                .legend(|(x, y)| {
                    PathElement::new(
                        vec![
                            (x, y - 4),
                            (x + 18, y - 4),
                            (x + 18, y + 4),
                            (x, y + 4),
                            (x, y - 4),
                        ],
                        HULL.stroke_width(1),
                    )
                });
        }

        for (k, s) in self.planned.iter().enumerate() {
            let style = series_color(k).stroke_width(LINE_PX);
            let anno = chart.draw_series(LineSeries::new(
                s.traj.states.iter().map(|x| (x[0], x[1])),
                style,
            ))?;
            if !s.label.is_empty() {
                anno.label(s.label).legend(move |p| solid_mark(p, style));
            }
        }
        for (k, s) in self.tracked.iter().enumerate() {
            let style = series_color(k).stroke_width(LINE_PX);
            let anno = chart.draw_series(DashedLineSeries::new(
                s.traj.states.iter().map(|x| (x[0], x[1])),
                DASH_PX.0,
                DASH_PX.1,
                style,
            ))?;
            if !s.label.is_empty() {
                anno.label(s.label).legend(move |p| dashed_mark(p, style));
            }
        }

        draw_start_and_goal(&mut chart, sc)?;
        self.layout.draw_legend(&mut chart)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plots::test_util::{count_pixels, curve, render_rgb};

    #[test]
    fn short_numbers_drop_noise_digits() {
        assert_eq!(short_number(4.0), "4");
        assert_eq!(short_number(0.1 + 0.2), "0.3");
        assert_eq!(short_number(2.125), "2.125");
        assert_eq!(short_number(10.0), "10");
    }

    /// The bitmap backend (what the PNG file gets) draws every series in its colour.
    #[test]
    fn bitmap_shows_each_series_colour_and_the_goal() {
        let sc = Scenario::paper();
        let a = curve(200, 20.0, 1.0, 40.0, 1.0);
        let b = curve(150, 18.0, 1.2, 30.0, 0.8);
        let planned = [
            Series {
                label: "a",
                traj: &a,
            },
            Series {
                label: "b",
                traj: &b,
            },
        ];
        let (_, fig) = prepare(Path::new("mem"), "t", &sc, &planned, &[], 5.0).expect("valid");
        let buf = render_rgb(&fig);
        let count = |c: RGBColor| count_pixels(&buf, c);
        // each path is ~30 m long at ~24 px/m and 2 px wide: well over 500 px of its colour
        assert!(count(series_color(0)) > 500, "{}", count(series_color(0)));
        assert!(count(series_color(1)) > 500, "{}", count(series_color(1)));
        assert!(count(GOAL) > 50, "{}", count(GOAL));
        assert_eq!(count(series_color(2)), 0, "no third series was drawn");
    }
}
