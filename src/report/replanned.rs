//! `replanned.csv`: the trajectories the replanning loop flew, the plan and every accepted
//! replan's, as thin paths for the viewer's playback (`auv run --tracker replan`).

use std::io;

use model::Trajectory;

use crate::table::{self, Column};

/// Spacing of the samples written per trajectory, s: thin lines need no more.
pub const SPACING_S: f64 = 0.5;

/// One sample of one flown trajectory.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row {
    /// 0 for the first plan, k for the k-th accepted replan.
    pub replan: usize,
    /// When it began to be flown (its first time), s.
    pub t_from_s: f64,
    /// The sample's time on the plan's clock, s.
    pub t_s: f64,
    /// Position, m.
    pub x_m: f64,
    /// Position, m.
    pub y_m: f64,
}

/// The columns of `replanned.csv`.
pub const COLUMNS: [Column<Row>; 5] = [
    Column {
        name: "replan",
        unit: "",
        doc: "0 for the first plan, k for the k-th replan whose trajectory was flown",
        cell: |r| r.replan.to_string(),
    },
    Column {
        name: "t_from_s",
        unit: "s",
        doc: "when it began to be flown: its fix's time (0 for the plan)",
        cell: |r| r.t_from_s.to_string(),
    },
    Column {
        name: "t_s",
        unit: "s",
        doc: "time of the sample on the plan's clock",
        cell: |r| r.t_s.to_string(),
    },
    Column {
        name: "x_m",
        unit: "m",
        doc: "planned position east",
        cell: |r| r.x_m.to_string(),
    },
    Column {
        name: "y_m",
        unit: "m",
        doc: "planned position north",
        cell: |r| r.y_m.to_string(),
    },
];

/// The rows of `trajectories` (the plan, then each accepted replan's), sampled every
/// [`SPACING_S`] and at each one's end.
pub fn rows(trajectories: &[Trajectory]) -> Vec<Row> {
    let mut out = Vec::new();
    for (k, traj) in trajectories.iter().enumerate() {
        if traj.is_empty() {
            continue;
        }
        let (t0, t1) = (traj.t_start_s(), traj.t_end_s());
        let n = ((t1 - t0) / SPACING_S).ceil().max(1.0) as usize;
        for i in 0..=n {
            let t = if i == n {
                t1
            } else {
                t0 + i as f64 * SPACING_S
            };
            let (x, _) = traj.sample(t);
            out.push(Row {
                replan: k,
                t_from_s: t0,
                t_s: t,
                x_m: x[0],
                y_m: x[1],
            });
        }
    }
    out
}

/// `replanned.csv` of a run.
///
/// # Errors
/// Only if the CSV writer fails (an internal error).
pub fn csv(trajectories: &[Trajectory]) -> io::Result<Vec<u8>> {
    table::csv(&COLUMNS, rows(trajectories).iter())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(t0: f64, t1: f64) -> Trajectory {
        let mut tr = Trajectory::default();
        for k in 0..=10 {
            let t = t0 + (t1 - t0) * k as f64 / 10.0;
            tr.t_s.push(t);
            tr.states.push([t, 2.0 * t, 0.0, 0.0, 0.0, 0.0]);
            tr.controls.push([0.0; 3]);
        }
        tr
    }

    #[test]
    fn every_trajectory_is_sampled_to_its_end_under_its_own_index() {
        let rows = rows(&[line(0.0, 2.2), line(1.0, 1.2)]);
        let first: Vec<_> = rows.iter().filter(|r| r.replan == 0).collect();
        let t: Vec<f64> = first.iter().map(|r| r.t_s).collect();
        assert_eq!(t, [0.0, 0.5, 1.0, 1.5, 2.0, 2.2]);
        assert!(
            first
                .iter()
                .all(|r| r.t_from_s.to_bits() == 0 && (r.y_m - 2.0 * r.x_m).abs() < 1e-12)
        );
        let second: Vec<_> = rows.iter().filter(|r| r.replan == 1).collect();
        assert_eq!(
            second.len(),
            2,
            "a piece shorter than the spacing: its ends"
        );
        assert!((second[1].t_s - 1.2).abs() < 1e-15);
        assert_eq!(second[0].t_from_s.to_bits(), 1f64.to_bits());
        let text = String::from_utf8(csv(&[line(0.0, 0.4)]).expect("csv")).expect("utf-8");
        assert_eq!(text.lines().next(), Some("replan,t_from_s,t_s,x_m,y_m"));
        assert_eq!(text.lines().count(), 3);
    }
}
