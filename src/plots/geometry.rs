//! Shapes in world coordinates and axis ranges.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use model::Shape;

/// Points per full turn of an outline.
const OUTLINE_POINTS: usize = 96;

/// `OUTLINE_POINTS` points on the boundary of `e` (m), counter-clockwise, not closed.
pub(crate) fn shape_outline(e: &Shape) -> Vec<(f64, f64)> {
    (0..OUTLINE_POINTS)
        .map(|k| {
            let p = e.boundary_point(TAU * k as f64 / OUTLINE_POINTS as f64);
            (p[0], p[1])
        })
        .collect()
}

/// Closed outline (first point repeated at the end) of a capsule of overall `length_m` and
/// `width_m`, its axis along the heading `psi_rad`, centred on `(x_m, y_m)`.
///
/// The capsule is the set of points within `width_m / 2` of the segment of half-length
/// `(length_m - width_m) / 2` on the axis, as in [`model::Hull`].
pub(crate) fn capsule_outline(
    x_m: f64,
    y_m: f64,
    psi_rad: f64,
    length_m: f64,
    width_m: f64,
) -> Vec<(f64, f64)> {
    let rho = 0.5 * width_m.max(0.0);
    let half = 0.5 * (length_m - width_m).max(0.0);
    let n = OUTLINE_POINTS / 2;
    let (s, c) = psi_rad.sin_cos();
    let mut pts = Vec::with_capacity(2 * n + 3);
    // bow cap from -90° to +90° around (+half, 0), then stern cap from 90° to 270°
    for (cx, a0) in [(half, -FRAC_PI_2), (-half, FRAC_PI_2)] {
        for k in 0..=n {
            let a = a0 + PI * k as f64 / n as f64;
            let (bx, by) = (cx + rho * a.cos(), rho * a.sin());
            pts.push((x_m + c * bx - s * by, y_m + s * bx + c * by));
        }
    }
    if let Some(&p0) = pts.first() {
        pts.push(p0);
    }
    pts
}

/// Smallest and largest of `values` (ignoring none: callers pass finite values), or `None`
/// when there are none.
pub(crate) fn min_max(values: impl IntoIterator<Item = f64>) -> Option<[f64; 2]> {
    values.into_iter().fold(None, |acc, v| match acc {
        None => Some([v, v]),
        Some([lo, hi]) => Some([lo.min(v), hi.max(v)]),
    })
}

/// `[lo, hi]` widened by `frac` of its span on each side; a (near) empty span is first
/// widened to a visible one around its centre. `None` when the result is not finite.
pub(crate) fn padded(range: [f64; 2], frac: f64) -> Option<[f64; 2]> {
    let [lo, hi] = range;
    let span = hi - lo;
    let scale = lo.abs().max(hi.abs());
    let (lo, hi) = if span <= 1e-9 * scale.max(1.0) {
        let half = if scale > 0.0 { 0.05 * scale } else { 0.5 };
        let mid = 0.5 * (lo + hi);
        (mid - half, mid + half)
    } else {
        (lo - frac * span, hi + frac * span)
    };
    (lo.is_finite() && hi.is_finite() && hi > lo).then_some([lo, hi])
}

