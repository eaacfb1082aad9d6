//! The safety campaign: seeded random fields ([`auv::fields`]; the first cases of the shipped
//! `campaigns/fields.toml`, `auv campaign`'s generator) planned for both objectives
//! from both guesses in the default (safe) formulation. No plan that is `converged` or
//! `acceptable` may touch an obstacle, by the certifier's proof on the planned path or in
//! the PD-tracked simulation; at least 97 % of the plans succeed; and no plan, failed or
//! not, runs past the planner's wall-clock budget (with a slack for the checks around it).
//!
//! `cargo test --test safety` runs the CI set (40 fields, 160 plans, two worker threads:
//! about 2 minutes on 2 cores); `cargo test --release --test safety -- --ignored` the larger
//! one (200 fields, 800 plans, 10 minutes on 2 cores).

use std::sync::Mutex;
use std::time::Instant;

use auv::fields::random_field;
use auv::pipeline;
use model::{Scenario, SolverKind};
use planner::plan::SAFE_TOL_M;
use planner::{GuessChoice, PlanOptions};
use tracker::Mode;

/// Held by every test of this binary while it plans: the harness runs tests in parallel,
/// and a plan's outcome depends on its wall clock (the time limit), so the campaign's two
/// workers get the machine's two cores to themselves.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// What a campaign found.
#[derive(Debug, Default)]
struct Campaign {
    plans: usize,
    succeeded: usize,
    /// Plans reported safe that the certifier or the tracked run contradicts.
    unsafe_successes: Vec<String>,
    /// Plans that did not succeed (status and seconds).
    failures: Vec<String>,
    /// Plans that ran past the budget.
    over_budget: Vec<String>,
    slowest_s: f64,
    /// The smallest clearance of a PD-tracked run of a successful plan, m, and its label
    /// (how close tracking comes to the margin; reported, not asserted).
    closest_pd: Option<(f64, String)>,
}

/// Plans, certifies and (on success) PD-tracks one case.
fn fly(sc: &Scenario, objective: &str, guess: GuessChoice, solver: SolverKind, c: &mut Campaign) {
    let label = format!(
        "{} {objective} {guess:?} N={} {solver:?}",
        sc.name, sc.nodes
    );
    let opts = PlanOptions {
        objective: Some(objective.into()),
        guess: Some(guess),
        solver: Some(solver),
        ..Default::default()
    };
    let t0 = Instant::now();
    let plan = pipeline::plan(sc, &opts).unwrap_or_else(|e| panic!("{label}: {e:#}"));
    let seconds = t0.elapsed().as_secs_f64();
    c.plans += 1;
    c.slowest_s = c.slowest_s.max(seconds);
    eprintln!("{label}: {} in {seconds:.2} s", plan.status);
    // the budget bounds the planner's own clock; the slack covers the last iteration
    let budget_s = sc.planner.time_limit_s;
    if plan.solve_time_s > budget_s + 1.0 {
        c.over_budget
            .push(format!("{label}: {:.1} s", plan.solve_time_s));
    }
    if !plan.status.is_success() {
        c.failures
            .push(format!("{label}: {} after {seconds:.1} s", plan.status));
        return;
    }
    c.succeeded += 1;
    let reference = pipeline::reference(&plan);
    let cert = pipeline::certify(sc, &reference).expect("certify");
    if !cert.hull_clear() {
        c.unsafe_successes.push(format!(
            "{label}: {} but the certifier finds hull contact {:?}",
            plan.status, cert.hull.first_contact
        ));
    }
    // the planner proves the clearance to SAFE_TOL_M (the solver's feasibility tolerance)
    if plan.min_clearance_path_lower_m < sc.planner.margin_m - SAFE_TOL_M {
        c.unsafe_successes.push(format!(
            "{label}: {} with a proved path clearance of {} m below the margin",
            plan.status, plan.min_clearance_path_lower_m
        ));
    }
    let pd = pipeline::track(sc, &reference, Mode::Pd).expect("track");
    if let Some(m) = pd.metrics.min_clearance_overall_m()
        && c.closest_pd.as_ref().is_none_or(|(best, _)| m < *best)
    {
        c.closest_pd = Some((m, label.clone()));
    }
    if pd.metrics.n_collisions() > 0 {
        c.unsafe_successes.push(format!(
            "{label}: {} but the PD-tracked run collides {} times",
            plan.status,
            pd.metrics.n_collisions()
        ));
    }
}

