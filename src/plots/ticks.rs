//! Tick positions and labels of the chart axes.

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
}
