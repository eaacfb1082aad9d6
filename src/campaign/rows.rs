//! The rows of `cases.csv`: one per case × objective × guess × tracker, the campaign's own
//! columns ([`case_columns`]) and then those of `auv run`'s `summary.csv`
//! ([`crate::report::summary::run_columns`]).

use std::io;

use tracker::Mode;

use super::case::Case;
use crate::pipeline::CaseResult;
use crate::report::cell;
use crate::report::summary::{self, SummaryRow};
use crate::table::{self, Column};

/// One plan of a case: its result, or the error that stopped it.
#[derive(Debug)]
pub struct PlanOutcome<'a> {
    /// The case.
    pub case: &'a Case,
    /// The objective planned.
    pub objective: &'a str,
    /// The guess planned from (`linear`, `spline`).
    pub guess: &'a str,
    /// The result, or the error (a bug: an internal failure of the pipeline).
    pub result: Result<&'a CaseResult, String>,
}

/// A row: a plan and one tracker mode.
#[derive(Debug, Clone, Copy)]
pub struct CaseRow<'a> {
    /// The plan.
    pub outcome: &'a PlanOutcome<'a>,
    /// The tracker mode of the row.
    pub mode: Mode,
}

impl CaseRow<'_> {
    fn result(&self) -> Option<&CaseResult> {
        self.outcome.result.as_ref().ok().copied()
    }
}

/// The gap of the portfolio's first start (the single plan) to its winner, % of |J| of the
/// winner; `None` for a single start, or when either did not succeed.
pub fn single_gap_pct(r: &CaseResult) -> Option<f64> {
    let p = &r.portfolio;
    if p.runs.len() < 2 {
        return None;
    }
    let best = p.best()?;
    let first = p.runs.first().filter(|s| s.is_candidate())?.plan.as_ref()?;
    Some(100.0 * (first.cost - best.cost) / best.cost.abs().max(1e-12))
}

/// The campaign's columns, before the summary's.
pub fn case_columns<'a>() -> [Column<CaseRow<'a>>; 13] {
    [
        Column {
            name: "case",
            unit: "",
            doc: "case index in the campaign (0-based)",
            cell: |r| r.outcome.case.index.to_string(),
        },
        Column {
            name: "seed",
            unit: "",
            doc: "seed the case was drawn from: the spec's master seed plus the index",
            cell: |r| r.outcome.case.seed.to_string(),
        },
        Column {
            name: "asked_guess",
            unit: "",
            doc: "the guess the spec plans the case from (the portfolio's own start; `guess` \
                  names the winner's)",
            cell: |r| r.outcome.guess.to_string(),
        },
        Column {
            name: "obstacles",
            unit: "",
            doc: "obstacles in the field",
            cell: |r| r.outcome.case.scenario.obstacles.len().to_string(),
        },
        Column {
            name: "width_m",
            unit: "m",
            doc: "width of the area",
            cell: |r| r.outcome.case.scenario.bounds.x[1].to_string(),
        },
        Column {
            name: "height_m",
            unit: "m",
            doc: "height of the area",
            cell: |r| r.outcome.case.scenario.bounds.y[1].to_string(),
        },
        Column {
            name: "current_mps",
            unit: "m/s",
            doc: "speed of the water current in the simulation",
            cell: |r| r.outcome.case.current_mps().to_string(),
        },
        Column {
            name: "current_dir_rad",
            unit: "rad",
            doc: "direction the current flows towards, from east",
            cell: |r| r.outcome.case.current_dir_rad.to_string(),
        },
        Column {
            name: "hydro_scale",
            unit: "",
            doc: "factor on the simulated vehicle's hydrodynamic coefficients (model mismatch)",
            cell: |r| r.outcome.case.scenario.sim.hydro_scale.to_string(),
        },
        Column {
            name: "hull_clear",
            unit: "",
            doc: "the certifier proves the planned path's hull clear of every obstacle",
            cell: |r| {
                r.result()
                    .map(|c| c.certification.hull_clear().to_string())
                    .unwrap_or_default()
            },
        },
        Column {
            name: "single_gap_pct",
            unit: "%",
            doc: "J of the portfolio's first start (the single plan) over the winner's, in % \
                  (empty for one start, or when either failed)",
            cell: |r| {
                r.result()
                    .and_then(single_gap_pct)
                    .map(cell)
                    .unwrap_or_default()
            },
        },
        Column {
            name: "contradiction",
            unit: "",
            doc: "what contradicts a plan reported safe: hull contact on its path, or PD \
                  collisions (empty when nothing does); any makes the campaign exit 4",
            cell: |r| {
                r.result()
                    .and_then(CaseResult::safety_contradiction)
                    .unwrap_or_default()
            },
        },
        Column {
            name: "error",
            unit: "",
            doc: "the internal error that stopped the case's plan (a bug; empty normally)",
            cell: |r| r.outcome.result.as_ref().err().cloned().unwrap_or_default(),
        },
    ]
}

/// The header of `cases.csv`.
pub fn header() -> String {
    format!(
        "{},{}",
        table::header(&case_columns()),
        table::header(&summary::run_columns())
    )
}

/// The cells of a row.
fn cells(row: &CaseRow<'_>) -> Vec<String> {
    let mut v = table::cells(&case_columns(), row);
    match row.result() {
        Some(r) => {
            let s = SummaryRow {
                plan: &r.plan,
                portfolio: &r.portfolio,
                mode: Some(row.mode),
                metrics: r.track(row.mode).map(|t| &t.metrics),
                guided: r.guided.as_ref().filter(|_| row.mode == Mode::Replan),
            };
            v.extend(table::cells(&summary::run_columns(), &s));
        }
        None => {
            // an error: name the plan and leave its numbers empty
            v.extend(summary::run_columns().iter().map(|c| match c.name {
                "scenario" => row.outcome.case.scenario.name.clone(),
                "objective" => row.outcome.objective.to_string(),
                "guess" => row.outcome.guess.to_string(),
                "status" => "error".to_string(),
                "tracker" => row.mode.as_str().to_string(),
                _ => String::new(),
            }));
        }
    }
    v
}

/// The rows of a case's plans (no header), one per outcome × mode.
///
/// # Errors
/// Only if the CSV writer fails (an internal error).
pub fn case_csv(outcomes: &[PlanOutcome<'_>], modes: &[Mode]) -> io::Result<Vec<u8>> {
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    for o in outcomes {
        for &mode in modes {
            w.write_record(cells(&CaseRow { outcome: o, mode }))?;
        }
    }
    w.into_inner().map_err(|e| io::Error::other(e.to_string()))
}
