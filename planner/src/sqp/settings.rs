//! Settings of the SQP solver.

use std::time::Duration;

use crate::qp::QpSettings;

/// SQP settings. Every field has a documented default; override with struct-update syntax:
/// `SqpSettings { max_iter: 50, ..Default::default() }`.
#[derive(Debug, Clone, PartialEq)]
pub struct SqpSettings {
    /// Iteration limit (default 300).
    pub max_iter: usize,
    /// Wall-clock limit (default 60 s).
    pub time_limit: Duration,
    /// Tolerance on the scaled stationarity residual (default 1e-7).
    pub tol: f64,
    /// Tolerance on the largest constraint violation, in scaled units (default 1e-8).
    pub tol_feas: f64,
    /// Tolerance on complementarity max |μ_i g_i| (default 1e-7).
    pub tol_compl: f64,
    /// Looser tolerance for the `Acceptable` status, applied to all three tests when the
    /// solver cannot make further progress (default 1e-4 on stationarity and complementarity;
    /// feasibility must still meet `tol_feas`·100).
    pub acceptable_tol: f64,
    /// Stop with `Acceptable` once the `acceptable_tol` tests have held for this many
    /// consecutive iterations (default 15, as IPOPT's `acceptable_iter`; 0 disables).
    pub acceptable_iter: usize,
    /// Stall test: when stationarity and complementarity have met `acceptable_tol` and the
    /// violation `acceptable_feas_tol` for `acceptable_iter` consecutive iterations, and the
    /// objective changed by at most this fraction (of max(1, |f|)) over them, the point is
    /// polished to feasibility and returned as `Acceptable` (default 1e-5; IPOPT's
    /// `acceptable_obj_change_tol`, there off by default; 0 disables).
    pub acceptable_obj_change_tol: f64,
    /// Largest scaled violation for the stall test (default 1e-4); the returned point must
    /// still meet 100·`tol_feas` after the polish.
    pub acceptable_feas_tol: f64,
    /// Initial smallest eigenvalue δ of every convexified Hessian block (default 1e-2).
    pub hessian_reg: f64,
    /// Lower limit of the adaptive δ (default 1e-7).
    pub hessian_reg_min: f64,
    /// Upper limit of the adaptive δ (default 1e4).
    pub hessian_reg_max: f64,
    /// Factor (< 1) on δ after a full step (default 0.2).
    pub hessian_reg_decrease: f64,
    /// Factor (> 1) on δ after a step shorter than ½ (default 10).
    pub hessian_reg_increase: f64,
    /// Weight ρ of the augmented-Lagrangian term in P = ∇²L + ρ·Σ ∇cᵢ∇cᵢᵀ + δ·I, summed
    /// over the equality constraints and the active inequalities and bounds (default 10; 0
    /// switches the exact-Hessian mode off and always uses the block-eigenvalue
    /// convexification). On the linearized feasible set the ρ term is constant, so with δ = 0
    /// the QP step is the exact-Hessian Newton step whenever the reduced Hessian is positive
    /// definite.
    pub al_rho: f64,
    /// Largest augmented-Lagrangian weight (default 1000): ρ is multiplied by 10 after ten
    /// consecutive iterations whose shift exceeded `al_rho_raise_shift`, up to this value.
    pub al_rho_max: f64,
    /// Shift above which an iteration counts towards raising ρ (default 1e-2).
    pub al_rho_raise_shift: f64,
    /// Only iterations with at most this scaled violation count towards raising ρ (default
    /// 1e-3): far from feasible a large ρ makes the QP ill-conditioned (measured: the
    /// cluttered scenario's joint plan then stalls infeasible).
    pub al_rho_raise_feas: f64,
    /// First nonzero shift δ tried when P is not positive definite (default 1e-4). The shift
    /// follows the inertia correction of IPOPT (Wächter and Biegler 2006, §3.1): δ = 0 first
    /// (but see `shift_retry_zero`), then max(`shift_min`, δ_last/3) (or `shift_init` when
    /// δ_last = 0), multiplied by 8 (100 when δ_last = 0; but see `shift_retry_last`) until a
    /// sparse LDLᵀ shows P positive definite.
    pub shift_init: f64,
    /// Smallest nonzero shift (default 1e-20).
    pub shift_min: f64,
    /// Try δ = 0 first in every iteration, as IPOPT does (default false). With false, once an
    /// iteration needed a shift, the search starts at max(`shift_min`, δ_last/3) until an
    /// elastic step resets the multipliers: the exact Hessian is not tried again, saving a
    /// factorization per iteration and keeping a decaying proximal term along the singular
    /// thrust arc. Measured (paper scenario, paper formulation, spline guess, one run each):
    /// minimum time 1.3-2x faster at every N from 20 to 200 (N = 50: 1.12 -> 0.61 s,
    /// N = 200: 6.3 -> 3.3 s, and `converged` instead of `acceptable` at N = 80 to 200);
    /// joint objective 6-14 more SQP iterations for the same J (N = 50: 38 -> 44), time within
    /// the run-to-run noise.
    pub shift_retry_zero: bool,
    /// When the search's first shift, below δ_last, fails the test, try δ_last next (it made
    /// the previous iteration's P positive definite) before growing by 8 (default true; false
    /// is IPOPT's rule, 8·δ_last/3 next). Along the singular arc the smallest shift that works
    /// stays near δ_last, so IPOPT's rule accepts about 2.7·δ_last every few iterations: a
    /// larger proximal term and shorter steps. Measured (paper scenario, 3 runs each, true
    /// against false): from the spline guess minimum time N = 50 44 against 61 SQP
    /// iterations, N = 200 40 against 62, safe formulation 47 `converged` against 91
    /// `acceptable`; joint N = 200 59 against 64 iterations but 0.98-1.03 against 0.91-0.96 s
    /// (one QP more goes to Clarabel); from the linear guess mixed (minimum time N = 80 115
    /// against 59 iterations, N = 120 39 against 51).
    pub shift_retry_last: bool,
    /// Try each iteration's QP first with the inertia test of its KKT matrix instead of the
    /// positive-definiteness test of P (default true; the planner keeps it only for
    /// objectives with an energy term, see `planner::plan`): the active-set shortcut solves
    /// the QP with P = ∇²L + ρΣ∇cᵢ∇cᵢᵀ + δI for the search's shifts (no factorization of P
    /// alone) and its solution is the step when the KKT matrix of the final guess has n
    /// positive eigenvalues (P positive definite on the null space of the active rows, as
    /// IPOPT's test of its KKT matrix) and the step has positive curvature dᵀPd; a wrong
    /// inertia moves δ on as a failed test of P does. When the shortcut does not solve the QP
    /// in `QpSettings::local_max_factorizations` passes, the search goes on with the test of
    /// P from the shift reached (P must then be positive definite: the interior-point
    /// fallback solves convex QPs only); an ill-conditioned KKT matrix turns the inertia test
    /// off for the rest of the solve. Measured (paper scenario, joint objective, `auv bench`
    /// node sweep, 3 runs each, against the parent commit): the same J at every N, from the
    /// spline guess 42 → 28 SQP iterations and 0.094 → 0.075 s at N = 50, 59 → 47 and 1.04 →
    /// 0.68 s at N = 200, 51 → 7 and 80 → 24 positive-definiteness tests; from the linear
    /// guess 1.0-1.2× faster.
    pub inertia_test: bool,
    /// Largest shift (default 1e10); beyond it the iteration falls back to the
    /// block-eigenvalue convexification.
    pub shift_max: f64,
    /// Accept trial points by the filter of Wächter and Biegler (2006) as well as by the ℓ1
    /// merit function (default true); false uses the ℓ1 merit alone.
    pub filter: bool,
    /// The filter accepts no trial point whose constraint violation θ exceeds this multiple of
    /// the current one θ_k, unless θ stays below [`SqpSettings::filter_theta_floor`]; the ℓ1
    /// merit test may still accept it (default 2; infinity turns the bound off, leaving the
    /// filter's θ_max = 1e4 max(1, θ₀) alone). A step that lowers f by multiplying θ is
    /// typical of minimum time far from feasibility: the linearized dynamics let tf drop to
    /// its lower bound. Accepted by the filter, such a step leaves an iterate from which the
    /// SQP creeps (measured: crossing scenario, minimum time, safe formulation, segments of 5,
    /// θ 0.19 → 3.8, then `max_iterations` at N = 80 and 120 without a bound; the 16-obstacle
    /// field of `auv bench` from the linear guess, θ 0.3 → 2.15 in the first step,
    /// `max_iterations` with a bound of 10). docs/BENCHMARKS.md has the sweeps behind 2.
    pub filter_theta_growth: f64,
    /// Violation below which the filter's growth bound does not apply, as a multiple of
    /// max(1, θ₀) (default 0.1): near feasibility a step may double a small violation on its
    /// way to the solution (measured: with the floor at θ_min = 1e-4 max(1, θ₀) and a bound
    /// of 2, minimum time at N = 200 from the spline guess took 96 SQP iterations instead of
    /// 44). Finite and at least 0.
    pub filter_theta_floor: f64,
    /// Armijo constant of the merit line search (default 1e-4).
    pub armijo: f64,
    /// Largest number of step halvings (default 40).
    pub max_backtracks: usize,
    /// Try a second-order correction when the full step is rejected (default true).
    pub second_order_correction: bool,
    /// Initial ℓ1 merit penalty (default 1).
    pub penalty_init: f64,
    /// Largest elastic-mode penalty before the problem is declared locally infeasible
    /// (default 1e8).
    pub elastic_penalty_max: f64,
    /// QP multipliers above this magnitude mark a nearly inconsistent linearization, and the
    /// elastic QP is solved instead (default 1e6).
    pub elastic_switch_multiplier: f64,
    /// First trust-region radius (∞-norm of the step in scaled variables) of the elastic QP
    /// (default 10, i.e. no limit at first). The elastic mode runs when the linearization is
    /// inconsistent, i.e. far from feasible, where a long linearized step can be worthless:
    /// the radius shrinks to the step length taken after a step shorter than the full one,
    /// to a quarter after a failed line search, and doubles after a full step. It bounds the
    /// variables that have finite bounds (all of them in the GPM transcription). A small first
    /// radius (0.1) was measured to stall the narrow scenario's joint plan.
    pub elastic_radius_init: f64,
    /// Smallest trust-region radius of the elastic QP (default 1e-4).
    pub elastic_radius_min: f64,
    /// Largest trust-region radius of the elastic QP (default 10).
    pub elastic_radius_max: f64,
    /// QP subproblem settings.
    pub qp: QpSettings,
}

