//! `bench.md`: a header on the run, per sweep its table and growth table, and what the
//! columns mean (generated from the tables, [`TABLE`] and [`super::csv::COLUMNS`]).

use std::fmt::Write as _;

use model::Scenario;

use super::machine;
use super::obstacles::ObstacleKind;
use super::running::Measured;
use super::settings::{BenchSettings, Sweep};
use super::stats::{Growth, Row};
use crate::table::{self, Column};

/// What `bench.md` says about the run besides the tables.
#[derive(Debug, Clone)]
pub struct Header {
    /// The command line, as typed.
    pub command_line: String,
    /// Where the base scenario came from.
    pub base_label: String,
    /// The base scenario.
    pub base: Scenario,
    /// The host.
    pub machine: machine::Machine,
    /// The git commit of the measured build (or why it is unknown).
    pub commit: String,
    /// Start of the run (UTC).
    pub date: String,
    /// Load averages at the start and at the end.
    pub load: (String, String),
    /// Wall time of the whole run, s.
    pub wall_time_s: f64,
}

/// A column of the sweep tables: its name is the heading; numbers are right-aligned.
#[derive(Debug, Clone, Copy)]
pub struct Shown {
    /// The column.
    pub column: Column<Row>,
    /// True for a column of numbers.
    pub numeric: bool,
}

/// A column of numbers.
const fn number(
    name: &'static str,
    unit: &'static str,
    doc: &'static str,
    cell: fn(&Row) -> String,
) -> Shown {
    Shown {
        column: Column {
            name,
            unit,
            doc,
            cell,
        },
        numeric: true,
    }
}

/// A column of text.
const fn text(name: &'static str, doc: &'static str, cell: fn(&Row) -> String) -> Shown {
    Shown {
        column: Column {
            name,
            unit: "",
            doc,
            cell,
        },
        numeric: false,
    }
}

/// A number of the representative run, empty without one.
fn rep(row: &Row, f: fn(&Measured) -> String) -> String {
    row.representative().map(f).unwrap_or_default()
}

/// One of (median, min, max) of the wall times with three decimals, empty without a plan.
fn time(row: &Row, k: usize) -> String {
    row.times_s()
        .map(|t| format!("{:.3}", [t.0, t.1, t.2][k]))
        .unwrap_or_default()
}

/// Part `k` of the representative run's time split, in % of its wall time.
fn percent(row: &Row, k: usize) -> String {
    match row.representative() {
        Some(m) if m.solve_time_s > 0.0 => {
            format!("{:.1}", 100.0 * m.split().parts()[k] / m.solve_time_s)
        }
        _ => String::new(),
    }
}

/// The status, in bold when a run did not succeed.
fn status(row: &Row) -> String {
    if row.failed() > 0 {
        format!("**{}**", row.status())
    } else {
        row.status()
    }
}

/// The plan's SQP iterations, `total (earlier + last)` when it ran more than one solve.
fn sqp_iterations(m: &Measured) -> String {
    if m.earlier_iterations() > 0 {
        format!(
            "{} ({} + {})",
            m.iterations,
            m.earlier_iterations(),
            m.stats.n_iter
        )
    } else {
        m.iterations.to_string()
    }
}

/// QP solve time per factorization (interior-point iterations and shortcut
/// factorizations), ms.
fn ms_per_factorization(m: &Measured) -> String {
    let factorizations = m.stats.n_qp_iter + m.stats.n_kkt_factorizations;
    if factorizations > 0 {
        format!(
            "{:.3}",
            1e3 * m.stats.qp_solve_time_s / factorizations as f64
        )
    } else {
        String::new()
    }
}

