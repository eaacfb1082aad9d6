//! Golden-section search for the minimum of a unimodal function on an interval.
//!
//! One loop serves the planner's path-clearance refinement and the simulator's
//! certificate and ellipse-distance searches; each keeps its own stopping rule and tie rule
//! (the numbers they report depend on both, bit for bit), given as [`GoldenStop`] and
//! `keep_left_on_tie`.

/// When the search stops; checked before every step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GoldenStop {
    /// After this many steps.
    Steps(usize),
    /// Once the bracket is at most this wide (same units as the interval).
    Width(f64),
    /// After at most `max_steps` steps, or earlier once at least one step is done and the
    /// bracket is at most `rel` × (1 + max(|lo|, |hi|)) wide.
    RelativeWidth {
        /// Step limit.
        max_steps: usize,
        /// Relative width.
        rel: f64,
    },
}

/// The last two interior points of a search and their values, `x1 < x2` in the bracket.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GoldenBracket {
    /// Left interior point.
    pub x1: f64,
    /// f(x1).
    pub f1: f64,
    /// Right interior point.
    pub x2: f64,
    /// f(x2).
    pub f2: f64,
}

impl GoldenBracket {
    /// The interior point with the smaller value (the left one on a tie).
    pub fn best(&self) -> (f64, f64) {
        if self.f1 <= self.f2 {
            (self.x1, self.f1)
        } else {
            (self.x2, self.f2)
        }
    }
}

/// Golden-section search of `f` on [lo, hi]. Each step drops the outer part beside the
/// interior point with the larger value; on equal values it keeps the left part when
/// `keep_left_on_tie`, else the right part. f is evaluated once per step after the first
/// two points. For a function that is not unimodal on [lo, hi] the result is a local
/// minimum of the points visited; the ends are never evaluated (callers that need them
/// compare f(lo) and f(hi) themselves).
pub fn golden_section(
    lo: f64,
    hi: f64,
    stop: GoldenStop,
    keep_left_on_tie: bool,
    mut f: impl FnMut(f64) -> f64,
) -> GoldenBracket {
    let g = 0.5 * (5.0_f64.sqrt() - 1.0);
    let (mut a, mut b) = (lo, hi);
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    let mut steps = 0;
    loop {
        let done = match stop {
            GoldenStop::Steps(n) => steps >= n,
            GoldenStop::Width(w) => b - a <= w,
            GoldenStop::RelativeWidth { max_steps, rel } => {
                steps >= max_steps || (steps > 0 && b - a <= rel * (1.0 + lo.abs().max(hi.abs())))
            }
        };
        if done {
            break;
        }
        let keep_left = if keep_left_on_tie { f1 <= f2 } else { f1 < f2 };
        if keep_left {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2);
        }
        steps += 1;
    }
    GoldenBracket { x1, f1, x2, f2 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_a_parabola_under_each_stop_rule() {
        let f = |t: f64| (t - 0.3).powi(2);
        for stop in [
            GoldenStop::Steps(60),
            GoldenStop::Width(1e-10),
            GoldenStop::RelativeWidth {
                max_steps: 90,
                rel: 1e-15,
            },
        ] {
            let r = golden_section(-1.0, 2.0, stop, true, f);
            let (x, v) = r.best();
            assert!((x - 0.3).abs() < 1e-7, "{stop:?}: x = {x}");
            assert!(v < 1e-13, "{stop:?}: f = {v}");
            assert!(r.x1 <= r.x2);
        }
    }

    #[test]
    fn counts_steps_and_breaks_ties_as_told() {
        let mut evals = 0;
        golden_section(0.0, 1.0, GoldenStop::Steps(7), true, |t| {
            evals += 1;
            t
        });
        assert_eq!(evals, 2 + 7);
        // a constant function: every step is a tie, so the bracket walks to one end
        let left = golden_section(0.0, 1.0, GoldenStop::Steps(30), true, |_| 1.0);
        let right = golden_section(0.0, 1.0, GoldenStop::Steps(30), false, |_| 1.0);
        assert!(left.x2 < 1e-5, "kept the left part: {left:?}");
        assert!(right.x1 > 1.0 - 1e-5, "kept the right part: {right:?}");
        // the width rule stops at the requested width
        let mut evals = 0;
        golden_section(0.0, 1.0, GoldenStop::Width(1e-3), true, |t| {
            evals += 1;
            (t - 0.5).abs()
        });
        // 0.618^k <= 1e-3 first at k = 15
        assert_eq!(evals, 2 + 15);
    }
}
