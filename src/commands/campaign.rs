//! `auv campaign`: run a Monte Carlo campaign from a spec, resumably and in shards; `auv
//! campaign merge` combines the shards.

use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Instant;

use anyhow::Context as _;
use auv::campaign::{self, Shard, Spec, report, run as work};
use auv::error::invalid_input;
use indicatif::{ProgressBar, ProgressStyle};

use crate::exit::Status;

/// Arguments of `auv campaign`.
#[derive(Debug, clap::Args)]
#[command(
    about = "Run a Monte Carlo campaign of random cases (spec file); resume it; merge its shards",
    long_about = "Draws the spec's cases (random obstacle fields, start and goal, N, \
        disturbances), each from (master seed, case index) alone, and plans, certifies and \
        tracks every objective x guess of each, the cases in parallel on all cores. Each \
        finished case is written to DIR/cases/K.csv at once, so a killed campaign run again \
        with the same command does only the cases still missing. At the end the report: \
        DIR/cases.csv (one row per case x objective x guess x tracker), DIR/campaign.md \
        (rates, distributions, figures, worst cases with the commands that rerun them) and \
        DIR/figures/.\n\n\
        On a cluster, each machine runs `--shard I/N` (cases with index % N == I) into its \
        own DIR, and `auv campaign merge DIR... --out OUT` makes the report of the whole \
        campaign, the same as one machine's. docs/USAGE.md has a Slurm array job.\n\n\
        Shipped specs: campaigns/*.toml; the format is in docs/USAGE.md.",
    after_help = "Exit status: 0 done, 4 a plan reported safe collides in the simulation or \
        certifies with contact, 2 invalid input (spec, option, DIR in the way), 1 internal \
        failure (also when a case stopped with an internal error; the report is written).\n\n\
        Examples:\n    auv campaign campaigns/fields.toml --cases 20\n    \
        auv campaign campaigns/fields.toml --export-case 7 > case-7.toml\n    \
        auv campaign campaigns/fields.toml --shard 0/3 --out reports/shard-0\n    \
        auv campaign merge reports/shard-0 reports/shard-1 reports/shard-2 --out reports/all",
    args_conflicts_with_subcommands = true,
    subcommand_negates_reqs = true
)]
pub struct Args {
    #[command(subcommand)]
    pub merge: Option<Merge>,

    /// The campaign spec (TOML).
    #[arg(required = true, value_name = "SPEC.toml")]
    pub spec: Option<PathBuf>,

    /// Number of cases, overriding the spec's `cases`.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=campaign::spec::MAX_CASES as i64))]
    pub cases: Option<u32>,

    /// Worker threads (0 = all cores).
    #[arg(long, value_name = "N", default_value_t = 0, value_parser = clap::value_parser!(u16).range(0..=1024))]
    pub threads: u16,

    /// Run only shard I of N (0-based: cases with index % N == I).
    #[arg(long, value_name = "I/N", value_parser = Shard::parse)]
    pub shard: Option<Shard>,

    /// Write case K's scenario file to stdout (rerun it with `auv run`) and stop.
    #[arg(long, value_name = "K")]
    pub export_case: Option<usize>,

    /// Campaign directory [default: reports/campaign/<name>, with `-shard-I-of-N` for a
    /// shard].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,

    /// Start over in DIR when it holds another campaign or an earlier auv output.
    #[arg(long)]
    pub force: bool,
}

/// `auv campaign merge`.
#[derive(Debug, clap::Subcommand)]
pub enum Merge {
    /// Combine the directories of a campaign's shards into one campaign directory and report.
    Merge {
        /// The shards' campaign directories.
        #[arg(required = true, value_name = "DIR")]
        dirs: Vec<PathBuf>,
        /// The merged campaign directory.
        #[arg(long, value_name = "OUT")]
        out: PathBuf,
        /// Replace OUT when it holds an earlier auv output.
        #[arg(long)]
        force: bool,
    },
}