/// The columns of the sweep tables.
pub const TABLE: [Shown; 26] = [
    number("obstacles", "", "obstacles of the scenario", |r| {
        r.case.scenario.obstacles.len().to_string()
    }),
    number("N", "", "LG points", |r| r.case.nodes.to_string()),
    number("segments", "", "LG segments K the plan used", |r| {
        rep(r, |m| m.segments.to_string())
    }),
    text("objective", "objective name", |r| r.case.objective.clone()),
    text("guess", "initial guess", |r| {
        r.case.guess.as_str().to_string()
    }),
    number("runs", "", "plans of the configuration", |r| {
        r.outcomes.len().to_string()
    }),
    text(
        "status",
        "every run's status, with counts when they differ; in bold when a run did not \
         succeed (not `converged` or `acceptable`)",
        status,
    ),
    number("tf (s)", "s", "final time", |r| {
        rep(r, |m| format!("{:.3}", m.tf_s))
    }),
    number("J", "", "objective J (J = tf for minimum time)", |r| {
        rep(r, |m| format!("{:.3}", m.cost))
    }),
    number(
        "SQP iterations",
        "",
        "the plan's total, written total (earlier + last) when it ran more than one SQP solve: \
         the coarse warm start (objectives with an energy term, and minimum time from the \
         linear guess), or for an energy term on N >= 4 x `planner.intermediate_nodes` the \
         whole plan on that many points (the mesh sequence); earlier rounds of the safe \
         formulation",
        |r| rep(r, sqp_iterations),
    ),
    number("QP solves", "", "QP solves of the last SQP solve", |r| {
        rep(r, |m| m.stats.n_qp.to_string())
    }),
    number(
        "by active set",
        "",
        "QPs answered by the active-set shortcut, a single KKT solve verified at Clarabel's \
         tolerances",
        |r| rep(r, |m| m.stats.n_qp_active_set.to_string()),
    ),
    number(
        "QP IP iterations",
        "",
        "Clarabel interior-point iterations",
        |r| rep(r, |m| m.stats.n_qp_iter.to_string()),
    ),
    number(
        "active-set factorizations",
        "",
        "KKT factorizations of the shortcut, successful or not",
        |r| rep(r, |m| m.stats.n_kkt_factorizations.to_string()),
    ),
    number(
        "active-set updates",
        "",
        "passes of the shortcut solved by a low-rank update of its last factorization instead \
         of a new one",
        |r| rep(r, |m| m.stats.n_kkt_updates.to_string()),
    ),
    number(
        "PD tests",
        "",
        "positive-definiteness tests of the QP's Hessian P in the shift search, one sparse \
         Cholesky factorization of P each, passed or not (a failed one stopped at its first \
         non-positive pivot)",
        |r| rep(r, |m| m.stats.n_pd_tests.to_string()),
    ),
    number(
        "median time (s)",
        "s",
        "median wall time of the plans",
        |r| time(r, 0),
    ),
    number("min (s)", "s", "shortest wall time", |r| time(r, 1)),
    number("max (s)", "s", "longest wall time", |r| time(r, 2)),
    number(
        "ms / factorization",
        "ms",
        "QP solve time over QP IP iterations plus active-set factorizations: each is about one \
         sparse LDL factorization (the updates' time is in it too)",
        |r| rep(r, ms_per_factorization),
    ),
    number(
        "deriv %",
        "%",
        "derivatives, Hessian convexification and its positive-definiteness tests",
        |r| percent(r, 0),
    ),
    number(
        "QP setup %",
        "%",
        "QP assembly and Clarabel setup/update",
        |r| percent(r, 1),
    ),
    number("QP solve %", "%", "Clarabel", |r| percent(r, 2)),
    number(
        "line search %",
        "%",
        "the line search's function evaluations (its second-order-correction QPs are under QP \
         setup / solve)",
        |r| percent(r, 3),
    ),
    number("other SQP %", "%", "the rest of the last SQP solve", |r| {
        percent(r, 4)
    }),
    number(
        "outside SQP %",
        "%",
        "guess, coarse solve or intermediate plan, earlier rounds, transcription and clearance \
         check",
        |r| percent(r, 5),
    ),
];

/// The heading and alignment lines of the sweep tables.
fn table_head() -> String {
    let names: Vec<&str> = TABLE.iter().map(|c| c.column.name).collect();
    let align: Vec<&str> = TABLE
        .iter()
        .map(|c| if c.numeric { "---:" } else { "---" })
        .collect();
    format!("| {} |\n|{}|\n", names.join(" | "), align.join("|"))
}

/// One row of a sweep table.
fn table_row(row: &Row) -> String {
    let cells: Vec<String> = TABLE.iter().map(|c| (c.column.cell)(row)).collect();
    format!("| {} |\n", cells.join(" | "))
}

