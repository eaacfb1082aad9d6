//! `auv campaign`: a small campaign end to end. The same spec gives the same `cases.csv`
//! (solve times aside) on one or two threads, in three shards merged, and killed and
//! resumed; any case reruns from its exported scenario file with `auv run`; bad specs and
//! options exit 2 naming the field.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use super::{assert_no_panic, auv, outcome, read_csv, repo_path, scratch_dir};

/// Six small cases: one objective, one guess, a two-start portfolio, PD only.
const SPEC: &str = "name = \"tiny\"\nseed = 500\ncases = 6\ntrackers = [\"pd\"]\n\n\
    [field]\nwidth_m = [25.0, 35.0]\nheight_m = [25.0, 35.0]\nobstacles = [2, 6]\n\
    nodes = [12, 18]\n\n\
    [plan]\nobjectives = [\"min-time\"]\nguesses = [\"spline\"]\nstarts = 2\n\n\
    [disturbances]\ncurrent_mps = [0.0, 0.1]\nhydro_scale = [0.9, 1.1]\nnoise_position_m = 0.02\n";

/// The columns that hold wall-clock times: the only ones allowed to differ between runs.
const TIME_COLUMNS: [&str; 2] = ["solve_time_s", "portfolio_time_s"];

fn s(p: &Path) -> String {
    p.display().to_string()
}

/// `cases.csv` of a campaign directory with the time columns blanked.
fn cases_without_times(dir: &Path) -> Vec<Vec<(String, String)>> {
    let (header, rows) = read_csv(&dir.join("cases.csv"));
    rows.into_iter()
        .map(|r| {
            header
                .iter()
                .map(|h| {
                    let v = if TIME_COLUMNS.contains(&h.as_str()) {
                        String::new()
                    } else {
                        r[h].clone()
                    };
                    (h.clone(), v)
                })
                .collect()
        })
        .collect()
}

fn write_spec(dir: &Path, text: &str) -> PathBuf {
    std::fs::create_dir_all(dir).expect("scratch");
    let f = dir.join("spec.toml");
    std::fs::write(&f, text).expect("spec");
    f
}

fn campaign(args: &[&str]) -> (Option<i32>, String, String) {
    let out = auv(&[&["campaign"], args].concat());
    let o = outcome(&out);
    assert_no_panic(&o.1, &o.2);
    o
}

