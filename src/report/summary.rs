//! `summary.csv`: one row per plan (`auv plan`), or per plan and tracker mode (`auv run`,
//! `auv paper`).
//!
//! `auv plan`'s file has the [`plan_columns`]; `auv run`'s and `auv paper`'s have them
//! followed by the [`tracker_columns`] ([`run_columns`]). The plan's numbers are written
//! with [`cell`] (empty when they do not exist, e.g. a clearance without obstacles), the
//! tracker's with Rust's shortest round-trip formatting.

use std::io;

use planner::Plan;
use planner::multistart::Portfolio;
use tracker::{Mode, TrackMetrics};

use super::cell;
use crate::pipeline::{CaseResult, Guided};
use crate::table::{self, Column};

/// One row of `summary.csv`: a plan and, in `auv run` and `auv paper`, one tracker mode and
/// its run.
#[derive(Debug, Clone, Copy)]
pub struct SummaryRow<'a> {
    /// The plan.
    pub plan: &'a Plan,
    /// The portfolio it was chosen from.
    pub portfolio: &'a Portfolio,
    /// The tracker mode of the row; `None` in `auv plan`'s summary (no tracker columns).
    pub mode: Option<Mode>,
    /// The metrics of the run; `None` when the plan was not tracked (its tracker columns are
    /// empty but for the mode).
    pub metrics: Option<&'a TrackMetrics>,
    /// What the replanning loop did, on the row of [`Mode::Replan`].
    pub guided: Option<&'a Guided>,
}

impl<'a> SummaryRow<'a> {
    /// The row of `auv plan`'s summary.
    pub fn plan(plan: &'a Plan, portfolio: &'a Portfolio) -> Self {
        Self {
            plan,
            portfolio,
            mode: None,
            metrics: None,
            guided: None,
        }
    }

    /// The rows of a case in `auv run`'s summary: one per mode it asked for
    /// ([`CaseResult::modes`]).
    pub fn tracked(case: &'a CaseResult) -> impl Iterator<Item = Self> + 'a {
        case.modes.iter().map(move |&mode| Self {
            plan: &case.plan,
            portfolio: &case.portfolio,
            mode: Some(mode),
            metrics: case.track(mode).map(|t| &t.metrics),
            guided: case.guided.as_ref().filter(|_| mode == Mode::Replan),
        })
    }

    /// A number of the replanning loop, or an empty cell on the other rows.
    fn replan(&self, f: fn(&Guided) -> String) -> String {
        self.guided.map(f).unwrap_or_default()
    }

    /// A tracker metric, or an empty cell when the plan was not tracked.
    fn metric(&self, f: fn(&TrackMetrics) -> String) -> String {
        self.metrics.map(f).unwrap_or_default()
    }
}

/// The columns of a plan, the whole of `auv plan`'s summary: its settings, how the
/// portfolio chose it, its outcome.
pub fn plan_columns<'a>() -> Vec<Column<SummaryRow<'a>>> {
    let mut v = settings_columns().to_vec();
    v.extend(portfolio_columns());
    v.extend(outcome_columns());
    v
}

/// The plan's settings: scenario, objective, guess, formulation, solver, mesh, warm start.
fn settings_columns<'a>() -> [Column<SummaryRow<'a>>; 9] {
    [
        Column {
            name: "scenario",
            unit: "",
            doc: "scenario name (its `name` key)",
            cell: |r| r.plan.scenario.clone(),
        },
        Column {
            name: "objective",
            unit: "",
            doc: "objective name",
            cell: |r| r.plan.objective.clone(),
        },
        Column {
            name: "guess",
            unit: "",
            doc: "initial guess: `linear`, `spline`, a guess file, or `linear->spline` when \
                  the plan from the linear guess was replaced by one from the spline guess",
            cell: |r| r.plan.guess.clone(),
        },
        Column {
            name: "formulation",
            unit: "",
            doc: "obstacle formulation: `safe` (hull kept clear on the continuous path) or \
                  `paper` (point vehicle, obstacles at the nodes only)",
            cell: |r| r.plan.formulation.as_str().to_string(),
        },
        Column {
            name: "solver",
            unit: "",
            doc: "NLP solver of every solve of the plan: `sqp` (sequential quadratic \
                  programming) or `ipm` (interior point); `--solver`, else the scenario's \
                  `planner.solver`",
            cell: |r| r.plan.solver.as_str().to_string(),
        },
        Column {
            name: "nodes",
            unit: "",
            doc: "Legendre-Gauss points N of the transcription",
            cell: |r| r.plan.nodes.to_string(),
        },
        Column {
            name: "segments",
            unit: "",
            doc: "LG segments K of the mesh the plan used",
            cell: |r| r.plan.segments.to_string(),
        },
        Column {
            name: "warm_start",
            unit: "",
            doc: "what the solve on the plan's own mesh started from: `none` (the initial \
                  guess), `coarse` (the coarse solve), `mesh_sequence` (the plan on fewer \
                  points) or `refinement` (adaptive mesh: the plan on the mesh before)",
            cell: |r| r.plan.warm_start.as_str().to_string(),
        },
        Column {
            name: "warm_start_nodes",
            unit: "",
            doc: "LG points of that earlier stage (empty for `none`)",
            cell: |r| {
                r.plan
                    .warm_start
                    .nodes()
                    .map_or(String::new(), |n| n.to_string())
            },
        },
    ]
}

