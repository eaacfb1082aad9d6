//! `auv bench`: timing and iteration counts of the planner over a node sweep and an
//! obstacle sweep; markdown and CSV tables.

use std::io::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context as _;
use auv::bench::obstacles::ObstacleKind;
use auv::bench::{self, BenchSettings, Header, machine};
use auv::error::invalid_input;
use auv::{output, table};
use model::{GuessKind, Scenario};

use super::args::{self, FormulationArg, SolverArg};
use crate::exit::{self, Status};

/// `--guesses` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum GuessArg {
    /// States linear in time from start to goal.
    Linear,
    /// A natural cubic spline around the obstacles.
    Spline,
}

impl From<GuessArg> for GuessKind {
    fn from(g: GuessArg) -> Self {
        match g {
            GuessArg::Linear => GuessKind::Linear,
            GuessArg::Spline => GuessKind::Spline,
        }
    }
}

/// `--sweeps` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SweepArg {
    /// The base scenario at every --nodes count.
    Nodes,
    /// Generated scenarios with every --obstacles count.
    Obstacles,
}

/// Arguments of `auv bench`.
#[derive(Debug, clap::Args)]
#[command(
    about = "Time the planner over node and obstacle counts; write markdown and CSV tables",
    long_about = long_about(),
    after_help = "Exit status: 0 every plan succeeded (converged or acceptable); 3 some plan \
        did not (the tables are written anyway, the status column says which); 1 a planner \
        error in some run (also written) or an internal failure; 2 invalid arguments.\n\n\
        Examples:\n    cargo run --release -- bench --quick\n    \
        auv bench --nodes 10,20,50 --obstacles 8,16 --objectives joint --repeats 3\n    \
        auv bench --sweeps nodes --nodes 50 --objectives min-time --guesses spline\n    \
        auv bench --sweeps obstacles --obstacles 4,8,16 --obstacle-kinds ellipse,p4,moving\n    \
        auv bench scenarios/cluttered.toml --formulation safe --out /tmp/bench"
)]
pub struct Args {
    /// Base scenario [default: the built-in paper scenario, identical to
    /// scenarios/paper.toml].
    #[arg(value_name = "SCENARIO.toml")]
    pub scenario: Option<PathBuf>,

    /// Sweeps to run, comma-separated.
    #[arg(
        long,
        value_enum,
        value_name = "SWEEP,...",
        value_delimiter = ',',
        default_value = "nodes,obstacles"
    )]
    pub sweeps: Vec<SweepArg>,

    /// Node counts N of the node sweep, comma-separated, each 2..=400
    /// [default: 10,20,30,50,80,120,200; with --quick 10,20].
    #[arg(
        long,
        value_name = "N,...",
        value_delimiter = ',',
        value_parser = clap::value_parser!(u16).range(model::MIN_NODES as i64..=model::MAX_NODES as i64)
    )]
    pub nodes: Option<Vec<u16>>,

    /// Obstacle counts of the obstacle sweep, comma-separated, each 0..=200
    /// [default: 4,8,16,32,64; with --quick 4,8].
    #[arg(
        long,
        value_name = "COUNT,...",
        value_delimiter = ',',
        value_parser = clap::value_parser!(u16).range(0..=200)
    )]
    pub obstacles: Option<Vec<u16>>,

    /// Obstacle kinds of the obstacle sweep, comma-separated; every count is run with each:
    /// `ellipse` (circles and axis-aligned ellipses), `p<p>` for an even p in 2..=12 (the
    /// same field as rotated P-criterion shapes |X|^p + |Y|^p <= 1, shrunk to stay in the
    /// ellipses' bounding circles), `moving` (the ellipse field with every other obstacle
    /// moving 4-8 m in 30-60 s, then standing).
    #[arg(
        long,
        value_name = "KIND,...",
        value_delimiter = ',',
        default_value = "ellipse",
        value_parser = parse_obstacle_kind
    )]
    pub obstacle_kinds: Vec<ObstacleKind>,

    /// LG points N of the obstacle sweep, 2..=400.
    #[arg(
        long,
        value_name = "N",
        default_value_t = 30,
        value_parser = clap::value_parser!(u16).range(model::MIN_NODES as i64..=model::MAX_NODES as i64)
    )]
    pub obstacle_nodes: u16,

    /// Seed of the obstacle generator.
    #[arg(long, value_name = "SEED", default_value_t = 1)]
    pub seed: u64,

    /// Initial guesses, comma-separated.
    #[arg(
        long,
        value_enum,
        value_name = "GUESS,...",
        value_delimiter = ',',
        default_value = "linear,spline"
    )]
    pub guesses: Vec<GuessArg>,

    /// Objectives by name, comma-separated [default: every objective of the base scenario;
    /// min-time,joint for the paper scenario].
    #[arg(long, value_name = "NAME,...", value_delimiter = ',')]
    pub objectives: Option<Vec<String>>,

    /// Obstacle formulation of every plan (paper: as the IPOPT reference).
    #[arg(long, value_enum, default_value = "paper")]
    pub formulation: FormulationArg,

    /// NLP solver of every plan of the run [default: the base scenario's
    /// planner.solver, ipm unless it says otherwise].
    #[arg(long, value_enum)]
    pub solver: Option<SolverArg>,

    /// LG segments K, with N/K >= 2 for every N (sizes differ by at most one); 0 = the
    /// scenario's choice (automatic: K = N/10 rounded down below N = 80, N/5 from 80 on).
    #[arg(long, value_name = "K", default_value_t = 0)]
    pub segments: u16,

    /// Plans per configuration, >= 1 [default: 5; with --quick 1].
    #[arg(
        long,
        value_name = "R",
        value_parser = clap::value_parser!(u16).range(1..)
    )]
    pub repeats: Option<u16>,

    /// SQP iteration limit of every solve, >= 1 [default: the scenario's
    /// planner.max_iter, 300 unless the scenario sets it].
    #[arg(
        long,
        value_name = "ITER",
        value_parser = clap::value_parser!(u32).range(1..)
    )]
    pub max_iter: Option<u32>,

    /// A small smoke run: one repeat, N = 10,20, obstacle counts 4,8 (--repeats, --nodes
    /// and --obstacles given explicitly still win).
    #[arg(long)]
    pub quick: bool,

    /// Output directory, created if needed; bench.md and bench.csv in it are replaced.
    #[arg(long, value_name = "DIR", default_value = "reports/bench")]
    pub out: PathBuf,
}

