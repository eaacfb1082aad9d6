//! The files a run writes: trajectories as CSV, the summary tables, and the text printed
//! for a plan.
//!
//! Numbers are written with Rust's shortest round-trip formatting (they read back
//! bit-exact). A quantity that does not exist is an empty cell: the clearances of a
//! scenario without obstacles, the tracker metrics of a plan that was not tracked.

use std::fmt::Write as _;
use std::io;

use model::Trajectory;
use planner::{Plan, WarmStart};
use tracker::{SUMMARY_COLUMNS, TrackMetrics};

use crate::pipeline::Certification;

/// Header of `plan.csv` and `plan_dense.csv`: time, the six states and the three thrusts.
pub const TRAJECTORY_HEADER: &str = "t_s,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,tu_n,tv_n,tr_nm";

/// Columns of a plan's row in `summary.csv`, in order.
pub const PLAN_COLUMNS: [&str; 18] = [
    "scenario",
    "objective",
    "guess",
    "formulation",
    "nodes",
    "segments",
    "warm_start",
    "warm_start_nodes",
    "status",
    "iterations",
    "solve_time_s",
    "tf_s",
    "cost",
    "energy",
    "mean_tu_n",
    "min_clearance_nodes_m",
    "min_clearance_path_m",
    "max_violation",
];

/// Columns of `summary.csv` of `auv run` and `auv paper`: [`PLAN_COLUMNS`] then the
/// tracker's [`SUMMARY_COLUMNS`].
pub fn run_columns() -> Vec<&'static str> {
    PLAN_COLUMNS
        .iter()
        .chain(SUMMARY_COLUMNS.iter())
        .copied()
        .collect()
}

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

/// The values of [`PLAN_COLUMNS`] for a plan.
pub fn plan_values(plan: &Plan) -> Vec<String> {
    vec![
        plan.scenario.clone(),
        plan.objective.clone(),
        plan.guess.clone(),
        plan.formulation.as_str().to_string(),
        plan.nodes.to_string(),
        plan.segments.to_string(),
        plan.warm_start.as_str().to_string(),
        plan.warm_start
            .nodes()
            .map_or(String::new(), |n| n.to_string()),
        plan.status.as_str().to_string(),
        plan.iterations.to_string(),
        cell(plan.solve_time_s),
        cell(plan.tf_s),
        cell(plan.cost),
        cell(plan.energy),
        cell(plan.mean_tu_n),
        cell(plan.min_clearance_nodes_m),
        cell(plan.min_clearance_path_m),
        cell(plan.max_violation),
    ]
}

/// The values of the run columns for a plan and one tracking run, or with empty metrics
/// (only the mode named) when the plan was not tracked.
pub fn run_values(plan: &Plan, mode: tracker::Mode, metrics: Option<&TrackMetrics>) -> Vec<String> {
    let mut row = plan_values(plan);
    match metrics {
        Some(m) => row.extend(m.summary_values()),
        None => {
            row.push(mode.as_str().to_string());
            row.extend(std::iter::repeat_n(
                String::new(),
                SUMMARY_COLUMNS.len() - 1,
            ));
        }
    }
    row
}

/// Columns of `certificates.csv`: per plan, what [`sim::certify()`] finds on the continuous
/// path, with the scenario's hull (`hull_*`) and for the path itself, a point vehicle
/// (`path_*`). `hull_contact` and `path_cuts_obstacle` are `yes` or `no`; the contact time
/// and obstacle are empty without contact.
pub const CERTIFICATE_COLUMNS: [&str; 13] = [
    "scenario",
    "objective",
    "guess",
    "formulation",
    "samples",
    "hull_contact",
    "hull_first_contact_s",
    "hull_first_contact_obstacle",
    "hull_min_clearance_m",
    "hull_min_obstacle",
    "path_cuts_obstacle",
    "path_min_clearance_m",
    "path_min_obstacle",
];

