//! The CSV files a run writes, one module and one column table ([`crate::table`]) per
//! file, and the text printed for a plan.
//!
//! - [`trajectory`] — `plan.csv`, `plan_dense.csv` and `auv plan --guess-out`;
//! - [`summary`] — `summary.csv` of `auv plan`, `auv run` and `auv paper`;
//! - [`certificates`] — `certificates.csv`;
//! - [`costates`] — `costates.csv`, the plan's costates and Hamiltonian at its LG points;
//! - [`starts`] — `starts.csv`, the starts of a multistart portfolio;
//! - [`track`] — `track_open-loop.csv`, `track_pd.csv` and `track_replan.csv`;
//! - [`replans`] — `replans.csv`, the replans of the replanning loop;
//! - [`replanned`] — `replanned.csv`, the trajectories it flew.
//!
//! Numbers are written with Rust's shortest round-trip formatting (they read back
//! bit-exact). A quantity that does not exist is an empty cell: the clearances of a
//! scenario without obstacles, the tracker metrics of a plan that was not tracked.

pub mod certificates;
pub mod costates;
pub mod replanned;
pub mod replans;
pub mod starts;
pub mod summary;
pub mod track;
pub mod trajectory;

use std::fmt::Write as _;

use planner::{Plan, WarmStart};

use crate::pipeline::Certification;

