//! `replans.csv`: one row per replan of the replanning loop (`auv run --tracker replan`).

use std::io;

use guidance::ReplanRecord;

use super::cell;
use crate::table::{self, Column};

/// The columns of `replans.csv`.
pub fn columns<'a>() -> [Column<&'a ReplanRecord>; 9] {
    [
        Column {
            name: "t_s",
            unit: "s",
            doc: "time of the navigation fix the replan started from, on the plan's clock",
            cell: |r| r.t_s.to_string(),
        },
        Column {
            name: "status",
            unit: "",
            doc: "`ok` when its trajectory was flown; else what ended it: a planner status \
                  (`max_iterations`, `time_limit`, `unsafe`, ...), `invalid` (no sub-problem \
                  from the fix, e.g. a fix within the hull circumradius of an obstacle), \
                  `refused` (the certifier found contact), `tracker` or `late` (the run ended \
                  before `guidance.latency_s` had passed)",
            cell: |r| r.status.clone(),
        },
        Column {
            name: "solve_time_s",
            unit: "s",
            doc: "wall time of the replan",
            cell: |r| r.solve_time_s.to_string(),
        },
        Column {
            name: "iterations",
            unit: "",
            doc: "solver iterations of the replan",
            cell: |r| r.iterations.to_string(),
        },
        Column {
            name: "tf_s",
            unit: "s",
            doc: "duration of the replanned part, to the goal or to the window's end (empty \
                  when the replan failed)",
            cell: |r| cell(r.tf_s),
        },
        Column {
            name: "t_end_s",
            unit: "s",
            doc: "final time of the reference in force after the replan",
            cell: |r| r.t_end_s.to_string(),
        },
        Column {
            name: "current_east_mps",
            unit: "m/s",
            doc: "east part of the current the replan planned in beyond the scenario's known \
                  water: the loop's estimate (`guidance.estimate_current`), 0 without one",
            cell: |r| r.current_mps[0].to_string(),
        },
        Column {
            name: "current_north_mps",
            unit: "m/s",
            doc: "its north part",
            cell: |r| r.current_mps[1].to_string(),
        },
        Column {
            name: "reason",
            unit: "",
            doc: "why it failed, in words (empty when flown)",
            cell: |r| r.reason.clone(),
        },
    ]
}

/// `replans.csv` of a run.
///
/// # Errors
/// Only if the CSV writer fails (an internal error).
pub fn csv(replans: &[ReplanRecord]) -> io::Result<Vec<u8>> {
    table::csv(&columns(), replans.iter())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_replan_has_an_empty_duration_and_its_reason() {
        let ok = ReplanRecord {
            t_s: 2.0,
            status: "ok".into(),
            reason: String::new(),
            solve_time_s: 0.03,
            iterations: 21,
            tf_s: 51.5,
            t_end_s: 53.5,
            current_mps: [0.125, -0.5],
        };
        let failed = ReplanRecord {
            t_s: 4.0,
            status: "max_iterations".into(),
            reason: "the replan at t = 4 s ended max_iterations".into(),
            tf_s: f64::NAN,
            ..ok.clone()
        };
        let text = String::from_utf8(csv(&[ok, failed]).expect("csv")).expect("utf-8");
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], table::header(&columns()));
        assert_eq!(lines[1], "2,ok,0.03,21,51.5,53.5,0.125,-0.5,");
        assert_eq!(
            lines[2],
            "4,max_iterations,0.03,21,,53.5,0.125,-0.5,the replan at t = 4 s ended \
             max_iterations"
        );
    }
}