/// How the multistart portfolio chose the plan.
fn portfolio_columns<'a>() -> [Column<SummaryRow<'a>>; 3] {
    [
        Column {
            name: "starts",
            unit: "",
            doc: "starts of the multistart portfolio the plan was chosen from (1: a single \
                  plan); each is a row of `starts.csv`",
            cell: |r| r.portfolio.runs.len().to_string(),
        },
        Column {
            name: "winner",
            unit: "",
            doc: "the start whose plan won (its label in `starts.csv`); empty when no start \
                  succeeded (the row is then the first start's plan)",
            cell: |r| r.portfolio.winner_label().unwrap_or_default().to_string(),
        },
        Column {
            name: "portfolio_time_s",
            unit: "s",
            doc: "wall time of the whole portfolio, every start (`solve_time_s` is the \
                  reported plan's own)",
            cell: |r| cell(r.portfolio.wall_time_s),
        },
    ]
}

/// The plan's outcome: status, work, tf, J, energy, clearances, violation.
fn outcome_columns<'a>() -> [Column<SummaryRow<'a>>; 14] {
    [
        Column {
            name: "status",
            unit: "",
            doc: "`converged`, `acceptable`, `max_iterations`, `max_time`, `infeasible`, \
                  `qp_failed`, `numerical_error` or `unsafe` (path not proved clear)",
            cell: |r| r.plan.status.as_str().to_string(),
        },
        Column {
            name: "iterations",
            unit: "",
            doc: "solver iterations of every solve of the plan, the earlier stage's included",
            cell: |r| r.plan.iterations.to_string(),
        },
        Column {
            name: "solve_time_s",
            unit: "s",
            doc: "wall time of the whole plan",
            cell: |r| cell(r.plan.solve_time_s),
        },
        Column {
            name: "tf_s",
            unit: "s",
            doc: "final time tf",
            cell: |r| cell(r.plan.tf_s),
        },
        Column {
            name: "cost",
            unit: "",
            doc: "objective J = w1·tf + w2·energy",
            cell: |r| cell(r.plan.cost),
        },
        Column {
            name: "energy",
            unit: "N²·s",
            doc: "thrust energy ∫(Tu² + Tv² + Tr²) dt (Gauss quadrature)",
            cell: |r| cell(r.plan.energy),
        },
        Column {
            name: "mean_tu_n",
            unit: "N",
            doc: "mean surge thrust Tu over the LG points",
            cell: |r| cell(r.plan.mean_tu_n),
        },
        Column {
            name: "min_clearance_nodes_m",
            unit: "m",
            doc: "smallest clearance at the nodes: distance to the obstacles minus the hull \
                  circumradius (`safe`) or of the point vehicle (`paper`); empty without \
                  obstacles",
            cell: |r| cell(r.plan.min_clearance_nodes_m),
        },
        Column {
            name: "min_clearance_path_m",
            unit: "m",
            doc: "the same over the continuous path",
            cell: |r| cell(r.plan.min_clearance_path_m),
        },
        Column {
            name: "max_violation",
            unit: "",
            doc: "largest constraint violation of the NLP (scaled: state defects over the \
                  state's bound magnitude; the obstacle function is dimensionless)",
            cell: |r| cell(r.plan.max_violation),
        },
        Column {
            name: "max_ode_error",
            unit: "",
            doc: "largest relative ODE residual of the continuous solution over the segments \
                  (GPOPS-II's error estimate)",
            cell: |r| cell(r.plan.max_ode_error),
        },
        Column {
            name: "hamiltonian_spread",
            unit: "",
            doc: "(max H − min H) / abs(mean H) of the Hamiltonian over the LG points, from the \
                  costates the multipliers give (constant for the continuous optimum; it \
                  jumps where an obstacle constraint is active at a node, docs/NUMERICS.md)",
            cell: |r| cell(r.plan.hamiltonian_spread()),
        },
        Column {
            name: "min_principle_gap",
            unit: "",
            doc: "the largest H(u) − min over the thrust box of H, relative to the scale of H: \
                  0 when the thrust minimizes the Hamiltonian at every LG point",
            cell: |r| cell(r.plan.min_principle_gap()),
        },
        Column {
            name: "mesh_rounds",
            unit: "",
            doc: "adaptive mesh (`planner.mesh`, `--mesh`): re-solves on refined meshes; 0 for                   a fixed mesh (`nodes` and `segments` are the final mesh's)",
            cell: |r| {
                r.plan
                    .refinement
                    .as_ref()
                    .map_or(0, planner::Refinement::resolves)
                    .to_string()
            },
        },
    ]
}

