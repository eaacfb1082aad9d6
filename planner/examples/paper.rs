//! Plans the paper scenario's objectives and prints the results.
//!
//! `cargo run --release -p planner --example paper -- [objective] [linear|spline|FILE.csv] [paper|safe] [nodes] [segments]`

use model::{Formulation, Scenario};
use planner::{GuessChoice, PlanOptions, plan};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sc = match std::env::var("SCEN") {
        Ok(path) => match Scenario::from_file(std::path::Path::new(&path)) {
            Ok(sc) => sc,
            Err(e) => {
                eprintln!("error: {e}");
                return;
            }
        },
        Err(_) => Scenario::paper(),
    };
    let opts = PlanOptions {
        objective: args.first().cloned(),
        guess: args.get(1).map(|s| GuessChoice::parse(s)),
        formulation: args.get(2).map(|s| {
            if s == "paper" {
                Formulation::Paper
            } else {
                Formulation::Safe
            }
        }),
        nodes: args.get(3).and_then(|s| s.parse().ok()),
        segments: args.get(4).and_then(|s| s.parse().ok()),
        coarse_nodes: std::env::var("COARSE").ok().and_then(|s| s.parse().ok()),
        ..Default::default()
    };
    let mut opts = opts;
    if let Ok(v) = std::env::var("HREG") {
        let mut s = planner::sqp::SqpSettings {
            max_iter: 300,
            ..Default::default()
        };
        s.hessian_reg = v.parse().unwrap_or(1e-6);
        opts.sqp = Some(s);
    }
    if let Ok(v) = std::env::var("MAXIT") {
        let mut s = opts.sqp.clone().unwrap_or_default();
        s.max_iter = v.parse().unwrap_or(300);
        if let Ok(f) = std::env::var("FILTER") {
            s.filter = f == "1";
        }
        if let Ok(m) = std::env::var("RHOMAX") {
            s.al_rho_max = m.parse().unwrap_or(1000.0);
        }
        if let Ok(m) = std::env::var("QPTOL") {
            s.qp.tol_gap = m.parse().unwrap_or(1e-9);
            s.qp.tol_feas = m.parse().unwrap_or(1e-9);
        }
        if let Ok(m) = std::env::var("EQUIL") {
            s.qp.equilibrate = m == "1";
        }
        if let Ok(m) = std::env::var("REFN") {
            s.qp.refine_max_iter = m.parse().unwrap_or(10);
        }
        if let Ok(m) = std::env::var("REFTOL") {
            s.qp.refine_reltol = m.parse().unwrap_or(1e-13);
        }
        if let Ok(m) = std::env::var("LDL") {
            s.qp.direct_solve_method = m;
        }
        if let Ok(r) = std::env::var("ERAD") {
            s.elastic_radius_init = r.parse().unwrap_or(0.1);
        }
        if let Ok(r) = std::env::var("RHO") {
            s.al_rho = r.parse().unwrap_or(10.0);
        }
        opts.sqp = Some(s);
    }
    match plan(&sc, &opts) {
        Ok(p) => {
            for h in &p.history {
                println!(
                    "{:4} d {:8.1e} f {:12.6e} inf {:9.2e} stat {:9.2e} compl {:9.2e} |d| {:9.2e} a {:7.4} nu {:9.2e} qp {:3} {}{}{}",
                    h.iter,
                    h.hessian_reg,
                    h.objective,
                    h.infeasibility,
                    h.stationarity,
                    h.complementarity,
                    h.step_norm,
                    h.alpha,
                    h.penalty,
                    h.qp_iterations,
                    if h.elastic { "E" } else { "" },
                    if h.soc { "S" } else { "" },
                    if h.exact_hessian { "X" } else { "" }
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
        Err(e) => eprintln!("error: {e}"),
    }
}
