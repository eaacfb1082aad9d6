//! Angle helpers. All angles in this workspace are radians.

use std::f64::consts::PI;

/// Wraps an angle to the half-open interval `(-π, π]`.
///
/// Non-finite input is returned unchanged (NaN stays NaN), so callers can
/// still detect it.
///
/// ```
/// use model::wrap_angle;
/// let a = wrap_angle(3.0 * std::f64::consts::PI);
/// assert!((a - std::f64::consts::PI).abs() < 1e-12);
/// ```
pub fn wrap_angle(angle_rad: f64) -> f64 {
    if !angle_rad.is_finite() {
        return angle_rad;
    }
    let two_pi = 2.0 * PI;
    let mut a = angle_rad.rem_euclid(two_pi); // [0, 2π)
    if a > PI {
        a -= two_pi;
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn wrap_is_idempotent_and_in_range(a in -100.0f64..100.0) {
            let w = wrap_angle(a);
            prop_assert!(w > -PI - 1e-12 && w <= PI + 1e-12);
            prop_assert!((wrap_angle(w) - w).abs() < 1e-12);
            // same angle modulo 2π
            let d = (a - w) / (2.0 * PI);
            prop_assert!((d - d.round()).abs() < 1e-9);
        }
    }
}
