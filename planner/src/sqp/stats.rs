//! Status, statistics and iteration history of an SQP solve.

use crate::qp::QpStatus;

/// How an SQP solve ended. Only `Converged` and `Acceptable` are plans.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SqpStatus {
    /// All KKT tests met at the requested tolerances.
    Converged,
    /// KKT tests met at the looser acceptable tolerance; no further progress was possible.
    Acceptable,
    /// Iteration limit reached.
    MaxIterations,
    /// Time limit reached.
    MaxTime,
    /// The constraints could not be satisfied: a stationary point of the infeasibility was
    /// reached with the elastic penalty at its limit.
    Infeasible,
    /// The QP subproblem failed (and the elastic fallback failed too).
    QpFailed(QpStatus),
    /// The line search found no acceptable step.
    LineSearchFailed,
    /// A non-finite value appeared in the problem functions.
    NumericalError,
}

impl SqpStatus {
    /// True for the statuses that describe a usable solution.
    pub fn is_success(self) -> bool {
        matches!(self, SqpStatus::Converged | SqpStatus::Acceptable)
    }

    /// Lowercase name used in reports (`converged`, `acceptable`, `max_iterations`,
    /// `max_time`, `infeasible`, `qp_failed`, `numerical_error`).
    pub fn as_str(self) -> &'static str {
        match self {
            SqpStatus::Converged => "converged",
            SqpStatus::Acceptable => "acceptable",
            SqpStatus::MaxIterations => "max_iterations",
            SqpStatus::MaxTime => "max_time",
            SqpStatus::Infeasible => "infeasible",
            SqpStatus::QpFailed(_) => "qp_failed",
            SqpStatus::LineSearchFailed | SqpStatus::NumericalError => "numerical_error",
        }
    }
}

impl std::fmt::Display for SqpStatus {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SqpStatus::QpFailed(q) => write!(f, "qp_failed ({q:?})"),
            SqpStatus::LineSearchFailed => write!(f, "numerical_error (line search failed)"),
            s => f.write_str(s.as_str()),
        }
    }
}

/// One row of the iteration history.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IterRecord {
    /// Iteration index (0 = the initial point).
    pub iter: usize,
    /// Objective (scaled NLP units).
    pub objective: f64,
    /// Largest constraint violation (scaled).
    pub infeasibility: f64,
    /// Scaled stationarity residual.
    pub stationarity: f64,
    /// Complementarity max |μ_i g_i|.
    pub complementarity: f64,
    /// ‖d‖∞ of the step taken from this point (0 for the last record).
    pub step_norm: f64,
    /// Step length α.
    pub alpha: f64,
    /// ℓ1 merit value at this point.
    pub merit: f64,
    /// Merit penalty ν.
    pub penalty: f64,
    /// Interior-point iterations of the QP(s) solved at this point.
    pub qp_iterations: u32,
    /// The elastic QP was used.
    pub elastic: bool,
    /// A second-order correction was accepted.
    pub soc: bool,
    /// The Hessian shift δ accepted for this step (0 when the iteration accepted none).
    pub shift: f64,
}

/// Counters and timings of a solve.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SqpStats {
    /// SQP iterations.
    pub n_iter: usize,
    /// QP solves (including elastic and second-order-correction solves).
    pub n_qp: usize,
    /// Total interior-point iterations over all QPs.
    pub n_qp_iter: u64,
    /// QPs solved by the active-set shortcut (a verified KKT point; the rest by Clarabel).
    pub n_qp_active_set: usize,
    /// KKT factorizations of the active-set shortcut, successful or not.
    pub n_kkt_factorizations: u64,
    /// Passes of the active-set shortcut solved by a low-rank update of its last
    /// factorization instead of a new one.
    pub n_kkt_updates: u64,
    /// Positive-definiteness tests of the QP's P in the Hessian-shift search (one sparse
    /// LDLᵀ of P + δI each, passed or not).
    pub n_pd_tests: u64,
    /// QPs of the inertia test (`InertiaSettings::test`) whose KKT matrix had the wrong
    /// inertia at the shift tried (each one shortcut factorization, counted in
    /// `n_kkt_factorizations` too).
    pub n_inertia_fails: u64,
    /// Function evaluations (objective + constraints).
    pub n_fun_eval: usize,
    /// Derivative evaluations (gradient + Jacobian + Hessian).
    pub n_deriv_eval: usize,
    /// Time in derivative evaluation and Hessian convexification, s.
    pub deriv_time_s: f64,
    /// Time assembling QP data and in Clarabel setup/update, s.
    pub qp_setup_time_s: f64,
    /// Time in Clarabel solves, s.
    pub qp_solve_time_s: f64,
    /// Time in the line search (function evaluations and second-order-correction QPs), s.
    pub line_search_time_s: f64,
    /// The part of `line_search_time_s` spent setting up and solving second-order-correction
    /// QPs, s; it is also counted in `qp_setup_time_s` and `qp_solve_time_s`, so
    /// `line_search_time_s - line_search_qp_time_s` is the line search's own time.
    pub line_search_qp_time_s: f64,
    /// Interior-point solver: the part of `qp_solve_time_s` in numeric KKT factorizations
    /// (inertia correction's included), s; the rest of it is the solves (0 for the SQP,
    /// whose factorizations are inside its QP solves).
    pub kkt_factor_time_s: f64,
    /// Total wall time, s.
    pub total_time_s: f64,
}

impl SqpStats {
    /// Counts the work of a QP attempt, its shortcut factorizations and updates and its time,
    /// but not a QP solve (alone: a local attempt that did not give the step, with a wrong
    /// inertia or no verified solution).
    pub(crate) fn add_qp_work(&mut self, sol: &crate::qp::QpSolution) {
        self.n_kkt_factorizations += u64::from(sol.kkt_factorizations);
        self.n_kkt_updates += u64::from(sol.kkt_updates);
        self.qp_setup_time_s += sol.setup_time_s;
        self.qp_solve_time_s += sol.solve_time_s;
    }

    /// Counts one QP solve: its interior-point iterations, its shortcut work and its setup
    /// and solve times.
    pub(crate) fn add_qp(&mut self, sol: &crate::qp::QpSolution) {
        self.n_qp += 1;
        self.n_qp_iter += u64::from(sol.iterations);
        self.n_qp_active_set += usize::from(sol.by_active_set);
        self.add_qp_work(sol);
    }
}