/// The columns of one tracked run, after the [`plan_columns`] in `auv run`'s summary.
pub fn tracker_columns<'a>() -> [Column<SummaryRow<'a>>; 13] {
    [
        Column {
            name: "tracker",
            unit: "",
            doc: "tracker mode: `open-loop` (planned thrust only), `pd` (with the PD \
                  corrector) or `replan` (the replanning loop, `auv run --tracker`); named on \
                  the rows of a plan that was not tracked too",
            cell: |r| r.mode.map(Mode::as_str).unwrap_or_default().to_string(),
        },
        Column {
            name: "terminal_pos_err_m",
            unit: "m",
            doc: "position error at the end of the run (after settling, where the tracker \
                  settles; else at tf)",
            cell: |r| r.metric(|m| m.terminal().pos_err_m.to_string()),
        },
        Column {
            name: "terminal_heading_err_rad",
            unit: "rad",
            doc: "heading error, at the same time",
            cell: |r| r.metric(|m| m.terminal().heading_err_rad.to_string()),
        },
        Column {
            name: "rms_cross_track_m",
            unit: "m",
            doc: "RMS distance to the planned path over [0, tf]",
            cell: |r| r.metric(|m| m.rms_cross_track_m.to_string()),
        },
        Column {
            name: "max_cross_track_m",
            unit: "m",
            doc: "largest distance to the planned path over [0, tf]",
            cell: |r| r.metric(|m| m.max_cross_track_m.to_string()),
        },
        Column {
            name: "min_clearance_sim_m",
            unit: "m",
            doc: "smallest hull clearance in the simulation, over every obstacle (empty \
                  without obstacles)",
            cell: |r| {
                r.metric(|m| {
                    m.min_clearance_overall_m()
                        .map(|c| c.to_string())
                        .unwrap_or_default()
                })
            },
        },
        Column {
            name: "collisions",
            unit: "",
            doc: "contacts the simulation recorded",
            cell: |r| r.metric(|m| m.n_collisions().to_string()),
        },
        Column {
            name: "energy_used",
            unit: "N²·s",
            doc: "thrust energy applied over the whole run",
            cell: |r| r.metric(|m| m.energy_used.to_string()),
        },
        Column {
            name: "arrival_time_s",
            unit: "s",
            doc: "time from which the vehicle stays within 0.1 m and 0.05 rad of the goal pose \
                  to the end of the run (empty: it is not there at the end)",
            cell: |r| r.metric(|m| m.arrival_t_s.map(|t| t.to_string()).unwrap_or_default()),
        },
        Column {
            name: "replans",
            unit: "",
            doc: "replans of the replanning loop (empty on the other trackers' rows)",
            cell: |r| r.replan(|g| g.replans.len().to_string()),
        },
        Column {
            name: "replan_failures",
            unit: "",
            doc: "replans that gave no flown trajectory (the vehicle kept the plan in force)",
            cell: |r| r.replan(|g| g.failures().to_string()),
        },
        Column {
            name: "replan_solve_median_s",
            unit: "s",
            doc: "median wall time of a replan (empty without replans)",
            cell: |r| {
                r.replan(|g| {
                    g.solve_time_median_max_s()
                        .map(|(m, _)| m.to_string())
                        .unwrap_or_default()
                })
            },
        },
        Column {
            name: "replan_solve_max_s",
            unit: "s",
            doc: "largest wall time of a replan (empty without replans)",
            cell: |r| {
                r.replan(|g| {
                    g.solve_time_median_max_s()
                        .map(|(_, m)| m.to_string())
                        .unwrap_or_default()
                })
            },
        },
    ]
}

