//! The one place a plan hands its NLP to a solver: [`solve_nlp`] dispatches on
//! [`SolverKind`] to the SQP ([`crate::sqp::solve_warm`]) or the interior-point method
//! ([`crate::ipm::solve_warm`]), with the stage's time limit on either.

use std::time::Duration;

use model::SolverKind;

use crate::error::PlannerError;
use crate::ipm::{self, IpmSettings};
use crate::nlp::Nlp;
use crate::sqp::{self, SqpResult, SqpSettings};

/// Solves `nlp` from `z0` (initial multipliers `y0` = (equalities, inequalities) when
/// given) with `solver`, its settings (`sqp_settings` or `ipm_settings`; the other is not
/// read) and `time_limit` in place of their own time limit: a stage, round or fallback
/// solves in the time its plan has left, whichever solver runs.
///
/// # Errors
/// The solver's [`PlannerError`] (invalid settings, a `z0` of the wrong length, non-finite
/// problem functions at the start; for now every interior-point solve: it is not built
/// yet). Not converging is not an error: see [`SqpResult::status`].
pub fn solve_nlp<P: Nlp + ?Sized>(
    solver: SolverKind,
    nlp: &P,
    z0: &[f64],
    y0: Option<(&[f64], &[f64])>,
    sqp_settings: &SqpSettings,
    ipm_settings: &IpmSettings,
    time_limit: Duration,
) -> Result<SqpResult, PlannerError> {
    match solver {
        SolverKind::Sqp => {
            let settings = SqpSettings {
                time_limit,
                ..sqp_settings.clone()
            };
            sqp::solve_warm(nlp, z0, y0, &settings)
        }
        SolverKind::Ipm => {
            let settings = IpmSettings {
                time_limit,
                ..ipm_settings.clone()
            };
            ipm::solve_warm(nlp, z0, y0, &settings)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plan::{PlanOptions, ipm_settings_from, min_time_10, plan, plan_setup};
    use crate::sqp::SqpStatus;

    /// `solver` on the setup's NLP from its start with `limit`.
    fn solve_with(s: &crate::plan::PlanSetup, solver: SolverKind, limit: Duration) -> SqpResult {
        solve_nlp(
            solver,
            &s.transcription,
            &s.z0,
            None,
            &s.settings,
            &s.ipm_settings,
            limit,
        )
        .expect("solve")
    }

    #[test]
    fn the_time_limit_given_is_the_solvers() {
        let (sc, opts) = min_time_10();
        let s = plan_setup(&sc, &opts).expect("setup");
        // the settings allow 20 s; the limit given stops either solver at once
        for solver in [SolverKind::Sqp, SolverKind::Ipm] {
            let res = solve_with(&s, solver, Duration::from_nanos(1));
            assert_eq!(res.status, SqpStatus::MaxTime, "{solver:?}");
        }
    }

    #[test]
    fn the_interior_point_method_is_dispatched_to() {
        let (sc, opts) = min_time_10();
        let s = plan_setup(&sc, &opts).expect("setup");
        let by_ipm = solve_with(&s, SolverKind::Ipm, Duration::from_secs(20));
        assert!(by_ipm.status.is_success(), "{}", by_ipm.status);
        // the interior-point history: μ in the penalty column, no QP iterations; the SQP
        // from the same start takes other steps
        assert!(by_ipm.history.iter().all(|r| r.qp_iterations == 0));
        assert!(by_ipm.stats.n_kkt_factorizations >= by_ipm.stats.n_iter as u64);
        let by_sqp = solve_with(&s, SolverKind::Sqp, Duration::from_secs(20));
        assert_ne!(by_ipm.z, by_sqp.z);
        // and a plan that asks for it is solved by it
        let ipm = PlanOptions {
            solver: Some(SolverKind::Ipm),
            ..opts
        };
        let p = plan(&sc, &ipm).expect("plan");
        assert_eq!(p.solver, SolverKind::Ipm);
        assert!(p.status.is_success(), "{}", p.status);
    }

    #[test]
    fn the_interior_point_settings_are_the_scenarios() {
        let mut sc = model::Scenario::paper();
        sc.planner.max_iter = 77;
        sc.planner.time_limit_s = 3.5;
        sc.planner.tol = 1e-5;
        let s = ipm_settings_from(&sc);
        assert_eq!(s.max_iter, 77);
        assert_eq!(s.time_limit, Duration::from_secs_f64(3.5));
        assert!((s.tol - 1e-5).abs() < 1e-20);
        // the acceptable level is at least the tolerance, so any valid scenario's is valid
        assert!((s.acceptable_tol - 1e-5).abs() < 1e-20);
        assert_eq!(s.acceptable_iter, IpmSettings::default().acceptable_iter);
        s.validate().expect("valid");
        sc.planner.tol = 0.5;
        ipm_settings_from(&sc).validate().expect("valid");
        let d = ipm_settings_from(&model::Scenario::paper());
        assert!((d.acceptable_tol - IpmSettings::default().acceptable_tol).abs() < 1e-20);
    }
}
