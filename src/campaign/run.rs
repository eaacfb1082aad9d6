//! Running a campaign's cases into its directory: in parallel, resumably, one shard of them.
//!
//! A campaign directory holds:
//!
//! ```text
//! DIR/.auv-output     marker: written by `auv campaign`
//! DIR/spec.toml       the spec, byte for byte
//! DIR/state.toml      the case count and the shard this directory runs
//! DIR/cases/K.csv     the rows of case K (no header), written whole (temporary name, rename)
//! DIR/cases.csv, DIR/campaign.md, DIR/figures/   the report (`super::report`)
//! ```
//!
//! A case is done when its file exists; a killed run leaves only whole case files (and
//! temporary ones the next run removes), so running the same command again does the cases
//! that are missing and nothing else. Each case is planned on one thread (its portfolio's
//! starts one after the other); the cases run in parallel on a rayon pool.

use std::collections::BTreeSet;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;

use anyhow::Context as _;
use model::GuessKind;
use planner::PlanOptions;
use planner::multistart::PortfolioOptions;
use rayon::prelude::*;

use super::case::{self, Case};
use super::rows::{self, PlanOutcome};
use super::spec::Spec;
use crate::error::invalid_input;
use crate::output::{self, Rules, StagedDir};
use crate::pipeline::{self, CaseResult};

