//! Distributions over a Monte Carlo campaign: the empirical CDF and the histogram of one
//! value (solve time, cost, ...) per labelled sample.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::Sample;
use super::error::PlotError;
use super::geometry::{Corner, emptiest_corner, min_max, padded};
use super::output::{DrawError, Figure, OutputPaths, titled_canvas};
use super::style::*;
use super::ticks::{TickedAxis, Ticks, linear_ticks, log_ticks};
use super::validate::check_samples;

/// Most samples one distribution figure draws (one per palette colour, so none repeats).
pub const MAX_SAMPLES: usize = PALETTE.len();

/// Most bins of a [`histogram_figure`].
pub const MAX_BINS: usize = 200;

/// The y range of a CDF: a little beyond 0..1, so the flat ends stay off the frame.
const CDF_Y: [f64; 2] = [-0.03, 1.03];

/// Draws the empirical distribution function of each sample, the fraction of its values
/// `<= x`, as a step curve against an x axis described by `x_label` (give the unit, e.g.
/// `"solve time (s)"`), and writes `<stem>.png` and `<stem>.svg` (900 × 700 px).
///
/// Sample `k` is drawn in the `k`-th palette colour; the legend (in the emptiest corner)
/// shows each label with its count, `label (n = 37)`. An empty sample is allowed beside
/// non-empty ones: it has its legend entry (`n = 0`) and no curve. Each curve starts at 0 on
/// the left edge, rises by `1/n` at each value (by `m/n` at a value that occurs `m` times)
/// and runs on at 1 to the right edge. With `log_x` the x axis is logarithmic. When all
/// values are equal the x range is widened around them.
///
/// # Errors
/// [`PlotError::InvalidInput`] when `samples` is empty or longer than [`MAX_SAMPLES`], every
/// sample is empty, a value is not finite (named as `samples[1] ("joint").values[4]`), a
/// value is `<= 0` with `log_x`, or `stem` names no file; [`PlotError::Io`] /
/// [`PlotError::Draw`] as for every figure.
pub fn cdf_figure(
    stem: &Path,
    title: &str,
    x_label: &str,
    samples: &[Sample<'_>],
    log_x: bool,
) -> Result<[PathBuf; 2], PlotError> {
    let (out, fig) = prepare_cdf(stem, title, x_label, samples, log_x)?;
    out.write(&fig)
}

/// Draws a histogram of the samples with `bins` equal-width bins spanning the smallest to
/// the largest value of all samples, against an x axis described by `x_label` (with unit)
/// and a y axis counting `cases`, and writes `<stem>.png` and `<stem>.svg` (900 × 700 px).
///
/// In each bin the non-empty samples stand side by side, sample `k` in the `k`-th palette
/// colour; the legend (in the emptiest corner) shows each label with its count,
/// `label (n = 37)`. An empty sample is allowed beside non-empty ones: it has its legend
/// entry (`n = 0`) and no bars. The bins count as [`bin_counts`] does (the largest value is
/// in the last bin). When all values are equal the bins are spread over a range widened
/// around them, the values in the middle of the middle bin.
///
/// # Errors
/// [`PlotError::InvalidInput`] when `samples` is empty or longer than [`MAX_SAMPLES`], every
/// sample is empty, a value is not finite (named as `samples[1] ("joint").values[4]`),
/// `bins` is not in `1..=`[`MAX_BINS`], or `stem` names no file; [`PlotError::Io`] /
/// [`PlotError::Draw`] as for every figure.
pub fn histogram_figure(
    stem: &Path,
    title: &str,
    x_label: &str,
    samples: &[Sample<'_>],
    bins: usize,
) -> Result<[PathBuf; 2], PlotError> {
    let (out, fig) = prepare_histogram(stem, title, x_label, samples, bins)?;
    out.write(&fig)
}

/// How many of `values` fall in each of `bins` equal-width bins over `[lo, hi]`.
///
/// Bin `i` holds the values `v` with `e_i <= v < e_(i+1)`, where `e_i = lo + (hi − lo)·i/bins`,
/// and the last bin holds `hi` too, so every value in `[lo, hi]` is counted exactly once.
/// Values outside `[lo, hi]` and NaN are not counted. With `lo == hi` the values equal to it
/// are `hi`, so in the last bin; `bins = 0` gives no bins.
///
/// ```
/// use auv::plots::bin_counts;
/// let counts = bin_counts(&[0.0, 0.5, 1.0, 2.5, 4.0, 9.0], 0.0, 4.0, 4);
/// assert_eq!(counts, [2, 1, 1, 1]); // 4.0 is in the last bin, 9.0 outside
/// ```
pub fn bin_counts(values: &[f64], lo: f64, hi: f64, bins: usize) -> Vec<usize> {
    let mut counts = vec![0; bins];
    if bins == 0 {
        return counts;
    }
    let edge = |i: usize| bin_edge([lo, hi], bins, i);
    for &v in values {
        if !(v >= lo && v <= hi) {
            continue;
        }
        let f = if hi > lo { (v - lo) / (hi - lo) } else { 0.0 };
        let mut i = ((f * bins as f64) as usize).min(bins - 1);
        // rounding may put a value on an edge into the neighbouring bin: settle it against
        // the edges the histogram draws
        while i + 1 < bins && v >= edge(i + 1) {
            i += 1;
        }
        while i > 0 && v < edge(i) {
            i -= 1;
        }
        counts[i] += 1;
    }
    counts
}

/// A range of width `span` for `bins` bins in which `v` is the centre of bin `bins / 2`.
fn centred_bin(v: f64, span: f64, bins: usize) -> [f64; 2] {
    let w = span / bins as f64;
    let lo = v - ((bins / 2) as f64 + 0.5) * w;
    [lo, lo + span]
}

/// Edge `i` (`0..=bins`) of `bins` equal-width bins over `range`; the last edge is exact.
fn bin_edge(range: [f64; 2], bins: usize, i: usize) -> f64 {
    if i >= bins {
        range[1]
    } else {
        range[0] + (range[1] - range[0]) * (i as f64 / bins as f64)
    }
}

/// The steps of the empirical distribution function of `values` (in any order): each
/// distinct value, ascending, with the fraction of the values `<= it`. The last fraction is
/// exactly 1; no values give no steps.
fn cdf_steps(values: &[f64]) -> Vec<(f64, f64)> {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len() as f64;
    (0..v.len())
        // of equal values only the last makes a step (sorted: `next <= here` means equal)
        .filter(|&i| v.get(i + 1).is_none_or(|&next| next > v[i]))
        .map(|i| (v[i], (i + 1) as f64 / n))
        .collect()
}

/// The polyline of a CDF with `steps` across the axis range `x` (axis coordinates; `axis`
/// maps a value onto the axis): flat at 0 from the left edge, a vertical rise at each step,
/// flat at 1 to the right edge. Empty for no steps.
fn step_line(steps: &[(f64, f64)], x: [f64; 2], axis: impl Fn(f64) -> f64) -> Vec<(f64, f64)> {
    if steps.is_empty() {
        return Vec::new();
    }
    let mut pts = Vec::with_capacity(2 * steps.len() + 2);
    pts.push((x[0], 0.0));
    let mut level = 0.0;
    for &(v, f) in steps {
        let u = axis(v);
        pts.push((u, level));
        pts.push((u, f));
        level = f;
    }
    pts.push((x[1], level));
    pts
}

/// Points along `line` no further apart than 2 % of the box `x` × `y` in either direction,
/// so long flat or steep pieces count in [`emptiest_corner`] as much as they cover.
fn along(line: &[(f64, f64)], x: [f64; 2], y: [f64; 2]) -> Vec<(f64, f64)> {
    let (wx, wy) = (x[1] - x[0], y[1] - y[0]);
    let mut pts = Vec::new();
    for w in line.windows(2) {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        let reach = ((x1 - x0).abs() / wx).max((y1 - y0).abs() / wy);
        let pieces = (reach / 0.02).ceil().clamp(1.0, 50.0) as usize;
        pts.extend((0..pieces).map(|j| {
            let s = j as f64 / pieces as f64;
            (x0 + s * (x1 - x0), y0 + s * (y1 - y0))
        }));
    }
    pts.extend(line.last());
    pts
}

/// The legend text of a sample: `label (n = 37)`, or `n = 37` without a label.
fn legend_label(s: &Sample<'_>) -> String {
    let n = s.values.len();
    if s.label.is_empty() {
        format!("n = {n}")
    } else {
        format!("{} (n = {n})", s.label)
    }
}

/// Checks the input and lays out the CDF figure (everything but drawing).
fn prepare_cdf<'a>(
    stem: &Path,
    title: &'a str,
    x_label: &'a str,
    samples: &[Sample<'_>],
    log_x: bool,
) -> Result<(OutputPaths, CdfFigure<'a>), PlotError> {
    let out = OutputPaths::from_stem(stem)?;
    check_samples(&out, samples, MAX_SAMPLES, log_x)?;
    let axis = |v: f64| if log_x { v.log10() } else { v };
    let x = min_max(
        samples
            .iter()
            .flat_map(|s| s.values.iter().map(|&v| axis(v))),
    )
    .and_then(|r| padded(r, 0.04))
    .ok_or_else(|| out.invalid("samples", "the values are too large to draw"))?;
    let x_ticks = if log_x {
        log_ticks(x)
    } else {
        linear_ticks(x, 0.0)
    };
    let lines: Vec<Vec<(f64, f64)>> = samples
        .iter()
        .map(|s| step_line(&cdf_steps(s.values), x, axis))
        .collect();
    let legend = emptiest_corner(lines.iter().flat_map(|l| along(l, x, CDF_Y)), x, CDF_Y);
    let fig = CdfFigure {
        title,
        x_label,
        labels: samples.iter().map(legend_label).collect(),
        lines,
        x,
        x_ticks,
        y_ticks: linear_ticks([0.0, 1.0], 0.2),
        legend,
    };
    Ok((out, fig))
}

/// Checks the input and lays out the histogram (everything but drawing).
fn prepare_histogram<'a>(
    stem: &Path,
    title: &'a str,
    x_label: &'a str,
    samples: &[Sample<'_>],
    bins: usize,
) -> Result<(OutputPaths, HistogramFigure<'a>), PlotError> {
    let out = OutputPaths::from_stem(stem)?;
    check_samples(&out, samples, MAX_SAMPLES, false)?;
    if !(1..=MAX_BINS).contains(&bins) {
        return Err(out.invalid("bins", format!("{bins} bins, need 1 to {MAX_BINS}")));
    }
    let too_large = || out.invalid("samples", "the values are too large to draw");
    let values = min_max(samples.iter().flat_map(|s| s.values.iter().copied()));
    let edges = values.and_then(|r| padded(r, 0.0)).ok_or_else(too_large)?;
    let edges = match values {
        // (nearly) all values equal: `padded` widened the range; shift it so they sit in the
        // middle of a bin rather than on an edge
        Some(r) if edges[0] < r[0] => centred_bin(0.5 * (r[0] + r[1]), edges[1] - edges[0], bins),
        _ => edges,
    };
    let x = padded(edges, 0.03).ok_or_else(too_large)?;
    let counts: Vec<Vec<usize>> = samples
        .iter()
        .map(|s| bin_counts(s.values, edges[0], edges[1], bins))
        .collect();
    let most = counts.iter().flatten().copied().max().unwrap_or(0).max(1);
    let y = [0.0, 1.1 * most as f64];
    let mut fig = HistogramFigure {
        title,
        x_label,
        labels: samples.iter().map(legend_label).collect(),
        counts,
        edges,
        bins,
        x,
        x_ticks: linear_ticks(x, 0.0),
        y,
        y_ticks: linear_ticks(y, 1.0),
        legend: Corner::UpperRight,
    };
    // each bar as a column of points from its foot to its top
    let columns: Vec<(f64, f64)> = fig
        .bars()
        .flat_map(|b| {
            let mid = 0.5 * (b.x[0] + b.x[1]);
            (0..=4).map(move |j| (mid, b.count as f64 * f64::from(j) / 4.0))
        })
        .collect();
    fig.legend = emptiest_corner(columns, x, y);
    Ok((out, fig))
}

/// The axes of both figures: values (or their logarithms) across, with the given ticks.
type Axes = Cartesian2d<TickedAxis, TickedAxis>;

/// A chart on `area` with `x` × `y` ranges, the given ticks and axis descriptions, and a
/// faint mesh at the ticks.
fn draw_axes<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    (x, x_ticks, x_desc): ([f64; 2], &Ticks, &str),
    (y, y_ticks, y_desc): ([f64; 2], &Ticks, &str),
) -> Result<ChartContext<'a, DB, Axes>, DrawError> {
    let mut chart = ChartBuilder::on(area)
        .margin(15)
        .margin_right(25)
        .x_label_area_size(50)
        .y_label_area_size(85)
        .build_cartesian_2d(x_ticks.axis(x), y_ticks.axis(y))?;
    let x_tick = |v: &f64| x_ticks.label(*v);
    let y_tick = |v: &f64| y_ticks.label(*v);
    chart
        .configure_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .x_label_formatter(&x_tick)
        .y_label_formatter(&y_tick)
        .axis_desc_style(axis_font())
        .label_style(tick_font())
        .bold_line_style(BLACK.mix(0.12))
        .light_line_style(TRANSPARENT)
        .draw()?;
    Ok(chart)
}