/// A number for a CSV cell; non-finite values (no obstacle, so no clearance) are empty.
pub fn cell(v: f64) -> String {
    if !v.is_finite() {
        String::new()
    } else if v != 0.0 && !(1e-4..1e15).contains(&v.abs()) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

/// One line on the certifier's findings, for people.
pub fn certification_text(c: &Certification) -> String {
    match (c.hull.first_contact, c.hull_min_clearance_m()) {
        (_, None) => "no obstacles".into(),
        (None, Some(m)) => format!("clear, min hull clearance {m:.4} m"),
        (Some(e), Some(m)) => format!(
            "CONTACT: hull touches obstacle {} at t = {:.2} s (min hull clearance {:.4} m){}",
            e.obstacle,
            e.time_s,
            m,
            if c.path_cuts_obstacle() {
                format!(
                    "; the path itself cuts into an obstacle by {:.4} m",
                    -c.point_min_clearance_m().unwrap_or(0.0)
                )
            } else {
                String::new()
            }
        ),
    }
}

/// A clearance for people: `0.050 m`, or `none` without obstacles.
pub fn show_clearance(v: f64) -> String {
    if v.is_finite() {
        format!("{v:.4} m")
    } else {
        "none (no obstacles)".into()
    }
}

/// The text `auv plan` prints for a plan, one quantity per line.
pub fn plan_text(plan: &Plan) -> String {
    let mut s = String::new();
    let reserve = if plan.vehicle_radius_m > 0.0 {
        format!(
            " (distance minus the {:.3} m hull circumradius)",
            plan.vehicle_radius_m
        )
    } else {
        " (point vehicle)".into()
    };
    let warm_start = match plan.warm_start {
        WarmStart::None if plan.warm_start_iterations == 0 => {
            "none (from the initial guess)".to_string()
        }
        WarmStart::None => format!(
            "none: the earlier stage failed or its path was not clear ({} of the iterations), \
             the solve started from the initial guess",
            plan.warm_start_iterations
        ),
        WarmStart::Coarse { nodes } => format!(
            "the coarse solve on {nodes} LG points ({} of the iterations)",
            plan.warm_start_iterations
        ),
        WarmStart::MeshSequence { nodes } => format!(
            "the plan on {nodes} LG points, mesh sequence ({} of the iterations)",
            plan.warm_start_iterations
        ),
        other => format!(
            "{} ({} of the iterations)",
            other.as_str(),
            plan.warm_start_iterations
        ),
    };
    let status = match plan.fallback_from {
        Some(first) => format!(
            "{} (from the spline guess: the plan from the linear guess ended {first})",
            plan.status
        ),
        None if plan.status == planner::PlanStatus::Unsafe => format!(
            "unsafe (the continuous path comes closer than the safe clearance after {} \
             rounds; not a plan)",
            plan.rounds.len()
        ),
        None => plan.status.as_str().to_string(),
    };
    let mut rows: Vec<(&str, String)> = vec![
        ("status", status),
        ("iterations", plan.iterations.to_string()),
        ("warm start", warm_start),
        ("solve time", format!("{:.3} s", plan.solve_time_s)),
        ("tf", format!("{:.4} s", plan.tf_s)),
        ("J", format!("{:.6}", plan.cost)),
        ("energy", format!("{:.2} N²·s", plan.energy)),
        ("mean Tu", format!("{:.3} N", plan.mean_tu_n)),
        (
            "clearance nodes",
            show_clearance(plan.min_clearance_nodes_m) + &reserve,
        ),
        (
            "clearance path",
            show_clearance(plan.min_clearance_path_m) + &reserve,
        ),
        ("max violation", format!("{:.3e}", plan.max_violation)),
        ("max ODE error", format!("{:.3e}", plan.max_ode_error)),
    ];
    if let Some(c) = &plan.costates {
        rows.push((
            "Hamiltonian",
            format!(
                "mean {:.6} (-w1 = {}{}), spread {:.2e}, minimum-principle gap {:.2e}",
                c.mean_hamiltonian,
                -plan.weights.0,
                if c.time_varying {
                    " for a time-invariant problem; moving obstacles make H vary"
                } else {
                    ""
                },
                c.hamiltonian_spread(),
                c.max_min_principle_gap()
            ),
        ));
    }
    if let Some(r) = &plan.refinement {
        rows.push(("mesh", mesh_text(r)));
    }
    let _ = writeln!(
        s,
        "{} / {}: guess {}, formulation {}, solver {}, {} nodes in {} segment{}",
        plan.scenario,
        plan.objective,
        plan.guess,
        plan.formulation.as_str(),
        plan.solver.as_str(),
        plan.nodes,
        plan.segments,
        if plan.segments == 1 { "" } else { "s" }
    );
    for (label, value) in rows {
        let _ = writeln!(s, "  {:<18}{value}", format!("{label}:"));
    }
    s
}

/// An adaptive mesh's refinement in a line: the re-solves, the meshes' sizes and estimates,
/// and how it ended.
fn mesh_text(r: &planner::Refinement) -> String {
    let steps: Vec<String> = r
        .rounds
        .iter()
        .map(|m| format!("{}/{} {:.1e}", m.nodes, m.segments, m.max_ode_error))
        .collect();
    let end = match r.end {
        planner::RefinementEnd::Met => format!("tolerance {:.0e} met", r.tol),
        other => format!("tolerance {:.0e} not met: {}", r.tol, other.as_str()),
    };
    format!(
        "adaptive, {} re-solve{} (points/segments error: {}); {end}",
        r.resolves(),
        if r.resolves() == 1 { "" } else { "s" },
        steps.join(" -> ")
    )
}

/// The portfolio's starts for people: a line on the whole, then one per start (none for a
/// single plan).
pub fn portfolio_text(p: &planner::multistart::Portfolio) -> String {
    let mut s = String::new();
    if p.runs.len() < 2 {
        return s;
    }
    let winner = match p.winner {
        Some(k) => format!("winner {} (start {k})", p.runs[k].start.label),
        None => "no start succeeded; the first start's plan is reported".to_string(),
    };
    let _ = writeln!(
        s,
        "portfolio: {} starts on {} thread{} in {:.3} s; {winner}",
        p.runs.len(),
        p.threads,
        if p.threads == 1 { "" } else { "s" },
        p.wall_time_s
    );
    for (k, r) in p.runs.iter().enumerate() {
        let mark = if p.winner == Some(k) { "*" } else { " " };
        let what = match &r.plan {
            None => "skipped (budget)".to_string(),
            Some(plan) => format!(
                "{:<15} J {:>12.6}  tf {:>9.4} s  {:>7.3} s{}",
                plan.status.as_str(),
                plan.cost,
                plan.tf_s,
                plan.solve_time_s,
                r.rejected
                    .as_deref()
                    .map_or(String::new(), |w| format!("  rejected: {w}"))
            ),
        };
        let _ = writeln!(s, " {mark}{k:>3} {:<14} {what}", r.start.label);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missing_quantities_are_empty_cells() {
        assert_eq!(cell(f64::INFINITY), "");
        assert_eq!(cell(-0.25), "-0.25");
        assert_eq!(cell(0.0), "0");
        assert_eq!(cell(2.5e-13), "2.5e-13");
        let tiny = 2.5579538487363607e-13_f64;
        assert_eq!(
            cell(tiny).parse::<f64>().map(f64::to_bits),
            Ok(tiny.to_bits())
        );
    }
}
