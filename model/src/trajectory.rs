//! Sampled trajectories: the common currency between planner, simulation and tracker.

use crate::dynamics::{Control, State};

/// A trajectory as samples `(t_s, state, control)` with strictly increasing times.
///
/// Between samples, [`Trajectory::sample`] interpolates linearly; the planner exports its
/// continuous solution densely sampled, so the interpolation error is far below the
/// tolerances that matter (it reports the sampling it used).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// Sample times, s, strictly increasing.
    pub t_s: Vec<f64>,
    /// States at the sample times.
    pub states: Vec<State>,
    /// Controls (thrust) at the sample times.
    pub controls: Vec<Control>,
}

impl Trajectory {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// First sample time, s.
    pub fn t_start_s(&self) -> f64 {
        self.t_s.first().copied().unwrap_or(0.0)
    }

    /// Last sample time, s.
    pub fn t_end_s(&self) -> f64 {
        self.t_s.last().copied().unwrap_or(0.0)
    }

    /// Checks lengths, monotone time and finiteness.
    ///
    /// # Errors
    /// A description of the first problem found.
    pub fn check(&self) -> Result<(), String> {
        let n = self.t_s.len();
        if n == 0 {
            return Err("trajectory has no samples".into());
        }
        if self.states.len() != n || self.controls.len() != n {
            return Err(format!(
                "length mismatch: {} times, {} states, {} controls",
                n,
                self.states.len(),
                self.controls.len()
            ));
        }
        for k in 0..n {
            if !self.t_s[k].is_finite()
                || self.states[k].iter().any(|v| !v.is_finite())
                || self.controls[k].iter().any(|v| !v.is_finite())
            {
                return Err(format!("non-finite value at sample {k}"));
            }
            if k > 0 && self.t_s[k] <= self.t_s[k - 1] {
                return Err(format!("time not increasing at sample {k}"));
            }
        }
        Ok(())
    }

    /// Index `k` with `t_s[k] <= t < t_s[k+1]` (clamped), and the fraction in between.
    fn locate(&self, t: f64) -> (usize, f64) {
        let n = self.t_s.len();
        if n < 2 || t <= self.t_s[0] {
            return (0, 0.0);
        }
        if t >= self.t_s[n - 1] {
            return (n - 2, 1.0);
        }
        let k = self.t_s.partition_point(|&ti| ti <= t) - 1;
        let k = k.min(n - 2);
        let w = (t - self.t_s[k]) / (self.t_s[k + 1] - self.t_s[k]);
        (k, w)
    }

    /// State and control at time `t_s`, linearly interpolated, held constant outside the
    /// sampled interval.
    ///
    /// # Panics
    /// If the trajectory is empty.
    pub fn sample(&self, t_s: f64) -> (State, Control) {
        assert!(
            !self.is_empty(),
            "invariant: sample() on an empty trajectory"
        );
        if self.len() == 1 {
            return (self.states[0], self.controls[0]);
        }
        let (k, w) = self.locate(t_s);
        let (x0, x1) = (&self.states[k], &self.states[k + 1]);
        let (u0, u1) = (&self.controls[k], &self.controls[k + 1]);
        let x = std::array::from_fn(|i| (1.0 - w) * x0[i] + w * x1[i]);
        let u = std::array::from_fn(|i| (1.0 - w) * u0[i] + w * u1[i]);
        (x, u)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sample_interpolates_and_clamps() {
        let tr = Trajectory {
            t_s: vec![0.0, 1.0, 3.0],
            states: vec![[0.0; 6], [1.0; 6], [3.0; 6]],
            controls: vec![[0.0; 3], [2.0; 3], [2.0; 3]],
        };
        tr.check().unwrap();
        let (x, u) = tr.sample(2.0);
        assert!((x[0] - 2.0).abs() < 1e-12 && (u[1] - 2.0).abs() < 1e-12);
        let (x, _) = tr.sample(0.5);
        assert!((x[3] - 0.5).abs() < 1e-12);
        assert!((tr.sample(-1.0).0[0]).abs() < 1e-12);
        assert!((tr.sample(10.0).0[0] - 3.0).abs() < 1e-12);
    }

    #[test]
    fn check_rejects_bad_samples() {
        let mut tr = Trajectory {
            t_s: vec![0.0, 1.0],
            states: vec![[0.0; 6], [1.0; 6]],
            controls: vec![[0.0; 3], [2.0; 3]],
        };
        assert!(tr.check().is_ok());
        tr.t_s[1] = 0.0;
        assert!(tr.check().is_err());
        tr.t_s[1] = 1.0;
        tr.states[1][2] = f64::NAN;
        assert!(tr.check().is_err());
    }
}
