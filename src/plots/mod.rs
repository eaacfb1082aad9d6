//! Figures (PNG and SVG) of plans and tracked runs, drawn with plotters.
//!
//! Every figure function writes the same picture twice, as `<stem>.png` (a bitmap for
//! reports) and `<stem>.svg` (vector, for papers), and returns the two paths in that order:
//!
//! - [`trajectory_figure`]: the x–y plane (m, equal aspect) with the area bounds, the filled
//!   obstacle ellipses, start and goal, planned paths (solid), tracked paths (dashed) and hull
//!   outlines along the first planned path (the paper's Figure 1 type);
//! - [`thrust_figure`]: Tu, Tv (N) and Tr (N·m) against time with the thrust bounds
//!   (Figure 2 type);
//! - [`velocity_figure`]: u, v (m/s) and r (rad/s) against time (Figure 3 type);
//! - [`starts_figure`]: the x–y plane as [`trajectory_figure`] draws it, with the path of
//!   every start of a multistart portfolio: converged starts thin and muted, failed starts
//!   thin, dashed and lighter, the winner thick and strong on top;
//! - [`bar_figure`]: one bar per scenario or objective, e.g. average thrust or speed
//!   (Figures 4 and 5 type);
//! - [`cdf_figure`]: the empirical distribution function of one value (solve time, cost, ...)
//!   per sample of a Monte Carlo campaign, as step curves, on a linear or log x axis;
//! - [`histogram_figure`]: the same samples as a histogram, side-by-side bars per bin.
//!
//! Input is checked before anything is drawn: an empty list of series, an empty or
//! non-finite trajectory, a non-finite bound or value, or a directory that does not exist is a
//! [`PlotError`] naming the file and the reason; nothing panics on bad data. Both pictures
//! are rendered completely (the PNG into a temporary file next to the target) before either
//! target is replaced, so a failure leaves no partial figure behind.
//!
//! Text is drawn with the Ubuntu Light face from `epaint_default_fonts`, registered with
//! plotters once per process, so no system fonts (and no display) are needed.

mod bars;
mod distribution;
mod error;
mod geometry;
mod output;
mod plane;
mod starts;
mod style;
mod ticks;
mod timeseries;
mod trajectory;
mod validate;

#[cfg(test)]
mod test_util;

pub use bars::{MAX_BARS, bar_figure};
pub use distribution::{MAX_BINS, MAX_SAMPLES, bin_counts, cdf_figure, histogram_figure};
pub use error::PlotError;
pub use starts::{PathLegend, StartPath, paths_figure, starts_figure};
pub use timeseries::{costate_figure, thrust_figure, velocity_figure};
pub use trajectory::{MAX_HULL_OUTLINES, trajectory_figure};

use model::Trajectory;

/// One drawn trajectory and its legend label.
#[derive(Debug, Clone, Copy)]
pub struct Series<'a> {
    /// Legend label (may be empty: then the series has no legend entry).
    pub label: &'a str,
    /// The samples to draw; must pass [`Trajectory::check`].
    pub traj: &'a Trajectory,
}

/// One labelled sample of values of a [`cdf_figure`] or [`histogram_figure`], e.g. the solve
/// times of one objective over a Monte Carlo campaign.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a> {
    /// Legend label; the legend shows it with the count, `label (n = 37)` (just `n = 37`
    /// when it is empty).
    pub label: &'a str,
    /// The values, in the unit named by the figure's x label; each must be finite (and > 0
    /// on a log axis). May be empty when another sample of the figure is not.
    pub values: &'a [f64],
}

/// One bar of a [`bar_figure`].
#[derive(Debug, Clone, Copy)]
pub struct Bar<'a> {
    /// Label under the bar (scenario or objective name).
    pub label: &'a str,
    /// Bar height in the unit named by the figure's y label; must be finite.
    pub value: f64,
}
#[cfg(test)]
mod tests;
