//! End-to-end tests of the root package: the scenario files in `scenarios/` and the `auv`
//! command line (one test binary, one module per concern).

#![deny(clippy::float_cmp)]

mod adaptive;
mod bench;
mod bench_kinds;
mod campaign;
mod cli;
mod costates;
mod fields;
mod limits;
mod noise;
mod output;
mod outputs;
mod paper;
mod plan;
mod plan_mesh;
mod run;
mod scenarios;
mod solver;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Files every planned case directory of `auv run` / `auv paper` holds, tracked or not.
pub const PLAN_CASE_FILES: [&str; 8] = [
    "plan.csv",
    "plan_dense.csv",
    "trajectory.png",
    "trajectory.svg",
    "thrust.png",
    "thrust.svg",
    "velocity.png",
    "velocity.svg",
];

/// The tracked time series a converged case directory holds as well.
pub const TRACK_CASE_FILES: [&str; 2] = ["track_open-loop.csv", "track_pd.csv"];

/// A path relative to the repository root.
pub fn repo_path(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// The `*.toml` files of a directory below the repository root, sorted.
pub fn toml_files(dir: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(repo_path(dir))
        .unwrap_or_else(|e| panic!("cannot list {dir}: {e}"))
        .map(|entry| entry.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

/// Runs the `auv` binary built for these tests, from the repository root.
pub fn auv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_auv"))
        .args(args)
        .current_dir(repo_path("."))
        .output()
        .expect("the auv binary runs")
}

/// Exit code, stdout and stderr of a finished `auv` run.
pub fn outcome(out: &Output) -> (Option<i32>, String, String) {
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Asserts that nothing in a run's output looks like a panic.
pub fn assert_no_panic(stdout: &str, stderr: &str) {
    for text in [stdout, stderr] {
        assert!(
            !text.contains("panicked") && !text.contains("RUST_BACKTRACE"),
            "the binary panicked:\n{text}"
        );
    }
}

/// A fresh, empty scratch directory for one test (removed first if a previous run left it).
pub fn scratch_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("auv-e2e-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir)
        .unwrap_or_else(|e| panic!("cannot create {}: {e}", dir.display()));
    dir
}

/// A CSV file: its header line's cells and its rows as column → cell maps.
pub fn read_csv(path: &Path) -> (Vec<String>, Vec<HashMap<String, String>>) {
    let mut r = csv::Reader::from_path(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    let header: Vec<String> = r
        .headers()
        .unwrap_or_else(|e| panic!("{}: no header: {e}", path.display()))
        .iter()
        .map(str::to_string)
        .collect();
    let rows = r
        .records()
        .map(|rec| {
            let rec = rec.unwrap_or_else(|e| panic!("{}: bad row: {e}", path.display()));
            header
                .iter()
                .cloned()
                .zip(rec.iter().map(str::to_string))
                .collect()
        })
        .collect();
    (header, rows)
}

/// A cell parsed as a number, with the file and column in the panic message.
pub fn num(row: &HashMap<String, String>, column: &str) -> f64 {
    let cell = row
        .get(column)
        .unwrap_or_else(|| panic!("no column {column:?} in {row:?}"));
    cell.parse()
        .unwrap_or_else(|_| panic!("column {column:?}: not a number: {cell:?}"))
}

/// The first line of a file.
pub fn first_line(path: &Path) -> String {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()))
        .lines()
        .next()
        .unwrap_or_default()
        .to_string()
}

/// The paper scenario's text with `nodes` replaced and extra TOML appended (tables only:
/// the built-in file ends with an array of tables).
pub fn paper_variant(nodes: usize, extra: &str) -> String {
    let text = model::scenario::PAPER_TOML.replace("nodes = 50\n", &format!("nodes = {nodes}\n"));
    assert!(
        text.contains(&format!("nodes = {nodes}\n")),
        "nodes line not found"
    );
    format!("{text}\n{extra}\n")
}

/// The exact header of plan.csv and plan_dense.csv.
pub const TRAJECTORY_HEADER: &str = "t_s,x_m,y_m,psi_rad,u_mps,v_mps,r_radps,tu_n,tv_n,tr_nm";

/// The exact header of `auv plan`'s summary.csv.
pub const PLAN_SUMMARY_HEADER: &str = "scenario,objective,guess,formulation,solver,nodes,segments,\
warm_start,warm_start_nodes,starts,winner,portfolio_time_s,status,iterations,solve_time_s,tf_s,cost,energy,mean_tu_n,min_clearance_nodes_m,\
min_clearance_path_m,max_violation,max_ode_error,hamiltonian_spread,min_principle_gap,mesh_rounds";

/// The exact header of starts.csv.
pub const STARTS_HEADER: &str = "start,label,guess_class,plan_class,status,rejected,iterations,\
solve_time_s,tf_s,cost,min_clearance_path_m,winner";

/// The exact header of `auv run`'s and `auv paper`'s summary.csv.
pub const RUN_SUMMARY_HEADER: &str = "scenario,objective,guess,formulation,solver,nodes,segments,\
warm_start,warm_start_nodes,starts,winner,portfolio_time_s,status,iterations,solve_time_s,tf_s,cost,energy,mean_tu_n,min_clearance_nodes_m,\
min_clearance_path_m,max_violation,max_ode_error,hamiltonian_spread,min_principle_gap,mesh_rounds,tracker,terminal_pos_err_m,terminal_heading_err_rad,\
rms_cross_track_m,max_cross_track_m,min_clearance_sim_m,collisions,energy_used,arrival_time_s,\
replans,replan_failures,replan_solve_median_s,replan_solve_max_s";

/// A help text with its wrapped lists joined: a line break after a comma, and the next
/// line's indent, removed.
pub fn join_wrapped(text: &str) -> String {
    let mut joined = String::new();
    let mut rest = text;
    while let Some(i) = rest.find(",\n") {
        joined.push_str(&rest[..=i]);
        rest = rest[i + 2..].trim_start();
    }
    joined.push_str(rest);
    joined
}

/// A successful planner status.
pub fn is_success(status: &str) -> bool {
    status == "converged" || status == "acceptable"
}
