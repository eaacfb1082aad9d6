//! Small nonlinear programs with known solutions, for the tests and benchmarks of the NLP
//! solvers ([`crate::sqp`], [`crate::ipm`]).
//!
//! Three sets, each a `Vec` of [`TestProblem`]s (a problem, its start point and what a
//! solver should find from there):
//!
//! - [`hock_schittkowski()`]: problems of W. Hock and K. Schittkowski, *Test Examples for
//!   Nonlinear Programming Codes*, Lecture Notes in Economics and Mathematical Systems 187,
//!   Springer, 1981, with that book's start points and optimal values;
//! - [`nonconvex()`]: problems with an indefinite Hessian away from the solution and a
//!   documented local optimum reached from the given start;
//! - [`infeasible()`]: problems whose constraints have no solution.
//!
//! [`all()`] is the three together. The problems are [`DenseNlp`]s: dense, hand-written
//! exact derivatives. Inequalities are stated as g(z) ≤ 0 (the book writes g(z) ≥ 0; the
//! problems here negate its rows).

mod dense;
mod hock_schittkowski;
mod infeasible;
mod nonconvex;

pub use dense::{DenseNlp, Hessian, Jacobian};
pub use hock_schittkowski::hock_schittkowski;
pub use infeasible::infeasible;
pub use nonconvex::nonconvex;

use crate::nlp::Nlp;

/// The relative accuracy of the objective a solver is expected to reach on a regular problem
/// (see [`relative_error`]).
pub const F_TOL: f64 = 1e-6;

/// A test problem, its start point and its expected outcome.
pub struct TestProblem {
    /// Short lowercase name (`"hs071"`, `"rosenbrock_disk"`, …), unique over [`all()`].
    pub name: &'static str,
    /// The problem.
    pub nlp: Box<dyn Nlp + Send + Sync>,
    /// The start point (the book's for the Hock-Schittkowski problems; it may lie outside
    /// the bounds).
    pub z0: Vec<f64>,
    /// What a solver should find from `z0`.
    pub expected: Expected,
}

impl std::fmt::Debug for TestProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TestProblem")
            .field("name", &self.name)
            .field("n", &self.nlp.n())
            .field("z0", &self.z0)
            .field("expected", &self.expected)
            .finish_non_exhaustive()
    }
}

/// What a solver should find.
#[derive(Debug, Clone, PartialEq)]
pub enum Expected {
    /// A (local) minimum with objective `f`, at `z` when the point is known.
    Optimum {
        /// The optimal objective.
        f: f64,
        /// The minimizer, when known (to full precision: the constraints hold at it to
        /// rounding).
        z: Option<Vec<f64>>,
        /// The relative accuracy of f a solver is expected to reach ([`F_TOL`], looser for
        /// degenerate problems), measured by [`relative_error`].
        f_tol: f64,
        /// Whether KKT multipliers exist at `z` (false when no constraint qualification
        /// holds there, as in HS013).
        kkt: bool,
    },
    /// The constraints (with the bounds) have no solution.
    Infeasible,
}

impl Expected {
    /// A regular optimum: f within [`F_TOL`], multipliers exist.
    fn optimum(f: f64, z: Vec<f64>) -> Self {
        Expected::Optimum {
            f,
            z: Some(z),
            f_tol: F_TOL,
            kkt: true,
        }
    }
}

/// |value − reference| / max(1, |reference|): relative, absolute near zero.
pub fn relative_error(value: f64, reference: f64) -> f64 {
    (value - reference).abs() / reference.abs().max(1.0)
}

/// The largest violation of the constraints and bounds of `nlp` at `z`: max over
/// |cᵢ(z)|, max(gⱼ(z), 0) and the bound excesses (0 when feasible).
///
/// # Panics
/// If `z` does not have `nlp.n()` entries.
pub fn max_violation(nlp: &(impl Nlp + ?Sized), z: &[f64]) -> f64 {
    let n = nlp.n();
    assert_eq!(z.len(), n, "point of the wrong dimension");
    let (mut lb, mut ub) = (vec![0.0; n], vec![0.0; n]);
    nlp.bounds(&mut lb, &mut ub);
    let (mut c, mut g) = (vec![0.0; nlp.m_eq()], vec![0.0; nlp.m_ineq()]);
    nlp.constraints(z, &mut c, &mut g);
    let bounds = (0..n).map(|i| (lb[i] - z[i]).max(z[i] - ub[i]));
    c.iter()
        .map(|v| v.abs())
        .chain(g.iter().copied())
        .chain(bounds)
        .fold(0.0, f64::max)
}

/// [`hock_schittkowski()`], [`nonconvex()`] and [`infeasible()`] together.
pub fn all() -> Vec<TestProblem> {
    let mut problems = hock_schittkowski();
    problems.extend(nonconvex());
    problems.extend(infeasible());
    problems
}
