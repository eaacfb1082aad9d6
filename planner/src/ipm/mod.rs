//! A primal-dual interior-point method for [`Nlp`] problems: IPOPT's
//! algorithm (Wächter and Biegler, Math. Prog. 106, 2006) with one KKT factorization per
//! iteration.

mod settings;

pub use settings::{IpmSettings, MuStrategy};

use crate::error::PlannerError;
use crate::nlp::Nlp;
use crate::sqp::SqpResult;

/// Solves the NLP from `z0`, with initial multipliers `y0` = (equalities, inequalities) when
/// given (zero otherwise).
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
    let _ = (nlp, z0, y0);
    settings
        .validate()
        .map_err(|(f, r)| PlannerError::invalid(format!("IpmSettings.{f}"), r))?;
    Err(PlannerError::invalid(
        "solver",
        "the interior-point solver is not built yet",
    ))
}