#[test]
fn a_campaign_is_the_same_on_one_or_two_threads_and_in_three_shards_merged() {
    let root = scratch_dir("campaign-same");
    let spec = write_spec(&root, SPEC);
    let one = root.join("one");
    let (code, stdout, stderr) = campaign(&[&s(&spec), "--threads", "1", "--out", &s(&one)]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let reference = cases_without_times(&one);
    assert_eq!(
        reference.len(),
        6,
        "one row per case (one objective, guess, tracker)"
    );
    let cases: Vec<&str> = reference.iter().map(|r| r[0].1.as_str()).collect();
    assert_eq!(cases, ["0", "1", "2", "3", "4", "5"]);
    let md = std::fs::read_to_string(one.join("campaign.md")).expect("campaign.md");
    for want in [
        "## Rates",
        "## Distributions",
        "## Worst cases",
        "--export-case",
    ] {
        assert!(md.contains(want), "campaign.md lacks {want:?}:\n{md}");
    }
    assert!(one.join("figures/solve_time_cdf.png").is_file());
    assert!(one.join("figures/terminal_error_pd_cdf.svg").is_file());
    // the rows say what they are: every case planned, certified, flown
    let (_, rows) = read_csv(&one.join("cases.csv"));
    for r in &rows {
        assert_eq!(r["tracker"], "pd");
        assert_eq!(r["starts"], "2");
        assert!(r["error"].is_empty(), "{r:?}");
        let current: f64 = r["current_mps"].parse().expect("current");
        assert!((0.0..0.1).contains(&current), "{current}");
    }
    let planned = rows
        .iter()
        .filter(|r| matches!(r["status"].as_str(), "converged" | "acceptable"))
        .count();
    assert!(planned >= 5, "{planned} of 6 planned:\n{md}");

    let two = root.join("two");
    let (code, _, stderr) = campaign(&[&s(&spec), "--threads", "2", "--out", &s(&two)]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(
        cases_without_times(&two),
        reference,
        "2 threads differ from 1"
    );

    let mut shards = Vec::new();
    for i in 0..3 {
        let d = root.join(format!("shard-{i}"));
        let (code, stdout, stderr) = campaign(&[
            &s(&spec),
            "--shard",
            &format!("{i}/3"),
            "--threads",
            "1",
            "--out",
            &s(&d),
        ]);
        assert_eq!(code, Some(0), "{stdout}\n{stderr}");
        assert!(!d.join("cases.csv").exists(), "a shard writes no report");
        shards.push(s(&d));
    }
    let merged = root.join("merged");
    // a missing shard is named, and nothing is written
    let (code, _, stderr) = campaign(&["merge", &shards[0], &shards[2], "--out", &s(&merged)]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("2 of 6 cases are not done (cases 1, 4)"),
        "{stderr}"
    );
    assert!(!merged.exists());
    let mut args = vec!["merge"];
    args.extend(shards.iter().map(String::as_str));
    args.extend(["--out", merged.to_str().expect("utf-8")]);
    let (code, stdout, stderr) = campaign(&args);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    assert_eq!(
        cases_without_times(&merged),
        reference,
        "3 shards merged differ"
    );
    assert!(merged.join("campaign.md").is_file());

    // a case reruns from its scenario file with `auv run`, to the same plan
    let (code, toml, stderr) = campaign(&[&s(&spec), "--export-case", "4"]);
    assert_eq!(code, Some(0), "{stderr}");
    let case = root.join("case-4.toml");
    std::fs::write(&case, toml).expect("case file");
    let rerun = root.join("rerun");
    let out = auv(&[
        "run",
        &s(&case),
        "--objective",
        "min-time",
        "--guess",
        "spline",
        "--out",
        &s(&rerun),
    ]);
    let (code, stdout, stderr) = outcome(&out);
    assert!(code == Some(0) || code == Some(3), "{stdout}\n{stderr}");
    let (_, run_rows) = read_csv(&rerun.join("summary.csv"));
    let run_pd = run_rows
        .iter()
        .find(|r| r["tracker"] == "pd")
        .expect("pd row");
    let camp = rows.iter().find(|r| r["case"] == "4").expect("case 4");
    for col in [
        "scenario",
        "status",
        "tf_s",
        "cost",
        "winner",
        "terminal_pos_err_m",
        "collisions",
    ] {
        assert_eq!(run_pd[col], camp[col], "{col}");
    }
}

#[test]
fn a_killed_campaign_resumes_to_the_same_results() {
    let root = scratch_dir("campaign-resume");
    let spec = write_spec(&root, SPEC);
    let whole = root.join("whole");
    let (code, _, stderr) = campaign(&[&s(&spec), "--threads", "1", "--out", &s(&whole)]);
    assert_eq!(code, Some(0), "{stderr}");

    let dir = root.join("killed");
    let mut child = Command::new(env!("CARGO_BIN_EXE_auv"))
        .args(["campaign", &s(&spec), "--threads", "1", "--out", &s(&dir)])
        .current_dir(repo_path("."))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("auv runs");
    let t0 = Instant::now();
    let done = |d: &Path| {
        std::fs::read_dir(d.join("cases"))
            .map(|it| {
                it.filter_map(Result::ok)
                    .filter(|e| !e.file_name().to_string_lossy().starts_with('.'))
                    .count()
            })
            .unwrap_or(0)
    };
    while done(&dir) < 2 && t0.elapsed() < Duration::from_secs(300) {
        if child.try_wait().expect("wait").is_some() {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    let finished = done(&dir);
    assert!(
        (2..6).contains(&finished),
        "{finished} cases done before the kill"
    );
    assert!(!dir.join("cases.csv").exists(), "no report before the end");
    let (code, _, stderr) = campaign(&[&s(&spec), "--threads", "1", "--out", &s(&dir)]);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(
        stderr.contains(&format!("resuming: {finished} of 6 cases already done")),
        "{stderr}"
    );
    assert_eq!(cases_without_times(&dir), cases_without_times(&whole));

    // the directory now holds this campaign: another spec is refused, nothing deleted
    let other = write_spec(&root.join("other"), &SPEC.replace("seed = 500", "seed = 7"));
    let (code, _, stderr) = campaign(&[&s(&other), "--out", &s(&dir)]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(
        stderr.contains("holds a campaign of another spec"),
        "{stderr}"
    );
    assert!(dir.join("cases.csv").is_file());
}

#[test]
fn bad_campaign_input_exits_2_naming_the_field() {
    let root = scratch_dir("campaign-bad");
    for (edit, field) in [
        (
            ("obstacles = [2, 6]", "obstacles = [6, 2]"),
            "field.obstacles",
        ),
        (("cases = 6", "cases = 0"), "cases"),
        (("trackers = [\"pd\"]", "trackers = [\"lqr\"]"), "trackers"),
        (("starts = 2", "starts = -1"), "plan.starts"),
        (
            ("hydro_scale = [0.9, 1.1]", "hydro_scale = [0.0, 1.1]"),
            "disturbances.hydro_scale",
        ),
        (("[field]", "[feld]"), "feld"),
    ] {
        let spec = write_spec(&root.join(field), &SPEC.replace(edit.0, edit.1));
        let (code, stdout, stderr) = campaign(&[&s(&spec), "--out", &s(&root.join("o"))]);
        assert_eq!(code, Some(2), "{field}: {stdout}\n{stderr}");
        assert!(
            stderr.contains(&format!("spec.toml: {field}")),
            "{field}: {stderr}"
        );
        assert!(!root.join("o").exists(), "{field}: output written");
    }
    let spec = write_spec(&root, SPEC);
    for (args, says) in [
        (vec!["--shard", "3/3"], "0 <= I < N"),
        (vec!["--export-case", "6"], "cases 0 to 5"),
        (vec!["--cases", "0"], "--cases"),
    ] {
        let (code, _, stderr) = campaign(&[&[s(&spec).as_str()], &args[..]].concat());
        assert_eq!(code, Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
    }
    // a directory that auv did not write is never used, nor deleted
    let mine = root.join("mine");
    std::fs::create_dir_all(&mine).expect("dir");
    std::fs::write(mine.join("notes.txt"), "keep").expect("file");
    for force in [false, true] {
        let mut args = vec![s(&spec), "--out".into(), s(&mine)];
        if force {
            args.push("--force".into());
        }
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, stderr) = campaign(&args);
        assert_eq!(code, Some(2), "{stderr}");
        assert_eq!(
            std::fs::read_to_string(mine.join("notes.txt")).expect("kept"),
            "keep"
        );
    }
    // merging a directory that is no campaign is refused
    let (code, _, stderr) = campaign(&["merge", &s(&mine), "--out", &s(&root.join("m"))]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("not a campaign directory"), "{stderr}");
}

#[test]
fn the_shipped_specs_are_valid_and_export_their_cases() {
    for spec in super::toml_files("campaigns") {
        let (code, toml, stderr) = campaign(&[&s(&spec), "--export-case", "0"]);
        assert_eq!(code, Some(0), "{}: {stderr}", spec.display());
        assert!(toml.contains("[[obstacles]]"), "{toml}");
    }
}

/// The safety and portfolio campaigns of `tests/` fly the first cases of the shipped
/// `campaigns/fields.toml`: one generator for the product and its tests.
#[test]
fn the_test_campaigns_fields_are_the_shipped_campaigns_cases() {
    let spec = auv::campaign::Spec::from_file(&repo_path("campaigns/fields.toml")).expect("spec");
    for k in 0..50 {
        let case = auv::campaign::draw(&spec, k).expect("case").scenario;
        let field = auv::fields::random_field(k as u64);
        assert_eq!(case.obstacles, field.obstacles, "case {k}");
        assert_eq!(
            (case.start, case.goal),
            (field.start, field.goal),
            "case {k}"
        );
        assert_eq!(
            (case.nodes, &case.bounds),
            (field.nodes, &field.bounds),
            "case {k}"
        );
    }
}

/// The shipped random-field campaign's first twenty cases (80 plans): exit 0, no plan
/// reported safe is contradicted, at least 97 % plan, and the PD runs that end beyond the
/// spec's tolerance (fewer than the five the report lists) are among its worst cases.
#[test]
fn the_shipped_field_campaign_runs_clean_on_twenty_cases() {
    let dir = scratch_dir("campaign-fields-20");
    let spec = repo_path("campaigns/fields.toml");
    let (code, stdout, stderr) = campaign(&[&s(&spec), "--cases", "20", "--out", &s(&dir)]);
    assert_eq!(code, Some(0), "{stdout}\n{stderr}");
    let (_, rows) = read_csv(&dir.join("cases.csv"));
    assert_eq!(rows.len(), 80, "20 cases x 2 objectives x 2 guesses x pd");
    let planned: Vec<_> = rows
        .iter()
        .filter(|r| matches!(r["status"].as_str(), "converged" | "acceptable"))
        .collect();
    assert!(
        planned.len() * 100 >= 97 * rows.len(),
        "{} of 80 planned",
        planned.len()
    );
    for r in &planned {
        assert_eq!(r["hull_clear"], "true", "{r:?}");
        assert!(
            r["contradiction"].is_empty() && r["collisions"] == "0",
            "{r:?}"
        );
    }
    let md = std::fs::read_to_string(dir.join("campaign.md")).expect("campaign.md");
    let far: Vec<_> = planned
        .iter()
        .filter(|r| r["terminal_pos_err_m"].parse::<f64>().expect("error") > 0.1)
        .collect();
    assert!(
        far.len() <= 5,
        "{} PD runs end more than 0.1 m off",
        far.len()
    );
    for r in far {
        assert!(
            md.contains(&format!(
                "case {} {} {}",
                r["case"], r["objective"], r["asked_guess"]
            )),
            "{r:?} is not among the worst cases"
        );
    }
}

/// A campaign whose plan, safe for its model, collides under PD through an unmodelled
/// current (case 2 of the shipped `campaigns/disturbed.toml`, as case 0 of seed 1000002):
/// exit 4, the contradiction in `cases.csv` and among the worst cases of `campaign.md`.
#[test]
fn a_contradicted_safe_plan_makes_the_campaign_exit_4() {
    let root = scratch_dir("campaign-unsafe");
    let shipped =
        std::fs::read_to_string(repo_path("campaigns/disturbed.toml")).expect("disturbed.toml");
    let text = shipped
        .replace("seed = 1000000", "seed = 1000002")
        .replace("cases = 100", "cases = 1")
        .replace("trackers = [\"pd\", \"open-loop\"]", "trackers = [\"pd\"]")
        .replace(
            "objectives = [\"min-time\", \"joint\"]",
            "objectives = [\"min-time\"]",
        );
    assert_ne!(text, shipped);
    let spec = write_spec(&root, &text);
    let dir = root.join("out");
    let (code, stdout, stderr) = campaign(&[&s(&spec), "--out", &s(&dir)]);
    let (_, rows) = read_csv(&dir.join("cases.csv"));
    assert_eq!(rows.len(), 1);
    let said = &rows[0]["contradiction"];
    assert!(
        said.contains("the pd run has"),
        "{:?}\n{stdout}\n{stderr}",
        rows[0]
    );
    assert_eq!(code, Some(4), "{stdout}\n{stderr}");
    assert!(
        stderr.contains("1 plans reported safe are contradicted"),
        "{stderr}"
    );
    let md = std::fs::read_to_string(dir.join("campaign.md")).expect("campaign.md");
    assert!(md.contains("### Not planned or contradicted (1)"), "{md}");
    assert!(
        md.contains("contradicted: disturbed-0/min-time (the pd run has"),
        "{md}"
    );
}