/// The growth table of one sweep (empty when no series has two sizes).
fn growth_table(rows: &[&Row], sweep: Sweep) -> String {
    let series = Growth::of(rows, sweep);
    if series.iter().all(|g| g.exponent().is_none()) {
        return String::new();
    }
    let size = match sweep {
        Sweep::Nodes => "N",
        Sweep::Obstacles => "obstacles",
    };
    let fmt = |p: Option<f64>| p.map(|p| format!("{p:.2}")).unwrap_or_else(|| "–".into());
    let mut s = format!(
        "Growth with {size} (exponent p of a least-squares fit of median time ≈ c·{size}ᵖ on \
         log-log axes; p = 1 is linear; rows with a failed run left out):\n\n\
         | objective | guess | {size} (rows in the fit) | median time (s) | p | p between the \
         two largest | p of the last solve's time per SQP iteration |\n|---|---|---|---|---:|---:|---:|\n"
    );
    for g in &series {
        let (first, last) = (g.points.first(), g.points.last());
        let range = match (first, last) {
            (Some(a), Some(b)) => format!("{} … {} ({})", a.0, b.0, g.points.len()),
            _ => "none".into(),
        };
        let range = if g.left_out > 0 {
            format!("{range}, {} left out", g.left_out)
        } else {
            range
        };
        let times = match (first, last) {
            (Some(a), Some(b)) => format!("{:.3} → {:.3}", a.1, b.1),
            _ => String::new(),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {range} | {times} | {} | {} | {} |",
            g.objective,
            g.guess.as_str(),
            fmt(g.exponent()),
            fmt(g.last_exponent()),
            fmt(g.per_iteration_exponent())
        );
    }
    s.push('\n');
    s
}