struct CdfFigure<'a> {
    title: &'a str,
    x_label: &'a str,
    /// Legend text per sample.
    labels: Vec<String>,
    /// The step polyline per sample, axis coordinates (empty for an empty sample).
    lines: Vec<Vec<(f64, f64)>>,
    /// The x range drawn, axis coordinates (log10 of the values on a log axis).
    x: [f64; 2],
    x_ticks: Ticks,
    y_ticks: Ticks,
    legend: Corner,
}

impl Figure for CdfFigure<'_> {
    fn size_px(&self) -> (u32, u32) {
        CHART_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let area = titled_canvas(root, self.title)?;
        let mut chart = draw_axes(
            &area,
            (self.x, &self.x_ticks, self.x_label),
            (CDF_Y, &self.y_ticks, "fraction of values ≤ x"),
        )?;
        for (k, (line, label)) in self.lines.iter().zip(&self.labels).enumerate() {
            let style = series_color(k).stroke_width(LINE_PX);
            chart
                .draw_series(LineSeries::new(line.iter().copied(), style))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style));
        }
        draw_legend_box(&mut chart, self.legend.position())?;
        Ok(())
    }
}

/// One drawn bar of a histogram.
#[derive(Debug, Clone, Copy, PartialEq)]
struct HistBar {
    /// Which sample.
    sample: usize,
    /// Left and right edge, value axis.
    x: [f64; 2],
    /// Cases in the bin (> 0).
    count: usize,
}