impl Default for SqpSettings {
    fn default() -> Self {
        Self {
            max_iter: 300,
            time_limit: Duration::from_secs(60),
            tol: 1e-7,
            tol_feas: 1e-8,
            tol_compl: 1e-7,
            acceptable_tol: 1e-4,
            acceptable_iter: 15,
            acceptable_obj_change_tol: 1e-5,
            acceptable_feas_tol: 1e-4,
            hessian_reg: 1e-2,
            hessian_reg_min: 1e-7,
            hessian_reg_max: 1e4,
            hessian_reg_decrease: 0.2,
            hessian_reg_increase: 10.0,
            al_rho: 10.0,
            al_rho_max: 1000.0,
            al_rho_raise_shift: 1e-2,
            al_rho_raise_feas: 1e-3,
            shift_init: 1e-4,
            shift_min: 1e-20,
            shift_retry_zero: false,
            shift_retry_last: true,
            inertia_test: true,
            shift_max: 1e10,
            filter: true,
            filter_theta_growth: 2.0,
            filter_theta_floor: 0.1,
            armijo: 1e-4,
            max_backtracks: 40,
            second_order_correction: true,
            penalty_init: 1.0,
            elastic_penalty_max: 1e8,
            elastic_switch_multiplier: 1e6,
            elastic_radius_init: 10.0,
            elastic_radius_min: 1e-4,
            elastic_radius_max: 10.0,
            qp: QpSettings::default(),
        }
    }
}

