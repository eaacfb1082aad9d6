//! `planner.solver` and `--solver`: which NLP solver plans, on `auv plan`, `auv run` and
//! `auv bench`: each command plans with the solver asked for, and its CSVs say which. Each
//! plan is the paper scenario at 10 nodes in the paper formulation (well under a second).

use std::path::Path;

use crate::{assert_no_panic, auv, is_success, outcome, paper_variant, read_csv, scratch_dir};

fn path_str(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// The paper scenario at 10 nodes, paper formulation, with `solver` as its
/// `planner.solver` (none: the default), written into `dir`.
fn scenario(dir: &Path, solver: Option<&str>) -> String {
    let mut planner = String::from("[planner]\nformulation = \"paper\"\n");
    if let Some(s) = solver {
        planner.push_str(&format!("solver = \"{s}\"\n"));
    }
    let file = dir.join(format!("paper10-{}.toml", solver.unwrap_or("default")));
    std::fs::write(&file, paper_variant(10, &planner)).expect("write the scenario");
    path_str(&file)
}

/// Runs `auv` and checks that it planned with `solver`: exit 0, every summary.csv row names
/// it and succeeded.
fn assert_planned_by(args: &[&str], out: &Path, solver: &str) {
    let (code, stdout, stderr) = outcome(&auv(args));
    assert_no_panic(&stdout, &stderr);
    assert_eq!(code, Some(0), "auv {args:?}:\n{stdout}{stderr}");
    let summary = if out.join("summary.csv").exists() {
        out.join("summary.csv")
    } else {
        out.join("bench.csv")
    };
    let (header, rows) = read_csv(&summary);
    assert!(header.iter().any(|c| c == "solver"), "{header:?}");
    assert!(!rows.is_empty(), "auv {args:?}: no rows");
    for row in &rows {
        assert_eq!(row["solver"], solver, "auv {args:?}: {row:?}");
        if let Some(status) = row.get("status") {
            assert!(is_success(status), "auv {args:?}: {row:?}");
        }
        // bench.csv: the interior point's factorizations are timed apart
        if let Some(t) = row.get("kkt_factor_time_s") {
            let t: f64 = t.parse().expect("a number");
            assert!(t > 0.0, "auv {args:?}: {row:?}");
        }
    }
    let _ = std::fs::remove_dir_all(out);
}

#[test]
fn the_interior_point_solver_plans_runs_and_benches() {
    let dir = scratch_dir("solver-ipm");
    let sc = scenario(&dir, None);
    let out = dir.join("out");
    let o = path_str(&out);
    let plan = ["plan", &sc, "--objective", "min-time", "--out", &o];
    assert_planned_by(&[&plan[..], &["--solver", "ipm"]].concat(), &out, "ipm");
    let run = ["run", &sc, "--objective", "min-time", "--out", &o];
    assert_planned_by(&[&run[..], &["--solver", "ipm"]].concat(), &out, "ipm");
    let bench = [
        "bench",
        &sc,
        "--quick",
        "--sweeps",
        "nodes",
        "--nodes",
        "10",
        "--objectives",
        "min-time",
        "--guesses",
        "spline",
        "--out",
        &o,
    ];
    assert_planned_by(&[&bench[..], &["--solver", "ipm"]].concat(), &out, "ipm");
    // the scenario's planner.solver, without the flag
    let ipm = scenario(&dir, Some("ipm"));
    assert_planned_by(
        &["plan", &ipm, "--objective", "min-time", "--out", &o],
        &out,
        "ipm",
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_flag_overrides_the_scenarios_solver() {
    let dir = scratch_dir("solver-override");
    // planner.solver = "ipm", --solver sqp: the SQP plans, and summary.csv says so
    let sc = scenario(&dir, Some("ipm"));
    for (command, out) in [("plan", dir.join("plan")), ("run", dir.join("run"))] {
        let o = path_str(&out);
        let args = [
            command,
            &sc,
            "--objective",
            "min-time",
            "--solver",
            "sqp",
            "--out",
            &o,
        ];
        let (code, stdout, stderr) = outcome(&auv(&args));
        assert_no_panic(&stdout, &stderr);
        assert_eq!(code, Some(0), "auv {args:?}:\n{stdout}{stderr}");
        let (header, rows) = read_csv(&out.join("summary.csv"));
        assert!(header.iter().any(|c| c == "solver"), "{header:?}");
        assert!(!rows.is_empty(), "auv {command}: no rows");
        for row in &rows {
            assert_eq!(row["solver"], "sqp", "auv {command}: {row:?}");
            assert!(is_success(&row["status"]), "auv {command}: {row:?}");
        }
    }
    let plan_out = outcome(&auv(&[
        "plan",
        &scenario(&dir, Some("sqp")),
        "--out",
        &path_str(&dir.join("plan-sqp")),
    ]));
    assert_eq!(plan_out.0, Some(0), "{}{}", plan_out.1, plan_out.2);
    assert!(plan_out.1.contains("solver sqp"), "{}", plan_out.1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_bad_solver_flag_is_a_usage_error_naming_the_flag() {
    for command in ["plan", "run", "bench"] {
        let (code, stdout, stderr) = outcome(&auv(&[
            command,
            "scenarios/paper.toml",
            "--solver",
            "newton",
        ]));
        assert_no_panic(&stdout, &stderr);
        assert_eq!(code, Some(2), "auv {command}: {stdout}{stderr}");
        assert!(
            stderr.contains("invalid value 'newton' for '--solver <SOLVER>'")
                && stderr.contains("[possible values: sqp, ipm]"),
            "auv {command}: {stderr}"
        );
    }
}
