//! `bench.csv`: one row per configuration.
//!
//! The configuration's columns come first, then the times over its runs, then the
//! measurements of its representative run (the run of median time; see
//! [`Row::representative`]). A row without any plan (every run a planner error) has empty
//! measurement cells. Numbers are written with [`cell`].

use std::io;

use super::running::Measured;
use super::stats::Row;
use crate::report::cell;
use crate::table::{self, Column};

/// A cell of the representative run, empty without one.
fn rep(row: &Row, f: fn(&Measured) -> String) -> String {
    row.representative().map(f).unwrap_or_default()
}

/// One of (median, min, max) of the wall times, empty without a plan.
fn time(row: &Row, k: usize) -> String {
    row.times_s()
        .map(|t| cell([t.0, t.1, t.2][k]))
        .unwrap_or_default()
}

/// Part `k` of the representative run's time split ([`super::TimeSplit::parts`]).
fn split(row: &Row, k: usize) -> String {
    row.representative()
        .map(|m| cell(m.split().parts()[k]))
        .unwrap_or_default()
}

/// The columns of `bench.csv`.
pub const COLUMNS: [Column<Row>; 32] = [
    Column {
        name: "sweep",
        unit: "",
        doc: "`nodes` (the base scenario at several N) or `obstacles` (generated scenarios)",
        cell: |r| r.case.sweep.as_str().to_string(),
    },
    Column {
        name: "scenario",
        unit: "",
        doc: "scenario name (`random<count>-seed<seed>` for a generated one)",
        cell: |r| r.case.scenario.name.clone(),
    },
    Column {
        name: "obstacles",
        unit: "",
        doc: "obstacles of the scenario",
        cell: |r| r.case.scenario.obstacles.len().to_string(),
    },
    Column {
        name: "nodes",
        unit: "",
        doc: "LG points N",
        cell: |r| r.case.nodes.to_string(),
    },
    Column {
        name: "segments",
        unit: "",
        doc: "LG segments K the representative run used",
        cell: |r| rep(r, |m| m.segments.to_string()),
    },
    Column {
        name: "objective",
        unit: "",
        doc: "objective name",
        cell: |r| r.case.objective.clone(),
    },
    Column {
        name: "guess",
        unit: "",
        doc: "initial guess, `linear` or `spline`",
        cell: |r| r.case.guess.as_str().to_string(),
    },
    Column {
        name: "formulation",
        unit: "",
        doc: "obstacle formulation, `paper` or `safe`",
        cell: |r| r.case.formulation.as_str().to_string(),
    },
    Column {
        name: "solver",
        unit: "",
        doc: "NLP solver of every plan of the run, `sqp` or `ipm` (`--solver`, else the base \
              scenario's `planner.solver`)",
        cell: |r| r.case.solver.as_str().to_string(),
    },
    Column {
        name: "runs",
        unit: "",
        doc: "plans of the configuration (`--repeats`)",
        cell: |r| r.outcomes.len().to_string(),
    },
    Column {
        name: "failed",
        unit: "",
        doc: "runs that did not succeed (status not `converged` or `acceptable`, or a planner \
              error)",
        cell: |r| r.failed().to_string(),
    },
    Column {
        name: "status",
        unit: "",
        doc: "the runs' status, or `status:count` pairs joined by `;` when they differ \
              (`error` for a planner error)",
        cell: Row::status_csv,
    },
    Column {
        name: "solve_time_median_s",
        unit: "s",
        doc: "median wall time of the plans (the mean of the two middle ones for an even count)",
        cell: |r| time(r, 0),
    },
    Column {
        name: "solve_time_min_s",
        unit: "s",
        doc: "shortest wall time",
        cell: |r| time(r, 1),
    },
    Column {
        name: "solve_time_max_s",
        unit: "s",
        doc: "longest wall time",
        cell: |r| time(r, 2),
    },
    Column {
        name: "sqp_iterations",
        unit: "",
        doc: "SQP iterations of the whole plan (coarse solve, mesh sequence and every round \
              included)",
        cell: |r| rep(r, |m| m.iterations.to_string()),
    },
    Column {
        name: "last_solve_sqp_iterations",
        unit: "",
        doc: "SQP iterations of the last SQP solve (the plan's own mesh), to which the \
              counters below belong",
        cell: |r| rep(r, |m| m.stats.n_iter.to_string()),
    },
    Column {
        name: "qp_solves",
        unit: "",
        doc: "QP solves (elastic and second-order-correction ones included)",
        cell: |r| rep(r, |m| m.stats.n_qp.to_string()),
    },
    Column {
        name: "qp_ip_iterations",
        unit: "",
        doc: "Clarabel interior-point iterations over all QPs",
        cell: |r| rep(r, |m| m.stats.n_qp_iter.to_string()),
    },
    Column {
        name: "qp_by_active_set",
        unit: "",
        doc: "QPs answered by the active-set shortcut (one KKT solve verified at Clarabel's \
              tolerances)",
        cell: |r| rep(r, |m| m.stats.n_qp_active_set.to_string()),
    },
    Column {
        name: "active_set_factorizations",
        unit: "",
        doc: "KKT factorizations of the shortcut, successful or not",
        cell: |r| rep(r, |m| m.stats.n_kkt_factorizations.to_string()),
    },
    Column {
        name: "active_set_updates",
        unit: "",
        doc: "passes of the shortcut solved by a low-rank update of its last factorization",
        cell: |r| rep(r, |m| m.stats.n_kkt_updates.to_string()),
    },
    Column {
        name: "pd_tests",
        unit: "",
        doc: "positive-definiteness tests of the QP's Hessian P in the shift search (one sparse \
              Cholesky factorization each, passed or not)",
        cell: |r| rep(r, |m| m.stats.n_pd_tests.to_string()),
    },
    Column {
        name: "deriv_time_s",
        unit: "s",
        doc: "derivatives, Hessian convexification and its positive-definiteness tests",
        cell: |r| split(r, 0),
    },
    Column {
        name: "qp_setup_time_s",
        unit: "s",
        doc: "QP assembly and Clarabel setup/update (interior-point solver: KKT assembly)",
        cell: |r| split(r, 1),
    },
    Column {
        name: "qp_solve_time_s",
        unit: "s",
        doc: "Clarabel's interior-point iterations (interior-point solver: the KKT \
              factorizations and solves)",
        cell: |r| split(r, 2),
    },
    Column {
        name: "kkt_factor_time_s",
        unit: "s",
        doc: "interior-point solver: the part of qp_solve_time_s in numeric KKT \
              factorizations (0 for the SQP)",
        cell: |r| rep(r, |m| cell(m.stats.kkt_factor_time_s)),
    },
    Column {
        name: "line_search_time_s",
        unit: "s",
        doc: "the line search's own work (its second-order-correction QPs are under QP setup \
              and solve)",
        cell: |r| split(r, 3),
    },
    Column {
        name: "other_sqp_time_s",
        unit: "s",
        doc: "the rest of the last SQP solve (KKT tests, filter, workspace, bookkeeping)",
        cell: |r| split(r, 4),
    },
    Column {
        name: "outside_sqp_time_s",
        unit: "s",
        doc: "the plan's time outside its last SQP solve: guess, coarse solve or \
              intermediate plan, earlier rounds, transcription, clearance check; the six \
              parts add up to the plan's wall time",
        cell: |r| split(r, 5),
    },
    Column {
        name: "tf_s",
        unit: "s",
        doc: "final time tf",
        cell: |r| rep(r, |m| cell(m.tf_s)),
    },
    Column {
        name: "cost",
        unit: "",
        doc: "objective J = w1·tf + w2·energy (J = tf for minimum time)",
        cell: |r| rep(r, |m| cell(m.cost)),
    },
];