/// The campaign over `seeds`, the fields shared out over two threads (the outcome of a plan
/// does not depend on the thread; the lists are sorted).
fn campaign(seeds: std::ops::Range<u64>, solver: SolverKind) -> Campaign {
    let workers: u64 = 2;
    let parts: Vec<Campaign> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|w| {
                let seeds = seeds.clone();
                s.spawn(move || {
                    let mut c = Campaign::default();
                    for seed in seeds.filter(|k| k % workers == w) {
                        let sc = random_field(seed);
                        for objective in ["min-time", "joint"] {
                            for guess in [GuessChoice::Linear, GuessChoice::Spline] {
                                fly(&sc, objective, guess, solver, &mut c);
                            }
                        }
                    }
                    c
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a campaign thread"))
            .collect()
    });
    let mut c = Campaign::default();
    for p in parts {
        c.plans += p.plans;
        c.succeeded += p.succeeded;
        c.unsafe_successes.extend(p.unsafe_successes);
        c.failures.extend(p.failures);
        c.over_budget.extend(p.over_budget);
        c.slowest_s = c.slowest_s.max(p.slowest_s);
        if let Some((m, l)) = p.closest_pd
            && c.closest_pd.as_ref().is_none_or(|(best, _)| m < *best)
        {
            c.closest_pd = Some((m, l));
        }
    }
    c.unsafe_successes.sort();
    c.failures.sort();
    c.over_budget.sort();
    c
}

/// The campaign's verdict: nothing unsafe reported safe, nothing past the budget, and at
/// least `percent` % of the plans succeeded.
fn assert_campaign(c: &Campaign, percent: usize) {
    eprintln!(
        "safety campaign: {} plans, {} succeeded, slowest {:.1} s; closest PD-tracked run \
         {:?} m; failures: {:#?}",
        c.plans, c.succeeded, c.slowest_s, c.closest_pd, c.failures
    );
    assert!(
        c.unsafe_successes.is_empty(),
        "plans reported safe that are not: {:#?}",
        c.unsafe_successes
    );
    assert!(
        c.over_budget.is_empty(),
        "plans past the budget: {:#?}",
        c.over_budget
    );
    assert!(
        c.succeeded * 100 >= percent * c.plans,
        "only {} of {} plans succeeded: {:#?}",
        c.succeeded,
        c.plans,
        c.failures
    );
}

#[test]
fn forty_random_fields_plan_safely_by_sqp() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    assert_campaign(&campaign(0..40, SolverKind::Sqp), 97);
}

#[test]
fn forty_random_fields_plan_safely_by_interior_point() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    assert_campaign(&campaign(0..40, SolverKind::Ipm), 99);
}

#[test]
#[ignore = "200 fields, 800 plans: 10 minutes in release on 2 cores"]
fn two_hundred_random_fields_plan_safely_by_sqp() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    assert_campaign(&campaign(0..200, SolverKind::Sqp), 97);
}

#[test]
#[ignore = "200 fields, 800 plans: 3-10 minutes in release on 2 cores"]
fn two_hundred_random_fields_plan_safely_by_interior_point() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    assert_campaign(&campaign(0..200, SolverKind::Ipm), 99);
}

/// The two fields of the original report (in `tests/cases/`): joint plans from the linear
/// guess that were reported `converged` while the hull touched an obstacle, and while the
/// planner's own path clearance was negative.
#[test]
fn reported_fields_are_safe_or_say_so() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner());
    for file in [
        "converged-joint-collides.toml",
        "converged-joint-negative-clearance.toml",
    ] {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/cases")
            .join(file);
        let sc = Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"));
        for solver in [SolverKind::Sqp, SolverKind::Ipm] {
            let mut c = Campaign::default();
            fly(&sc, "joint", GuessChoice::Linear, solver, &mut c);
            assert!(
                c.unsafe_successes.is_empty(),
                "{file}: {:#?}",
                c.unsafe_successes
            );
            assert_eq!(c.succeeded, 1, "{file}: {:#?}", c.failures);
        }
    }
}
