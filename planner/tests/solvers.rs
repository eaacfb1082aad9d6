//! The two NLP solvers on the paper scenario's transcription: started from the other's
//! optimum (with its multipliers), each stays at that optimum: the same J to 1e-6.

use model::{Formulation, Scenario};
use planner::ipm::{self, IpmSettings};
use planner::{GuessChoice, PlanOptions, plan_setup, sqp};

/// The interior-point settings of a warm start from a solution: the barrier and the push
/// away from the bounds at the solution's own accuracy (as IPOPT's `warm_start_init_point`).
fn warm() -> IpmSettings {
    IpmSettings {
        mu_init: 1e-9,
        bound_push: 1e-9,
        bound_frac: 1e-9,
        ..Default::default()
    }
}

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-12)
}

#[test]
fn sqp_and_interior_point_agree_from_each_others_optimum() {
    let sc = Scenario::paper();
    for objective in ["min-time", "joint"] {
        let opts = PlanOptions {
            objective: Some(objective.into()),
            guess: Some(GuessChoice::Spline),
            nodes: Some(50),
            coarse_nodes: Some(0),
            formulation: Some(Formulation::Paper),
            ..Default::default()
        };
        let s = plan_setup(&sc, &opts).expect("setup");
        let nlp = &s.transcription;
        let by_sqp = sqp::solve(nlp, &s.z0, &s.settings).expect("sqp");
        let by_ipm = ipm::solve_warm(nlp, &s.z0, None, &IpmSettings::default()).expect("ipm");
        assert!(
            by_sqp.status.is_success(),
            "{objective}: sqp {}",
            by_sqp.status
        );
        assert!(
            by_ipm.status.is_success(),
            "{objective}: ipm {}",
            by_ipm.status
        );
        let ipm_there = ipm::solve_warm(
            nlp,
            &by_sqp.z,
            Some((&by_sqp.y_eq, &by_sqp.y_ineq)),
            &warm(),
        )
        .expect("ipm from the sqp optimum");
        let sqp_there = sqp::solve_warm(
            nlp,
            &by_ipm.z,
            Some((&by_ipm.y_eq, &by_ipm.y_ineq)),
            &s.settings,
        )
        .expect("sqp from the ipm optimum");
        for (what, r, reference) in [
            ("ipm from the sqp optimum", &ipm_there, &by_sqp),
            ("sqp from the ipm optimum", &sqp_there, &by_ipm),
        ] {
            assert!(r.status.is_success(), "{objective}, {what}: {}", r.status);
            let e = relative(r.objective, reference.objective);
            assert!(
                e <= 1e-6,
                "{objective}, {what}: J {} vs {} ({e:.1e})",
                r.objective,
                reference.objective
            );
            let moved =
                r.z.iter()
                    .zip(&reference.z)
                    .fold(0.0_f64, |a, (x, y)| a.max((x - y).abs()));
            // minimum time has flat directions (the thrust along singular arcs): the same J
            // at other controls; with the energy term the optimum is a point
            if objective == "joint" {
                assert!(moved <= 1e-4, "{objective}, {what}: moved {moved:.1e}");
            }
        }
    }
}
