//! The campaign report, made from the case files alone: `cases.csv` (every case's rows in
//! case order under one header), `campaign.md` (rates, distributions, figures, the worst
//! cases with the commands that rerun them) and `figures/`. A run on one machine and the
//! merge of its shards have the same case files, so they get the same report (solve times
//! aside).

use std::fmt::Write as _;
use std::fs;
use std::path::Path;

use anyhow::Context as _;

use super::rows;
use super::run::{self, case_file};
use super::spec::Spec;
use crate::error::invalid_input;
use crate::output::{self, Rules, StagedDir};
use crate::plots::{self, Sample};

/// `cases.csv` of the cases `0..cases` in `dir`: the header, then each case's file in
/// index order.
///
/// # Errors
/// Invalid input naming the missing cases when some have no file.
pub fn cases_csv(dir: &Path, cases: usize) -> anyhow::Result<Vec<u8>> {
    let done = run::done_cases(dir)?;
    let missing: Vec<usize> = (0..cases).filter(|k| !done.contains(k)).collect();
    if !missing.is_empty() {
        let first: Vec<String> = missing.iter().take(10).map(usize::to_string).collect();
        return Err(invalid_input(format!(
            "{}: {} of {cases} cases are not done (cases {}{}); run the campaign (or the \
             missing shards) to the end first",
            dir.display(),
            missing.len(),
            first.join(", "),
            if missing.len() > 10 { ", ..." } else { "" }
        )));
    }
    let mut out = rows::header().into_bytes();
    out.push(b'\n');
    for k in 0..cases {
        let f = case_file(dir, k);
        out.extend(fs::read(&f).with_context(|| format!("{}: cannot read", f.display()))?);
    }
    Ok(out)
}

/// One row of `cases.csv`, by column name.
#[derive(Debug, Clone)]
pub struct Record {
    cells: Vec<String>,
    names: std::rc::Rc<Vec<String>>,
}

impl Record {
    /// The cell of column `name` (empty when there is no such column).
    pub fn get(&self, name: &str) -> &str {
        self.names
            .iter()
            .position(|n| n == name)
            .and_then(|k| self.cells.get(k))
            .map_or("", String::as_str)
    }

    /// The number in column `name`, if the cell holds a finite one.
    pub fn num(&self, name: &str) -> Option<f64> {
        self.get(name).parse::<f64>().ok().filter(|v| v.is_finite())
    }

    /// True when the plan succeeded (`converged` or `acceptable`).
    pub fn planned(&self) -> bool {
        matches!(self.get("status"), "converged" | "acceptable")
    }

    /// `case K objective guess`.
    fn label(&self) -> String {
        format!(
            "{} {} {}",
            self.get("case"),
            self.get("objective"),
            self.get("asked_guess")
        )
    }
}

/// Parses `cases.csv`.
///
/// # Errors
/// When the text is not the CSV this module writes.
pub fn parse(csv_bytes: &[u8]) -> anyhow::Result<Vec<Record>> {
    let mut r = csv::ReaderBuilder::new().from_reader(csv_bytes);
    let names: Vec<String> = r
        .headers()
        .context("cases.csv: no header")?
        .iter()
        .map(str::to_string)
        .collect();
    let names = std::rc::Rc::new(names);
    let mut out = Vec::new();
    for rec in r.records() {
        let rec = rec.context("cases.csv: a malformed row")?;
        out.push(Record {
            cells: rec.iter().map(str::to_string).collect(),
            names: names.clone(),
        });
    }
    Ok(out)
}

/// Counts and distributions of a campaign, from its records.
#[derive(Debug, Default)]
pub struct Findings {
    /// Plans (case × objective × guess).
    pub plans: usize,
    /// Plans that succeeded.
    pub planned: usize,
    /// Successful plans whose path the certifier proves hull-clear.
    pub hull_clear: usize,
    /// Plans reported safe that the certifier or the PD run contradicts.
    pub contradicted: usize,
    /// Plans stopped by an internal error.
    pub errors: usize,
}

/// The plan-level records: the rows of the first tracker mode.
fn plan_rows<'a>(records: &'a [Record], first_mode: &'a str) -> impl Iterator<Item = &'a Record> {
    records
        .iter()
        .filter(move |r| r.get("tracker") == first_mode)
}

