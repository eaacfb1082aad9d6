//! Reading a finished `auv run --out DIR` back: `DIR/summary.csv` and, per objective,
//! `DIR/<scenario>/<objective>/{plan_dense.csv, track_open-loop.csv, track_pd.csv}` and,
//! after `--tracker replan`, `track_replan.csv` and `replanned.csv` (see
//! [`crate::artifacts`]). Nothing is re-planned.

use std::collections::HashMap;
use std::path::Path;

use anyhow::Context as _;
use model::{Scenario, Trajectory};
use tracker::Mode;

use super::series::{MAX_DRAWN_SAMPLES, Series};
use super::{Case, Origin, Replanned, Summary};
use crate::artifacts;
use crate::error::invalid_input;
use crate::report::trajectory::{self, Sample};
use crate::table::Column;

/// The time, state and thrust columns of `plan_dense.csv`, also the first ten of the
/// tracked-run CSVs.
const TRAJECTORY_COLUMNS: [Column<Sample>; 10] = trajectory::COLUMNS;

/// The clearance column of a tracked run (empty cells without obstacles).
const CLEARANCE_COLUMN: &str = "min_clearance_m";

/// A CSV file as a header and rows of cells.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn read(path: &Path) -> anyhow::Result<Self> {
        let mut r = csv::Reader::from_path(path)
            .with_context(|| format!("{}: cannot read", path.display()))?;
        let header = r
            .headers()
            .with_context(|| format!("{}: no header line", path.display()))?
            .iter()
            .map(str::to_string)
            .collect();
        let mut rows = Vec::new();
        for (k, rec) in r.records().enumerate() {
            let rec = rec.with_context(|| format!("{}: row {}", path.display(), k + 2))?;
            rows.push(rec.iter().map(str::to_string).collect());
        }
        Ok(Self { header, rows })
    }

    fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    fn row_map(&self, row: &[String]) -> HashMap<String, String> {
        self.header
            .iter()
            .cloned()
            .zip(row.iter().cloned())
            .collect()
    }
}

fn number(path: &Path, line: usize, column: &str, cell: &str) -> anyhow::Result<f64> {
    match cell.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(invalid_input(format!(
            "{}: line {line}, column {column}: {cell:?} is not a finite number",
            path.display()
        ))),
    }
}

/// `replanned.csv` ([`crate::report::replanned`]) as paths; none when the file is absent.
///
/// # Errors
/// Invalid input for a missing column, a cell that is not a number, or a `replan` index
/// that goes back.
fn read_replanned(path: &Path) -> anyhow::Result<Vec<Replanned>> {
    use crate::report::replanned::{COLUMNS, Row};
    if !path.is_file() {
        return Ok(Vec::new());
    }
    let table = Table::read(path)?;
    let mut idx = [0usize; 5];
    for (i, c) in COLUMNS.iter().enumerate() {
        idx[i] = table
            .column(c.name)
            .ok_or_else(|| invalid_input(format!("{}: no column {:?}", path.display(), c.name)))?;
    }
    let mut rows = Vec::with_capacity(table.rows.len());
    for (k, row) in table.rows.iter().enumerate() {
        let line = k + 2;
        let cell = |i: usize| row.get(idx[i]).map_or("", String::as_str);
        let v: Vec<f64> = (0..5)
            .map(|i| number(path, line, COLUMNS[i].name, cell(i)))
            .collect::<anyhow::Result<_>>()?;
        let replan = v[0] as usize;
        if v[0] < 0.0 || v[0].fract() != 0.0 || rows.last().is_some_and(|r: &Row| replan < r.replan)
        {
            return Err(invalid_input(format!(
                "{}: line {line}, column replan: {:?} is not a count that never goes back",
                path.display(),
                cell(0)
            )));
        }
        rows.push(Row {
            replan,
            t_from_s: v[1],
            t_s: v[2],
            x_m: v[3],
            y_m: v[4],
        });
    }
    Ok(Replanned::from_rows(&rows))
}

/// A trajectory CSV: the ten trajectory columns and, when present, the clearance column.
///
/// # Errors
/// Invalid input for a missing column, a cell that is not a finite number, or times that
/// do not increase.
pub fn read_series(path: &Path) -> anyhow::Result<(Trajectory, Option<Vec<Option<f64>>>)> {
    let table = Table::read(path)?;
    let mut idx = [0usize; 10];
    for (i, name) in TRAJECTORY_COLUMNS.iter().map(|c| c.name).enumerate() {
        idx[i] = table
            .column(name)
            .ok_or_else(|| invalid_input(format!("{}: no column {name:?}", path.display())))?;
    }
    let clearance_col = table.column(CLEARANCE_COLUMN);
    let mut traj = Trajectory::default();
    let mut clearance = clearance_col.map(|_| Vec::with_capacity(table.rows.len()));
    for (k, row) in table.rows.iter().enumerate() {
        let line = k + 2;
        let cell = |i: usize| -> anyhow::Result<f64> {
            let c = row.get(idx[i]).map(String::as_str).unwrap_or("");
            number(path, line, TRAJECTORY_COLUMNS[i].name, c)
        };
        traj.t_s.push(cell(0)?);
        traj.states
            .push([cell(1)?, cell(2)?, cell(3)?, cell(4)?, cell(5)?, cell(6)?]);
        traj.controls.push([cell(7)?, cell(8)?, cell(9)?]);
        if let (Some(col), Some(out)) = (clearance_col, clearance.as_mut()) {
            let c = row.get(col).map(String::as_str).unwrap_or("");
            out.push(if c.trim().is_empty() {
                None
            } else {
                Some(number(path, line, CLEARANCE_COLUMN, c)?)
            });
        }
    }
    traj.check()
        .map_err(|e| invalid_input(format!("{}: {e}", path.display())))?;
    Ok((traj, clearance))
}

