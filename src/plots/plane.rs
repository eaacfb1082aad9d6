//! The x–y plane shared by the trajectory and starts figures: the extent and legend corner,
//! the equal-aspect chart with its mesh, the area and obstacles, start and goal, the legend.

use model::Scenario;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::element::ComposedElement;
use plotters::prelude::*;

use super::error::PlotError;
use super::geometry::{Corner, emptiest_corner, equal_aspect, min_max, padded, shape_outline};
use super::output::{DrawError, OutputPaths};
use super::style::*;

/// A point in backend pixels (plotters' `BackendCoord`), as legend samples get it.
pub(crate) type Px = (i32, i32);

/// A chart of the x–y plane, m on both axes.
pub(crate) type PlaneChart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Where things go on the plane, decided before drawing.
#[derive(Debug, Clone, Copy)]
pub(crate) struct PlaneLayout {
    /// Data extent (x, y), m, before the equal-aspect widening.
    pub(crate) extent: ([f64; 2], [f64; 2]),
    /// The legend's corner.
    pub(crate) legend: Corner,
}

impl PlaneLayout {
    /// The extent holding the area of `sc`, its start, goal and obstacles, the `paths` and
    /// the `extra` points (padded by 4 %), and the legend corner with the fewest path points
    /// and obstacle outline points. `sc` must have passed
    /// [`check_plane_scenario`](super::validate::check_plane_scenario).
    ///
    /// # Errors
    /// The extent is too large to represent.
    pub(crate) fn new(
        out: &OutputPaths,
        sc: &Scenario,
        paths: impl Iterator<Item = (f64, f64)> + Clone,
        extra: impl Iterator<Item = (f64, f64)>,
    ) -> Result<Self, PlotError> {
        let (bx, by) = (sc.bounds.x, sc.bounds.y);
        // every obstacle's box at t = 0 (a moving one's centre stays in the area, which is
        // in the extent)
        let obstacle_box = sc.obstacles.iter().flat_map(|e| {
            let [hx, hy] = e.shape().half_extents_m();
            [
                (e.center[0] - hx, e.center[1] - hy),
                (e.center[0] + hx, e.center[1] + hy),
            ]
        });
        let points = || {
            [
                (bx[0], by[0]),
                (bx[1], by[1]),
                (sc.start[0], sc.start[1]),
                (sc.goal[0], sc.goal[1]),
            ]
            .into_iter()
            .chain(obstacle_box.clone())
            .chain(paths.clone())
        };
        let extra: Vec<(f64, f64)> = extra.collect();
        let xs = points().chain(extra.iter().copied()).map(|p| p.0);
        let ys = points().chain(extra.iter().copied()).map(|p| p.1);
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
        let legend = emptiest_corner(
            paths.chain(sc.obstacles.iter().flat_map(|e| shape_outline(&e.shape()))),
            x,
            y,
        );
        Ok(PlaneLayout {
            extent: (x, y),
            legend,
        })
    }

    /// The chart on `area`: the extent widened to equal metres per pixel on both axes, with
    /// the axis descriptions and a light grid drawn.
    pub(crate) fn chart<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
    ) -> Result<PlaneChart<'a, DB>, DrawError> {
        let build = |x: [f64; 2], y: [f64; 2]| {
            ChartBuilder::on(area)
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
        Ok(chart)
    }

    /// The legend box, in the layout's corner, naming every labelled series.
    pub(crate) fn draw_legend<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut PlaneChart<'a, DB>,
    ) -> Result<(), DrawError> {
        draw_legend_box(chart, self.legend.position())?;
        Ok(())
    }
}

/// The operating area rectangle and the obstacles of `sc` at their true outlines (filled,
/// outlined; moving ones where they are at t = 0), with legend entries "area" and (if there
/// are obstacles) "obstacle". A moving obstacle is also drawn, outline only, at each of
/// `times_s` (the times of the hull outlines, so the two can be paired), and its centre's
/// track up to the last of them ("moving obstacle").
pub(crate) fn draw_area_and_obstacles<DB: DrawingBackend>(
    chart: &mut PlaneChart<'_, DB>,
    sc: &Scenario,
    times_s: &[f64],
) -> Result<(), DrawError> {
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
                    .map(|e| Polygon::new(shape_outline(&e.shape()), fill)),
            )?
            .label("obstacle")
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], fill));
        chart.draw_series(sc.obstacles.iter().map(|e| {
            let mut pts = shape_outline(&e.shape());
            if let Some(&p0) = pts.first() {
                pts.push(p0);
            }
            PathElement::new(pts, OBSTACLE_EDGE.stroke_width(1))
        }))?;
    }
    draw_moving_obstacles(chart, sc, times_s)
}

/// The moving obstacles of `sc` at `times_s` (outlines) and their centres' tracks.
fn draw_moving_obstacles<DB: DrawingBackend>(
    chart: &mut PlaneChart<'_, DB>,
    sc: &Scenario,
    times_s: &[f64],
) -> Result<(), DrawError> {
    let moving: Vec<&model::Obstacle> = sc.obstacles.iter().filter(|e| e.is_moving()).collect();
    let t_end = times_s.iter().copied().fold(0.0_f64, f64::max);
    if moving.is_empty() || t_end <= 0.0 {
        return Ok(());
    }
    let edge = OBSTACLE_EDGE.mix(0.55).stroke_width(1);
    chart
        .draw_series(moving.iter().flat_map(|e| {
            times_s.iter().map(move |&t| {
                let mut pts = shape_outline(&e.at(t));
                if let Some(&p0) = pts.first() {
                    pts.push(p0);
                }
                PathElement::new(pts, edge)
            })
        }))?
        .label("moving obstacle at the hull times")
        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 18, y + 6)], edge));
    const TRACK_POINTS: usize = 200;
    chart.draw_series(moving.iter().map(|e| {
        let pts: Vec<(f64, f64)> = (0..=TRACK_POINTS)
            .map(|k| {
                let c = e.center_at(t_end * k as f64 / TRACK_POINTS as f64);
                (c[0], c[1])
            })
            .collect();
        PathElement::new(pts, edge)
    }))?;
    Ok(())
}

/// The start (green disc) and goal (red triangle) of `sc`, with legend entries.
pub(crate) fn draw_start_and_goal<DB: DrawingBackend>(
    chart: &mut PlaneChart<'_, DB>,
    sc: &Scenario,
) -> Result<(), DrawError> {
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
    Ok(())
}

/// The legend sample of a solid line drawn with `style`, at `(x, y)`.
pub(crate) fn solid_mark((x, y): Px, style: ShapeStyle) -> PathElement<Px> {
    PathElement::new(vec![(x, y), (x + 18, y)], style)
}

/// The legend sample of a dashed line drawn with `style`, at `(x, y)`.
pub(crate) fn dashed_mark<DB: DrawingBackend>(
    (x, y): Px,
    style: ShapeStyle,
) -> ComposedElement<Px, DB, PathElement<Px>, PathElement<Px>> {
    EmptyElement::at((x, y))
        + PathElement::new(vec![(0, 0), (7, 0)], style)
        + PathElement::new(vec![(11, 0), (18, 0)], style)
}