/// Runs `auv campaign`.
///
/// # Errors
/// Invalid input for a bad spec or option; I/O errors.
pub fn run(a: &Args) -> anyhow::Result<Status> {
    if let Some(Merge::Merge { dirs, out, force }) = &a.merge {
        let (spec, cases) = report::merge(dirs, out, *force)?;
        return finish(out, &spec, cases);
    }
    let file = a
        .spec
        .as_ref()
        .ok_or_else(|| invalid_input("campaign: name a SPEC.toml"))?;
    let spec = Spec::from_file(file)?;
    let cases = a.cases.map_or(spec.file.cases, |n| n as usize);
    if let Some(k) = a.export_case {
        if k >= cases {
            return Err(invalid_input(format!(
                "--export-case {k}: the campaign has cases 0 to {}",
                cases - 1
            )));
        }
        let case = campaign::draw(&spec, k)?;
        print!("{}", campaign::export(&spec, &case)?);
        return Ok(Status::Success);
    }
    let shard = a.shard.unwrap_or(Shard::WHOLE);
    let out = a.out.clone().unwrap_or_else(|| {
        let name = if shard == Shard::WHOLE {
            spec.file.name.clone()
        } else {
            format!(
                "{}-shard-{}-of-{}",
                spec.file.name, shard.index, shard.count
            )
        };
        PathBuf::from("reports/campaign").join(name)
    });
    work::open_dir(
        &out,
        &spec,
        cases,
        shard,
        a.force,
        std::slice::from_ref(file),
    )?;
    let done = work::done_cases(&out)?;
    let mine: Vec<usize> = (0..cases).filter(|&k| shard.owns(k)).collect();
    let todo: Vec<usize> = mine.iter().copied().filter(|k| !done.contains(k)).collect();
    let resumed = mine.len() - todo.len();
    if resumed > 0 {
        eprintln!(
            "{}: resuming: {resumed} of {} cases already done",
            out.display(),
            mine.len()
        );
    }
    let bar = progress_bar(mine.len(), resumed);
    let counts = Mutex::new((0usize, 0usize, 0usize));
    let t0 = Instant::now();
    let on_done = |k: usize, t: work::CaseTally, seconds: f64| {
        let mut c = counts.lock().unwrap_or_else(|e| e.into_inner());
        c.0 += 1;
        c.1 += t.failed;
        c.2 += t.unsafe_plans;
        let msg = format!("failed {} · unsafe {}", c.1, c.2);
        match &bar {
            Some(b) => {
                b.inc(1);
                b.set_message(msg);
            }
            None => eprintln!(
                "[{}/{}] case {k}: {} plans, {} failed, {} unsafe, {seconds:.1} s ({msg})",
                resumed + c.0,
                mine.len(),
                t.plans,
                t.failed,
                t.unsafe_plans
            ),
        }
    };
    let ran = work::run_cases(&spec, &out, &todo, a.threads as usize, &on_done);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    ran?;
    let elapsed = t0.elapsed().as_secs_f64();
    if !todo.is_empty() {
        eprintln!(
            "{} cases in {elapsed:.1} s ({:.1} cases per minute)",
            todo.len(),
            60.0 * todo.len() as f64 / elapsed.max(1e-9)
        );
    }
    if shard != Shard::WHOLE {
        println!(
            "{}: shard {shard} done ({} cases); merge the shards with `auv campaign merge`",
            out.display(),
            mine.len()
        );
        return Ok(Status::Success);
    }
    finish(&out, &spec, cases)
}

/// A bar on a terminal: done, failed, unsafe, ETA.
fn progress_bar(total: usize, done: usize) -> Option<ProgressBar> {
    use std::io::IsTerminal as _;
    std::io::stderr().is_terminal().then(|| {
        let b = ProgressBar::new(total as u64);
        if let Ok(style) = ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} {msg} · eta {eta}",
        ) {
            b.set_style(style.progress_chars("=> "));
        }
        b.set_position(done as u64);
        b.enable_steady_tick(std::time::Duration::from_millis(250));
        b
    })
}

/// Writes the report of the finished campaign in `dir` and says how it went.
fn finish(dir: &std::path::Path, spec: &Spec, cases: usize) -> anyhow::Result<Status> {
    let f = report::write(dir, spec, cases).context("writing the campaign report")?;
    println!(
        "{}: {} plans, {} planned, {} hull clear, {} contradicted, {} internal errors; \
         report in campaign.md",
        dir.display(),
        f.plans,
        f.planned,
        f.hull_clear,
        f.contradicted,
        f.errors
    );
    Ok(if f.contradicted > 0 {
        eprintln!(
            "error: {} plans reported safe are contradicted (see campaign.md)",
            f.contradicted
        );
        Status::Unsafe
    } else if f.errors > 0 {
        eprintln!(
            "error: {} plans stopped with an internal error (see cases.csv)",
            f.errors
        );
        Status::Internal
    } else {
        Status::Success
    })
}
