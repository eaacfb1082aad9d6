//! Planner benchmark: the paper scenario in the paper formulation (point vehicle, obstacles
//! at the LG points only, as in the IPOPT reference), for several node counts, both initial
//! guesses and both objectives. Prints a markdown table of medians over repeated runs.
//!
//! ```sh
//! cargo run --release -p planner --example bench -- [--repeats R] [--repeats-min-time R]
//!     [--nodes 10,20,30,50,80] [--objectives min-time,joint] [--guesses spline,linear]
//!     [--cap N:OBJECTIVE:R]... [--quick]
//! ```
//!
//! * `--repeats R`: runs per configuration (default 5).
//! * `--repeats-min-time R`: runs per `min-time` configuration (default: `--repeats`).
//! * `--cap N:OBJECTIVE:R`: at most R runs for that node count and objective (repeatable),
//!   e.g. `--cap 80:min-time:1`.
//! * `--quick`: one run per configuration, N = 10, 20 (a smoke test; overridden by explicit
//!   `--repeats` / `--nodes` given after it).
//!
//! Everything else is the scenario's default (`[planner]` of `scenarios/paper.toml`:
//! automatic segments, coarse warm-start mesh, SQP limits).
//!
//! Columns: "SQP iterations" is the plan's total, split as (coarse + fine) when the coarse
//! warm-start solve ran; "QP solves", "QP IP iterations" (Clarabel interior-point
//! iterations), "ms / QP IP iter" and the time split are of the final (fine) SQP solve
//! (`Plan::stats`). The split is in % of that solve's wall time (`SqpStats::total_time_s`):
//! derivative evaluation (with the Hessian convexification), QP setup (assembly and Clarabel
//! setup/update), QP solve (Clarabel), and "rest" = 100 − those three (line-search function
//! evaluations, filter, bookkeeping); these four do not overlap. "line search" is
//! `SqpStats::line_search_time_s` as the solver measures it, which *includes* the
//! second-order-correction QPs (also counted under QP setup/solve), so it overlaps the
//! others. "outside SQP" is the plan's wall time not in the fine solve (guess, coarse solve,
//! transcription, clearance check) in % of the plan's wall time. "median time" is
//! `Plan::solve_time_s` (the whole plan). Values that differ between runs are printed as
//! `median (min–max)`.

use std::process::{Command, ExitCode};

use model::{Formulation, Scenario};
use planner::{GuessChoice, Plan, PlanOptions, plan};

/// One benchmark configuration.
#[derive(Debug, Clone)]
struct Config {
    nodes: usize,
    objective: String,
    guess: String,
    repeats: usize,
}

/// Command-line options.
#[derive(Debug, Clone)]
struct Args {
    repeats: usize,
    repeats_min_time: Option<usize>,
    nodes: Vec<usize>,
    objectives: Vec<String>,
    guesses: Vec<String>,
    caps: Vec<(usize, String, usize)>,
}

const USAGE: &str = "usage: bench [--repeats R] [--repeats-min-time R] [--nodes 10,20,30,50,80] \
[--objectives min-time,joint] [--guesses spline,linear] [--cap N:OBJECTIVE:R]... [--quick]";

fn parse_count(flag: &str, s: &str) -> Result<usize, String> {
    match s.trim().parse::<usize>() {
        Ok(v) if v >= 1 => Ok(v),
        _ => Err(format!("{flag}: expected an integer >= 1, got {s:?}")),
    }
}

