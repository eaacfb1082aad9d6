//! `auv paper`: end to end into a scratch directory, every promised file, and the report's
//! contents against the written summary. Expensive: six plans (three cases, two
//! formulations) and twelve simulated runs.

use std::collections::HashMap;
use std::path::Path;

use crate::{
    PLAN_CASE_FILES, RUN_SUMMARY_HEADER, TRACK_CASE_FILES, assert_no_panic, auv, first_line,
    is_success, num, outcome, read_csv, scratch_dir,
};

fn non_empty_file(p: &Path) -> bool {
    std::fs::metadata(p).is_ok_and(|m| m.is_file() && m.len() > 0)
}

#[test]
fn paper_runs_end_to_end_and_writes_every_promised_file() {
    let dir = scratch_dir("paper");
    let out = dir.join("report");
    let o = out.to_string_lossy().into_owned();
    let started = std::time::Instant::now();
    let (code, stdout, stderr) = outcome(&auv(&["paper", "--out", &o]));
    eprintln!(
        "auv paper took {:.1} s\n{stdout}{stderr}",
        started.elapsed().as_secs_f64()
    );
    assert_no_panic(&stdout, &stderr);
    assert!(code == Some(0) || code == Some(3), "{stderr}");
    let (_, rows) = read_csv(&out.join("summary.csv"));
    let converged = |formulation: &str, case: &str| {
        let (objective, guess) = match case {
            "s1-min-time-spline" => ("min-time", "spline"),
            "s2-min-time-linear" => ("min-time", "linear"),
            _ => ("joint", "spline"),
        };
        rows.iter().any(|r| {
            r["formulation"] == formulation
                && r["objective"] == objective
                && r["guess"] == guess
                && is_success(&r["status"])
        })
    };
    let mut missing = Vec::new();
    let mut need = |p: &Path| {
        if !non_empty_file(p) {
            missing.push(p.display().to_string());
        }
    };
    for f in ["paper.md", "summary.csv", "certificates.csv"] {
        need(&out.join(f));
    }
    let cases = [
        "s1-min-time-spline",
        "s2-min-time-linear",
        "s3-joint-spline",
    ];
    for formulation in ["paper", "safe"] {
        for case in cases {
            let d = out.join(formulation).join(case);
            // a plan that did not converge is not tracked: no track_*.csv
            if converged(formulation, case) {
                for f in TRACK_CASE_FILES {
                    need(&d.join(f));
                }
            }
            for f in PLAN_CASE_FILES {
                need(&d.join(f));
            }
        }
        // the portfolio of each objective: its starts and their figure
        for objective in ["min-time", "joint"] {
            let d = out.join(formulation).join(format!("portfolio-{objective}"));
            for f in ["starts.csv", "starts.png", "starts.svg"] {
                need(&d.join(f));
            }
        }
        for stem in [
            "trajectories",
            "fig3a-mean-thrust",
            "fig3b-mean-speed",
            "fig5-thrust-s1-s3",
        ] {
            for ext in ["png", "svg"] {
                need(
                    &out.join("figures")
                        .join(format!("{formulation}-{stem}.{ext}")),
                );
            }
        }
    }
    assert!(
        missing.is_empty(),
        "missing or empty:\n  {}",
        missing.join("\n  ")
    );
    // nothing staged is left next to the report
    let entries: Vec<_> = std::fs::read_dir(&dir).expect("list").collect();
    assert_eq!(entries.len(), 1, "{entries:?}");

    assert_eq!(first_line(&out.join("summary.csv")), RUN_SUMMARY_HEADER);
    assert_eq!(
        rows.len(),
        21,
        "3 cases × 2 formulations × 2 trackers, then 3 disturbed cases × 3 trackers"
    );
    let (_, certs) = read_csv(&out.join("certificates.csv"));
    assert_eq!(certs.len(), 9);
    // the disturbed cases: the replanning loop arrives where open loop misses
    let disturbed: Vec<_> = rows
        .iter()
        .filter(|r| r["scenario"] == "paper-disturbed")
        .collect();
    assert_eq!(disturbed.len(), 9);
    for r in disturbed.iter().filter(|r| is_success(&r["status"])) {
        match r["tracker"].as_str() {
            "replan" => {
                assert!(num(r, "terminal_pos_err_m") < 0.1, "{r:?}");
                assert_eq!(r["collisions"], "0", "{r:?}");
                assert!(num(r, "replans") > 0.0);
            }
            "open-loop" => assert!(num(r, "terminal_pos_err_m") > 1.0, "{r:?}"),
            _ => {}
        }
    }
    for case in [
        "s1-min-time-spline",
        "s2-min-time-linear",
        "s3-joint-spline",
    ] {
        let d = out.join("disturbed").join(case);
        for f in ["track_replan.csv", "replans.csv", "replans.png"] {
            assert!(non_empty_file(&d.join(f)), "{}/{f}", d.display());
        }
    }
    let md = std::fs::read_to_string(out.join("paper.md")).expect("paper.md");
    // the paper's and IPOPT's numbers, with their sources
    let mut needles: Vec<String> = vec![
        auv::paper::PAPER.title.into(),
        auv::paper::PAPER.published_in.into(),
        auv::paper::IPOPT_SETUP.source.into(),
        auv::paper::BEST_KNOWN_MIN_TIME.tf_s.to_string(),
    ];
    for c in auv::paper::cases() {
        needles.extend(
            [c.published.tf_s, c.published.solve_time_s, c.ipopt.tf_s].map(|v| v.to_string()),
        );
        needles.extend(c.published.mean_tu_n.map(|v| v.to_string()));
    }
    for needle in &needles {
        assert!(md.contains(needle.as_str()), "paper.md lacks {needle:?}");
    }
    assert!(
        !md.contains("shared/"),
        "paper.md cites a path outside the repository"
    );
    // our numbers, as the summary has them
    for r in rows.iter().filter(|r| r["tracker"] == "pd") {
        let tf = format!("{:.3}", num(r, "tf_s"));
        assert!(md.contains(&tf), "paper.md lacks tf {tf} of {r:?}");
        let tu = format!("{:.2}", num(r, "mean_tu_n"));
        assert!(md.contains(&tu), "paper.md lacks mean Tu {tu} of {r:?}");
        if is_success(&r["status"]) {
            let e = format!("{:.4}", num(r, "terminal_pos_err_m"));
            assert!(
                md.contains(&e),
                "paper.md lacks the PD terminal error {e} of {r:?}"
            );
        }
    }
    // the portfolio's table: per formulation and objective its winner's J, never above the
    // single starts' of the same objective; the price of safety from those J
    let portfolio = md
        .split("## The best plan: a multistart portfolio")
        .nth(1)
        .and_then(|s| s.split("### The price of safety").next())
        .expect("a portfolio section");
    let table_rows: Vec<&str> = portfolio
        .lines()
        .filter(|l| l.starts_with("| min-time |") || l.starts_with("| joint |"))
        .collect();
    assert_eq!(table_rows.len(), 4, "{portfolio}");
    for l in &table_rows {
        let cells: Vec<&str> = l.split('|').map(str::trim).collect();
        let best: f64 = cells[4].parse().expect("the portfolio's J");
        for single in cells[3].split(", ") {
            let j: f64 = single
                .split(' ')
                .next()
                .and_then(|v| v.parse().ok())
                .expect("a single start's J");
            assert!(best <= j, "{l}");
        }
    }
    assert!(md.contains("### The price of safety"), "{md}");
    // the certifier's findings are in the report: as many "path cuts" yes as certificates say
    let cuts = certs
        .iter()
        .filter(|c| c["path_cuts_obstacle"] == "yes")
        .count();
    let contact = certs.iter().filter(|c| c["hull_contact"] == "yes").count();
    let section = md
        .split("## Certification")
        .nth(1)
        .and_then(|s| s.split("## Tracking").next())
        .expect("a certification section");
    assert_eq!(
        section.matches("**yes**").count(),
        cuts + contact,
        "{section}"
    );
    // the paper's formulation reserves nothing for the hull: a converged plan's hull touches
    // an obstacle (an unconverged iterate may lie anywhere)
    let case_converged = |c: &HashMap<String, String>| {
        rows.iter().any(|r| {
            r["formulation"] == c["formulation"]
                && r["objective"] == c["objective"]
                && r["guess"] == c["guess"]
                && is_success(&r["status"])
        })
    };
    for c in certs
        .iter()
        .filter(|c| c["formulation"] == "paper" && case_converged(c))
    {
        assert_eq!(c["hull_contact"], "yes", "{c:?}");
    }
    let _ = std::fs::remove_dir_all(&dir);
    // the joint plans converge (issue 3); a minimum-time plan that does not (issue 3's
    // linear-guess case is not met yet) is reported with its status, and the exit code says so
    let failed: Vec<&HashMap<String, String>> = rows
        .iter()
        .filter(|r| r["tracker"] == "pd" && !is_success(&r["status"]))
        .collect();
    for r in &failed {
        assert_ne!(r["objective"], "joint", "joint did not converge: {r:?}");
        assert!(
            md.contains(r["status"].as_str()),
            "paper.md does not report the status {} of {r:?}",
            r["status"]
        );
    }
    assert_eq!(
        code,
        Some(if failed.is_empty() { 0 } else { 3 }),
        "{stderr}"
    );
}

#[test]
fn paper_refuses_a_non_empty_out_dir() {
    let dir = scratch_dir("paper-exists");
    std::fs::write(dir.join("x"), "old").expect("write");
    let o = dir.to_string_lossy().into_owned();
    let (code, stdout, stderr) = outcome(&auv(&["paper", "--out", &o]));
    assert_no_panic(&stdout, &stderr);
    assert_eq!(code, Some(2), "{stdout}{stderr}");
    assert!(stderr.contains("--force"), "{stderr}");
    assert_eq!(std::fs::read_to_string(dir.join("x")).expect("kept"), "old");
    let _ = std::fs::remove_dir_all(&dir);
}