/// The kinds of the obstacle sweep's rows, in order of first appearance.
fn obstacle_kinds(rows: &[&Row]) -> Vec<ObstacleKind> {
    let mut kinds: Vec<ObstacleKind> = Vec::new();
    for k in rows.iter().filter_map(|r| r.case.obstacle_kind) {
        if !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    kinds
}

/// One sweep table with its growth table.
fn sweep_table(s: &mut String, part: &[&Row], sweep: Sweep) {
    s.push_str(&table_head());
    for r in part {
        s.push_str(&table_row(r));
    }
    s.push('\n');
    s.push_str(&growth_table(part, sweep));
}

/// The markdown tables of `rows` (the node sweep's, then one obstacle-sweep table per
/// obstacle kind, each with its growth table), without the header.
pub fn tables(rows: &[Row], settings: &BenchSettings) -> String {
    let mut s = String::new();
    let part: Vec<&Row> = rows
        .iter()
        .filter(|r| r.case.sweep == Sweep::Nodes)
        .collect();
    if let Some(first) = part.first() {
        let _ = writeln!(
            s,
            "## Node sweep: scenario `{}` ({} obstacles)\n",
            first.case.scenario.name,
            first.case.scenario.obstacles.len()
        );
        sweep_table(&mut s, &part, Sweep::Nodes);
    }
    let part: Vec<&Row> = rows
        .iter()
        .filter(|r| r.case.sweep == Sweep::Obstacles)
        .collect();
    for kind in obstacle_kinds(&part) {
        let of_kind: Vec<&Row> = part
            .iter()
            .copied()
            .filter(|r| r.case.obstacle_kind == Some(kind))
            .collect();
        let Some(first) = of_kind.first() else {
            continue;
        };
        // the ellipse field keeps the heading the sweep had before it had kinds
        let title = match kind {
            ObstacleKind::Ellipse => "## Obstacle sweep".to_string(),
            _ => format!("## Obstacle sweep, kind `{kind}`"),
        };
        let _ = writeln!(
            s,
            "{title}: {} in 60 m × 60 m, seed {}, N = {}\n",
            kind.describe(),
            settings.seed,
            first.case.nodes
        );
        sweep_table(&mut s, &of_kind, Sweep::Obstacles);
    }
    s
}

/// The planner settings line of the header.
fn planner_line(settings: &BenchSettings, base: &Scenario) -> String {
    let solver = settings.solver.unwrap_or(base.planner.solver);
    format!(
        "- planner: solver {}, formulation {}, segments {}, {} max_iter {}, time limit {} s per \
         solve, tol {:e}, coarse_nodes {}, intermediate_nodes {}; {} run(s) per configuration",
        solver.as_str(),
        settings.formulation.as_str(),
        if settings.segments > 0 {
            settings.segments.to_string()
        } else if base.planner.segments > 0 {
            format!("{} (scenario)", base.planner.segments)
        } else {
            "automatic (K = N/10 rounded down; N/5 from N = 80)".to_string()
        },
        solver.as_str().to_uppercase(),
        settings.max_iter.unwrap_or(base.planner.max_iter),
        base.planner.time_limit_s,
        base.planner.tol,
        base.planner.coarse_nodes,
        base.planner.intermediate_nodes,
        settings.repeats
    )
}

/// The header of `bench.md`: where, when and how the run was made, and its result.
fn header(header: &Header, settings: &BenchSettings, rows: &[Row]) -> String {
    let base = &header.base;
    let mut s = String::from("# auv bench\n\n");
    let _ = writeln!(s, "- date: {}", header.date);
    let _ = writeln!(s, "- command: `{}`", header.command_line);
    let _ = writeln!(s, "- commit: {}", header.commit);
    let _ = writeln!(s, "- machine: {}", header.machine.describe());
    let _ = writeln!(
        s,
        "- load average (1, 5, 15 min): {} at the start, {} at the end",
        header.load.0, header.load.1
    );
    let _ = writeln!(
        s,
        "- build: {}",
        if cfg!(debug_assertions) {
            "debug (timings are not representative; use `cargo run --release -- bench`)"
        } else {
            "release"
        }
    );
    let _ = writeln!(
        s,
        "- base scenario: {} (`{}`, {} obstacles, {} m × {} m)",
        header.base_label,
        base.name,
        base.obstacles.len(),
        base.bounds.x[1] - base.bounds.x[0],
        base.bounds.y[1] - base.bounds.y[0]
    );
    let _ = writeln!(s, "{}", planner_line(settings, base));
    let total = rows.len();
    let failed = rows.iter().filter(|r| r.failed() > 0).count();
    let _ = writeln!(
        s,
        "- result: {total} configurations, {failed} with a run that did not succeed; \
         {:.1} s wall time in all\n",
        header.wall_time_s
    );
    s
}

/// `bench.md`: the header, the tables and what the columns mean.
pub fn markdown(header_info: &Header, settings: &BenchSettings, rows: &[Row]) -> String {
    let mut s = header(header_info, settings, rows);
    s.push_str(&tables(rows, settings));
    s.push_str(&columns_section());
    s
}

/// What the columns of the tables and of `bench.csv` mean.
pub fn columns_section() -> String {
    let shown: Vec<Column<Row>> = TABLE.iter().map(|c| c.column).collect();
    format!(
        "## Columns\n\n\
         Every configuration is planned `runs` times with `planner::plan` (as `auv plan` \
         does). The times are the plans' wall times over the runs; every other column is from \
         the run of median time (the faster middle one for an even count). The counters from \
         QP solves to PD tests are of the last SQP solve (the one on the plan's own mesh). The \
         split is in % of the plan's wall time and adds up to 100.\n\n\
         {}\n\
         `bench.csv` has one row per configuration, the times and the split in seconds:\n\n\
         {}",
        table::reference(&shown),
        table::reference(&super::csv::COLUMNS)
    )
}

#[cfg(test)]
mod tests {
    use super::super::test_util::{measured, one_case};
    use super::*;
    use model::GuessKind;

    #[test]
    fn rows_have_a_cell_per_heading() {
        let row = Row {
            case: one_case(),
            outcomes: vec![
                measured("converged", true, 3.0),
                measured("max_time", false, 9.0),
            ],
        };
        let head = table_head();
        let table = table_row(&row);
        for line in head.lines() {
            assert_eq!(line.matches('|').count(), TABLE.len() + 1, "{line}");
        }
        assert_eq!(table.matches('|').count(), TABLE.len() + 1, "{table}");
        assert!(table.contains("**converged ×1, max_time ×1**"), "{table}");
        // no plan at all: empty measurements, still the right width
        let none = Row {
            case: one_case(),
            outcomes: vec![super::super::Outcome::Error("boom".into())],
        };
        assert_eq!(table_row(&none).matches('|').count(), TABLE.len() + 1);
    }

    #[test]
    fn the_obstacle_sweep_has_one_table_per_kind() {
        use super::super::obstacles::ObstacleKind;
        let settings = BenchSettings {
            nodes: vec![10],
            obstacle_counts: vec![4, 8],
            obstacle_kinds: vec![
                ObstacleKind::Ellipse,
                ObstacleKind::P(4),
                ObstacleKind::Moving,
            ],
            obstacle_nodes: 10,
            objectives: vec!["min-time".into()],
            guesses: vec![GuessKind::Spline],
            ..Default::default()
        };
        let cs = super::super::cases(&Scenario::paper(), &settings).expect("cases");
        let rows: Vec<Row> = cs
            .iter()
            .map(|c| Row {
                case: c.clone(),
                outcomes: vec![measured(
                    "converged",
                    true,
                    1e-3 * c.scenario.obstacles.len() as f64,
                )],
            })
            .collect();
        let md = tables(&rows, &settings);
        let headings: Vec<&str> = md.lines().filter(|l| l.starts_with("## ")).collect();
        assert_eq!(
            headings,
            [
                "## Node sweep: scenario `paper` (4 obstacles)",
                "## Obstacle sweep: random circles and ellipses in 60 m × 60 m, seed 1, N = 10",
                "## Obstacle sweep, kind `p4`: random rotated P-criterion shapes (p = 4) in \
                 60 m × 60 m, seed 1, N = 10",
                "## Obstacle sweep, kind `moving`: random circles and ellipses, every other one \
                 moving (4-8 m in 30-60 s, then standing) in 60 m × 60 m, seed 1, N = 10",
            ]
        );
        // each kind its table (one head each: 4) and its growth fit over 4 and 8 obstacles
        assert_eq!(
            md.matches("| obstacles | N | segments |").count(),
            4,
            "{md}"
        );
        assert_eq!(md.matches("Growth with obstacles").count(), 3, "{md}");
        assert_eq!(
            md.matches("| min-time | spline | 4 … 8 (2) |").count(),
            3,
            "{md}"
        );
        // the rows of a kind are under its heading
        let p4 = md.find("kind `p4`").expect("p4");
        let moving = md.find("kind `moving`").expect("moving");
        let rows_of = |from: usize, to: usize| {
            md[from..to]
                .lines()
                .filter(|l| l.starts_with("| 4 | 10 |") || l.starts_with("| 8 | 10 |"))
                .count()
        };
        assert_eq!(
            rows_of(md.find("## Obstacle sweep:").expect("ellipse"), p4),
            2
        );
        assert_eq!(rows_of(p4, moving), 2);
        assert_eq!(rows_of(moving, md.len()), 2);
    }

    #[test]
    fn every_column_is_explained() {
        let md = columns_section();
        for c in TABLE.iter().map(|c| c.column.name) {
            assert!(md.contains(&format!("| `{c}` |")), "{c}");
        }
        for c in &super::super::csv::COLUMNS {
            assert!(md.contains(&format!("| `{}` |", c.name)), "{}", c.name);
        }
    }

    #[test]
    fn growth_fits_each_series_and_leaves_failed_rows_out() {
        let settings = BenchSettings {
            // out of order: the series are sorted by size
            nodes: vec![40, 10, 80, 20],
            obstacle_counts: Vec::new(),
            objectives: vec!["min-time".into()],
            guesses: vec![GuessKind::Linear, GuessKind::Spline],
            ..Default::default()
        };
        let cs = super::super::cases(&Scenario::paper(), &settings).expect("cases");
        // linear guess: t = 1e-4 N² up to N = 40, then N³ (8x from 40 to 80; least squares
        // over the four: p = 2.3, numpy's polyfit); spline: t = 1e-3 N, its N = 80 row failed
        let rows: Vec<Row> = cs
            .iter()
            .map(|c| {
                let n = c.nodes as f64;
                let (t, ok) = match c.guess {
                    GuessKind::Linear if c.nodes == 80 => (1e-4 * 1600.0 * 8.0, true),
                    GuessKind::Linear => (1e-4 * n * n, true),
                    _ => (1e-3 * n, c.nodes != 80),
                };
                let status = if ok { "converged" } else { "max_iterations" };
                Row {
                    case: c.clone(),
                    outcomes: vec![measured(status, ok, t)],
                }
            })
            .collect();
        let refs: Vec<&Row> = rows.iter().collect();
        let g = Growth::of(&refs, Sweep::Nodes);
        assert_eq!(g.len(), 2);
        let (lin, spl) = (&g[0], &g[1]);
        assert_eq!(lin.guess, GuessKind::Linear);
        assert_eq!(lin.points.len(), 4);
        assert_eq!(
            lin.points.iter().map(|p| p.0).collect::<Vec<_>>(),
            [10, 20, 40, 80]
        );
        assert!((lin.exponent().expect("p") - 2.3).abs() < 1e-9);
        assert!((lin.last_exponent().expect("p") - 3.0).abs() < 1e-9);
        // the helper's last solve takes 0.9 t in 10 iterations
        assert!((lin.per_iteration_exponent().expect("p") - 2.3).abs() < 1e-9);
        assert_eq!((spl.points.len(), spl.left_out), (3, 1));
        assert!((spl.exponent().expect("p") - 1.0).abs() < 1e-9);
        let table = growth_table(&refs, Sweep::Nodes);
        assert!(
            table.contains("| min-time | linear | 10 … 80 (4) |"),
            "{table}"
        );
        assert!(table.contains("10 … 40 (3), 1 left out"), "{table}");
        assert!(
            table.contains("| 0.010 → 1.280 | 2.30 | 3.00 | 2.30 |"),
            "{table}"
        );
        // a single size: no fit, no table
        assert!(growth_table(&refs[..2], Sweep::Nodes).is_empty());
    }
}