/// The findings of the plan-level rows.
pub fn findings(records: &[Record], first_mode: &str) -> Findings {
    let mut f = Findings::default();
    for r in plan_rows(records, first_mode) {
        f.plans += 1;
        f.planned += usize::from(r.planned());
        f.hull_clear += usize::from(r.planned() && r.get("hull_clear") == "true");
        f.contradicted += usize::from(!r.get("contradiction").is_empty());
        f.errors += usize::from(!r.get("error").is_empty());
    }
    f
}

/// `a/b (p %)`.
fn rate(a: usize, b: usize) -> String {
    if b == 0 {
        return "0/0".into();
    }
    format!("{a}/{b} ({:.1} %)", 100.0 * a as f64 / b as f64)
}

/// `lo-hi`.
fn fmt_range([lo, hi]: [f64; 2]) -> String {
    format!("{lo}-{hi}")
}

/// A number in four significant digits.
fn short(x: f64) -> String {
    if x.fract().abs() < f64::MIN_POSITIVE && x.abs() < 1e6 {
        return format!("{x:.0}");
    }
    if x != 0.0 && !(1e-3..1e4).contains(&x.abs()) {
        format!("{x:.3e}")
    } else {
        let digits = if x.abs() >= 1.0 {
            3 - (x.abs().log10().floor() as i32).min(3)
        } else {
            4
        };
        format!("{x:.*}", digits.max(0) as usize)
    }
}

/// The value at quantile `q` of sorted `v` (nearest rank).
fn quantile(v: &[f64], q: f64) -> f64 {
    let k = ((q * v.len() as f64).ceil() as usize).clamp(1, v.len());
    v[k - 1]
}

/// A distribution table row: `| what | n | min | p50 | p90 | p99 | max |`.
fn dist_row(s: &mut String, what: &str, mut v: Vec<f64>) {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        let _ = writeln!(s, "| {what} | 0 | | | | | |");
        return;
    }
    let f = short;
    let _ = writeln!(
        s,
        "| {what} | {} | {} | {} | {} | {} | {} |",
        v.len(),
        f(v[0]),
        f(quantile(&v, 0.5)),
        f(quantile(&v, 0.9)),
        f(quantile(&v, 0.99)),
        f(v[v.len() - 1])
    );
}

/// The values of column `col` over `rows` where present.
fn values<'a>(rows: impl Iterator<Item = &'a Record>, col: &str) -> Vec<f64> {
    rows.filter_map(|r| r.num(col)).collect()
}

/// The command that reruns a record's plan, from the campaign directory.
fn rerun(r: &Record) -> String {
    let k = r.get("case");
    format!(
        "`auv campaign spec.toml --export-case {k} > case-{k}.toml && auv run case-{k}.toml \
         --objective {} --guess {}`",
        r.get("objective"),
        r.get("asked_guess")
    )
}

/// Writes the report of the finished campaign in `dir`: `cases.csv`, `campaign.md` and
/// `figures/`; returns the findings.
///
/// # Errors
/// Invalid input when cases are missing; I/O errors.
pub fn write(dir: &Path, spec: &Spec, cases: usize) -> anyhow::Result<Findings> {
    let csv_bytes = cases_csv(dir, cases)?;
    let records = parse(&csv_bytes)?;
    let first_mode = spec.trackers[0].as_str();
    let found = findings(&records, first_mode);
    // figures first: the text files name them
    let staged = StagedDir::new(&dir.join("figures"), Rules::new("campaign", true))?;
    let drawn = figures(staged.path(), spec, &records)?;
    staged.commit()?;
    let md = markdown(spec, cases, &records, &found, &drawn);
    output::write_files(
        dir,
        &[("cases.csv", &csv_bytes), ("campaign.md", md.as_bytes())],
    )?;
    Ok(found)
}

