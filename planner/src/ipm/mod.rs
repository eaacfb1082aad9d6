//! A primal-dual interior-point method for [`Nlp`] problems: IPOPT's
//! algorithm (Wächter and Biegler, Math. Prog. 106, 2006) with one KKT factorization per
//! iteration (more only while the inertia correction searches its shift).
//!
//! ```text
//! min f(x)  s.t.  c(x) = 0,  g(x) + s = 0,  lb ≤ x ≤ ub,  s ≥ 0
//! barrier   φ_μ(x, s) = f − μ Σ ln(x − lb) − μ Σ ln(ub − x) − μ Σ ln s
//! ```
//!
//! - `iterate.rs`: the bounds, the primal-dual iterate, fraction to the boundary, evaluations.
//! - `kkt.rs`: the reduced KKT matrix, its assembly, inertia correction, refined solves.
//! - `filter.rs`: the filter line search's acceptance tests.
//! - `solver.rs`: the loop (errors, termination, barrier update, direction, line search with
//!   second-order correction, update).
//! - `restoration.rs`: feasibility restoration and the infeasibility verdict.

mod filter;
mod iterate;
mod kkt;
mod restoration;
mod settings;
mod solver;

pub use settings::{IpmSettings, WarmStart};

use crate::error::PlannerError;
use crate::nlp::Nlp;
use crate::sqp::SqpResult;

/// Solves the NLP from `z0`, with initial multipliers `y0` = (equalities, inequalities) when
/// given (least-squares estimates otherwise).
///
/// # Errors
/// [`PlannerError`] if the settings are invalid, `z0` has the wrong length, or the problem
/// functions are non-finite at the start. Not converging is not an error: see
/// [`SqpResult::status`].
pub fn solve_warm<P: Nlp + ?Sized>(
    nlp: &P,
    z0: &[f64],
    y0: Option<(&[f64], &[f64])>,
    settings: &IpmSettings,
) -> Result<SqpResult, PlannerError> {
    settings
        .validate()
        .map_err(|(f, r)| PlannerError::invalid(format!("IpmSettings.{f}"), r))?;
    if z0.len() != nlp.n() {
        return Err(PlannerError::Dimension {
            what: "initial point",
            expected: nlp.n(),
            got: z0.len(),
        });
    }
    let mut solver = solver::Solver::new(nlp, z0, y0, settings)?;
    let status = solver.run();
    Ok(solver.finish(status))
}
