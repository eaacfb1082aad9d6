//! Settings of the interior-point solver ([`IpmSettings`]), with IPOPT's names and defaults
//! where the algorithm is IPOPT's (Wächter and Biegler 2006; the IPOPT option reference).

use std::time::Duration;

use crate::sqp::SettingError;

/// Interior-point settings: the limits at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct IpmSettings {
    /// Iteration limit (default 300).
    pub max_iter: usize,
    /// Wall-clock limit of the solve (default 60 s).
    pub time_limit: Duration,
    /// Tolerance of the scaled NLP error (IPOPT's `tol`, default 1e-8).
    pub tol: f64,
    /// Acceptable level of the scaled NLP error (`acceptable_tol`, default 1e-6).
    pub acceptable_tol: f64,
    /// Consecutive acceptable iterations that end the solve (`acceptable_iter`, default 15).
    pub acceptable_iter: usize,
    /// Initial barrier parameter (`mu_init`, default 1e-2; IPOPT's is 0.1: measured
    /// in docs/SOLVER.md, "Interior point").
    pub mu_init: f64,
    /// Smallest fraction-to-the-boundary parameter τ (`tau_min`, default 0.99).
    pub tau_min: f64,
    /// Least absolute distance of the start from a bound (`bound_push`, default 1e-2).
    pub bound_push: f64,
    /// Least relative distance of the start from a bound (`bound_frac`, default 1e-2).
    pub bound_frac: f64,
    /// A start with multipliers ([`WarmStart`]).
    pub warm_start: WarmStart,
}

/// The start from a solution with its multipliers (a round of the safe formulation
/// warm-started from the round before): a small barrier parameter and bound push, so that
/// the solve stays near the solution (IPOPT's `warm_start_init_point` with its
/// `warm_start_bound_push` and a user `mu_init`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WarmStart {
    /// The barrier parameter at the start (default 1e-6).
    pub mu_init: f64,
    /// The least distance of the start from a bound, absolute and relative (default 1e-3).
    pub bound_push: f64,
    /// The largest constraint violation of a start that is warm-started; a start further
    /// from feasibility (new rows far from satisfied) starts cold with its multipliers
    /// (default 0.1, scaled units).
    pub max_violation: f64,
}

impl Default for WarmStart {
    fn default() -> Self {
        Self {
            mu_init: 1e-6,
            bound_push: 1e-3,
            max_violation: 0.1,
        }
    }
}

impl Default for IpmSettings {
    fn default() -> Self {
        Self {
            max_iter: 300,
            time_limit: Duration::from_secs(60),
            tol: 1e-8,
            acceptable_tol: 1e-6,
            acceptable_iter: 15,
            mu_init: 1e-2,
            tau_min: 0.99,
            bound_push: 1e-2,
            bound_frac: 1e-2,
            warm_start: WarmStart::default(),
        }
    }
}

impl IpmSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// `(field, reason)` of the first invalid setting.
    pub fn validate(&self) -> Result<(), SettingError> {
        if self.max_iter == 0 {
            return Err(("max_iter", "must be >= 1".into()));
        }
        if self.time_limit.is_zero() {
            return Err(("time_limit", "must be > 0".into()));
        }
        let positive = |name: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((name, format!("must be finite and > 0, got {v}")))
            }
        };
        positive("tol", self.tol)?;
        positive("acceptable_tol", self.acceptable_tol)?;
        positive("mu_init", self.mu_init)?;
        positive("bound_push", self.bound_push)?;
        positive("bound_frac", self.bound_frac)?;
        positive("warm_start.mu_init", self.warm_start.mu_init)?;
        positive("warm_start.bound_push", self.warm_start.bound_push)?;
        let max_violation = self.warm_start.max_violation;
        if max_violation.is_nan() || max_violation < 0.0 {
            return Err((
                "warm_start.max_violation",
                format!("must be >= 0, got {}", self.warm_start.max_violation),
            ));
        }
        if self.warm_start.bound_push >= 0.5 {
            return Err((
                "warm_start.bound_push",
                format!("must be < 0.5, got {}", self.warm_start.bound_push),
            ));
        }
        if self.acceptable_tol < self.tol {
            return Err((
                "acceptable_tol",
                format!("must be >= tol ({}), got {}", self.tol, self.acceptable_tol),
            ));
        }
        if !(self.tau_min > 0.0 && self.tau_min < 1.0) {
            return Err((
                "tau_min",
                format!("must be in (0, 1), got {}", self.tau_min),
            ));
        }
        if self.bound_frac >= 0.5 {
            return Err((
                "bound_frac",
                format!("must be < 0.5, got {}", self.bound_frac),
            ));
        }
        Ok(())
    }
}