/// The figures: solve-time CDF, PD terminal-error and clearance CDFs, gap histogram.
/// Returns the stems drawn (a figure of no values is not drawn).
fn figures(dir: &Path, spec: &Spec, records: &[Record]) -> anyhow::Result<Vec<String>> {
    let mut drawn = Vec::new();
    let first = spec.trackers[0].as_str();
    let by_objective = |col: &str, rows_of: &dyn Fn(&Record) -> bool| -> Vec<(String, Vec<f64>)> {
        spec.objectives
            .iter()
            .map(|o| {
                let v = values(
                    records
                        .iter()
                        .filter(|r| r.get("objective") == o && rows_of(r)),
                    col,
                );
                (o.clone(), v)
            })
            .collect()
    };
    let draw_cdf = |stem: &str, title: &str, x: &str, data: &[(String, Vec<f64>)], log: bool| {
        let samples: Vec<Sample> = data
            .iter()
            .map(|(l, v)| Sample {
                label: l,
                values: v,
            })
            .collect();
        if samples.iter().all(|s| s.values.is_empty()) {
            return Ok(None);
        }
        plots::cdf_figure(&dir.join(stem), title, x, &samples, log)
            .map(|_| Some(stem.to_string()))
            .with_context(|| format!("drawing {stem}"))
    };
    let plan_level = |r: &Record| r.get("tracker") == first;
    let times = by_objective("portfolio_time_s", &|r| {
        plan_level(r) && r.num("portfolio_time_s").is_some_and(|t| t > 0.0)
    });
    drawn.extend(draw_cdf(
        "solve_time_cdf",
        "Plan time (portfolio wall time)",
        "time (s)",
        &times,
        true,
    )?);
    for mode in &spec.trackers {
        let m = mode.as_str();
        let err = by_objective("terminal_pos_err_m", &|r| r.get("tracker") == m);
        drawn.extend(draw_cdf(
            &format!("terminal_error_{m}_cdf"),
            &format!("Terminal position error, {m} tracker"),
            "distance to the goal (m)",
            &err,
            false,
        )?);
        let clear = by_objective("min_clearance_sim_m", &|r| r.get("tracker") == m);
        drawn.extend(draw_cdf(
            &format!("clearance_{m}_cdf"),
            &format!("Smallest hull clearance in the simulation, {m} tracker"),
            "clearance (m)",
            &clear,
            false,
        )?);
    }
    let gaps = by_objective("single_gap_pct", &plan_level);
    if gaps.iter().any(|(_, v)| !v.is_empty()) {
        let samples: Vec<Sample> = gaps
            .iter()
            .map(|(l, v)| Sample {
                label: l,
                values: v,
            })
            .collect();
        plots::histogram_figure(
            &dir.join("single_gap_hist"),
            "J of the single plan over the portfolio's winner",
            "gap (%)",
            &samples,
            20,
        )
        .context("drawing single_gap_hist")?;
        drawn.push("single_gap_hist".into());
    }
    Ok(drawn)
}

/// The head of `campaign.md`: title, description, the spec in words.
fn intro(spec: &Spec, cases: usize, plans: usize, trackers: &[String]) -> String {
    let file = &spec.file;
    let p = &spec.base.planner;
    let mut s = String::new();
    let _ = writeln!(s, "# Campaign `{}`\n", file.name);
    if let Some(d) = &file.description {
        let _ = writeln!(s, "{d}\n");
    }
    let names = |v: &[String]| v.join(", ");
    let guesses: Vec<String> = spec
        .guesses
        .iter()
        .map(|g| g.as_str().to_string())
        .collect();
    let _ = writeln!(
        s,
        "{cases} cases from master seed {} (case K is the field of seed {} + K), each planned \
         for {} from {} ({} plans); solver {}, formulation {}, {} start(s) per plan \
         (0 = automatic); trackers {}; arrived = a run ending within {} m of the goal with \
         no collision. The spec is `spec.toml` in this directory; `cases.csv` has every row \
         (columns: docs/OUTPUTS.md).\n",
        file.seed,
        file.seed,
        names(&spec.objectives),
        names(&guesses),
        plans,
        p.solver.as_str(),
        p.formulation.as_str(),
        p.starts,
        names(trackers),
        file.arrival_tol_m
    );
    let d = &file.disturbances;
    let _ = writeln!(
        s,
        "Disturbances of the simulation: current speed uniform in [{}, {}] m/s in a uniform \
         direction; hydrodynamic coefficients times a factor uniform in [{}, {}]; the PD \
         tracker's measurement noise, standard deviations {} m (x, y), {} rad (heading), {} \
         m/s (u, v), {} rad/s (r). Field: {} m × {} m, {} to {} obstacles of semi-axes {} to \
         {} m, N = {} to {}.\n",
        d.current_mps[0],
        d.current_mps[1],
        d.hydro_scale[0],
        d.hydro_scale[1],
        d.noise_position_m,
        d.noise_heading_rad,
        d.noise_velocity_mps,
        d.noise_yaw_rate_radps,
        fmt_range(file.field.width_m),
        fmt_range(file.field.height_m),
        file.field.obstacles[0],
        file.field.obstacles[1],
        file.field.semi_axis_m[0],
        file.field.semi_axis_m[1],
        file.field.nodes[0],
        file.field.nodes[1],
    );
    s
}

