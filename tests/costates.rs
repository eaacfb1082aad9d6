//! `auv plan` writes `costates.csv` (one row per LG point, the times of plan.csv's inner
//! rows) and the Hamiltonian's check: the paper scenario's joint plan has H near −w1 = −1 at
//! every node, and the thrust minimizes H (the gap is the solver's residual).

use crate::{assert_no_panic, auv, num, outcome, read_csv, scratch_dir};

#[test]
fn plan_writes_costates_at_the_lg_points_with_the_hamiltonian_check() {
    let dir = scratch_dir("costates");
    let out = dir.join("plan");
    let (code, stdout, stderr) = outcome(&auv(&[
        "plan",
        "scenarios/paper.toml",
        "--objective",
        "joint",
        "--starts",
        "1",
        "--out",
        out.to_str().expect("utf-8 path"),
    ]));
    assert_no_panic(&stdout, &stderr);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert!(
        stdout.contains("Hamiltonian:      mean -1.0000"),
        "{stdout}"
    );
    let (header, rows) = read_csv(&out.join("costates.csv"));
    assert_eq!(
        header.join(","),
        "t_s,lambda_x,lambda_y,lambda_psi,lambda_u,lambda_v,lambda_r,hamiltonian,sigma_tu,\
         sigma_tv,sigma_tr,min_principle_gap"
    );
    let (_, plan) = read_csv(&out.join("plan.csv"));
    let (_, summary) = read_csv(&out.join("summary.csv"));
    let s = &summary[0];
    assert_eq!(rows.len().to_string(), s["nodes"]);
    assert_eq!(rows.len() + 2, plan.len(), "start, the LG points, goal");
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (r, p) in rows.iter().zip(&plan[1..]) {
        assert_eq!(r["t_s"], p["t_s"]);
        let h = num(r, "hamiltonian");
        // H = −w1 = −1 up to the jumps at the obstacle contacts (a few per cent)
        assert!((h + 1.0).abs() < 0.1, "H {h} at t = {}", r["t_s"]);
        assert!(num(r, "min_principle_gap") >= 0.0);
        (lo, hi) = (lo.min(h), hi.max(h));
    }
    // the spread column is (max − min) / |mean H| of the same values, mean H = −1
    let spread = num(s, "hamiltonian_spread");
    assert!(
        ((hi - lo) - spread).abs() < 1e-6 * spread.max(1.0),
        "{spread} vs {}",
        hi - lo
    );
    assert!(
        num(s, "min_principle_gap") < 1e-6,
        "{}",
        s["min_principle_gap"]
    );
}