fn parse_args(raw: &[String]) -> Result<Args, String> {
    let mut a = Args {
        repeats: 5,
        repeats_min_time: None,
        nodes: vec![10, 20, 30, 50, 80],
        objectives: vec!["min-time".into(), "joint".into()],
        guesses: vec!["spline".into(), "linear".into()],
        caps: Vec::new(),
    };
    let mut it = raw.iter();
    while let Some(flag) = it.next() {
        let mut value = || {
            it.next()
                .cloned()
                .ok_or_else(|| format!("{flag} needs a value\n{USAGE}"))
        };
        match flag.as_str() {
            "--repeats" => a.repeats = parse_count(flag, &value()?)?,
            "--repeats-min-time" => a.repeats_min_time = Some(parse_count(flag, &value()?)?),
            "--nodes" => {
                a.nodes = value()?
                    .split(',')
                    .map(|s| parse_count(flag, s))
                    .collect::<Result<_, _>>()?;
            }
            "--objectives" => {
                a.objectives = value()?.split(',').map(|s| s.trim().to_string()).collect();
            }
            "--guesses" => {
                a.guesses = value()?.split(',').map(|s| s.trim().to_string()).collect();
                if let Some(g) = a.guesses.iter().find(|g| *g != "spline" && *g != "linear") {
                    return Err(format!("--guesses: expected spline or linear, got {g:?}"));
                }
            }
            "--cap" => {
                let v = value()?;
                let parts: Vec<&str> = v.split(':').collect();
                if parts.len() != 3 {
                    return Err(format!("--cap: expected N:OBJECTIVE:R, got {v:?}"));
                }
                a.caps.push((
                    parse_count("--cap", parts[0])?,
                    parts[1].to_string(),
                    parse_count("--cap", parts[2])?,
                ));
            }
            "--quick" => {
                a.repeats = 1;
                a.repeats_min_time = None;
                a.nodes = vec![10, 20];
            }
            "-h" | "--help" => return Err(USAGE.to_string()),
            other => return Err(format!("unknown argument {other:?}\n{USAGE}")),
        }
    }
    if a.objectives.is_empty() || a.guesses.is_empty() || a.nodes.is_empty() {
        return Err(format!("nothing to run\n{USAGE}"));
    }
    Ok(a)
}

fn configs(a: &Args) -> Vec<Config> {
    let mut out = Vec::new();
    for &nodes in &a.nodes {
        for objective in &a.objectives {
            for guess in &a.guesses {
                let mut repeats = if objective == "min-time" {
                    a.repeats_min_time.unwrap_or(a.repeats)
                } else {
                    a.repeats
                };
                for (n, o, r) in &a.caps {
                    if *n == nodes && o == objective {
                        repeats = repeats.min(*r);
                    }
                }
                out.push(Config {
                    nodes,
                    objective: objective.clone(),
                    guess: guess.clone(),
                    repeats,
                });
            }
        }
    }
    out
}

