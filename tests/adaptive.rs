//! `auv run --mesh adaptive --mesh-tol`: the joint plan of the paper scenario refined to a
//! tighter tolerance replays open loop closer to its goal (docs/NUMERICS.md, "Adaptive mesh
//! refinement", has the table from 1e-2 to 1e-6), and a bad tolerance is refused.

use crate::{assert_no_panic, auv, num, outcome, read_csv, scratch_dir};

/// The open-loop row of `auv run` on the paper scenario's joint plan at `tol`: (nodes,
/// max_ode_error, mesh_rounds, open-loop terminal position error in m).
fn open_loop(tol: &str) -> (f64, f64, f64, f64) {
    let dir = scratch_dir(&format!("adaptive-{tol}"));
    let out = dir.join("run");
    let args = [
        "run",
        "scenarios/paper.toml",
        "--objective",
        "joint",
        "--starts",
        "1",
        "--mesh",
        "adaptive",
        "--mesh-tol",
        tol,
        "--out",
        out.to_str().expect("utf-8 path"),
    ];
    let (code, stdout, stderr) = outcome(&auv(&args));
    assert_no_panic(&stdout, &stderr);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let (_, rows) = read_csv(&out.join("summary.csv"));
    let row = rows
        .iter()
        .find(|r| r["tracker"] == "open-loop")
        .expect("an open-loop row");
    (
        num(row, "nodes"),
        num(row, "max_ode_error"),
        num(row, "mesh_rounds"),
        num(row, "terminal_pos_err_m"),
    )
}

#[test]
fn a_tighter_mesh_tolerance_replays_closer_to_the_goal_open_loop() {
    let (n3, e3, r3, d3) = open_loop("1e-3");
    let (n5, e5, r5, d5) = open_loop("1e-5");
    // 1e-3: the fixed mesh meets it already (7.4e-4 on 50 points); 1e-5 takes re-solves
    assert!(e3 <= 1e-3 && e5 <= 1e-5, "{e3} {e5}");
    assert!(
        r3 == 0.0 && r5 >= 1.0 && n5 > n3,
        "rounds {r3} {r5}, nodes {n3} {n5}"
    );
    // measured 1.2e-3 m and 2.0e-5 m
    assert!(
        d5 < d3 / 10.0,
        "open-loop terminal error {d3} m at 1e-3, {d5} m at 1e-5"
    );
}

#[test]
fn a_mesh_tolerance_out_of_range_is_refused() {
    for bad in ["0", "0.5", "-1e-6", "nan", "tight"] {
        let (code, stdout, stderr) =
            outcome(&auv(&["plan", "scenarios/paper.toml", "--mesh-tol", bad]));
        assert_no_panic(&stdout, &stderr);
        assert_eq!(code, Some(2), "{bad}: {stderr}");
        assert!(stderr.contains("--mesh-tol"), "{bad}: {stderr}");
    }
}