impl SqpSettings {
    /// Checks every field.
    ///
    /// # Errors
    /// `(field, reason)` of the first invalid setting.
    pub fn validate(&self) -> Result<(), (&'static str, String)> {
        let pos = |name: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((name, format!("must be finite and > 0, got {v}")))
            }
        };
        if self.max_iter == 0 {
            return Err(("max_iter", "must be >= 1".into()));
        }
        if self.time_limit.is_zero() {
            return Err(("time_limit", "must be > 0".into()));
        }
        pos("tol", self.tol)?;
        pos("tol_feas", self.tol_feas)?;
        pos("tol_compl", self.tol_compl)?;
        pos("acceptable_tol", self.acceptable_tol)?;
        pos("acceptable_feas_tol", self.acceptable_feas_tol)?;
        if !(self.acceptable_obj_change_tol.is_finite() && self.acceptable_obj_change_tol >= 0.0) {
            return Err((
                "acceptable_obj_change_tol",
                format!(
                    "must be finite and >= 0, got {}",
                    self.acceptable_obj_change_tol
                ),
            ));
        }
        pos("hessian_reg", self.hessian_reg)?;
        if !(self.al_rho.is_finite() && self.al_rho >= 0.0) {
            return Err((
                "al_rho",
                format!("must be finite and >= 0, got {}", self.al_rho),
            ));
        }
        if !(self.al_rho_max.is_finite() && self.al_rho_max >= self.al_rho) {
            return Err(("al_rho_max", "must be finite and >= al_rho".into()));
        }
        pos("al_rho_raise_shift", self.al_rho_raise_shift)?;
        pos("al_rho_raise_feas", self.al_rho_raise_feas)?;
        pos("shift_init", self.shift_init)?;
        pos("shift_min", self.shift_min)?;
        if !(self.shift_max.is_finite() && self.shift_max >= self.shift_init) {
            return Err(("shift_max", "must be finite and >= shift_init".into()));
        }
        pos("hessian_reg_min", self.hessian_reg_min)?;
        if self.hessian_reg_max < self.hessian_reg_min {
            return Err(("hessian_reg_max", "must be >= hessian_reg_min".into()));
        }
        if !(self.hessian_reg_decrease > 0.0 && self.hessian_reg_decrease <= 1.0) {
            return Err((
                "hessian_reg_decrease",
                format!("must be in (0, 1], got {}", self.hessian_reg_decrease),
            ));
        }
        if !(self.hessian_reg_increase >= 1.0 && self.hessian_reg_increase.is_finite()) {
            return Err((
                "hessian_reg_increase",
                format!("must be >= 1, got {}", self.hessian_reg_increase),
            ));
        }
        if self.filter_theta_growth.is_nan() || self.filter_theta_growth < 1.0 {
            return Err((
                "filter_theta_growth",
                format!(
                    "must be >= 1 (infinity = off), got {}",
                    self.filter_theta_growth
                ),
            ));
        }
        if !(self.filter_theta_floor.is_finite() && self.filter_theta_floor >= 0.0) {
            return Err((
                "filter_theta_floor",
                format!("must be finite and >= 0, got {}", self.filter_theta_floor),
            ));
        }
        pos("penalty_init", self.penalty_init)?;
        pos("elastic_penalty_max", self.elastic_penalty_max)?;
        pos("elastic_switch_multiplier", self.elastic_switch_multiplier)?;
        pos("elastic_radius_init", self.elastic_radius_init)?;
        pos("elastic_radius_min", self.elastic_radius_min)?;
        pos("elastic_radius_max", self.elastic_radius_max)?;
        if self.elastic_radius_min > self.elastic_radius_max {
            return Err((
                "elastic_radius_min",
                "must not exceed elastic_radius_max".into(),
            ));
        }
        if !(self.armijo > 0.0 && self.armijo < 0.5) {
            return Err((
                "armijo",
                format!("must be in (0, 0.5), got {}", self.armijo),
            ));
        }
        if self.qp.max_iter == 0 {
            return Err(("qp.max_iter", "must be >= 1".into()));
        }
        pos("qp.tol_feas", self.qp.tol_feas)?;
        pos("qp.tol_gap", self.qp.tol_gap)?;
        if !matches!(
            self.qp.direct_solve_method.as_str(),
            "qdldl" | "faer" | "auto"
        ) {
            return Err((
                "qp.direct_solve_method",
                format!(
                    "must be \"qdldl\", \"faer\" or \"auto\", got {:?}",
                    self.qp.direct_solve_method
                ),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filter_theta_growth_below_one_or_nan_is_rejected_by_name() {
        assert!(SqpSettings::default().validate().is_ok());
        let with = |g: f64| SqpSettings {
            filter_theta_growth: g,
            ..SqpSettings::default()
        };
        assert!(with(f64::INFINITY).validate().is_ok(), "infinity is off");
        assert!(with(1.0).validate().is_ok());
        for bad in [0.5, 0.0, -1.0, f64::NAN] {
            let (field, _) = with(bad).validate().expect_err("invalid growth bound");
            assert_eq!(field, "filter_theta_growth", "{bad}");
        }
    }

    #[test]
    fn filter_theta_floor_negative_or_not_finite_is_rejected_by_name() {
        let with = |v: f64| SqpSettings {
            filter_theta_floor: v,
            ..SqpSettings::default()
        };
        assert!(
            with(0.0).validate().is_ok(),
            "0: the bound holds down to θ = 0"
        );
        assert!(with(5.0).validate().is_ok());
        for bad in [-1e-3, f64::INFINITY, f64::NAN] {
            let (field, _) = with(bad).validate().expect_err("invalid floor");
            assert_eq!(field, "filter_theta_floor", "{bad}");
        }
    }
}