/// `campaign.md`.
fn markdown(
    spec: &Spec,
    cases: usize,
    records: &[Record],
    f: &Findings,
    figures: &[String],
) -> String {
    let file = &spec.file;
    let trackers: Vec<String> = spec
        .trackers
        .iter()
        .map(|m| m.as_str().to_string())
        .collect();
    let mut s = intro(spec, cases, f.plans, &trackers);
    let first = trackers[0].as_str();
    let mut groups: Vec<(String, Vec<&Record>)> = spec
        .objectives
        .iter()
        .map(|o| {
            (
                o.clone(),
                records.iter().filter(|r| r.get("objective") == o).collect(),
            )
        })
        .collect();
    if groups.len() > 1 {
        groups.push(("all".into(), records.iter().collect()));
    }
    let _ = writeln!(s, "## Rates\n");
    let _ = write!(
        s,
        "| objective | plans | planned | hull clear | contradicted |"
    );
    for m in &trackers {
        let _ = write!(s, " {m} arrived | {m} collided |");
    }
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "|---|---:|---:|---:|---:|{}",
        "---:|---:|".repeat(trackers.len())
    );
    let tol = file.arrival_tol_m;
    for (name, rs) in &groups {
        let plans: Vec<&&Record> = rs.iter().filter(|r| r.get("tracker") == first).collect();
        let planned = plans.iter().filter(|r| r.planned()).count();
        let clear = plans
            .iter()
            .filter(|r| r.planned() && r.get("hull_clear") == "true")
            .count();
        let contradicted = plans
            .iter()
            .filter(|r| !r.get("contradiction").is_empty())
            .count();
        let _ = write!(
            s,
            "| {name} | {} | {} | {} | {contradicted} |",
            plans.len(),
            rate(planned, plans.len()),
            rate(clear, planned),
        );
        for m in &trackers {
            let runs: Vec<&&Record> = rs
                .iter()
                .filter(|r| r.get("tracker") == m && r.planned())
                .collect();
            let arrived = runs
                .iter()
                .filter(|r| {
                    r.num("terminal_pos_err_m").is_some_and(|e| e <= tol)
                        && r.get("collisions") == "0"
                })
                .count();
            let collided = runs
                .iter()
                .filter(|r| r.num("collisions").is_some_and(|c| c > 0.0))
                .count();
            let _ = write!(s, " {} | {} |", rate(arrived, planned), collided);
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "\nPlanned: the plan converged (or ended acceptable); in the safe formulation that \
         includes the planner's own proof of clearance. Hull clear: the independent certifier \
         proves the continuous path of the hull clear (of the planned plans). Contradicted: a \
         plan reported safe that the certifier or the PD-tracked run contradicts; any makes \
         `auv campaign` exit 4. Internal errors: {}.\n",
        f.errors
    );
    distributions(&mut s, &groups, first, &trackers);
    let _ = writeln!(s, "## Figures\n");
    for fig in figures {
        let _ = writeln!(s, "![{fig}](figures/{fig}.png)");
    }
    worst_cases(&mut s, records, first, &trackers);
    s
}

/// The distributions table of `campaign.md`.
fn distributions(
    s: &mut String,
    groups: &[(String, Vec<&Record>)],
    first: &str,
    trackers: &[String],
) {
    let _ = writeln!(s, "## Distributions\n");
    let _ = writeln!(s, "| quantity | n | min | p50 | p90 | p99 | max |");
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|");
    for (name, rs) in groups {
        let plans = || rs.iter().copied().filter(|r| r.get("tracker") == first);
        let ok = || plans().filter(|r| r.planned());
        dist_row(
            s,
            &format!("{name}: plan time (s)"),
            values(plans(), "portfolio_time_s"),
        );
        dist_row(
            s,
            &format!("{name}: iterations"),
            values(plans(), "iterations"),
        );
        // one start has no gap to report
        let gaps = values(ok(), "single_gap_pct");
        if !gaps.is_empty() {
            dist_row(s, &format!("{name}: single-plan gap (%)"), gaps);
        }
        dist_row(
            s,
            &format!("{name}: path clearance (m)"),
            values(ok(), "min_clearance_path_m"),
        );
        for m in trackers {
            let runs = || {
                rs.iter()
                    .copied()
                    .filter(|r| r.get("tracker") == m && r.planned())
            };
            dist_row(
                s,
                &format!("{name}: {m} terminal error (m)"),
                values(runs(), "terminal_pos_err_m"),
            );
            dist_row(
                s,
                &format!("{name}: {m} sim clearance (m)"),
                values(runs(), "min_clearance_sim_m"),
            );
        }
    }
    let _ = writeln!(
        s,
        "\nPlan time is the portfolio's wall time on one thread (cases run in parallel); \
         quantiles are nearest-rank.\n"
    );
}

