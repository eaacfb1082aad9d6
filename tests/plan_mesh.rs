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

#[test]
fn guess_out_writes_start_nodes_goal_and_reads_back_as_a_guess() {
    let dir = scratch_dir("plan-guess-out");
    let guess = dir.join("guess.csv");
    for (segments, label) in [("2", "two segments"), ("1", "one segment")] {
        let (code, stdout, stderr) = outcome(&auv(&[
            "plan",
            "scenarios/paper.toml",
            "--objective",
            "min-time",
            "--guess",
            "spline",
            "--nodes",
            "10",
            "--segments",
            segments,
            "--coarse-nodes",
            "0",
            "--formulation",
            "paper",
            "--guess-out",
            &path_str(&guess),
            "--out",
            &path_str(&dir.join("out")),
        ]));
        assert_no_panic(&stdout, &stderr);
        assert_eq!(code, Some(0), "{label}: {stdout}{stderr}");
        assert!(
            stdout.contains(&format!("10 nodes in {segments} segment")),
            "{label}: {stdout}"
        );
        assert_eq!(first_line(&guess), TRAJECTORY_HEADER, "{label}");
        let (_, rows) = read_csv(&guess);
        assert_eq!(rows.len(), 10 + 2, "{label}: start, 10 LG points, goal");
        let (first, last) = (&rows[0], &rows[rows.len() - 1]);
        assert!(num(first, "t_s").abs() < 1e-12, "{label}: {first:?}");
        for (k, c) in STATE_COLUMNS.iter().enumerate() {
            assert!(
                (num(first, c) - START[k]).abs() < 1e-12,
                "{label}: {c} {first:?}"
            );
            assert!(
                (num(last, c) - GOAL[k]).abs() < 1e-12,
                "{label}: {c} {last:?}"
            );
        }
        let t: Vec<f64> = rows.iter().map(|r| num(r, "t_s")).collect();
        assert!(t.windows(2).all(|w| w[1] > w[0]), "{label}: times {t:?}");
    }
    // the file is a valid guess; in one segment, for min time (cost scaled by tf alone), it
    // is exactly the spline guess's start point: the same solve, bit for bit
    let (code, stdout, stderr) = outcome(&auv(&[
        "plan",
        "scenarios/paper.toml",
        "--objective",
        "min-time",
        "--guess",
        &path_str(&guess),
        "--nodes",
        "10",
        "--segments",
        "1",
        "--formulation",
        "paper",
        "--out",
        &path_str(&dir.join("out2")),
    ]));
    assert_no_panic(&stdout, &stderr);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(stdout.contains("guess guess.csv"), "{stdout}");
    let (_, spline) = read_csv(&dir.join("out/summary.csv"));
    let (_, file) = read_csv(&dir.join("out2/summary.csv"));
    for c in ["status", "iterations", "tf_s", "cost"] {
        assert_eq!(spline[0][c], file[0][c], "{c}");
    }
}

#[test]
fn segments_that_do_not_divide_the_nodes_are_invalid_input() {
    let dir = scratch_dir("plan-segments");
    let guess = dir.join("guess.csv");
    let out = dir.join("out");
    for extra in [
        Vec::new(),
        vec!["--guess-out".to_string(), path_str(&guess)],
    ] {
        let mut args = vec![
            "plan",
            "scenarios/paper.toml",
            "--nodes",
            "50",
            "--segments",
            "7",
            "--out",
        ];
        let o = path_str(&out);
        args.push(&o);
        args.extend(extra.iter().map(String::as_str));
        let (code, stdout, stderr) = outcome(&auv(&args));
        assert_no_panic(&stdout, &stderr);
        assert_eq!(code, Some(2), "auv {args:?}: {stdout}{stderr}");
        assert!(stderr.contains("segments"), "auv {args:?}: {stderr}");
        assert!(!out.exists() && !guess.exists(), "auv {args:?} wrote files");
    }
    // --coarse-nodes outside 0 | 3..=400
    let (code, _, stderr) = outcome(&auv(&[
        "plan",
        "scenarios/paper.toml",
        "--coarse-nodes",
        "2",
        "--out",
        &path_str(&out),
    ]));
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("--coarse-nodes"), "{stderr}");
}