/// Ranges containing `x` and `y` (m) with equal metres per pixel on a plotting area of
/// `px = (width, height)` pixels: the tighter axis is widened symmetrically.
pub(crate) fn equal_aspect(x: [f64; 2], y: [f64; 2], px: (u32, u32)) -> ([f64; 2], [f64; 2]) {
    let (w, h) = (f64::from(px.0.max(1)), f64::from(px.1.max(1)));
    let m_per_px = ((x[1] - x[0]) / w).max((y[1] - y[0]) / h);
    let grow = |r: [f64; 2], n_px: f64| {
        let mid = 0.5 * (r[0] + r[1]);
        let half = 0.5 * m_per_px * n_px;
        [mid - half, mid + half]
    };
    (grow(x, w), grow(y, h))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn capsule_outline_has_the_hull_extent_and_heading() {
        // 2 m long, 0.5 m wide, heading 90°: spans 0.5 m in x and 2 m in y
        let pts = capsule_outline(3.0, 4.0, FRAC_PI_2, 2.0, 0.5);
        let xs = min_max(pts.iter().map(|p| p.0)).expect("points");
        let ys = min_max(pts.iter().map(|p| p.1)).expect("points");
        assert_relative_eq!(xs[0], 2.75, epsilon = 1e-9);
        assert_relative_eq!(xs[1], 3.25, epsilon = 1e-9);
        assert_relative_eq!(ys[0], 3.0, epsilon = 1e-9);
        assert_relative_eq!(ys[1], 5.0, epsilon = 1e-9);
        assert_eq!(pts.first(), pts.last(), "outline is closed");
        // every point is exactly width/2 from the core segment
        for &(x, y) in &pts {
            let along = (y - 4.0).clamp(-0.75, 0.75);
            let d = (x - 3.0).hypot(y - 4.0 - along);
            assert_relative_eq!(d, 0.25, epsilon = 1e-9);
        }
    }

    #[test]
    fn ellipse_outline_lies_on_the_ellipse() {
        let e = Shape::ellipse([1.0, -2.0], [3.0, 0.5]);
        let pts = shape_outline(&e);
        assert_eq!(pts.len(), OUTLINE_POINTS);
        for &(x, y) in &pts {
            assert!(e.h(x, y).abs() < 1e-12);
        }
        // a rotated superellipse's outline is on its boundary too
        let s = Shape {
            p: 6,
            rotation_rad: 0.4,
            ..e
        };
        for &(x, y) in &shape_outline(&s) {
            assert!(s.h(x, y).abs() < 1e-12);
        }
        let xs = min_max(pts.iter().map(|p| p.0)).expect("points");
        assert_relative_eq!(xs[1], 4.0, epsilon = 1e-12);
    }

    #[test]
    fn equal_aspect_gives_equal_scale_and_contains_the_data() {
        let (x, y) = equal_aspect([0.0, 30.0], [5.0, 15.0], (600, 400));
        assert_relative_eq!(
            (x[1] - x[0]) / 600.0,
            (y[1] - y[0]) / 400.0,
            epsilon = 1e-12
        );
        assert!(x[0] <= 0.0 && x[1] >= 30.0 && y[0] <= 5.0 && y[1] >= 15.0);
        // x is the binding axis here: unchanged
        assert_relative_eq!(x[0], 0.0);
        assert_relative_eq!(x[1], 30.0);
        assert_relative_eq!(0.5 * (y[0] + y[1]), 10.0);
        let (x, y) = equal_aspect([0.0, 1.0], [0.0, 30.0], (500, 500));
        assert_relative_eq!(x[1] - x[0], 30.0);
        assert_relative_eq!(y[1] - y[0], 30.0);
    }

    #[test]
    fn padding_widens_and_handles_flat_and_huge_ranges() {
        let r = padded([0.0, 10.0], 0.1).expect("finite");
        assert_relative_eq!(r[0], -1.0);
        assert_relative_eq!(r[1], 11.0);
        let r = padded([2.0, 2.0], 0.1).expect("finite");
        assert!(r[0] < 2.0 && r[1] > 2.0);
        let r = padded([0.0, 0.0], 0.1).expect("finite");
        assert!(r[0] < 0.0 && r[1] > 0.0);
        assert!(padded([-1e308, 1e308], 0.1).is_none());
        assert_eq!(min_max([3.0, -1.0, 2.0]), Some([-1.0, 3.0]));
        assert_eq!(min_max(std::iter::empty()), None);
    }
}

/// A corner of the plotting area, for the legend box.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Corner {
    /// Top right.
    UpperRight,
    /// Top left.
    UpperLeft,
    /// Bottom right.
    LowerRight,
    /// Bottom left.
    LowerLeft,
}

impl Corner {
    /// The plotters legend position of this corner.
    pub(crate) fn position(self) -> plotters::chart::SeriesLabelPosition {
        use plotters::chart::SeriesLabelPosition as P;
        match self {
            Corner::UpperRight => P::UpperRight,
            Corner::UpperLeft => P::UpperLeft,
            Corner::LowerRight => P::LowerRight,
            Corner::LowerLeft => P::LowerLeft,
        }
    }
}

/// The corner of the box `x` × `y` whose quarter-size neighbourhood (40 % of each side)
/// holds the fewest of `points`; ties prefer upper right, upper left, lower right, lower left.
pub(crate) fn emptiest_corner(
    points: impl IntoIterator<Item = (f64, f64)>,
    x: [f64; 2],
    y: [f64; 2],
) -> Corner {
    let corners = [
        Corner::UpperRight,
        Corner::UpperLeft,
        Corner::LowerRight,
        Corner::LowerLeft,
    ];
    let mut count = [0usize; 4];
    let (wx, wy) = (x[1] - x[0], y[1] - y[0]);
    for (px, py) in points {
        let fx = (px - x[0]) / wx;
        let fy = (py - y[0]) / wy;
        let (left, right) = (fx <= 0.4, fx >= 0.6);
        let (low, up) = (fy <= 0.4, fy >= 0.6);
        count[0] += usize::from(up && right);
        count[1] += usize::from(up && left);
        count[2] += usize::from(low && right);
        count[3] += usize::from(low && left);
    }
    let best = (0..4).min_by_key(|&i| count[i]).unwrap_or(0);
    corners[best]
}

#[cfg(test)]
mod corner_tests {
    use super::*;

    #[test]
    fn legend_goes_where_the_data_is_not() {
        // a diagonal from lower left to upper right leaves the other two corners free
        let diag = (0..=100).map(|k| (k as f64, k as f64));
        assert_eq!(
            emptiest_corner(diag, [0.0, 100.0], [0.0, 100.0]),
            Corner::UpperLeft
        );
        let anti = (0..=100).map(|k| (k as f64, 100.0 - k as f64));
        assert_eq!(
            emptiest_corner(anti, [0.0, 100.0], [0.0, 100.0]),
            Corner::UpperRight
        );
        let mut pts: Vec<(f64, f64)> = vec![(90.0, 90.0), (10.0, 90.0), (90.0, 10.0)];
        pts.extend([(80.0, 80.0), (20.0, 80.0)]);
        assert_eq!(
            emptiest_corner(pts, [0.0, 100.0], [0.0, 100.0]),
            Corner::LowerLeft
        );
    }
}
