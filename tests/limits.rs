//! The input caps that no single file in `scenarios/invalid/` can show: a scenario file
//! over 1 MiB, more than 1000 obstacles, and `--guess` files that are too large or do not
//! reach the goal.

use std::path::Path;

use crate::{assert_no_panic, auv, outcome, paper_variant, scratch_dir};

fn path_str(p: &Path) -> String {
    p.to_string_lossy().into_owned()
}

#[test]
fn a_scenario_file_over_1_mib_is_refused_unread() {
    let dir = scratch_dir("limits-big-file");
    let file = dir.join("big.toml");
    // a valid scenario padded with comments past the cap
    let mut text = paper_variant(10, "");
    while text.len() <= 1 << 20 {
        text.push_str("# padding padding padding padding padding padding padding padding\n");
    }
    std::fs::write(&file, &text).expect("write");
    let f = path_str(&file);
    for args in [
        vec!["check", &f],
        vec!["plan", &f, "--guess-out", "/dev/null"],
    ] {
        let (code, out, err) = outcome(&auv(&args));
        assert_no_panic(&out, &err);
        assert_eq!(code, Some(2), "auv {args:?}: {err}");
        assert!(
            err.contains(&format!(
                "error: {f}: .: the file is larger than 1048576 bytes (1 MiB)"
            )),
            "auv {args:?}: {err}"
        );
    }
    // the same scenario under the cap is fine
    std::fs::write(&file, paper_variant(10, "")).expect("write");
    let (code, _, err) = outcome(&auv(&["check", &f]));
    assert_eq!(code, Some(0), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The paper scenario without its obstacles, plus `n` small circles far from the path.
fn with_obstacles(n: usize) -> String {
    let text = paper_variant(10, "");
    let cut = text.find("[[obstacles]]").expect("paper has obstacles");
    let mut text = text[..cut].to_string();
    for k in 0..n {
        let x = 1.0 + 0.02 * (k % 50) as f64;
        let y = 28.0 + 0.02 * (k / 50) as f64;
        text.push_str(&format!(
            "[[obstacles]]\ncenter = [{x}, {y}]\nradii = [0.001, 0.001]\n"
        ));
    }
    text
}

#[test]
fn more_than_1000_obstacles_are_refused() {
    let dir = scratch_dir("limits-obstacles");
    let file = dir.join("many.toml");
    let f = path_str(&file);
    std::fs::write(&file, with_obstacles(1001)).expect("write");
    let (code, out, err) = outcome(&auv(&["check", &f]));
    assert_no_panic(&out, &err);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!(
            "error: {f}: obstacles: at most 1000 [[obstacles]] entries are allowed, got 1001"
        )),
        "{err}"
    );
    std::fs::write(&file, with_obstacles(1000)).expect("write");
    let (code, _, err) = outcome(&auv(&["check", &f]));
    assert_eq!(code, Some(0), "1000 obstacles are allowed: {err}");
    let _ = std::fs::remove_dir_all(&dir);
}

const HEADER: &str = "t_s,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,tu_n,tv_n,tr_nm";

/// A guess of two rows from the paper's start (0, 0) to `(x, y)`.
fn guess_to(x: f64, y: f64) -> String {
    format!("{HEADER}\n0,0,0,1.0,0,0,0,0,0,0\n60,{x},{y},0.5,0,0,0,0,0,0\n")
}

#[test]
fn a_guess_that_stops_short_of_the_goal_is_refused() {
    let dir = scratch_dir("limits-guess");
    let short = dir.join("short.csv");
    let s = path_str(&short);
    // 21 m short of the goal (25, 25); the tolerance is max(1 m, 5 % of 35.36 m) = 1.768 m
    std::fs::write(&short, guess_to(10.0, 10.0)).expect("write");
    let out_file = path_str(&dir.join("g.csv"));
    let o = path_str(&dir.join("out"));
    let cases: [Vec<&str>; 2] = [
        vec![
            "plan",
            "scenarios/paper.toml",
            "--guess",
            &s,
            "--guess-out",
            &out_file,
        ],
        vec!["run", "scenarios/paper.toml", "--guess", &s, "--out", &o],
    ];
    for args in &cases {
        let (code, out, err) = outcome(&auv(args));
        assert_no_panic(&out, &err);
        assert_eq!(code, Some(2), "auv {args:?}: {err}");
        assert!(
            err.contains(&format!("error: --guess {s}: its last row is at (10, 10)"))
                && err.contains("from the goal (25, 25) of scenarios/paper.toml")
                && err.contains("within 1.768 m"),
            "auv {args:?}: {err}"
        );
    }
    assert!(!dir.join("g.csv").exists() && !dir.join("out").exists());
    // 1.70 m from the goal: inside the tolerance
    let near = dir.join("near.csv");
    std::fs::write(&near, guess_to(23.8, 23.8)).expect("write");
    let n = path_str(&near);
    let (code, _, err) = outcome(&auv(&[
        "plan",
        "scenarios/paper.toml",
        "--guess",
        &n,
        "--guess-out",
        &out_file,
    ]));
    assert_eq!(code, Some(0), "{err}");
    // 1.84 m from the goal: outside
    std::fs::write(&near, guess_to(23.7, 23.7)).expect("write");
    let (code, _, err) = outcome(&auv(&[
        "plan",
        "scenarios/paper.toml",
        "--guess",
        &n,
        "--guess-out",
        &out_file,
    ]));
    assert_eq!(code, Some(2), "{err}");
    // a guess that starts elsewhere is refused the same way
    std::fs::write(
        &near,
        format!("{HEADER}\n0,5,0,1.0,0,0,0,0,0,0\n60,25,25,0.5,0,0,0,0,0,0\n"),
    )
    .expect("write");
    let (code, _, err) = outcome(&auv(&[
        "plan",
        "scenarios/paper.toml",
        "--guess",
        &n,
        "--guess-out",
        &out_file,
    ]));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("its first row is at (5, 0)") && err.contains("start (0, 0)"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_guess_file_over_4_mib_is_refused_unread() {
    let dir = scratch_dir("limits-guess-big");
    let big = dir.join("big.csv");
    let mut text = guess_to(25.0, 25.0);
    while text.len() <= 4 << 20 {
        text.push_str("# padding padding padding padding padding padding padding padding\n");
    }
    std::fs::write(&big, &text).expect("write");
    let b = path_str(&big);
    let out_file = path_str(&dir.join("g.csv"));
    let (code, out, err) = outcome(&auv(&[
        "plan",
        "scenarios/paper.toml",
        "--guess",
        &b,
        "--guess-out",
        &out_file,
    ]));
    assert_no_panic(&out, &err);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains(&format!(
            "error: --guess {b}: the file is {} bytes",
            text.len()
        )) && err.contains("4 MiB"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