/// One `--obstacle-kinds` entry.
fn parse_obstacle_kind(s: &str) -> Result<ObstacleKind, String> {
    ObstacleKind::parse(s)
}

/// `auv bench --help`'s text, with the column list of `bench.csv`.
fn long_about() -> String {
    // bench.csv's line, then its column list (wrapped after a comma, the next lines aligned
    // with the files' texts)
    const BENCH_CSV: &str = "  bench.csv  one row per configuration: ";
    let columns = table::name_list(&bench::csv::COLUMNS, BENCH_CSV.len(), 13, 90);
    format!(
        "Time the planner over two sweeps and report where the time goes.\n\n\
        Node sweep: the base scenario at every --nodes count. Obstacle sweep: scenarios with \
        the base scenario's vehicle, bounds, objectives and settings, but a 60 m x 60 m area, \
        start (3, 3) m and goal (57, 57) m, and --obstacles random non-overlapping circles \
        and axis-aligned ellipses generated from --seed (the same seed always gives the same \
        obstacles; the field of n obstacles is the first n of a larger one), at \
        --obstacle-nodes LG points; --obstacle-kinds runs each count also (or instead) as \
        rotated P-criterion shapes (p4, ...) or with every other obstacle moving (moving), \
        scenarios named random<count>-<kind>-seed<seed>, one table per kind. --sweeps picks one or both. Each point of a sweep is planned for every objective \
        and guess, --repeats times, as `auv plan` would plan it.\n\n\
        For every configuration: the median, min and max wall time of the plans; from the \
        run of median time the SQP iterations, QP solves, Clarabel interior-point \
        iterations, the time split (derivatives, QP setup, QP solve, line search, other), \
        tf and J; and every run's status. The tables are printed and written whole into \
        DIR:\n\n  \
        bench.md   a header (date, command line, the git commit the binary was built from, CPU, cores, load), the tables, \
        what the columns mean\n\
        {BENCH_CSV}{columns}\n\n\
        One progress line per configuration goes to stderr. Build with --release for \
        meaningful times. What the columns of bench.csv mean: docs/OUTPUTS.md (and bench.md)."
    )
}