/// The worst cases: failures, the slowest, the largest terminal errors, the closest
/// approaches, the largest gaps; each with its rerun command.
fn worst_cases(s: &mut String, records: &[Record], first: &str, trackers: &[String]) {
    const SHOWN: usize = 5;
    let _ = writeln!(s, "\n## Worst cases\n");
    let _ = writeln!(
        s,
        "Each line's command reruns the plan from this directory (it writes the case's \
         scenario file and runs it).\n"
    );
    let plans: Vec<&Record> = records
        .iter()
        .filter(|r| r.get("tracker") == first)
        .collect();
    let bad: Vec<&&Record> = plans
        .iter()
        .filter(|r| !r.planned() || !r.get("contradiction").is_empty())
        .collect();
    let _ = writeln!(s, "### Not planned or contradicted ({})\n", bad.len());
    for r in bad.iter().take(20) {
        let why = if r.get("contradiction").is_empty() {
            r.get("status").to_string()
        } else {
            format!("contradicted: {}", r.get("contradiction"))
        };
        let _ = writeln!(s, "- case {}: {why}; {}", r.label(), rerun(r));
    }
    if bad.len() > 20 {
        let _ = writeln!(s, "- ... {} more in cases.csv", bad.len() - 20);
    }
    let top = |s: &mut String, title: &str, rows: Vec<&Record>, col: &str, largest: bool| {
        let mut v: Vec<(&Record, f64)> = rows
            .into_iter()
            .filter_map(|r| r.num(col).map(|x| (r, x)))
            .collect();
        v.sort_by(|a, b| {
            if largest {
                b.1.total_cmp(&a.1)
            } else {
                a.1.total_cmp(&b.1)
            }
        });
        if v.is_empty() {
            return;
        }
        let _ = writeln!(s, "\n### {title}\n");
        for (r, x) in v.iter().take(SHOWN) {
            let _ = writeln!(
                s,
                "- case {}: {col} = {}; {}",
                r.label(),
                short(*x),
                rerun(r)
            );
        }
    };
    top(s, "Slowest plans", plans.clone(), "portfolio_time_s", true);
    let ok: Vec<&Record> = plans.iter().copied().filter(|r| r.planned()).collect();
    top(
        s,
        "Largest single-plan gaps",
        ok.clone(),
        "single_gap_pct",
        true,
    );
    for m in trackers {
        let runs: Vec<&Record> = records
            .iter()
            .filter(|r| r.get("tracker") == m && r.planned())
            .collect();
        top(
            s,
            &format!("Largest {m} terminal errors"),
            runs.clone(),
            "terminal_pos_err_m",
            true,
        );
        top(
            s,
            &format!("Closest {m} approaches"),
            runs,
            "min_clearance_sim_m",
            false,
        );
    }
}