fn opt_number(row: &HashMap<String, String>, key: &str) -> Option<f64> {
    row.get(key)
        .and_then(|c| c.trim().parse::<f64>().ok())
        .filter(|v| v.is_finite())
}

fn mode_named(name: &str) -> Option<Mode> {
    Mode::WITH_REPLAN.into_iter().find(|m| m.as_str() == name)
}

/// The summary of one objective from its rows of `summary.csv` (one per tracker mode).
fn summary_from_rows(rows: &[HashMap<String, String>]) -> Summary {
    let mut s = Summary::default();
    if let Some(r) = rows.first() {
        s.status = r.get("status").cloned().unwrap_or_default();
        s.converged = matches!(s.status.as_str(), "converged" | "acceptable");
        s.iterations = opt_number(r, "iterations").map(|v| v as usize);
        s.solve_time_s = opt_number(r, "solve_time_s");
        s.tf_s = opt_number(r, "tf_s");
        s.cost = opt_number(r, "cost");
        s.energy = opt_number(r, "energy");
        s.min_clearance_m = opt_number(r, "min_clearance_path_m");
    }
    for r in rows {
        let mode = r.get("tracker").and_then(|m| mode_named(m));
        if let (Some(mode), Some(c)) = (mode, opt_number(r, "collisions")) {
            s.collisions.push((mode, c as usize));
        }
    }
    s
}

/// Every objective of `sc` with results under `dir`, in the scenario's order.
///
/// # Errors
/// Invalid input when `dir` has no `summary.csv`, no results for this scenario, or a file
/// that cannot be read as written by `auv run`.
pub fn load(sc: &Scenario, dir: &Path) -> anyhow::Result<Vec<Case>> {
    let summary_path = dir.join("summary.csv");
    if !summary_path.is_file() {
        return Err(invalid_input(format!(
            "--results {}: no summary.csv; expected the output directory of `auv run --out DIR`",
            dir.display()
        )));
    }
    let summary = Table::read(&summary_path)?;
    let rows: Vec<HashMap<String, String>> =
        summary.rows.iter().map(|r| summary.row_map(r)).collect();
    let mine = |obj: &str| -> Vec<HashMap<String, String>> {
        rows.iter()
            .filter(|r| {
                r.get("scenario").is_some_and(|s| *s == sc.name)
                    && r.get("objective").is_some_and(|o| o == obj)
            })
            .cloned()
            .collect()
    };
    let mut cases = Vec::new();
    for obj in &sc.objectives {
        let case_dir = dir.join(&sc.name).join(&obj.name);
        let dense = case_dir.join("plan_dense.csv");
        if !dense.is_file() {
            continue;
        }
        let (traj, _) = read_series(&dense)?;
        let planned = Series::with_hull_clearance(sc, traj).decimated(MAX_DRAWN_SAMPLES);
        let mut tracks = Vec::new();
        for mode in Mode::WITH_REPLAN {
            let path = case_dir.join(artifacts::track_file(mode));
            if !path.is_file() {
                continue;
            }
            let (traj, clearance) = read_series(&path)?;
            let series = match clearance {
                Some(clearance_m) if clearance_m.len() == traj.len() => {
                    Series { traj, clearance_m }
                }
                _ => Series::with_hull_clearance(sc, traj),
            };
            tracks.push((mode, series.decimated(MAX_DRAWN_SAMPLES)));
        }
        let rows = mine(&obj.name);
        let first = rows.first();
        let cell = |k: &str| first.and_then(|r| r.get(k)).cloned().unwrap_or_default();
        let mut summary = summary_from_rows(&rows);
        if rows.is_empty() {
            summary.status = "unknown (no row in summary.csv)".into();
        }
        let replanned = read_replanned(&case_dir.join("replanned.csv"))?;
        cases.push(Case {
            objective: obj.name.clone(),
            guess: cell("guess"),
            formulation: cell("formulation"),
            nodes: first
                .and_then(|r| opt_number(r, "nodes"))
                .map(|v| v as usize),
            planned,
            tracks,
            replanned,
            summary,
            origin: Origin::Results(case_dir),
        });
    }
    if cases.is_empty() {
        let mut others: Vec<&str> = rows
            .iter()
            .filter_map(|r| r.get("scenario").map(String::as_str))
            .collect();
        others.sort_unstable();
        others.dedup();
        return Err(invalid_input(format!(
            "--results {}: no results for scenario {:?} (expected {}/<objective>/plan_dense.csv; \
             summary.csv has scenarios: {}); pass the scenario file those results came from",
            dir.display(),
            sc.name,
            dir.join(&sc.name).display(),
            if others.is_empty() {
                "none".to_string()
            } else {
                others.join(", ")
            }
        )));
    }
    Ok(cases)
}