struct HistogramFigure<'a> {
    title: &'a str,
    x_label: &'a str,
    /// Legend text per sample.
    labels: Vec<String>,
    /// Cases per bin, per sample.
    counts: Vec<Vec<usize>>,
    /// First and last bin edge.
    edges: [f64; 2],
    bins: usize,
    /// The x range drawn (the edges and a margin).
    x: [f64; 2],
    x_ticks: Ticks,
    /// The count range drawn.
    y: [f64; 2],
    y_ticks: Ticks,
    legend: Corner,
}

impl HistogramFigure<'_> {
    /// The bars to draw: in each bin, a slot per non-empty sample (in sample order) of an
    /// equal share of 90 % of the bin width; no bar for an empty bin.
    fn bars(&self) -> impl Iterator<Item = HistBar> + '_ {
        const FILL: f64 = 0.9;
        let drawn: Vec<usize> = (0..self.counts.len())
            .filter(|&k| self.counts[k].iter().any(|&c| c > 0))
            .collect();
        let slots = drawn.len().max(1) as f64;
        (0..self.bins).flat_map(move |i| {
            let (e0, e1) = (
                bin_edge(self.edges, self.bins, i),
                bin_edge(self.edges, self.bins, i + 1),
            );
            let slot = FILL * (e1 - e0) / slots;
            let start = e0 + 0.5 * (1.0 - FILL) * (e1 - e0);
            drawn
                .clone()
                .into_iter()
                .enumerate()
                .filter_map(move |(j, k)| {
                    let count = self.counts[k][i];
                    let left = start + j as f64 * slot;
                    (count > 0).then_some(HistBar {
                        sample: k,
                        x: [left, left + slot],
                        count,
                    })
                })
        })
    }
}

