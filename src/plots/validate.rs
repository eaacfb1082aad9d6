//! Input checks shared by the figures: everything is checked before anything is drawn.

use model::{Scenario, Trajectory};

use super::error::PlotError;
use super::output::OutputPaths;
use super::{Sample, Series};

/// Every series must be a valid trajectory ([`model::Trajectory::check`]: non-empty,
/// consistent lengths, finite values, increasing times). `list` names the argument
/// (`planned`, `series`, ...).
pub(crate) fn check_series(
    out: &OutputPaths,
    list: &str,
    series: &[Series<'_>],
) -> Result<(), PlotError> {
    check_trajectories(out, list, series.iter().map(|s| (s.label, s.traj)))
}

/// Every labelled trajectory must pass [`model::Trajectory::check`]; an error names it as
/// `<list>[k] ("<label>")`.
pub(crate) fn check_trajectories<'a>(
    out: &OutputPaths,
    list: &str,
    trajectories: impl IntoIterator<Item = (&'a str, &'a Trajectory)>,
) -> Result<(), PlotError> {
    for (k, (label, traj)) in trajectories.into_iter().enumerate() {
        traj.check()
            .map_err(|reason| out.invalid(format!("{list}[{k}] ({label:?})"), reason))?;
    }
    Ok(())
}

/// What the x–y plane draws of `sc` must be drawable: finite, non-empty bounds, a finite
/// start and goal, and obstacles with a finite centre and positive semi-axes.
pub(crate) fn check_plane_scenario(out: &OutputPaths, sc: &Scenario) -> Result<(), PlotError> {
    check_range(out, "bounds.x", sc.bounds.x)?;
    check_range(out, "bounds.y", sc.bounds.y)?;
    check_finite(out, "start", &sc.start[..2])?;
    check_finite(out, "goal", &sc.goal[..2])?;
    for (k, e) in sc.obstacles.iter().enumerate() {
        check_finite(out, &format!("obstacles[{k}].center"), &e.center)?;
        check_finite(out, &format!("obstacles[{k}].radii"), &e.radii)?;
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

/// The samples of a distribution figure: at least one and at most `max`, every value finite
/// (and > 0 when `positive`, for a log axis), and not all of them empty. A bad value is named
/// `samples[k] ("<label>").values[i]`.
pub(crate) fn check_samples(
    out: &OutputPaths,
    samples: &[Sample<'_>],
    max: usize,
    positive: bool,
) -> Result<(), PlotError> {
    if samples.is_empty() {
        return Err(out.invalid("samples", "no samples to draw"));
    }
    if samples.len() > max {
        return Err(out.invalid(
            "samples",
            format!("{} samples, at most {max} can be drawn", samples.len()),
        ));
    }
    for (k, s) in samples.iter().enumerate() {
        let what = |i: usize| format!("samples[{k}] ({:?}).values[{i}]", s.label);
        if let Some(i) = s.values.iter().position(|v| !v.is_finite()) {
            return Err(out.invalid(what(i), format!("must be finite, got {}", s.values[i])));
        }
        if positive && let Some(i) = s.values.iter().position(|&v| v <= 0.0) {
            return Err(out.invalid(
                what(i),
                format!("must be > 0 on a log x axis, got {}", s.values[i]),
            ));
        }
    }
    if samples.iter().all(|s| s.values.is_empty()) {
        return Err(out.invalid("samples", "every sample is empty: no values to draw"));
    }
    Ok(())
}