/// The values of [`CERTIFICATE_COLUMNS`].
pub fn certificate_values(plan: &Plan, c: &Certification) -> Vec<String> {
    let yes_no = |b: bool| if b { "yes" } else { "no" }.to_string();
    let contact = c.hull.first_contact;
    let hull_min = c.hull.min_clearance;
    let point_min = c.point.min_clearance;
    vec![
        plan.scenario.clone(),
        plan.objective.clone(),
        plan.guess.clone(),
        plan.formulation.as_str().to_string(),
        c.samples.to_string(),
        yes_no(!c.hull_clear()),
        contact.map(|e| cell(e.time_s)).unwrap_or_default(),
        contact.map(|e| e.obstacle.to_string()).unwrap_or_default(),
        hull_min.map(|m| cell(m.clearance_m)).unwrap_or_default(),
        hull_min.map(|m| m.obstacle.to_string()).unwrap_or_default(),
        yes_no(c.path_cuts_obstacle()),
        point_min.map(|m| cell(m.clearance_m)).unwrap_or_default(),
        point_min
            .map(|m| m.obstacle.to_string())
            .unwrap_or_default(),
    ]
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

/// A trajectory as CSV with [`TRAJECTORY_HEADER`].
pub fn trajectory_csv(tr: &Trajectory) -> String {
    let mut s = String::with_capacity(64 * (tr.len() + 1));
    s.push_str(TRAJECTORY_HEADER);
    s.push('\n');
    for k in 0..tr.len() {
        let x = &tr.states[k];
        let u = &tr.controls[k];
        // writing to a String cannot fail
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{}",
            tr.t_s[k], x[0], x[1], x[2], x[3], x[4], x[5], u[0], u[1], u[2]
        );
    }
    s
}

/// A table as CSV (quoted where a cell needs it, e.g. a guess file name with a comma).
///
/// # Errors
/// Only if a row's length differs from the header's (a bug).
pub fn table_csv<S: AsRef<str>>(header: &[&str], rows: &[Vec<S>]) -> io::Result<Vec<u8>> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header)?;
    for r in rows {
        if r.len() != header.len() {
            return Err(io::Error::other(format!(
                "summary row has {} cells for {} columns",
                r.len(),
                header.len()
            )));
        }
        w.write_record(r.iter().map(|c| c.as_ref()))?;
    }
    w.into_inner().map_err(|e| io::Error::other(e.to_string()))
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
    let rows: [(&str, String); 11] = [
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
    ];
    let _ = writeln!(
        s,
        "{} / {}: guess {}, formulation {}, {} nodes in {} segment{}",
        plan.scenario,
        plan.objective,
        plan.guess,
        plan.formulation.as_str(),
        plan.nodes,
        plan.segments,
        if plan.segments == 1 { "" } else { "s" }
    );
    for (label, value) in rows {
        let _ = writeln!(s, "  {:<18}{value}", format!("{label}:"));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trajectory_csv_round_trips_numbers() {
        let tr = Trajectory {
            t_s: vec![0.0, 0.1],
            states: vec![[1.0, 2.0, 0.5, 0.25, -0.125, 1e-17], [3.0; 6]],
            controls: vec![[74.0, -53.0, 0.1 + 0.2], [0.0; 3]],
        };
        let text = trajectory_csv(&tr);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], TRAJECTORY_HEADER);
        assert_eq!(lines.len(), 3);
        let cells: Vec<f64> = lines[1]
            .split(',')
            .map(|c| c.parse().expect("a number"))
            .collect();
        let want: [f64; 10] = [
            0.0,
            1.0,
            2.0,
            0.5,
            0.25,
            -0.125,
            1e-17,
            74.0,
            -53.0,
            0.1 + 0.2,
        ];
        assert_eq!(cells.len(), want.len());
        for (g, w) in cells.iter().zip(want) {
            assert_eq!(g.to_bits(), w.to_bits());
        }
    }

    #[test]
    fn tables_quote_awkward_cells_and_check_lengths() {
        let out = table_csv(&["a", "b"], &[vec!["x,y", "1"]]).expect("valid table");
        assert_eq!(String::from_utf8(out).expect("utf-8"), "a,b\n\"x,y\",1\n");
        assert!(table_csv(&["a", "b"], &[vec!["1"]]).is_err());
    }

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
        assert_eq!(
            run_columns().len(),
            PLAN_COLUMNS.len() + SUMMARY_COLUMNS.len()
        );
        assert_eq!(run_columns()[PLAN_COLUMNS.len()], "tracker");
    }
}