/// `bench.csv` of the rows.
///
/// # Errors
/// Only if the CSV writer fails (an internal error).
pub fn csv(rows: &[Row]) -> io::Result<Vec<u8>> {
    table::csv(&COLUMNS, rows)
}

#[cfg(test)]
mod tests {
    use super::super::Outcome;
    use super::super::test_util::{measured, one_case};
    use super::*;

    #[test]
    fn a_row_is_its_configuration_times_and_representative_run() {
        let row = Row {
            case: one_case(),
            outcomes: vec![
                measured("converged", true, 3.0),
                measured("max_time", false, 9.0),
                measured("converged", true, 1.0),
                Outcome::Error("boom".into()),
            ],
        };
        let none = Row {
            case: one_case(),
            outcomes: vec![Outcome::Error("boom".into())],
        };
        let text = String::from_utf8(csv(&[row, none]).expect("in memory")).expect("utf-8");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], table::header(&COLUMNS));
        let cells: Vec<&str> = lines[1].split(',').collect();
        let get = |name: &str| {
            let k = COLUMNS.iter().position(|c| c.name == name).expect(name);
            cells[k]
        };
        assert_eq!(cells.len(), COLUMNS.len());
        assert_eq!(get("status"), "converged:2;max_time:1;error:1");
        assert_eq!(get("runs"), "4");
        assert_eq!(get("failed"), "2");
        assert_eq!(get("solve_time_median_s"), "3");
        assert_eq!(get("solve_time_min_s"), "1");
        // the representative run's: 12 iterations, 10 of them in the last solve
        assert_eq!(get("sqp_iterations"), "12");
        assert_eq!(get("last_solve_sqp_iterations"), "10");
        assert_eq!(get("qp_solve_time_s"), "1.5");
        // no plan at all: the configuration only, the measurements empty
        let cells: Vec<&str> = lines[2].split(',').collect();
        assert_eq!(cells.len(), COLUMNS.len());
        assert_eq!(cells[COLUMNS.len() - 1], "");
        assert_eq!(cells[0], "nodes");
    }
}
