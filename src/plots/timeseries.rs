//! Three stacked panels against time: thrust (paper Figure 2), velocities (Figure 3), and the
//! Hamiltonian with the position costates.

use std::path::{Path, PathBuf};

use model::Trajectory;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::Series;
use super::error::PlotError;
use super::geometry::{emptiest_corner, min_max, padded};
use super::output::{DrawError, Figure, OutputPaths, titled_canvas};
use super::style::*;
use super::validate::{check_finite, check_series};

/// Draws the thrust of each series against time in three stacked panels, Tu (N), Tv (N)
/// and Tr (N·m), with the lower and upper bounds `lb_n`, `ub_n` (same order) as dashed
/// lines, and writes `<stem>.png` and `<stem>.svg` (900 × 700 px).
///
/// Series `k` is drawn in the `k`-th palette colour in every panel; the legend is in the top
/// panel.
///
/// # Errors
/// [`PlotError::InvalidInput`] when `series` is empty, a series fails
/// [`model::Trajectory::check`], a bound is not finite or `lb_n[i] > ub_n[i]`, or `stem`
/// names no file; [`PlotError::Io`] / [`PlotError::Draw`] as for every figure.
pub fn thrust_figure(
    stem: &Path,
    title: &str,
    series: &[Series<'_>],
    lb_n: [f64; 3],
    ub_n: [f64; 3],
) -> Result<[PathBuf; 2], PlotError> {
    let out = OutputPaths::from_stem(stem)?;
    check_finite(&out, "lb_n", &lb_n)?;
    check_finite(&out, "ub_n", &ub_n)?;
    if let Some(i) = (0..3).find(|&i| lb_n[i] > ub_n[i]) {
        return Err(out.invalid(
            format!("lb_n[{i}]"),
            format!("lower bound {} exceeds upper bound {}", lb_n[i], ub_n[i]),
        ));
    }
    let panels = [
        Panel::new("Tu (N)", |tr, k| tr.controls[k][0]).with_bounds(lb_n[0], ub_n[0]),
        Panel::new("Tv (N)", |tr, k| tr.controls[k][1]).with_bounds(lb_n[1], ub_n[1]),
        Panel::new("Tr (N·m)", |tr, k| tr.controls[k][2]).with_bounds(lb_n[2], ub_n[2]),
    ];
    time_figure(&out, title, series, panels)
}

/// Draws the body velocities of each series against time in three stacked panels,
/// u (m/s), v (m/s) and r (rad/s), and writes `<stem>.png` and `<stem>.svg` (900 × 700 px).
///
/// # Errors
/// [`PlotError::InvalidInput`] when `series` is empty, a series fails
/// [`model::Trajectory::check`], or `stem` names no file; [`PlotError::Io`] /
/// [`PlotError::Draw`] as for every figure.
pub fn velocity_figure(
    stem: &Path,
    title: &str,
    series: &[Series<'_>],
) -> Result<[PathBuf; 2], PlotError> {
    let out = OutputPaths::from_stem(stem)?;
    let panels = [
        Panel::new("u (m/s)", |tr, k| tr.states[k][3]),
        Panel::new("v (m/s)", |tr, k| tr.states[k][4]),
        Panel::new("r (rad/s)", |tr, k| tr.states[k][5]),
    ];
    time_figure(&out, title, series, panels)
}

/// Draws the Hamiltonian and the position costates of a plan against time in three stacked
/// panels, H (with −w1, its value at the optimum, dashed), λx and λy, and writes
/// `<stem>.png` and `<stem>.svg` (900 × 700 px). `t_s` are the LG points' times, `h` and
/// `lambda_xy` the values there (docs/NUMERICS.md, "Costates and the Hamiltonian").
///
/// # Errors
/// [`PlotError::InvalidInput`] for fewer than two points, lengths that differ, times that do
/// not increase or a value that is not finite, or a `stem` that names no file;
/// [`PlotError::Io`] / [`PlotError::Draw`] as for every figure.
pub fn costate_figure(
    stem: &Path,
    title: &str,
    t_s: &[f64],
    h: &[f64],
    lambda_xy: &[[f64; 2]],
    w1: f64,
) -> Result<[PathBuf; 2], PlotError> {
    let out = OutputPaths::from_stem(stem)?;
    check_finite(&out, "w1", &[w1])?;
    if h.len() != t_s.len() || lambda_xy.len() != t_s.len() {
        return Err(out.invalid("h", "one value per time is needed"));
    }
    // the values ride in a trajectory's state slots, so the panels read them as the other
    // figures read theirs
    let traj = Trajectory {
        t_s: t_s.to_vec(),
        states: h
            .iter()
            .zip(lambda_xy)
            .map(|(&h, l)| [h, l[0], l[1], 0.0, 0.0, 0.0])
            .collect(),
        controls: vec![[0.0; 3]; t_s.len()],
    };
    let series = [Series {
        label: "at the LG points",
        traj: &traj,
    }];
    let panels = [
        Panel::new("H (cost/s)", |tr, k| tr.states[k][0])
            .with_bounds(-w1, -w1)
            .with_bounds_label("-w1"),
        Panel::new("λx (cost/m)", |tr, k| tr.states[k][1]),
        Panel::new("λy (cost/m)", |tr, k| tr.states[k][2]),
    ];
    time_figure(&out, title, &series, panels)
}

/// One panel: what it shows and how to read it from a trajectory sample.
struct Panel {
    /// Axis description with unit.
    y_desc: &'static str,
    /// The value at sample `k`.
    value: fn(&Trajectory, usize) -> f64,
    /// Lower and upper bound lines, if any.
    bounds: Option<[f64; 2]>,
    /// The legend's name of the bound lines.
    bounds_label: &'static str,
    /// Value range drawn (filled in by [`time_figure`]).
    y: [f64; 2],
}

impl Panel {
    fn new(y_desc: &'static str, value: fn(&Trajectory, usize) -> f64) -> Self {
        Panel {
            y_desc,
            value,
            bounds: None,
            bounds_label: "bounds",
            y: [0.0, 1.0],
        }
    }

    fn with_bounds(mut self, lo: f64, hi: f64) -> Self {
        self.bounds = Some([lo, hi]);
        self
    }

    fn with_bounds_label(mut self, label: &'static str) -> Self {
        self.bounds_label = label;
        self
    }

    fn points<'a>(&self, tr: &'a Trajectory) -> impl Iterator<Item = (f64, f64)> + Clone + 'a {
        let value = self.value;
        tr.t_s
            .iter()
            .enumerate()
            .map(move |(k, &t)| (t, value(tr, k)))
    }
}

