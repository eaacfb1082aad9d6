//! `auv plan --segments / --coarse-nodes / --guess-out`: the initial guess written at the
//! nodes, read back as a guess, and a segment count that does not divide the nodes.

use std::path::Path;

use crate::{
    TRAJECTORY_HEADER, assert_no_panic, auv, first_line, num, outcome, read_csv, scratch_dir,
};

fn path_str(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

/// The paper scenario's start and goal (scenarios/paper.toml).
const START: [f64; 6] = [0.0, 0.0, std::f64::consts::FRAC_PI_3, 0.0, 0.0, 0.0];
const GOAL: [f64; 6] = [25.0, 25.0, std::f64::consts::FRAC_PI_6, 0.0, 0.0, 0.0];
const STATE_COLUMNS: [&str; 6] = ["x_m", "y_m", "psi_rad", "u_mps", "v_mps", "r_radps"];

/// `auv plan scenarios/paper.toml`, min time, paper formulation, `nodes`, and `extra`.
fn plan_paper(nodes: &str, extra: &[&str]) -> (Option<i32>, String, String) {
    let mut args = vec![
        "plan",
        "scenarios/paper.toml",
        "--objective",
        "min-time",
        "--nodes",
        nodes,
        "--formulation",
        "paper",
    ];
    args.extend(extra);
    let (code, stdout, stderr) = outcome(&auv(&args));
    assert_no_panic(&stdout, &stderr);
    (code, stdout, stderr)
}

#[test]
fn guess_out_writes_start_nodes_goal_and_reads_back_as_a_guess() {
    let dir = scratch_dir("plan-guess-out");
    let guess = dir.join("guess.csv");
    let (g, out) = (path_str(&guess), dir.join("out"));
    for segments in ["2", "1"] {
        let (code, stdout, stderr) = plan_paper(
            "10",
            &[
                "--guess",
                "spline",
                "--segments",
                segments,
                "--coarse-nodes",
                "0",
                "--guess-out",
                &g,
                "--out",
                &path_str(&out),
            ],
        );
        assert_eq!(code, Some(0), "K = {segments}: {stdout}{stderr}");
        assert!(
            stdout.contains("nothing solved"),
            "K = {segments}: {stdout}"
        );
        assert!(!out.exists(), "K = {segments}: --guess-out planned anyway");
        assert_eq!(first_line(&guess), TRAJECTORY_HEADER, "K = {segments}");
        let (_, rows) = read_csv(&guess);
        assert_eq!(
            rows.len(),
            10 + 2,
            "K = {segments}: start, 10 LG points, goal"
        );
        let (first, last) = (&rows[0], &rows[rows.len() - 1]);
        assert!(num(first, "t_s").abs() < 1e-12, "K = {segments}: {first:?}");
        for (k, c) in STATE_COLUMNS.iter().enumerate() {
            assert!(
                (num(first, c) - START[k]).abs() < 1e-12,
                "K = {segments}: {c} {first:?}"
            );
            assert!(
                (num(last, c) - GOAL[k]).abs() < 1e-12,
                "K = {segments}: {c} {last:?}"
            );
        }
        let t: Vec<f64> = rows.iter().map(|r| num(r, "t_s")).collect();
        assert!(t.windows(2).all(|w| w[1] > w[0]), "K = {segments}: {t:?}");
    }
    // read back as a guess in one segment, for min time (cost scaled by tf alone), the file
    // is exactly the spline guess's start point: the same solve, bit for bit
    let runs = [
        ("spline", dir.join("spline")),
        (g.as_str(), dir.join("file")),
    ];
    for (guess_arg, o) in &runs {
        let (code, stdout, stderr) = plan_paper(
            "10",
            &[
                "--guess",
                guess_arg,
                "--segments",
                "1",
                "--starts",
                "1",
                "--out",
                &path_str(o),
            ],
        );
        assert_eq!(code, Some(0), "--guess {guess_arg}: {stdout}{stderr}");
    }
    let (_, spline) = read_csv(&runs[0].1.join("summary.csv"));
    let (_, file) = read_csv(&runs[1].1.join("summary.csv"));
    assert_eq!(file[0]["guess"], "guess.csv");
    for c in ["status", "iterations", "tf_s", "cost"] {
        assert_eq!(spline[0][c], file[0][c], "{c}");
    }
}

#[test]
fn segments_of_fewer_than_two_points_are_invalid_input() {
    let dir = scratch_dir("plan-segments");
    let (guess, out) = (dir.join("guess.csv"), dir.join("out"));
    let (g, o) = (path_str(&guess), path_str(&out));
    for extra in [vec![], vec!["--guess-out", g.as_str()]] {
        let mut args = vec!["--segments", "26", "--out", &o];
        args.extend(extra);
        let (code, stdout, stderr) = plan_paper("50", &args);
        assert_eq!(code, Some(2), "auv plan {args:?}: {stdout}{stderr}");
        assert!(stderr.contains("segments"), "auv plan {args:?}: {stderr}");
        assert!(
            !out.exists() && !guess.exists(),
            "auv plan {args:?} wrote files"
        );
    }
    // --coarse-nodes outside 0 | 3..=400
    let (code, _, stderr) = plan_paper("10", &["--coarse-nodes", "2", "--out", &o]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("--coarse-nodes"), "{stderr}");
}
