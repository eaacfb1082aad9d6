//! Warm replan solve times of the replanning loop, per solver and LG-point count, on the
//! paper scenario in a 0.2 m/s cross current with every hydrodynamic coefficient 20 % low
//! (the planner knows neither). Prints a markdown table: replans, failures, median and
//! largest wall time of a replan, and the real-time factor (the replan period over the
//! solve time: above 1, a replan is done before the next one is due), and the wall time of
//! the current observer's fit at each fix.
//!
//! ```text
//! cargo run --release -p guidance --example replan_bench [-- OBJECTIVE ...]
//! ```

use std::time::Instant;

use guidance::{PlannerReplanner, Replan, ReplanFailure, Replanner, fly};
use model::{Control, Scenario, SolverKind, State, Trajectory};
use planner::PlanOptions;
use sim::SimAuv;
use tracker::TrackSettings;

/// The planner's replanner, with the wall time of every observer fit recorded.
struct Timed {
    inner: PlannerReplanner,
    observe_s: Vec<f64>,
}

impl Replanner for Timed {
    fn replan(
        &mut self,
        t_s: f64,
        fix: &State,
        in_force: &Trajectory,
    ) -> Result<Replan, ReplanFailure> {
        self.inner.replan(t_s, fix, in_force)
    }

    fn observe(&mut self, fix: &State, thrusts: &[Control], dt_s: f64) {
        let start = Instant::now();
        self.inner.observe(fix, thrusts, dt_s);
        self.observe_s.push(start.elapsed().as_secs_f64());
    }

    fn estimated_current(&self) -> [f64; 2] {
        self.inner.estimated_current()
    }
}

/// Median and largest of `t`.
fn median_max(mut t: Vec<f64>) -> (f64, f64) {
    t.sort_by(f64::total_cmp);
    match t.len() {
        0 => (f64::NAN, f64::NAN),
        k => (t[k / 2], t[k - 1]),
    }
}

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
         real-time factor (median / max) | observer fit median / max (ms) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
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
                let mut replanner = Timed {
                    inner: PlannerReplanner::new(&sc, objective),
                    observe_s: Vec::new(),
                };
                let run = fly(
                    &mut auv,
                    &reference,
                    &mut replanner,
                    &sc.guidance,
                    &TrackSettings::from_scenario(&sc).with_settle_s(10.0),
                    &clearance,
                )?;
                let (median, max) =
                    median_max(run.replans.iter().map(|r| r.solve_time_s).collect());
                let (obs_median, obs_max) = median_max(replanner.observe_s);
                let period = sc.guidance.replan_period_s;
                println!(
                    "| {objective} | {solver} | {nodes} | {} | {} | {median:.4} | {max:.4} | \
                     {period} | {:.0} / {:.0} | {:.2} / {:.2} |",
                    run.replans.len(),
                    run.failures(),
                    period / median,
                    period / max,
                    1e3 * obs_median,
                    1e3 * obs_max
                );
            }
        }
    }
    Ok(())
}