/// `auv campaign merge`: the case files of `dirs` (shards of one campaign) into `out`,
/// which then holds the whole campaign as if run on one machine.
///
/// # Errors
/// Invalid input when a directory is not a campaign directory, the directories hold
/// different specs or case counts, or `out` is in the way.
pub fn merge(
    dirs: &[std::path::PathBuf],
    out: &Path,
    force: bool,
) -> anyhow::Result<(Spec, usize)> {
    let first = dirs
        .first()
        .ok_or_else(|| invalid_input("campaign merge: name at least one directory"))?;
    let state = run::read_dir_state(first)?;
    for d in &dirs[1..] {
        let other = run::read_dir_state(d)?;
        if other.spec_text != state.spec_text || other.cases != state.cases {
            return Err(invalid_input(format!(
                "{} and {}: not shards of one campaign (their spec.toml or case counts differ)",
                first.display(),
                d.display()
            )));
        }
    }
    let spec = Spec::from_toml_str(&state.spec_text, &first.join("spec.toml"))?;
    let staged = StagedDir::new(out, Rules::new("campaign", force).protecting(dirs))?;
    let p = staged.path();
    fs::write(p.join("spec.toml"), &state.spec_text)
        .and_then(|()| {
            fs::write(
                p.join("state.toml"),
                run::state_text(state.cases, run::Shard::WHOLE),
            )
        })
        .and_then(|()| fs::create_dir(p.join("cases")))
        .with_context(|| format!("{}: cannot write", p.display()))?;
    let mut have = std::collections::BTreeSet::new();
    for d in dirs {
        for k in run::done_cases(d)? {
            if k < state.cases && have.insert(k) {
                let (from, to) = (case_file(d, k), case_file(p, k));
                fs::copy(&from, &to).with_context(|| {
                    format!("{}: cannot copy to {}", from.display(), to.display())
                })?;
            }
        }
    }
    // refuse before anything is in place when cases are missing
    cases_csv(p, state.cases)?;
    let merged = staged.commit()?;
    debug_assert_eq!(merged, out);
    Ok((spec, state.cases))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `cases.csv` of the columns the findings read: plans of cases 0-3 flown by two
    /// trackers.
    const CSV: &str = "case,objective,asked_guess,tracker,status,hull_clear,contradiction,error,\
        terminal_pos_err_m\n\
        0,joint,spline,pd,converged,true,,,0.01\n\
        0,joint,spline,open-loop,converged,true,,,2.5\n\
        1,joint,spline,pd,acceptable,false,\"f-1/joint (the certifier finds hull contact)\",,0.02\n\
        1,joint,spline,open-loop,acceptable,false,\"f-1/joint (the certifier finds hull contact)\",,3\n\
        2,joint,spline,pd,max_iterations,,,,\n\
        2,joint,spline,open-loop,max_iterations,,,,\n\
        3,joint,spline,pd,error,,,boom,\n\
        3,joint,spline,open-loop,error,,,boom,\n";

    #[test]
    fn the_findings_count_plans_once_whatever_the_trackers() {
        let records = parse(CSV.as_bytes()).expect("csv");
        assert_eq!(records.len(), 8);
        let f = findings(&records, "pd");
        assert_eq!(
            (f.plans, f.planned, f.hull_clear, f.contradicted, f.errors),
            (4, 2, 1, 1, 1)
        );
        assert_eq!(records[0].num("terminal_pos_err_m"), Some(0.01));
        assert_eq!(records[4].num("terminal_pos_err_m"), None);
        assert_eq!(records[2].label(), "1 joint spline");
        assert!(rerun(&records[2]).contains("--export-case 1 > case-1.toml"));
    }

    #[test]
    fn quantiles_are_nearest_rank_and_numbers_short() {
        let v: Vec<f64> = (1..=10).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5).to_bits(), 5.0f64.to_bits());
        assert_eq!(quantile(&v, 0.9).to_bits(), 9.0f64.to_bits());
        assert_eq!(quantile(&v, 0.99).to_bits(), 10.0f64.to_bits());
        assert_eq!(quantile(&v[..1], 0.01).to_bits(), 1.0f64.to_bits());
        assert_eq!(short(66.0), "66");
        assert_eq!(short(0.21563), "0.2156");
        assert_eq!(short(1.0791), "1.079");
        assert_eq!(short(3.9e-7), "3.900e-7");
    }

    #[test]
    fn a_report_of_missing_cases_names_them() {
        let dir = std::env::temp_dir().join(format!("auv-report-missing-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(dir.join("cases")).expect("dir");
        for k in [0, 2] {
            fs::write(case_file(&dir, k), "x\n").expect("case");
        }
        // a temporary file of a killed run is no case
        fs::write(dir.join("cases/.1.csv.partial-77"), "x\n").expect("tmp");
        let e = cases_csv(&dir, 4).expect_err("cases 1 and 3 are missing");
        assert!(
            e.to_string()
                .contains("2 of 4 cases are not done (cases 1, 3)"),
            "{e}"
        );
        let whole = cases_csv(&dir, 3).map(|_| ()).expect_err("case 1");
        assert!(whole.to_string().contains("(cases 1)"), "{whole}");
        fs::write(case_file(&dir, 1), "y\n").expect("case");
        let text = String::from_utf8(cases_csv(&dir, 3).expect("all done")).expect("utf-8");
        assert_eq!(text, format!("{}\nx\ny\nx\n", rows::header()));
        let _ = fs::remove_dir_all(&dir);
    }
}
