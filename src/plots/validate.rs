//! Input checks shared by the figures: everything is checked before anything is drawn.

use super::Series;
use super::error::PlotError;
use super::output::OutputPaths;

/// Every series must be a valid trajectory ([`model::Trajectory::check`]: non-empty,
/// consistent lengths, finite values, increasing times). `list` names the argument
/// (`planned`, `series`, ...).
pub(crate) fn check_series(
    out: &OutputPaths,
    list: &str,
    series: &[Series<'_>],
) -> Result<(), PlotError> {
    for (k, s) in series.iter().enumerate() {
        s.traj
            .check()
            .map_err(|reason| out.invalid(format!("{list}[{k}] ({:?})", s.label), reason))?;
    }
    Ok(())
}

/// Every value must be finite.
pub(crate) fn check_finite(out: &OutputPaths, what: &str, values: &[f64]) -> Result<(), PlotError> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(i) if values.len() > 1 => Err(out.invalid(
            format!("{what}[{i}]"),
            format!("must be finite, got {}", values[i]),
        )),
        Some(i) => Err(out.invalid(what, format!("must be finite, got {}", values[i]))),
        None => Ok(()),
    }
}

/// A `[lo, hi]` range must be finite with `lo < hi`.
pub(crate) fn check_range(out: &OutputPaths, what: &str, r: [f64; 2]) -> Result<(), PlotError> {
    check_finite(out, what, &r)?;
    if r[0] < r[1] {
        Ok(())
    } else {
        Err(out.invalid(
            what,
            format!("need lower < upper, got [{}, {}]", r[0], r[1]),
        ))
    }
}