impl Figure for HistogramFigure<'_> {
    fn size_px(&self) -> (u32, u32) {
        CHART_SIZE_PX
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError> {
        let area = titled_canvas(root, self.title)?;
        let mut chart = draw_axes(
            &area,
            (self.x, &self.x_ticks, self.x_label),
            (self.y, &self.y_ticks, "cases"),
        )?;
        for (k, label) in self.labels.iter().enumerate() {
            let fill = series_color(k).filled();
            let bars: Vec<_> = self
                .bars()
                .filter(|b| b.sample == k)
                .map(|b| Rectangle::new([(b.x[0], 0.0), (b.x[1], b.count as f64)], fill))
                .collect();
            chart
                .draw_series(bars)?
                .label(label)
                .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 14, y + 6)], fill));
        }
        draw_legend_box(&mut chart, self.legend.position())?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plots::test_util::{count_pixels, render_rgb};

    fn sample<'a>(label: &'a str, values: &'a [f64]) -> Sample<'a> {
        Sample { label, values }
    }

    #[test]
    fn cdf_steps_rise_once_per_distinct_value() {
        assert_eq!(
            cdf_steps(&[3.0, 1.0, 2.0, 2.0]),
            [(1.0, 0.25), (2.0, 0.75), (3.0, 1.0)]
        );
        assert_eq!(cdf_steps(&[7.0; 5]), [(7.0, 1.0)]);
        assert!(cdf_steps(&[]).is_empty());
        // the last fraction is exactly 1 even where k/n does not divide evenly
        let steps = cdf_steps(&[0.3, 0.1, 0.2]);
        assert_eq!(steps.last().map(|s| s.1.to_bits()), Some(1f64.to_bits()));
        assert!((steps[0].1 - 1.0 / 3.0).abs() < 1e-15);
    }

    #[test]
    fn step_line_runs_flat_from_edge_to_edge() {
        let line = step_line(&[(1.0, 0.5), (3.0, 1.0)], [0.0, 4.0], |v| v);
        assert_eq!(
            line,
            [
                (0.0, 0.0),
                (1.0, 0.0),
                (1.0, 0.5),
                (3.0, 0.5),
                (3.0, 1.0),
                (4.0, 1.0)
            ]
        );
        // on a log axis the steps sit at the logarithms
        let line = step_line(&[(100.0, 1.0)], [1.0, 3.0], f64::log10);
        assert!((line[1].0 - 2.0).abs() < 1e-12 && (line[2].0 - 2.0).abs() < 1e-12);
        assert!(step_line(&[], [0.0, 1.0], |v| v).is_empty());
    }

    #[test]
    fn points_along_a_line_are_close_together() {
        let pts = along(
            &[(0.0, 0.0), (10.0, 0.0), (10.0, 1.0)],
            [0.0, 10.0],
            [0.0, 1.0],
        );
        assert_eq!(pts.first(), Some(&(0.0, 0.0)));
        assert_eq!(pts.last(), Some(&(10.0, 1.0)));
        assert!(pts.len() >= 100, "{}", pts.len());
        for w in pts.windows(2) {
            let (dx, dy) = ((w[1].0 - w[0].0) / 10.0, w[1].1 - w[0].1);
            assert!(
                dx.abs() <= 0.02 + 1e-12 && dy.abs() <= 0.02 + 1e-12,
                "{w:?}"
            );
        }
    }

    #[test]
    fn bin_counts_count_every_value_once_and_the_maximum_last() {
        let v: Vec<f64> = (0..=10).map(f64::from).collect();
        assert_eq!(bin_counts(&v, 0.0, 10.0, 5), [2, 2, 2, 2, 3]);
        assert_eq!(bin_counts(&v, 0.0, 10.0, 1), [11]);
        for (lo, hi, bins) in [
            (0.1, 0.7, 6),
            (-3.3, 17.9, 7),
            (1e-3, 1e3, 200),
            (0.0, 1.0, 3),
        ] {
            let mut vals: Vec<f64> = (0..=997)
                .map(|k| lo + (hi - lo) * f64::from(k) / 997.0)
                .collect();
            vals.extend([lo, hi]);
            let c = bin_counts(&vals, lo, hi, bins);
            assert_eq!(c.len(), bins);
            assert_eq!(c.iter().sum::<usize>(), vals.len(), "[{lo}, {hi}] / {bins}");
            let top = bin_counts(&[hi], lo, hi, bins);
            assert_eq!(top[bins - 1], 1, "the maximum is in the last bin: {top:?}");
            // a value on an edge belongs to the bin that starts there, the float just below
            // it to the bin before
            for i in 0..bins {
                let e = bin_edge([lo, hi], bins, i);
                let c = bin_counts(&[e], lo, hi, bins);
                assert_eq!(c[i], 1, "edge {i} of [{lo}, {hi}] / {bins}: {c:?}");
                if i > 0 {
                    let c = bin_counts(&[e.next_down()], lo, hi, bins);
                    assert_eq!(
                        c[i - 1],
                        1,
                        "below edge {i} of [{lo}, {hi}] / {bins}: {c:?}"
                    );
                }
            }
        }
        // outside the range and NaN are not counted
        assert_eq!(
            bin_counts(&[-1.0, 11.0, f64::NAN, 5.0, 10.0], 0.0, 10.0, 2),
            [0, 2]
        );
        assert_eq!(bin_counts(&[2.0, 2.0, 3.0], 2.0, 2.0, 3), [0, 0, 2]);
        assert!(bin_counts(&[1.0], 0.0, 1.0, 0).is_empty());
    }

    #[test]
    fn equal_values_sit_in_the_middle_of_the_middle_bin() {
        for bins in [1, 9, 10] {
            let s = [sample("a", &[5.0; 3])];
            let (_, fig) = prepare_histogram(Path::new("mem"), "", "", &s, bins).expect("valid");
            let mut want = vec![0; bins];
            want[bins / 2] = 3;
            assert_eq!(fig.counts[0], want, "{bins} bins");
            let bars: Vec<HistBar> = fig.bars().collect();
            assert_eq!(bars.len(), 1);
            let mid = 0.5 * (bars[0].x[0] + bars[0].x[1]);
            assert!((mid - 5.0).abs() < 1e-9, "{bars:?}");
            assert!(fig.x[0] < bars[0].x[0] && bars[0].x[1] < fig.x[1]);
        }
        let (_, fig) =
            prepare_cdf(Path::new("mem"), "", "", &[sample("a", &[0.0; 4])], false).expect("valid");
        assert!(fig.x[0] < 0.0 && fig.x[1] > 0.0, "{:?}", fig.x);
    }

    #[test]
    fn histogram_bars_share_a_bin_side_by_side_skipping_empty_samples() {
        let s = [
            sample("a", &[0.0, 0.0, 1.0]),
            sample("none", &[]),
            sample("b", &[1.0]),
        ];
        let (_, fig) = prepare_histogram(Path::new("mem"), "", "", &s, 2).expect("valid");
        assert_eq!(fig.counts, [vec![2, 1], vec![0, 0], vec![0, 1]]);
        let bars: Vec<HistBar> = fig.bars().collect();
        let of = |k: usize| bars.iter().filter(|b| b.sample == k).count();
        assert_eq!((of(0), of(1), of(2)), (2, 0, 1), "{bars:?}");
        // in the second bin [0.5, 1]: a then b, each 45 % of the bin, centred in it
        let in_bin: Vec<&HistBar> = bars.iter().filter(|b| b.x[0] >= 0.5).collect();
        assert_eq!(in_bin.len(), 2);
        let (a, b) = (in_bin[0], in_bin[1]);
        assert_eq!((a.sample, a.count, b.sample, b.count), (0, 1, 2, 1));
        assert!((a.x[1] - b.x[0]).abs() < 1e-12);
        assert!((a.x[1] - a.x[0] - 0.225).abs() < 1e-12);
        assert!((0.5 * (a.x[0] + b.x[1]) - 0.75).abs() < 1e-12);
        // the empty sample keeps its legend entry
        assert_eq!(fig.labels, ["a (n = 3)", "none (n = 0)", "b (n = 1)"]);
    }

    #[test]
    fn the_legend_avoids_the_curves() {
        // most values on the right: the curve runs along the bottom, the upper left is free
        let right = [0.0, 9.0, 9.5, 9.7, 10.0, 10.0];
        let (_, fig) =
            prepare_cdf(Path::new("mem"), "", "", &[sample("r", &right)], false).expect("valid");
        assert_eq!(fig.legend, Corner::UpperLeft);
        // most values on the left: the curve runs along the top, the lower right is free
        let left = [0.0, 0.0, 0.3, 0.5, 1.0, 10.0];
        let (_, fig) =
            prepare_cdf(Path::new("mem"), "", "", &[sample("l", &left)], false).expect("valid");
        assert_eq!(fig.legend, Corner::LowerRight);
    }

    /// The bitmap backend (what the PNG file gets) draws every non-empty sample in its
    /// colour; an empty one only has its legend mark.
    #[test]
    fn bitmap_shows_each_drawn_sample_in_its_colour() {
        let a: Vec<f64> = (0..20).map(|k| 1.0 + f64::from(k)).collect();
        let c: Vec<f64> = (0..20).map(|k| 5.0 + 0.5 * f64::from(k)).collect();
        let s = [sample("a", &a), sample("empty", &[]), sample("c", &c)];
        let (_, fig) = prepare_cdf(Path::new("mem"), "t", "x", &s, true).expect("valid");
        let buf = render_rgb(&fig);
        let count = |k: usize| count_pixels(&buf, series_color(k));
        // each curve climbs ~580 px and runs ~770 px across, 2 px wide
        assert!(count(0) > 1000, "{}", count(0));
        assert!(count(2) > 1000, "{}", count(2));
        // the empty sample: the 18 × 2 px legend mark only
        assert!(count(1) > 0 && count(1) < 100, "{}", count(1));
        assert_eq!(count(3), 0, "no fourth sample was drawn");

        let (_, fig) = prepare_histogram(Path::new("mem"), "t", "x", &s, 10).expect("valid");
        let buf = render_rgb(&fig);
        let count = |k: usize| count_pixels(&buf, series_color(k));
        assert!(count(0) > 5000, "{}", count(0));
        assert!(count(2) > 5000, "{}", count(2));
        // the empty sample: the 14 × 12 px legend mark only
        assert!(count(1) > 0 && count(1) < 300, "{}", count(1));
        assert_eq!(count(3), 0, "no fourth sample was drawn");
    }
}