/// The part of the case indices one machine runs: cases with `index % count == index_of`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 0-based.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Shard {
    /// Every case.
    pub const WHOLE: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N` (0 <= I < N <= 100 000), as given to `--shard`.
    ///
    /// # Errors
    /// A message on what is wrong.
    pub fn parse(s: &str) -> Result<Self, String> {
        let (i, n) = s
            .split_once('/')
            .ok_or_else(|| format!("expected I/N (e.g. 0/3), got {s:?}"))?;
        let index: usize = i
            .trim()
            .parse()
            .map_err(|_| format!("shard index {i:?} is not a whole number"))?;
        let count: usize = n
            .trim()
            .parse()
            .map_err(|_| format!("shard count {n:?} is not a whole number"))?;
        if !(1..=100_000).contains(&count) || index >= count {
            return Err(format!(
                "need 0 <= I < N <= 100000 (I is 0-based, as Slurm's array task id), got {index}/{count}"
            ));
        }
        Ok(Self { index, count })
    }

    /// Whether the shard runs case `k`.
    pub fn owns(self, k: usize) -> bool {
        k % self.count == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// `state.toml` of a directory that runs `cases` cases of `shard`.
pub fn state_text(cases: usize, shard: Shard) -> String {
    format!("cases = {cases}\nshard = \"{shard}\"\n")
}

/// The case count of a `state.toml`.
fn state_cases(text: &str) -> Option<usize> {
    text.lines()
        .find_map(|l| l.strip_prefix("cases = "))
        .and_then(|v| v.trim().parse().ok())
}

/// `K.csv`: the file of case K in `DIR/cases`.
fn case_file_name(k: usize) -> String {
    format!("{k}.csv")
}

/// `DIR/cases/K.csv`.
pub fn case_file(dir: &Path, k: usize) -> PathBuf {
    dir.join("cases").join(case_file_name(k))
}

/// The cases with a file in `DIR/cases` (names `K.csv`; temporary files are skipped).
///
/// # Errors
/// When the directory cannot be listed.
pub fn done_cases(dir: &Path) -> anyhow::Result<BTreeSet<usize>> {
    let cases = dir.join("cases");
    let mut done = BTreeSet::new();
    for entry in
        fs::read_dir(&cases).with_context(|| format!("{}: cannot list", cases.display()))?
    {
        let entry = entry.with_context(|| format!("{}: cannot list", cases.display()))?;
        let name = entry.file_name();
        if let Some(k) = name
            .to_str()
            .and_then(|n| n.strip_suffix(".csv"))
            .filter(|k| !k.is_empty() && k.bytes().all(|c| c.is_ascii_digit()))
            .and_then(|k| k.parse().ok())
        {
            done.insert(k);
        }
    }
    Ok(done)
}

/// A campaign directory read back: its spec text and case count.
#[derive(Debug)]
pub struct DirState {
    /// `spec.toml`, as written.
    pub spec_text: String,
    /// `state.toml`, as written.
    pub state_text: String,
    /// Its case count.
    pub cases: usize,
}

/// Reads a campaign directory's spec and state.
///
/// # Errors
/// Invalid input when `dir` is not a campaign directory.
pub fn read_dir_state(dir: &Path) -> anyhow::Result<DirState> {
    if output::marker_command(dir).as_deref() != Some("campaign") {
        return Err(invalid_input(format!(
            "{}: not a campaign directory (no {} written by `auv campaign`)",
            dir.display(),
            output::MARKER
        )));
    }
    let read = |name: &str| {
        fs::read_to_string(dir.join(name))
            .map_err(|e| invalid_input(format!("{}: cannot read {name}: {e}", dir.display())))
    };
    let spec_text = read("spec.toml")?;
    let state_text = read("state.toml")?;
    let cases = state_cases(&state_text)
        .ok_or_else(|| invalid_input(format!("{}: state.toml has no case count", dir.display())))?;
    Ok(DirState {
        spec_text,
        state_text,
        cases,
    })
}

/// Opens `dir` for the campaign: creates it (spec, state, empty `cases/`) when it does not
/// exist or is empty, or `force` is given and it holds an earlier `auv` output; resumes it
/// when it holds this campaign (same spec text, case count and shard).
///
/// # Errors
/// Invalid input when `dir` holds something else (another spec, another shard, files not
/// written by `auv`), or an I/O error.
pub fn open_dir(
    dir: &Path,
    spec: &Spec,
    cases: usize,
    shard: Shard,
    force: bool,
    protect: &[PathBuf],
) -> anyhow::Result<()> {
    let state = state_text(cases, shard);
    if !force && output::marker_command(dir).as_deref() == Some("campaign") {
        let had = read_dir_state(dir)?;
        if had.spec_text != spec.text || had.state_text != state {
            return Err(invalid_input(format!(
                "--out {}: holds a campaign of another spec, case count or shard ({}); choose \
                 another --out, or give --force to start it over",
                dir.display(),
                had.state_text.trim().replace('\n', ", ")
            )));
        }
        fs::create_dir_all(dir.join("cases"))
            .with_context(|| format!("{}: cannot create cases/", dir.display()))?;
        return Ok(());
    }
    let staged = StagedDir::new(dir, Rules::new("campaign", force).protecting(protect))?;
    let p = staged.path();
    fs::write(p.join("spec.toml"), &spec.text)
        .and_then(|()| fs::write(p.join("state.toml"), &state))
        .and_then(|()| fs::create_dir(p.join("cases")))
        .with_context(|| format!("{}: cannot write", p.display()))?;
    staged.commit()?;
    Ok(())
}

/// What one finished case found, for progress.
#[derive(Debug, Clone, Copy, Default)]
pub struct CaseTally {
    /// Plans made.
    pub plans: usize,
    /// Plans that did not succeed (or stopped with an error).
    pub failed: usize,
    /// Plans reported safe that the certifier or the PD run contradicts.
    pub unsafe_plans: usize,
}

/// Plans, certifies and tracks every objective × guess of `case`, one thread.
fn fly(spec: &Spec, case: &Case) -> (Vec<u8>, CaseTally) {
    let single_thread = PortfolioOptions {
        starts: spec.base.planner.starts,
        threads: 1,
        budget: None,
    };
    let mut results: Vec<(String, GuessKind, Result<CaseResult, String>)> = Vec::new();
    for objective in &spec.objectives {
        for &guess in &spec.guesses {
            let opts = PlanOptions {
                objective: Some(objective.clone()),
                guess: Some(guess.into()),
                ..Default::default()
            };
            let r = pipeline::run_case_in(
                &case.scenario,
                &opts,
                &single_thread,
                &spec.trackers,
                &mut |_| {},
            )
            .map_err(|e| format!("{e:#}"));
            results.push((objective.clone(), guess, r));
        }
    }
    let mut tally = CaseTally::default();
    let outcomes: Vec<PlanOutcome> = results
        .iter()
        .map(|(objective, guess, r)| {
            tally.plans += 1;
            match r {
                Ok(c) => {
                    tally.failed += usize::from(!c.converged());
                    tally.unsafe_plans += usize::from(c.safety_contradiction().is_some());
                }
                Err(_) => tally.failed += 1,
            }
            PlanOutcome {
                case,
                objective,
                guess: guess.as_str(),
                result: r.as_ref().map_err(Clone::clone),
            }
        })
        .collect();
    let csv = rows::case_csv(&outcomes, &spec.trackers).unwrap_or_default();
    (csv, tally)
}

/// Runs the cases `todo` of `spec` into `dir` on `threads` threads (0 = all cores),
/// calling `on_done(index, tally, seconds)` as each finishes (from the worker threads,
/// one at a time).
///
/// # Errors
/// When a case cannot be drawn (a spec too crowded for its area) or its file cannot be
/// written; cases finished before stay written.
pub fn run_cases(
    spec: &Spec,
    dir: &Path,
    todo: &[usize],
    threads: usize,
    on_done: &(dyn Fn(usize, CaseTally, f64) + Sync),
) -> anyhow::Result<()> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("starting the worker threads")?;
    let report = Mutex::new(());
    pool.install(|| {
        todo.par_iter().try_for_each(|&k| -> anyhow::Result<()> {
            let t0 = Instant::now();
            let case = case::draw(spec, k)?;
            let (csv, tally) = fly(spec, &case);
            output::write_files(&dir.join("cases"), &[(&case_file_name(k), &csv)])?;
            let _one = report.lock().unwrap_or_else(|e| e.into_inner());
            on_done(k, tally, t0.elapsed().as_secs_f64());
            Ok(())
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_split_the_cases_and_parse_strictly() {
        let s = Shard::parse("1/3").expect("valid");
        assert_eq!(s, Shard { index: 1, count: 3 });
        let owned: Vec<usize> = (0..9).filter(|&k| s.owns(k)).collect();
        assert_eq!(owned, [1, 4, 7]);
        // every case in exactly one shard
        for k in 0..50 {
            let n = (0..3)
                .filter(|&i| Shard { index: i, count: 3 }.owns(k))
                .count();
            assert_eq!(n, 1);
        }
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2", "1/200000"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        assert_eq!(Shard::WHOLE.to_string(), "0/1");
        assert_eq!(state_cases(&state_text(17, s)), Some(17));
    }
}
