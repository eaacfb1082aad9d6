//! `starts.csv`: one row per start of a multistart portfolio ([`planner::multistart`]):
//! what it started from, where its plan went, how it ended, and which one won.

use std::io;

use planner::multistart::{Portfolio, StartRun};

use super::cell;
use crate::table::{self, Column};

/// One row: a start and the portfolio it belongs to.
#[derive(Debug, Clone, Copy)]
pub struct StartRow<'a> {
    /// The start's index (0: the plan's own guess).
    pub index: usize,
    /// What became of it.
    pub run: &'a StartRun,
    /// True for the winner.
    pub winner: bool,
}

/// The plan's number `f`, or an empty cell for a skipped start.
fn plan_cell(r: &StartRow<'_>, f: fn(&planner::Plan) -> String) -> String {
    r.run.plan.as_ref().map(f).unwrap_or_default()
}

/// The columns of `starts.csv`.
pub fn columns<'a>() -> [Column<StartRow<'a>>; 12] {
    [
        Column {
            name: "start",
            unit: "",
            doc: "index of the start (0: the plan's own guess, `--guess` or `initial_guess`)",
            cell: |r| r.index.to_string(),
        },
        Column {
            name: "label",
            unit: "",
            doc: "what it started from: `linear`, `spline`, a guess file, or `route-K` (the \
              spline guess along the shortest route of the K-th homotopy class)",
            cell: |r| r.run.start.label.clone(),
        },
        Column {
            name: "guess_class",
            unit: "",
            doc: "the class of the guess's path, one digit per obstacle: 0 passes it on the \
              start-goal line's side, 1 round its far side (empty for the linear guess and a \
              guess file)",
            cell: |r| r.run.start.class.clone().unwrap_or_default(),
        },
        Column {
            name: "plan_class",
            unit: "",
            doc: "the class of the plan's path through its nodes (same digits; `x` where it \
              winds round an obstacle or crosses it); empty when skipped",
            cell: |r| r.run.plan_class.clone().unwrap_or_default(),
        },
        Column {
            name: "status",
            unit: "",
            doc: "the plan's status (as in `summary.csv`), or `skipped` when the budget had \
              passed before it began",
            cell: |r| {
                r.run
                    .plan
                    .as_ref()
                    .map_or("skipped", |p| p.status.as_str())
                    .to_string()
            },
        },
        Column {
            name: "rejected",
            unit: "",
            doc: "why a successful plan did not compete (the certifier found hull contact); \
              empty otherwise",
            cell: |r| r.run.rejected.clone().unwrap_or_default(),
        },
        Column {
            name: "iterations",
            unit: "",
            doc: "solver iterations of every solve of the start's plan",
            cell: |r| plan_cell(r, |p| p.iterations.to_string()),
        },
        Column {
            name: "solve_time_s",
            unit: "s",
            doc: "wall time of the start's plan",
            cell: |r| plan_cell(r, |p| cell(p.solve_time_s)),
        },
        Column {
            name: "tf_s",
            unit: "s",
            doc: "final time tf of the start's plan",
            cell: |r| plan_cell(r, |p| cell(p.tf_s)),
        },
        Column {
            name: "cost",
            unit: "",
            doc: "its J = w1·tf + w2·energy",
            cell: |r| plan_cell(r, |p| cell(p.cost)),
        },
        Column {
            name: "min_clearance_path_m",
            unit: "m",
            doc: "its smallest clearance over the continuous path (as in `summary.csv`)",
            cell: |r| plan_cell(r, |p| cell(p.min_clearance_path_m)),
        },
        Column {
            name: "winner",
            unit: "",
            doc: "`true` for the start whose plan won (the smallest J among the successful, \
              accepted plans; ties to the earlier start)",
            cell: |r| r.winner.to_string(),
        },
    ]
}

/// The rows of a portfolio, in start order.
pub fn rows(p: &Portfolio) -> impl Iterator<Item = StartRow<'_>> {
    p.runs.iter().enumerate().map(|(index, run)| StartRow {
        index,
        run,
        winner: p.winner == Some(index),
    })
}

/// `starts.csv` of a portfolio.
///
/// # Errors
/// Only if the CSV writer fails (an internal error).
pub fn csv(p: &Portfolio) -> io::Result<Vec<u8>> {
    table::csv(&columns(), rows(p))
}
