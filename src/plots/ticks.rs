//! Tick positions and labels of the chart axes.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;

/// A tick spacing of about a tenth of `span` (1, 2 or 5 times a power of ten).
pub(crate) fn axis_step(span: f64) -> f64 {
    let raw = span / 10.0;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * p)
}

/// A tick label with as many decimals as the tick `step` needs, and no `-0`.
pub(crate) fn tick_label(v: f64, step: f64) -> String {
    let digits = if step.is_finite() && step > 0.0 {
        (-step.log10().floor()).clamp(0.0, 9.0) as usize
    } else {
        3
    };
    let v = if v.abs() < 0.5 * step { 0.0 } else { v };
    format!("{v:.digits$}")
}

/// The ticks of one axis: positions in the axis's own coordinate (a value, or its base-10
/// logarithm on a log axis), ascending, and their labels.
#[derive(Debug, Clone, Default)]
pub(crate) struct Ticks {
    /// Tick positions, axis coordinate.
    pub(crate) at: Vec<f64>,
    /// The label of each tick.
    pub(crate) labels: Vec<String>,
}

impl Ticks {
    /// The label of the tick nearest `v` (the mesh asks only at the ticks).
    pub(crate) fn label(&self, v: f64) -> String {
        self.at
            .iter()
            .zip(&self.labels)
            .min_by(|a, b| (a.0 - v).abs().total_cmp(&(b.0 - v).abs()))
            .map(|(_, l)| l.clone())
            .unwrap_or_default()
    }

    /// A linear axis over `range` with exactly these ticks (and their grid lines).
    pub(crate) fn axis(&self, range: [f64; 2]) -> TickedAxis {
        TickedAxis {
            inner: (range[0]..range[1]).into(),
            ticks: self.at.clone(),
        }
    }

    fn push(&mut self, at: f64, label: String) {
        self.at.push(at);
        self.labels.push(label);
    }
}

/// A linear `f64` axis whose ticks are given, not chosen by plotters (whose own
/// `WithKeyPoints` over `f64` cannot be given label formatters).
pub(crate) struct TickedAxis {
    inner: RangedCoordf64,
    ticks: Vec<f64>,
}

impl Ranged for TickedAxis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        // the ticks are the bold points; there are no light (minor) ones
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.inner.range()
    }
}

/// Evenly spaced ticks over `range` at the multiples of [`axis_step`] (at least `min_step`,
/// e.g. 1 for counts) that fall inside it.
pub(crate) fn linear_ticks(range: [f64; 2], min_step: f64) -> Ticks {
    let step = axis_step(range[1] - range[0]).max(min_step);
    let mut t = Ticks::default();
    if !(step.is_finite() && step > 0.0) {
        return t;
    }
    // a little slack so a tick on the edge of the range is kept despite rounding
    let slack = 1e-9 * step;
    let first = ((range[0] - slack) / step).ceil() as i64;
    let last = ((range[1] + slack) / step).floor() as i64;
    for k in first..=last.min(first + 100) {
        let v = k as f64 * step;
        t.push(v, tick_label(v, step));
    }
    t
}

/// Ticks of a log axis over `log_range` (base-10 logarithms of the values), placed at `10^e`
/// (thinned to at most about ten), or if fewer than three of those fit at `1, 2, 5 × 10^e`,
/// then at `1, ..., 9 × 10^e`, and for a range of less than a step of those at the
/// [`linear_ticks`] of the values. Labels show the value, not its logarithm.
pub(crate) fn log_ticks(log_range: [f64; 2]) -> Ticks {
    let [u0, u1] = log_range;
    let slack = 1e-9;
    let inside = |u: f64| u >= u0 - slack && u <= u1 + slack;
    let (e0, e1) = ((u0 - slack).floor() as i32, (u1 + slack).floor() as i32);
    let decades: Vec<i32> = (e0..=e1).filter(|&e| inside(f64::from(e))).collect();
    if decades.len() >= 3 {
        let every = decades.len().div_ceil(10) as i32;
        let mut t = Ticks::default();
        for &e in decades.iter().filter(|&&e| e.rem_euclid(every) == 0) {
            t.push(f64::from(e), power_label(1, e));
        }
        return t;
    }
    for mantissas in [&[1, 2, 5][..], &[1, 2, 3, 4, 5, 6, 7, 8, 9][..]] {
        let mut t = Ticks::default();
        for e in e0..=e1 {
            for &m in mantissas {
                let u = f64::from(m).log10() + f64::from(e);
                if inside(u) {
                    t.push(u, power_label(m, e));
                }
            }
        }
        if t.at.len() >= 3 {
            return t;
        }
    }
    let lin = linear_ticks([10f64.powf(u0), 10f64.powf(u1)], 0.0);
    let mut t = Ticks::default();
    for (v, l) in lin.at.iter().zip(lin.labels) {
        if *v > 0.0 {
            t.push(v.log10(), l);
        }
    }
    t
}

