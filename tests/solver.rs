//! `planner.solver` and `--solver`: which NLP solver plans, on `auv plan`, `auv run` and
//! `auv bench`. The interior-point solver is not built yet: every command asked to use it
//! fails cleanly (exit 2, the error says so, nothing written). Each plan is the paper
//! scenario at 10 nodes in the paper formulation (well under a second).

use std::path::Path;

use crate::{assert_no_panic, auv, is_success, outcome, paper_variant, read_csv, scratch_dir};

/// What a plan with the interior-point solver ends with while it is not built.
///
/// FLIP when the IPM lands: the tests below that use it then expect a plan (exit 0 or 3,
/// `solver` column `ipm`) instead of this error.
const IPM_NOT_BUILT: &str = "invalid solver: the interior-point solver is not built yet";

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

/// Runs `auv` and checks that it failed as the interior-point solver does today.
fn assert_ipm_not_built(args: &[&str], out: &Path) {
    let (code, stdout, stderr) = outcome(&auv(args));
    assert_no_panic(&stdout, &stderr);
    assert_eq!(code, Some(2), "auv {args:?}:\n{stdout}{stderr}");
    assert!(
        stderr.contains(&format!(
            "error: planning scenario \"paper\", objective \"min-time\": {IPM_NOT_BUILT}"
        )),
        "auv {args:?}: stderr lacks the solver's error:\n{stderr}"
    );
    assert!(!out.exists(), "auv {args:?} wrote {}", out.display());
    // nor left a staged directory next to it
    let parent = out.parent().expect("a parent");
    let left: Vec<String> = std::fs::read_dir(parent)
        .expect("list the scratch directory")
        .map(|e| {
            e.expect("an entry")
                .file_name()
                .to_string_lossy()
                .into_owned()
        })
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "auv {args:?} left {left:?}");
}

#[test]
fn the_interior_point_solver_is_not_built_yet_and_fails_cleanly() {
    let dir = scratch_dir("solver-ipm");
    let sc = scenario(&dir, None);
    let out = dir.join("out");
    let o = path_str(&out);
    let plan = ["plan", &sc, "--objective", "min-time", "--out", &o];
    assert_ipm_not_built(&[&plan[..], &["--solver", "ipm"]].concat(), &out);
    let run = ["run", &sc, "--objective", "min-time", "--out", &o];
    assert_ipm_not_built(&[&run[..], &["--solver", "ipm"]].concat(), &out);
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
    assert_ipm_not_built(&[&bench[..], &["--solver", "ipm"]].concat(), &out);
    // the scenario's planner.solver, without the flag
    let ipm = scenario(&dir, Some("ipm"));
    assert_ipm_not_built(
        &["plan", &ipm, "--objective", "min-time", "--out", &o],
        &out,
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