fn time_figure(
    out: &OutputPaths,
    title: &str,
    series: &[Series<'_>],
    mut panels: [Panel; 3],
) -> Result<[PathBuf; 2], PlotError> {
    if series.is_empty() {
        return Err(out.invalid("series", "no series to draw"));
    }
    check_series(out, "series", series)?;
    let t = min_max(
        series
            .iter()
            .flat_map(|s| [s.traj.t_start_s(), s.traj.t_end_s()]),
    )
    .and_then(|r| padded(r, 0.0))
    .ok_or_else(|| out.invalid("t_s", "the time span is too large to draw"))?;
    for p in &mut panels {
        let values = series
            .iter()
            .flat_map(|s| p.points(s.traj).map(|q| q.1))
            .chain(p.bounds.into_iter().flatten());
        p.y = min_max(values)
            .and_then(|r| padded(r, 0.08))
            .ok_or_else(|| out.invalid(p.y_desc, "the values are too large to draw"))?;
    }
    let legend = emptiest_corner(
        series.iter().flat_map(|s| panels[0].points(s.traj)),
        t,
        panels[0].y,
    );
    let fig = TimeFigure {
        title,
        series,
        panels,
        t,
        legend,
    };
    out.write(&fig)
}

struct TimeFigure<'a> {
    title: &'a str,
    series: &'a [Series<'a>],
    panels: [Panel; 3],
    /// Time range, s.
    t: [f64; 2],
    legend: super::geometry::Corner,
}

impl Figure for TimeFigure<'_> {
    fn size_px(&self) -> (u32, u32) {
        CHART_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let area = titled_canvas(root, self.title)?;
        let rows = area.split_evenly((3, 1));
        let bound_style = BOUND.stroke_width(1);
        for (i, (panel, row)) in self.panels.iter().zip(&rows).enumerate() {
            let last = i + 1 == self.panels.len();
            let mut chart = ChartBuilder::on(row)
                .margin(8)
                .margin_right(20)
                .x_label_area_size(if last { 45 } else { 25 })
                .y_label_area_size(80)
                .build_cartesian_2d(self.t[0]..self.t[1], panel.y[0]..panel.y[1])?;
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(panel.y_desc)
                .axis_desc_style(axis_font())
                .label_style(tick_font())
                .bold_line_style(BLACK.mix(0.12))
                .light_line_style(TRANSPARENT)
                .y_labels(5);
            if last {
                mesh.x_desc("t (s)");
            }
            mesh.draw()?;

            if let Some([lo, hi]) = panel.bounds {
                for (j, b) in [lo, hi].into_iter().enumerate() {
                    let anno = chart.draw_series(DashedLineSeries::new(
                        [(self.t[0], b), (self.t[1], b)],
                        DASH_PX.0,
                        DASH_PX.1,
                        bound_style,
                    ))?;
                    if i == 0 && j == 0 {
                        anno.label(panel.bounds_label).legend(move |(x, y)| {
                            EmptyElement::at((x, y))
                                + PathElement::new(vec![(0, 0), (7, 0)], bound_style)
                                + PathElement::new(vec![(11, 0), (18, 0)], bound_style)
                        });
                    }
                }
            }
            for (k, s) in self.series.iter().enumerate() {
                let style = series_color(k).stroke_width(LINE_PX);
                let anno = chart.draw_series(LineSeries::new(panel.points(s.traj), style))?;
                if i == 0 && !s.label.is_empty() {
                    anno.label(s.label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
                }
            }
            if i == 0 {
                draw_legend_box(&mut chart, self.legend.position())?;
            }
        }
        Ok(())
    }
}