/// `m × 10^e` as a plain number for everyday magnitudes (`0.002`, `50`), else as `me<e>`.
fn power_label(m: i32, e: i32) -> String {
    if (-3..=5).contains(&e) {
        let v = f64::from(m) * 10f64.powi(e);
        let digits = (-e).max(0) as usize;
        format!("{v:.digits$}")
    } else {
        format!("{m}e{e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_fit_the_step_and_never_show_minus_zero() {
        assert_eq!(tick_label(-1e-17, 0.05), "0.00");
        assert_eq!(tick_label(0.35, 0.05), "0.35");
        assert_eq!(tick_label(40.0, 5.0), "40");
        assert!((axis_step(45.0) - 5.0).abs() < 1e-12);
        assert!((axis_step(0.45) - 0.05).abs() < 1e-12);
    }

    fn labels(t: &Ticks) -> Vec<&str> {
        t.labels.iter().map(String::as_str).collect()
    }

    #[test]
    fn linear_ticks_cover_the_range_at_round_steps() {
        let t = linear_ticks([-0.3, 4.1], 0.0);
        assert_eq!(
            labels(&t),
            [
                "0.0", "0.5", "1.0", "1.5", "2.0", "2.5", "3.0", "3.5", "4.0"
            ]
        );
        assert!((t.at[2] - 1.0).abs() < 1e-12);
        assert_eq!(t.label(1.0 + 1e-12), "1.0");
        // counts: never a fractional step
        let t = linear_ticks([0.0, 3.3], 1.0);
        assert_eq!(labels(&t), ["0", "1", "2", "3"]);
        // the edges themselves are ticks
        assert_eq!(labels(&linear_ticks([0.0, 1.0], 0.0)).len(), 11);
    }

    #[test]
    fn log_ticks_use_decades_then_finer_steps() {
        let t = log_ticks([-0.1, 2.1]);
        assert_eq!(labels(&t), ["1", "10", "100"]);
        assert!((t.at[1] - 1.0).abs() < 1e-12);
        // half a decade each side of 1: 1, 2, 5 steps
        let t = log_ticks([0.5f64.log10() - 0.01, 5.5f64.log10()]);
        assert_eq!(labels(&t), ["0.5", "1", "2", "5"]);
        assert!((t.at[2] - 2f64.log10()).abs() < 1e-12);
        // many decades are thinned to about ten
        let t = log_ticks([-12.0, 12.0]);
        assert!(t.at.len() <= 13 && t.at.len() >= 8, "{:?}", labels(&t));
        assert!(t.labels.contains(&"1e-12".to_string()), "{:?}", labels(&t));
        assert!(t.labels.contains(&"1".to_string()), "{:?}", labels(&t));
        // 100 .. 110: too narrow for 1-2-5 steps, linear ticks on the values
        let t = log_ticks([2.0, 110f64.log10()]);
        assert_eq!(t.labels.first().map(String::as_str), Some("100"));
        assert!(t.at.len() >= 5, "{:?}", labels(&t));
        assert!(t.at.windows(2).all(|w| w[0] < w[1]));
    }

    #[test]
    fn power_labels_are_plain_for_everyday_magnitudes() {
        assert_eq!(power_label(2, -3), "0.002");
        assert_eq!(power_label(5, 1), "50");
        assert_eq!(power_label(1, 6), "1e6");
        assert_eq!(power_label(1, -4), "1e-4");
    }
}
