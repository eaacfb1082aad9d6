//! The x–y plane: area, obstacles, start and goal, planned and tracked paths, hull outlines.

use std::path::{Path, PathBuf};

use model::Scenario;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::Series;
use super::error::PlotError;
use super::geometry::{
    Corner, capsule_outline, ellipse_outline, emptiest_corner, equal_aspect, min_max, padded,
};
use super::output::{DrawError, Figure, OutputPaths, titled_canvas};
use super::style::*;
use super::validate::{check_finite, check_range, check_series};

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
    check_range(&out, "bounds.x", sc.bounds.x)?;
    check_range(&out, "bounds.y", sc.bounds.y)?;
    check_finite(&out, "start", &sc.start[..2])?;
    check_finite(&out, "goal", &sc.goal[..2])?;
    for (k, e) in sc.obstacles.iter().enumerate() {
        check_finite(&out, &format!("obstacles[{k}].center"), &e.center)?;
        check_finite(&out, &format!("obstacles[{k}].radii"), &e.radii)?;
        if !(e.radii[0] > 0.0 && e.radii[1] > 0.0) {
            return Err(out.invalid(
                format!("obstacles[{k}].radii"),
                format!(
                    "semi-axes must be > 0 m, got [{}, {}]",
                    e.radii[0], e.radii[1]
                ),
            ));
        }
    }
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
    let all = planned.iter().chain(tracked);
    let path_points = || {
        all.clone()
            .flat_map(|s| s.traj.states.iter().map(|x| (x[0], x[1])))
    };
    let obstacle_x = sc
        .obstacles
        .iter()
        .flat_map(|e| [e.center[0] - e.radii[0], e.center[0] + e.radii[0]]);
    let obstacle_y = sc
        .obstacles
        .iter()
        .flat_map(|e| [e.center[1] - e.radii[1], e.center[1] + e.radii[1]]);
    let reach = 0.5 * sc.hull.length_m.max(sc.hull.width_m);
    let hull_x = hulls.iter().flat_map(|h| [h.0 - reach, h.0 + reach]);
    let hull_y = hulls.iter().flat_map(|h| [h.1 - reach, h.1 + reach]);
    let xs = sc
        .bounds
        .x
        .into_iter()
        .chain([sc.start[0], sc.goal[0]])
        .chain(obstacle_x)
        .chain(hull_x)
        .chain(path_points().map(|p| p.0));
    let ys = sc
        .bounds
        .y
        .into_iter()
        .chain([sc.start[1], sc.goal[1]])
        .chain(obstacle_y)
        .chain(hull_y)
        .chain(path_points().map(|p| p.1));
    let (x, y) = match (
        min_max(xs).and_then(|r| padded(r, 0.04)),
        min_max(ys).and_then(|r| padded(r, 0.04)),
    ) {
        (Some(x), Some(y)) => (x, y),
        _ => {
            return Err(out.invalid(
                "extent",
                "the drawn region is too large to represent (values near f64::MAX)",
            ));
        }
    };
    let corner = emptiest_corner(
        path_points().chain(sc.obstacles.iter().flat_map(ellipse_outline)),
        x,
        y,
    );

    let fig = TrajectoryFigure {
        title,
        sc,
        planned,
        tracked,
        hulls,
        hull_every_s,
        extent: (x, y),
        legend: corner,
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
    /// Data extent (x, y), m, before the equal-aspect widening.
    extent: ([f64; 2], [f64; 2]),
    legend: Corner,
}

impl Figure for TrajectoryFigure<'_> {
    fn size_px(&self) -> (u32, u32) {
        TRAJECTORY_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let area = titled_canvas(root, self.title)?;
        let build = |x: [f64; 2], y: [f64; 2]| {
            ChartBuilder::on(&area)
                .margin(15)
                .x_label_area_size(55)
                .y_label_area_size(70)
                .build_cartesian_2d(x[0]..x[1], y[0]..y[1])
        };
        // building draws nothing: measure the plotting area, then widen for equal aspect
        let px = build(self.extent.0, self.extent.1)?
            .plotting_area()
            .dim_in_pixel();
        let (x, y) = equal_aspect(self.extent.0, self.extent.1, px);
        let mut chart = build(x, y)?;
        chart
            .configure_mesh()
            .x_desc("x (m)")
            .y_desc("y (m)")
            .axis_desc_style(axis_font())
            .label_style(tick_font())
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(TRANSPARENT)
            .draw()?;

        let sc = self.sc;
        let (bx, by) = (sc.bounds.x, sc.bounds.y);
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(bx[0], by[0]), (bx[1], by[1])],
                AREA.stroke_width(2),
            )))?
            .label("area")
            .legend(|(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], AREA.stroke_width(2)));

        if !sc.obstacles.is_empty() {
            let fill = OBSTACLE_FILL.mix(OBSTACLE_ALPHA).filled();
            chart
                .draw_series(
                    sc.obstacles
                        .iter()
                        .map(|e| Polygon::new(ellipse_outline(e), fill)),
                )?
                .label("obstacle")
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], fill));
            chart.draw_series(sc.obstacles.iter().map(|e| {
                let mut pts = ellipse_outline(e);
                if let Some(&p0) = pts.first() {
                    pts.push(p0);
                }
                PathElement::new(pts, OBSTACLE_EDGE.stroke_width(1))
            }))?;
        }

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
                anno.label(s.label)
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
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
                anno.label(s.label).legend(move |(x, y)| {
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(0, 0), (7, 0)], style)
                        + PathElement::new(vec![(11, 0), (18, 0)], style)
                });
            }
        }

        chart
            .draw_series(std::iter::once(Circle::new(
                (sc.start[0], sc.start[1]),
                6,
                START.filled(),
            )))?
            .label("start")
            .legend(|(x, y)| Circle::new((x + 9, y), 5, START.filled()));
        chart
            .draw_series(std::iter::once(TriangleMarker::new(
                (sc.goal[0], sc.goal[1]),
                8,
                GOAL.filled(),
            )))?
            .label("goal")
            .legend(|(x, y)| TriangleMarker::new((x + 9, y), 6, GOAL.filled()));

        chart
            .configure_series_labels()
            .position(self.legend.position())
            .label_font(legend_font())
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.5))
            .draw()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plots::output::Figure;
    use crate::plots::test_util::curve;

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
        crate::plots::output::ensure_fonts().expect("font");
        let (w, h) = fig.size_px();
        let mut buf = vec![0u8; (w * h * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
            fig.draw(&root).expect("draws");
            root.present().expect("presents");
        }
        let count = |c: RGBColor| {
            buf.chunks_exact(3)
                .filter(|p| p[0] == c.0 && p[1] == c.1 && p[2] == c.2)
                .count()
        };
        // each path is ~30 m long at ~24 px/m and 2 px wide: well over 500 px of its colour
        assert!(count(series_color(0)) > 500, "{}", count(series_color(0)));
        assert!(count(series_color(1)) > 500, "{}", count(series_color(1)));
        assert!(count(GOAL) > 50, "{}", count(GOAL));
        assert_eq!(count(series_color(2)), 0, "no third series was drawn");
    }
}