impl Args {
    /// The settings these arguments ask for (explicit values, else `--quick`'s, else the
    /// defaults).
    pub fn settings(&self) -> BenchSettings {
        let d = BenchSettings::default();
        let list = |v: &Option<Vec<u16>>, quick: &[usize], default: Vec<usize>| match v {
            Some(v) => v.iter().map(|&n| usize::from(n)).collect(),
            None if self.quick => quick.to_vec(),
            None => default,
        };
        let sweep = |s: SweepArg| self.sweeps.contains(&s);
        BenchSettings {
            nodes: if sweep(SweepArg::Nodes) {
                list(&self.nodes, &BenchSettings::QUICK_NODES, d.nodes)
            } else {
                Vec::new()
            },
            obstacle_counts: if sweep(SweepArg::Obstacles) {
                list(
                    &self.obstacles,
                    &BenchSettings::QUICK_OBSTACLES,
                    d.obstacle_counts,
                )
            } else {
                Vec::new()
            },
            obstacle_kinds: self.obstacle_kinds.clone(),
            obstacle_nodes: usize::from(self.obstacle_nodes),
            seed: self.seed,
            guesses: self.guesses.iter().map(|&g| g.into()).collect(),
            objectives: self.objectives.clone().unwrap_or_default(),
            formulation: self.formulation.into(),
            solver: self.solver.map(Into::into),
            segments: usize::from(self.segments),
            repeats: match self.repeats {
                Some(r) => usize::from(r),
                None if self.quick => 1,
                None => d.repeats,
            },
            max_iter: self.max_iter.and_then(|m| usize::try_from(m).ok()),
        }
    }
}

/// Prints a progress line on stderr; a closed stderr is not an error.
fn progress_line(line: &str) {
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

/// Runs `auv bench`.
///
/// # Errors
/// Invalid arguments before anything is planned; internal failures (output that cannot be
/// written). Plans that fail are reported in the tables and the exit status.
pub fn run(a: &Args) -> anyhow::Result<Status> {
    let (base, base_label) = match &a.scenario {
        Some(p) => (args::load(p)?, p.display().to_string()),
        None => (
            Scenario::paper(),
            "built-in paper scenario (identical to scenarios/paper.toml)".to_string(),
        ),
    };
    if a.out.exists() && !a.out.is_dir() {
        return Err(invalid_input(format!(
            "--out {}: exists and is not a directory",
            a.out.display()
        )));
    }
    let settings = a.settings();
    let cases = bench::cases(&base, &settings)?;
    let date = machine::utc_now();
    let load_start = machine::load_average();
    let t0 = Instant::now();
    let rows = bench::run(&cases, settings.repeats, &mut |line| progress_line(line))?;
    let header = Header {
        command_line: machine::shell_line(&std::env::args().collect::<Vec<_>>()),
        base_label,
        base,
        machine: machine::Machine::probe(),
        commit: machine::commit_note(),
        date,
        load: (load_start, machine::load_average()),
        wall_time_s: t0.elapsed().as_secs_f64(),
    };
    let md = bench::markdown(&header, &settings, &rows);
    let csv = bench::csv::csv(&rows).context("formatting bench.csv")?;
    output::write_files(&a.out, &[("bench.md", md.as_bytes()), ("bench.csv", &csv)])?;
    let mut stdout = std::io::stdout().lock();
    write!(stdout, "{md}").context("writing to stdout")?;
    writeln!(stdout, "wrote {}/{{bench.md, bench.csv}}", a.out.display())
        .context("writing to stdout")?;
    stdout.flush().context("writing to stdout")?;
    let errors: usize = rows.iter().map(bench::Row::errors).sum();
    let failed: Vec<String> = rows
        .iter()
        .filter(|r| r.failed() > 0)
        .map(|r| format!("{} ({})", r.case.label(), r.status()))
        .collect();
    let runs: usize = rows.iter().map(|r| r.outcomes.len()).sum();
    let failed_runs: usize = rows.iter().map(bench::Row::failed).sum();
    if failed.is_empty() {
        return Ok(Status::Success);
    }
    exit::print_error(format_args!(
        "{failed_runs} of {runs} plans did not succeed, in {} of {} configurations: {}",
        failed.len(),
        rows.len(),
        failed.join(", ")
    ));
    if errors > 0 {
        for r in &rows {
            for o in &r.outcomes {
                if let bench::Outcome::Error(e) = o {
                    exit::print_error(format_args!("{}: {e}", r.case.label()));
                }
            }
        }
        Ok(Status::Internal)
    } else {
        Ok(Status::NotConverged)
    }
}
