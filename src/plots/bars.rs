//! A bar chart comparing scenarios or objectives (paper Figures 4 and 5).

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::Bar;
use super::error::PlotError;
use super::geometry::{min_max, padded};
use super::output::{DrawError, Figure, OutputPaths, titled_canvas};
use super::style::*;
use super::ticks::{axis_step, tick_label};
use super::validate::check_finite;

/// Most bars one figure draws.
pub const MAX_BARS: usize = 200;

/// Draws one bar per entry of `bars`, left to right, labelled underneath and with its value
/// on top, against a y axis described by `y_label` (give the unit, e.g.
/// `"average thrust (N)"`), and writes `<stem>.png` and `<stem>.svg` (900 × 700 px).
///
/// Bars start at zero, so negative values hang below the axis.
///
/// # Errors
/// [`PlotError::InvalidInput`] when `bars` is empty or longer than [`MAX_BARS`], a value is
/// not finite, or `stem` names no file; [`PlotError::Io`] / [`PlotError::Draw`] as for every
/// figure.
pub fn bar_figure(
    stem: &Path,
    title: &str,
    y_label: &str,
    bars: &[Bar<'_>],
) -> Result<[PathBuf; 2], PlotError> {
    let out = OutputPaths::from_stem(stem)?;
    if bars.is_empty() {
        return Err(out.invalid("bars", "no bars to draw"));
    }
    if bars.len() > MAX_BARS {
        return Err(out.invalid(
            "bars",
            format!("{} bars, at most {MAX_BARS} can be drawn", bars.len()),
        ));
    }
    for (k, b) in bars.iter().enumerate() {
        check_finite(
            &out,
            &format!("bars[{k}] ({:?}).value", b.label),
            &[b.value],
        )?;
    }
    let [lo, hi] = min_max(bars.iter().map(|b| b.value).chain([0.0])).unwrap_or([0.0, 1.0]);
    let y = padded([lo, hi], 0.12)
        .ok_or_else(|| out.invalid("bars", "the values are too large to draw"))?;
    // bars start at zero: do not pad below a non-negative set (or above a non-positive one)
    let y = [
        if lo >= 0.0 { 0.0 } else { y[0] },
        if hi <= 0.0 { 0.0 } else { y[1] },
    ];
    let y = if y[1] > y[0] { y } else { [0.0, 1.0] };
    out.write(&BarFigure {
        title,
        y_label,
        bars,
        y,
    })
}

/// A value with 4 significant digits, without an exponent for everyday magnitudes.
pub(crate) fn format_value(v: f64) -> String {
    let a = v.abs();
    if a != 0.0 && !(1e-3..1e6).contains(&a) {
        format!("{v:.3e}")
    } else {
        let digits = if a == 0.0 {
            0
        } else {
            (3 - a.log10().floor() as i32).clamp(0, 6) as usize
        };
        format!("{v:.digits$}")
    }
}

struct BarFigure<'a> {
    title: &'a str,
    y_label: &'a str,
    bars: &'a [Bar<'a>],
    /// Value range drawn.
    y: [f64; 2],
}

impl Figure for BarFigure<'_> {
    fn size_px(&self) -> (u32, u32) {
        CHART_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let area = titled_canvas(root, self.title)?;
        let n = self.bars.len() as f64;
        let mut chart = ChartBuilder::on(&area)
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(85)
            .build_cartesian_2d(0.0..n, self.y[0]..self.y[1])?;
        let step = axis_step(self.y[1] - self.y[0]);
        let y_tick = |v: &f64| tick_label(*v, step);
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .y_desc(self.y_label)
            .y_label_formatter(&y_tick)
            .axis_desc_style(axis_font())
            .label_style(tick_font())
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(TRANSPARENT)
            .draw()?;

        // bar k fills [k + GAP, k + 1 − GAP] of its unit slot
        const GAP: f64 = 0.15;
        chart.draw_series(self.bars.iter().enumerate().map(|(k, b)| {
            let x0 = k as f64;
            Rectangle::new(
                [(x0 + GAP, 0.0), (x0 + 1.0 - GAP, b.value)],
                series_color(k).filled(),
            )
        }))?;
        chart.draw_series(self.bars.iter().enumerate().map(|(k, b)| {
            // the value sits just beyond the end of its bar
            let v = if b.value >= 0.0 {
                VPos::Bottom
            } else {
                VPos::Top
            };
            Text::new(
                format_value(b.value),
                (k as f64 + 0.5, b.value),
                tick_font().pos(Pos::new(HPos::Center, v)),
            )
        }))?;
        // category labels in the label area under the axis (elements are not clipped)
        let label_style = tick_font().pos(Pos::new(HPos::Center, VPos::Top));
        let y0 = self.y[0];
        chart.draw_series(self.bars.iter().enumerate().map(|(k, b)| {
            EmptyElement::at((k as f64 + 0.5, y0))
                + Text::new(b.label.to_string(), (0, 10), label_style.clone())
        }))?;
        Ok(())
    }
}

#[cfg(test)]
mod format_tests {
    use super::format_value;

    #[test]
    fn values_have_four_significant_digits() {
        assert_eq!(format_value(0.0), "0");
        assert_eq!(format_value(12.3456), "12.35");
        assert_eq!(format_value(0.51234), "0.5123");
        assert_eq!(format_value(-1234.4), "-1234");
        assert_eq!(format_value(2.5e7), "2.500e7");
    }
}
