//! Warm replan solve times of the replanning loop, per solver and LG-point count, on the
//! paper scenario in a 0.2 m/s cross current with every hydrodynamic coefficient 20 % low
//! (the planner knows neither). Prints a markdown table: replans, failures, median and
//! largest wall time of a replan, and the real-time factor (the replan period over the
//! solve time: above 1, a replan is done before the next one is due).
//!
//! ```text
//! cargo run --release -p guidance --example replan_bench [-- OBJECTIVE ...]
//! ```

use guidance::{PlannerReplanner, fly};
use model::{Scenario, SolverKind};
use planner::PlanOptions;
use sim::SimAuv;
use tracker::TrackSettings;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let objectives: Vec<String> = std::env::args().skip(1).collect();
    let objectives = if objectives.is_empty() {
        vec!["min-time".to_string(), "joint".to_string()]
    } else {
        objectives
    };
    let still = Scenario::paper();
    let mut sea = still.clone();
    sea.sim.current_mps = [-0.2 / 2f64.sqrt(), 0.2 / 2f64.sqrt()];
    sea.sim.hydro_scale = 0.8;
    println!(
        "| objective | solver | N | replans | failed | median (s) | max (s) | period (s) | \
         real-time factor (median / max) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for objective in &objectives {
        let opts = PlanOptions {
            objective: Some(objective.clone()),
            ..PlanOptions::default()
        };
        let plan = planner::plan(&still, &opts)?;
        if !plan.status.is_success() {
            return Err(format!("the first plan of {objective} did not converge").into());
        }
        let n = ((plan.tf_s / 0.05).ceil() as usize + 1).clamp(200, 20_000);
        let reference = plan.dense(n);
        for solver in SolverKind::ALL {
            for nodes in [20, 30, 40, 50] {
                let mut sc = sea.clone();
                sc.guidance.solver = solver;
                sc.guidance.nodes = nodes;
                let clearance = sim::clearances_of(&sc);
                let mut auv = SimAuv::from_scenario(&sc)?;
                let run = fly(
                    &mut auv,
                    &reference,
                    &mut PlannerReplanner::new(&sc, objective),
                    &sc.guidance,
                    &TrackSettings::from_scenario(&sc).with_settle_s(10.0),
                    &clearance,
                )?;
                let mut t: Vec<f64> = run.replans.iter().map(|r| r.solve_time_s).collect();
                t.sort_by(f64::total_cmp);
                let (median, max) = match t.len() {
                    0 => (f64::NAN, f64::NAN),
                    k => (t[k / 2], t[k - 1]),
                };
                let period = sc.guidance.replan_period_s;
                println!(
                    "| {objective} | {solver} | {nodes} | {} | {} | {median:.4} | {max:.4} | \
                     {period} | {:.0} / {:.0} |",
                    run.replans.len(),
                    run.failures(),
                    period / median,
                    period / max
                );
            }
        }
    }
    Ok(())
}
