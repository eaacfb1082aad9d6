//! Plans the paper scenario's objectives and prints the results.
//!
//! `cargo run --release -p planner --example paper -- [objective] [linear|spline|FILE.csv] [paper|safe] [nodes] [segments]`
//!
//! A development tool: prints the SQP history. The scenario's `[planner]` settings apply,
//! with overrides from the environment (see [`options`]); a value that does not parse is an
//! error (exit 2).

use model::{Formulation, Scenario};
use planner::{GuessChoice, PlanOptions, plan};

/// A parsed argument or environment variable, or an error naming it.
fn parse<T: std::str::FromStr>(name: &str, v: &str) -> Result<T, String> {
    v.trim()
        .parse()
        .map_err(|_| format!("{name}: cannot parse {v:?}"))
}

/// The environment variable `name`, parsed, if set.
fn env<T: std::str::FromStr>(name: &str) -> Result<Option<T>, String> {
    match std::env::var(name) {
        Ok(v) => parse(name, &v).map(Some),
        Err(_) => Ok(None),
    }
}

/// Options from the arguments and the SQP overrides from the environment: SCEN (scenario
/// file), COARSE, INTER (intermediate_nodes), SHMIN (shift_min), MAXIT, RHO, RHOMAX, ERAD,
/// QPTOL, REFN, REFTOL, LDL (qdldl|faer), EQUIL (0|1), FILTER (0|1), THGROW (the filter's
/// bound on the growth of the violation; `inf` = off),
/// THFLOOR (the violation, times max(1, θ₀), below which that bound does not apply),
/// ASMAX (active-set passes per QP, 0 = off), ASFAIL (the same after a failed
/// shortcut streak), RETRY0 (0|1: try the exact Hessian first in every iteration), RETRYLAST
/// (0|1: retry the last iteration's shift after a smaller one failed), INERTIA (0|1: the
/// inertia test of the shortcut's KKT matrix before the positive-definiteness test of P, or
/// the test of P alone; unset: the planner's choice by objective).
fn options(args: &[String]) -> Result<(Scenario, PlanOptions), String> {
    let sc = match std::env::var("SCEN") {
        Ok(path) => Scenario::from_file(std::path::Path::new(&path)).map_err(|e| e.to_string())?,
        Err(_) => Scenario::paper(),
    };
    let formulation = match args.get(2).map(String::as_str) {
        None => None,
        Some("paper") => Some(Formulation::Paper),
        Some("safe") => Some(Formulation::Safe),
        Some(other) => return Err(format!("formulation: expected paper|safe, got {other:?}")),
    };
    let mut s = planner::plan::sqp_settings_from(&sc);
    if let Some(v) = env("MAXIT")? {
        s.max_iter = v;
    }
    if let Some(v) = env("RHO")? {
        s.inertia.al_rho = v;
    }
    if let Some(v) = env("RHOMAX")? {
        s.inertia.al_rho_max = v;
    }
    if let Some(v) = env("ERAD")? {
        s.elastic.radius_init = v;
    }
    if let Some(v) = env::<f64>("QPTOL")? {
        s.qp.tol_gap = v;
        s.qp.tol_feas = v;
    }
    if let Some(v) = env("REFN")? {
        s.qp.refine_max_iter = v;
    }
    if let Some(v) = env("REFTOL")? {
        s.qp.refine_reltol = v;
    }
    if let Some(v) = env::<String>("LDL")? {
        s.qp.direct_solve_method = v;
    }
    if let Some(v) = env::<u8>("EQUIL")? {
        s.qp.equilibrate = v == 1;
    }
    if let Some(v) = env("ASMAX")? {
        s.qp.active_set_max_factorizations = v;
    }
    if let Some(v) = env::<u8>("RETRY0")? {
        s.inertia.shift_retry_zero = v != 0;
    }
    if let Some(v) = env("SHMIN")? {
        s.inertia.shift_min = v;
    }
    if let Some(v) = env::<u8>("RETRYLAST")? {
        s.inertia.shift_retry_last = v != 0;
    }
    if let Some(v) = env::<u8>("INERTIA")? {
        s.inertia.test = if v != 0 {
            planner::sqp::InertiaTest::Kkt
        } else {
            planner::sqp::InertiaTest::PositiveDefinite
        };
    }
    if let Some(v) = env("ASFAIL")? {
        s.qp.active_set_factorizations_after_failure = v;
    }
    if let Some(v) = env::<u8>("FILTER")? {
        s.line_search.filter = v == 1;
    }
    if let Some(v) = env("THGROW")? {
        s.line_search.filter_theta_growth = v;
    }
    if let Some(v) = env("THFLOOR")? {
        s.line_search.filter_theta_floor = v;
    }
    s.validate()
        .map_err(|(field, why)| format!("{field}: {why}"))?;
    let opts = PlanOptions {
        objective: args.first().cloned(),
        guess: args.get(1).map(|s| GuessChoice::parse(s)),
        formulation,
        nodes: args.get(3).map(|v| parse("nodes", v)).transpose()?,
        segments: args.get(4).map(|v| parse("segments", v)).transpose()?,
        coarse_nodes: env("COARSE")?,
        intermediate_nodes: env("INTER")?,
        // the scenario's (sqp unless it says otherwise); the settings above are the SQP's
        solver: None,
        sqp: Some(s),
        ..Default::default()
    };
    Ok((sc, opts))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (sc, opts) = match options(&args) {
        Ok(v) => v,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    };
    match plan(&sc, &opts) {
        Ok(p) => {
            for h in &p.history {
                println!(
                    "{:4} d {:8.1e} f {:12.6e} inf {:9.2e} stat {:9.2e} compl {:9.2e} |d| {:9.2e} a {:7.4} nu {:9.2e} qp {:3} {}{}",
                    h.iter,
                    h.shift,
                    h.objective,
                    h.infeasibility,
                    h.stationarity,
                    h.complementarity,
                    h.step_norm,
                    h.alpha,
                    h.penalty,
                    h.qp_iterations,
                    if h.elastic { "E" } else { "" },
                    if h.soc { "S" } else { "" }
                );
            }
            println!(
                "status {} iter {} time {:.3}s tf {:.4} J {:.4} E {:.1} meanTu {:.3} clear nodes {:.4} path {:.4} viol {:.2e}",
                p.status,
                p.iterations,
                p.solve_time_s,
                p.tf_s,
                p.cost,
                p.energy,
                p.mean_tu_n,
                p.min_clearance_nodes_m,
                p.min_clearance_path_m,
                p.max_violation
            );
            println!("{:?}", p.stats);
            for r in &p.rounds {
                println!("round {:?}", r);
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(2);
        }
    }
}