/// Median of a non-empty slice (mean of the two middle values for an even length); NaN
/// for an empty one.
fn median(v: &[f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    if s.len() % 2 == 1 {
        s[m]
    } else {
        0.5 * (s[m - 1] + s[m])
    }
}

fn median_usize(v: &[usize]) -> f64 {
    median(&v.iter().map(|&x| x as f64).collect::<Vec<_>>())
}

/// A median of counts, printed as an integer when it is one, with the range when the runs
/// differ.
fn fmt_count(v: &[usize]) -> String {
    let m = median_usize(v);
    let lo = v.iter().copied().min().unwrap_or(0);
    let hi = v.iter().copied().max().unwrap_or(0);
    let m_s = if m.fract().abs() < 1e-9 {
        format!("{m:.0}")
    } else {
        format!("{m:.1}")
    };
    if lo == hi {
        m_s
    } else {
        format!("{m_s} ({lo}–{hi})")
    }
}

/// A median of real values, with the range when the runs differ by more than `tol`.
fn fmt_real(v: &[f64], prec: usize, tol: f64) -> String {
    let m = median(v);
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if hi - lo > tol {
        format!("{m:.prec$} ({lo:.prec$}–{hi:.prec$})")
    } else {
        format!("{m:.prec$}")
    }
}

fn pct(part: f64, total: f64) -> f64 {
    if total > 0.0 {
        100.0 * part / total
    } else {
        f64::NAN
    }
}

/// Measured quantities of one run.
struct Run {
    status: String,
    segments: usize,
    tf_s: f64,
    cost: f64,
    iterations: usize,
    fine_iterations: usize,
    n_qp: usize,
    n_qp_iter: usize,
    solve_time_s: f64,
    deriv_pct: f64,
    setup_pct: f64,
    qp_pct: f64,
    rest_pct: f64,
    ls_pct: f64,
    other_pct: f64,
    ms_per_qp_iter: f64,
}

impl Run {
    fn from_plan(p: &Plan) -> Self {
        let s = &p.stats;
        let tot = s.total_time_s;
        Run {
            status: p.status.as_str().to_string(),
            segments: p.segments,
            tf_s: p.tf_s,
            cost: p.cost,
            iterations: p.iterations,
            fine_iterations: s.n_iter,
            n_qp: s.n_qp,
            n_qp_iter: usize::try_from(s.n_qp_iter).unwrap_or(usize::MAX),
            solve_time_s: p.solve_time_s,
            deriv_pct: pct(s.deriv_time_s, tot),
            setup_pct: pct(s.qp_setup_time_s, tot),
            qp_pct: pct(s.qp_solve_time_s, tot),
            rest_pct: pct(
                tot - s.deriv_time_s - s.qp_setup_time_s - s.qp_solve_time_s,
                tot,
            ),
            ls_pct: pct(s.line_search_time_s, tot),
            other_pct: pct((p.solve_time_s - tot).max(0.0), p.solve_time_s),
            ms_per_qp_iter: if s.n_qp_iter > 0 {
                1e3 * s.qp_solve_time_s / s.n_qp_iter as f64
            } else {
                f64::NAN
            },
        }
    }
}

/// Statuses of the runs: `converged` or e.g. `converged ×2, max_time ×1`.
fn fmt_status(runs: &[Run]) -> String {
    let mut seen: Vec<(String, usize)> = Vec::new();
    for r in runs {
        match seen.iter_mut().find(|(s, _)| *s == r.status) {
            Some((_, c)) => *c += 1,
            None => seen.push((r.status.clone(), 1)),
        }
    }
    if seen.len() == 1 {
        seen[0].0.clone()
    } else {
        seen.iter()
            .map(|(s, c)| format!("{s} ×{c}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

fn row(c: &Config, runs: &[Run]) -> String {
    let col = |f: fn(&Run) -> f64| runs.iter().map(f).collect::<Vec<_>>();
    let cnt = |f: fn(&Run) -> usize| runs.iter().map(f).collect::<Vec<_>>();
    let segs = cnt(|r| r.segments);
    let iters = cnt(|r| r.iterations);
    let fine = cnt(|r| r.fine_iterations);
    let coarse: Vec<usize> = iters
        .iter()
        .zip(&fine)
        .map(|(a, b)| a.saturating_sub(*b))
        .collect();
    let sqp = if coarse.iter().all(|&c| c == 0) {
        fmt_count(&iters)
    } else {
        format!(
            "{} ({} + {})",
            fmt_count(&iters),
            fmt_count(&coarse),
            fmt_count(&fine)
        )
    };
    format!(
        "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {:.3} | {:.3} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
        c.nodes,
        fmt_count(&segs),
        c.objective,
        c.guess,
        runs.len(),
        fmt_status(runs),
        fmt_real(&col(|r| r.tf_s), 3, 5e-4),
        fmt_real(&col(|r| r.cost), 3, 5e-4),
        sqp,
        fmt_count(&cnt(|r| r.n_qp)),
        fmt_count(&cnt(|r| r.n_qp_iter)),
        median(&col(|r| r.solve_time_s)),
        median(&col(|r| r.ms_per_qp_iter)),
        median(&col(|r| r.deriv_pct)),
        median(&col(|r| r.setup_pct)),
        median(&col(|r| r.qp_pct)),
        median(&col(|r| r.rest_pct)),
        median(&col(|r| r.ls_pct)),
        median(&col(|r| r.other_pct)),
    )
}

/// First `model name` of /proc/cpuinfo, or a note why there is none.
fn cpu_model() -> String {
    match std::fs::read_to_string("/proc/cpuinfo") {
        Ok(text) => text
            .lines()
            .find_map(|l| {
                let (k, v) = l.split_once(':')?;
                (k.trim() == "model name").then(|| v.trim().to_string())
            })
            .unwrap_or_else(|| "unknown (no `model name` in /proc/cpuinfo)".into()),
        Err(e) => format!("unknown (/proc/cpuinfo: {e})"),
    }
}

fn command_output(cmd: &str, args: &[&str]) -> Option<String> {
    let out = Command::new(cmd).args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8_lossy(&out.stdout).trim().to_string();
    (!s.is_empty()).then_some(s)
}

/// `git rev-parse --short HEAD`, with `-dirty` when tracked files differ from it.
fn git_commit() -> String {
    match command_output("git", &["rev-parse", "--short", "HEAD"]) {
        Some(c) => {
            let dirty =
                command_output("git", &["status", "--porcelain", "--untracked-files=no"]).is_some();
            if dirty { format!("{c}-dirty") } else { c }
        }
        None => "unknown (git rev-parse failed)".into(),
    }
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| {
            let v: Vec<&str> = s.split_whitespace().take(3).collect();
            (v.len() == 3).then(|| v.join(" "))
        })
        .unwrap_or_else(|| "unknown".into())
}

fn main() -> ExitCode {
    let raw: Vec<String> = std::env::args().skip(1).collect();
    let args = match parse_args(&raw) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let sc = Scenario::paper();
    for o in &args.objectives {
        if sc.objective(o).is_none() {
            eprintln!("unknown objective {o:?} (the paper scenario has min-time, joint)");
            return ExitCode::from(2);
        }
    }
    let nproc = std::thread::available_parallelism()
        .map(|n| n.to_string())
        .unwrap_or_else(|e| format!("unknown ({e})"));
    let commit = git_commit();
    println!(
        "machine: nproc {nproc}, CPU {}; commit {commit}; load average at start {}",
        cpu_model(),
        load_average()
    );
    println!(
        "scenario paper, formulation paper, other settings from the scenario's [planner] \
         (segments automatic, coarse_nodes {}, max_iter {}, time_limit_s {})",
        sc.planner.coarse_nodes, sc.planner.max_iter, sc.planner.time_limit_s
    );
    println!();
    println!(
        "| N | segments | objective | guess | runs | status | tf (s) | J | SQP iterations | QP solves | QP IP iterations | median time (s) | ms / QP IP iter | deriv % | QP setup % | QP solve % | rest % | line search % | outside SQP % |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    let t0 = std::time::Instant::now();
    let mut failures = 0;
    for c in configs(&args) {
        let opts = PlanOptions {
            objective: Some(c.objective.clone()),
            guess: Some(if c.guess == "linear" {
                GuessChoice::Linear
            } else {
                GuessChoice::Spline
            }),
            nodes: Some(c.nodes),
            formulation: Some(Formulation::Paper),
            ..Default::default()
        };
        let mut runs = Vec::with_capacity(c.repeats);
        for k in 0..c.repeats {
            match plan(&sc, &opts) {
                Ok(p) => {
                    eprintln!(
                        "[{:7.1} s] N {} {} {} run {}/{}: {} in {:.3} s, {} iterations, tf {:.3}",
                        t0.elapsed().as_secs_f64(),
                        c.nodes,
                        c.objective,
                        c.guess,
                        k + 1,
                        c.repeats,
                        p.status,
                        p.solve_time_s,
                        p.iterations,
                        p.tf_s
                    );
                    runs.push(Run::from_plan(&p));
                }
                Err(e) => {
                    eprintln!(
                        "N {} {} {} run {}: error: {e}",
                        c.nodes,
                        c.objective,
                        c.guess,
                        k + 1
                    );
                    failures += 1;
                }
            }
        }
        if runs.is_empty() {
            println!(
                "| {} | - | {} | {} | 0 | error | | | | | | | | | | | | | |",
                c.nodes, c.objective, c.guess
            );
        } else {
            println!("{}", row(&c, &runs));
        }
    }
    println!();
    println!(
        "total wall time {:.1} s; load average at end {}",
        t0.elapsed().as_secs_f64(),
        load_average()
    );
    if failures > 0 {
        eprintln!("{failures} run(s) returned an error");
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}