/// The columns of `auv run`'s and `auv paper`'s summary: [`plan_columns`] then
/// [`tracker_columns`].
pub fn run_columns<'a>() -> Vec<Column<SummaryRow<'a>>> {
    let mut v = plan_columns();
    v.extend(tracker_columns());
    v
}

/// `auv plan`'s `summary.csv`: one row.
///
/// # Errors
/// Only if the CSV writer fails (an internal error).
pub fn plan_csv(plan: &Plan, portfolio: &Portfolio) -> io::Result<Vec<u8>> {
    table::csv(&plan_columns(), [SummaryRow::plan(plan, portfolio)])
}

/// `auv run`'s and `auv paper`'s `summary.csv`: one row per case and tracker mode.
///
/// # Errors
/// Only if the CSV writer fails (an internal error).
pub fn run_csv(results: &[CaseResult]) -> io::Result<Vec<u8>> {
    table::csv(&run_columns(), results.iter().flat_map(SummaryRow::tracked))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tracker_columns_are_the_runs_metrics() {
        let case = crate::pipeline::tests::small_case();
        for row in SummaryRow::tracked(case) {
            let m = row.metrics.expect("the small case is tracked");
            let cells = table::cells(&tracker_columns(), &row);
            let term = m.terminal();
            let expect = [
                m.mode.as_str().to_string(),
                term.pos_err_m.to_string(),
                term.heading_err_rad.to_string(),
                m.rms_cross_track_m.to_string(),
                m.max_cross_track_m.to_string(),
                m.min_clearance_overall_m()
                    .map_or(String::new(), |c| c.to_string()),
                m.n_collisions().to_string(),
                m.energy_used.to_string(),
                m.arrival_t_s.map(|t| t.to_string()).unwrap_or_default(),
                String::new(),
                String::new(),
                String::new(),
                String::new(),
            ];
            assert_eq!(cells, expect, "{:?}", row.mode);
        }
    }

    #[test]
    fn an_untracked_plan_names_the_mode_and_leaves_the_metrics_empty() {
        let mut case = crate::pipeline::tests::small_case().clone();
        case.tracks.clear();
        let rows: Vec<SummaryRow> = SummaryRow::tracked(&case).collect();
        assert_eq!(rows.len(), Mode::ALL.len());
        for (row, mode) in rows.iter().zip(Mode::ALL) {
            let cells = table::cells(&tracker_columns(), row);
            assert_eq!(cells[0], mode.as_str());
            assert!(cells[1..].iter().all(String::is_empty), "{cells:?}");
        }
        let text =
            String::from_utf8(run_csv(std::slice::from_ref(&case)).expect("csv")).expect("utf-8");
        assert_eq!(text.lines().count(), 1 + Mode::ALL.len());
        assert_eq!(
            text.lines().next(),
            Some(table::header(&run_columns()).as_str())
        );
    }
}
