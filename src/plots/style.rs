//! Colours, sizes and fonts shared by the figures.

use plotters::chart::{ChartContext, SeriesLabelPosition};
use plotters::coord::CoordTranslate;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::prelude::DrawingBackend;
use plotters::style::{BLACK, Color, RGBColor, TextStyle, WHITE};

use super::output::FONT;

/// Series colours, in order (a colour-blind-friendly qualitative set).
pub(crate) const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// The colour of series number `k` (wrapping around the palette).
pub(crate) fn series_color(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// Obstacle fill (drawn with [`OBSTACLE_ALPHA`]).
pub(crate) const OBSTACLE_FILL: RGBColor = RGBColor(128, 128, 128);
/// Opacity of the obstacle fill.
pub(crate) const OBSTACLE_ALPHA: f64 = 0.55;
/// Obstacle outline.
pub(crate) const OBSTACLE_EDGE: RGBColor = RGBColor(64, 64, 64);
/// Hull outlines along the first planned path.
pub(crate) const HULL: RGBColor = RGBColor(105, 105, 105);
/// The operating area rectangle.
pub(crate) const AREA: RGBColor = RGBColor(0, 0, 0);
/// Start marker.
pub(crate) const START: RGBColor = RGBColor(0, 150, 0);
/// Goal marker.
pub(crate) const GOAL: RGBColor = RGBColor(200, 0, 0);
/// Bound lines of the thrust figure.
pub(crate) const BOUND: RGBColor = RGBColor(80, 80, 80);

/// Paths of the converged starts of a starts figure (a muted blue).
pub(crate) const CONVERGED: RGBColor = RGBColor(122, 146, 178);
/// Paths of the failed starts of a starts figure (dashed, a lighter tone of [`CONVERGED`]).
pub(crate) const FAILED: RGBColor = RGBColor(184, 198, 218);
/// The winning start's path of a starts figure (a strong orange, drawn on top).
pub(crate) const WINNER: RGBColor = RGBColor(230, 85, 13);

/// Series line width, px.
pub(crate) const LINE_PX: u32 = 2;
/// Width of the converged and failed starts' paths, px.
pub(crate) const THIN_LINE_PX: u32 = 1;
/// Width of the winning start's path, px.
pub(crate) const WINNER_LINE_PX: u32 = 3;
/// Dash length and gap of tracked series and bounds, px.
pub(crate) const DASH_PX: (u32, u32) = (9, 6);

/// Trajectory figure size (width, height), px.
pub(crate) const TRAJECTORY_SIZE_PX: (u32, u32) = (900, 900);
/// Size of the time-series and bar figures, px.
pub(crate) const CHART_SIZE_PX: (u32, u32) = (900, 700);

/// Title text.
pub(crate) fn title_font() -> TextStyle<'static> {
    (FONT, 24).into()
}

/// Axis descriptions.
pub(crate) fn axis_font() -> TextStyle<'static> {
    (FONT, 17).into()
}

/// Tick labels.
pub(crate) fn tick_font() -> TextStyle<'static> {
    (FONT, 14).into()
}

/// Legend entries.
pub(crate) fn legend_font() -> TextStyle<'static> {
    (FONT, 15).into()
}

/// Draws the legend box of `chart`'s labelled series at `position`: the one look of every
/// figure's legend.
pub(crate) fn draw_legend_box<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    position: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    chart
        .configure_series_labels()
        .position(position)
        .label_font(legend_font())
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK.mix(0.5))
        .draw()
}
