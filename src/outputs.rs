//! Every file the program writes, and `docs/OUTPUTS.md`: the reference made from the list of
//! files below and the column tables of the CSV files ([`crate::table`]).
//!
//! `docs/OUTPUTS.md` is generated, never edited: the end-to-end test `outputs` fails when the
//! committed file differs from [`markdown`], and `UPDATE_OUTPUTS=1 cargo test --test e2e
//! outputs` rewrites it.

use crate::report::{certificates, costates, starts, summary, track, trajectory};
use crate::table;
use crate::{bench, pipeline};

/// One file (or family of files) an `auv` command writes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputFile {
    /// Its path in the output directory `DIR` (`<case>` for a case directory).
    pub path: &'static str,
    /// The commands that write it.
    pub commands: &'static str,
    /// What it holds.
    pub content: String,
}

/// Every file the commands write, in the order of the reference.
pub fn files() -> Vec<OutputFile> {
    let mut all = case_files();
    all.extend(command_files());
    all
}

/// A file whose content is plain text.
fn file(path: &'static str, commands: &'static str, content: &str) -> OutputFile {
    OutputFile {
        path,
        commands,
        content: content.to_string(),
    }
}

/// The files of one case directory (`<case>/…`).
fn case_files() -> Vec<OutputFile> {
    vec![
        file(
            "`<case>/plan.csv`",
            "plan, run, paper",
            "the plan at its nodes: start, every Legendre-Gauss point, goal ([trajectory \
             columns](#trajectory-files))",
        ),
        OutputFile {
            path: "`<case>/plan_dense.csv`",
            commands: "plan, run, paper",
            content: format!(
                "the continuous plan sampled at {} equally spaced times ([trajectory \
                 columns](#trajectory-files))",
                pipeline::DENSE_CSV_SAMPLES
            ),
        },
        file(
            "`<case>/costates.csv`",
            "plan, run, paper",
            "the plan's costates, Hamiltonian, switching functions and minimum-principle gap \
             at its LG points ([columns](#costatescsv))",
        ),
        file(
            "`FILE.csv` of `--guess-out`",
            "plan",
            "the initial guess at the transcription's nodes, nothing solved ([trajectory \
             columns](#trajectory-files)); readable back with `--guess`",
        ),
        file(
            "`summary.csv`",
            "plan, run, paper",
            "one row per plan (`auv plan`: the plan's row), per plan and tracker mode (`auv \
             run`, `auv paper`) ([columns](#summarycsv))",
        ),
        file(
            "`<case>/starts.csv`",
            "plan, run, paper",
            "one row per start of the multistart portfolio the plan was chosen from \
             ([columns](#startscsv)); `auv paper` writes it into \
             `<formulation>/portfolio-<objective>/`",
        ),
        file(
            "`<case>/starts.png`, `.svg`",
            "run, paper",
            "every start's planned path over the obstacles, converged ones solid, failed ones \
             dashed, the winner thick",
        ),
        file(
            "`certificates.csv`",
            "run, paper",
            "per plan, the certifier's findings on its continuous path \
             ([columns](#certificatescsv))",
        ),
        file(
            "`<case>/track_open-loop.csv`, `<case>/track_pd.csv`",
            "run, paper",
            "the simulated runs of a converged plan, one row per plant step (`sim.dt_s`) plus \
             the final state ([columns](#tracked-runs))",
        ),
        file(
            "`<case>/track_replan.csv`, `<case>/replans.csv`",
            "run (`--tracker replan`)",
            "the replanning loop's run ([columns](#tracked-runs)) and one row per replan \
             ([columns](#replanscsv))",
        ),
        file(
            "`<case>/replanned.csv`",
            "run (`--tracker replan`)",
            "the trajectories the loop flew, the plan and every accepted replan's, every \
             0.5 s ([columns](#replannedcsv)); the viewer draws them",
        ),
        file(
            "`<case>/replans.png`, `.svg`",
            "run (`--tracker replan`)",
            "the path the replanning loop flew over the plan and every replan's trajectory",
        ),
        file(
            "`<case>/trajectory.png`, `.svg`",
            "run, paper",
            "obstacles, hull outlines along the plan, the planned and both tracked paths",
        ),
        file(
            "`<case>/thrust.png`, `velocity.png` (and `.svg`)",
            "run, paper",
            "planned and PD-applied thrust, planned and PD-tracked u, v, r against time",
        ),
        file(
            "`<case>/costates.png`, `.svg`",
            "run, paper",
            "the Hamiltonian (with −w1, its value at the optimum) and the costates λx, λy at \
             the LG points against time",
        ),
    ]
}

/// The files of a command's output directory besides its cases: the paper's report, the
/// bench's and the campaign's, and the marker.
fn command_files() -> Vec<OutputFile> {
    vec![
        file(
            "`paper.md`",
            "paper",
            "our numbers beside the paper's and the IPOPT reference, the certifier's \
             findings, the tracking results, the figures",
        ),
        file(
            "`figures/<formulation>-*.png`, `.svg`",
            "paper",
            "per formulation: the three trajectories, mean thrust and speed of scenarios 1 and \
             2 (the paper's Figure 3), thrust of scenarios 1 and 3 (Figure 5)",
        ),
        file(
            "`bench.md`",
            "bench",
            "the run's header (date, command, commit, machine, load), per sweep its table and \
             growth table, what the columns mean",
        ),
        file(
            "`bench.csv`",
            "bench",
            "one row per configuration ([columns](#benchcsv))",
        ),
        file(
            "`cases.csv`",
            "campaign",
            "one row per case × objective × guess × tracker: the campaign's columns, then \
             those of `summary.csv` ([columns](#casescsv))",
        ),
        file(
            "`campaign.md`",
            "campaign",
            "the spec in words, the rates (planned, hull clear, contradicted, arrived, \
             collided), distribution quantiles, the figures, the worst cases with the commands \
             that rerun them",
        ),
        file(
            "`figures/*_cdf.png`, `single_gap_hist.png` (and `.svg`)",
            "campaign",
            "CDFs per objective of plan time, terminal error and simulated clearance per \
             tracker; histogram of the single plan's gap to the portfolio's winner",
        ),
        file(
            "`spec.toml`, `state.toml`, `cases/K.csv`",
            "campaign",
            "the campaign directory's own state: the spec byte for byte, the case count and \
             shard, and each finished case's rows (what a resumed run skips and `merge` \
             copies)",
        ),
        file(
            "`.auv-output`",
            "plan, run, paper, campaign",
            "marker file naming the command and the `auv` version that wrote the directory \
             (`--force` replaces only a directory that holds it)",
        ),
    ]
}

/// A section on one CSV file: its heading, what to know about it, its column reference.
struct CsvSection {
    heading: &'static str,
    text: &'static str,
    columns: fn() -> String,
}

/// The CSV files' sections, in the order of [`files`].
const CSV_SECTIONS: [CsvSection; 10] = [
    CsvSection {
        heading: "Trajectory files",
        text: "`plan.csv`, `plan_dense.csv` and the file of `auv plan --guess-out`: one row \
               per sample of a trajectory, in time order. Numbers use Rust's shortest \
               round-trip formatting (they read back bit-exact). `auv plan --guess` reads \
               these columns back.",
        columns: || table::reference(&trajectory::COLUMNS),
    },
    CsvSection {
        heading: "summary.csv",
        text: "`auv plan` writes the plan columns only, one row; `auv run` and `auv paper` \
               write them followed by the tracker columns, one row per plan and tracker mode \
               (`open-loop`, then `pd`; `auv run --tracker` chooses them). A plan that did not converge is not tracked: its \
               rows name the mode and leave the other tracker columns empty. The plan's \
               numbers are written in exponent notation outside 1e-4 to 1e15, the tracker's \
               as shortest round-trip decimals; a quantity that does not exist (a clearance \
               without obstacles) is an empty cell.",
        columns: || table::reference(&summary::run_columns()),
    },
    CsvSection {
        heading: "starts.csv",
        text: "One row per start of the multistart portfolio (`planner::multistart`), in \
               start order: start 0 is the plan's own guess, then the spline and linear \
               guesses, then the shortest routes of further homotopy classes. A start's class \
               has one digit per obstacle in the scenario's order. `summary.csv` reports the \
               winner's plan (its `winner` column names it), or start 0's when no start \
               succeeded.",
        columns: || table::reference(&starts::columns()),
    },
    CsvSection {
        heading: "costates.csv",
        text: "One row per LG point of the plan, in time order: the costates mapped from \
               the last solve's multipliers (`planner::gpm::Costates`), the Hamiltonian, the \
               switching functions and the minimum-principle gap (docs/NUMERICS.md, \
               \"Costates and the Hamiltonian\"). \"cost\" is the unit of J: seconds when w1 \
               = 1 weighs tf. A plan without costates (a non-finite number on the way) has \
               the header only; a number that is not finite is an empty cell.",
        columns: || table::reference(&costates::columns()),
    },
    CsvSection {
        heading: "cases.csv",
        text: "One row per case × objective × guess × tracker of `auv campaign`, in case \
               order: the campaign's columns below, then every column of \
               [summary.csv](#summarycsv). The same spec gives the same file (the two time \
               columns aside) on any thread count, resumed or not, in one run or merged from \
               shards. A plan stopped by an internal error has its `error` cell set, status \
               `error` and empty numbers.",
        columns: || table::reference(&crate::campaign::rows::case_columns()),
    },
    CsvSection {
        heading: "certificates.csv",
        text: "One row per plan: what the certifier (`sim::certify`) finds on the continuous \
               planned path, with the scenario's hull (`hull_*`) and for the path itself, a \
               point (`path_*`). Obstacles are numbered from 0 in the scenario's order; a \
               contact or obstacle that does not exist is an empty cell.",
        columns: || table::reference(&certificates::COLUMNS),
    },
    CsvSection {
        heading: "Tracked runs",
        text: "`track_open-loop.csv`, `track_pd.csv` and `track_replan.csv`: one row per plant step of the \
               simulated run, plus the final state. The thrust is the applied (saturated) \
               thrust held over the step starting at `t_s`. Numbers as in the trajectory \
               files.",
        columns: || table::reference(&track::COLUMNS),
    },
    CsvSection {
        heading: "replans.csv",
        text: "One row per replan of the replanning loop (`auv run --tracker replan`, \
               docs/GUIDANCE.md), in time order: when its fix was taken, how it ended and \
               what it cost. A failed replan leaves the vehicle on the reference in force.",
        columns: || table::reference(&crate::report::replans::columns()),
    },
    CsvSection {
        heading: "replanned.csv",
        text: "The trajectories the replanning loop flew, in the order they were flown: the \
               plan (`replan` 0) and every replan whose trajectory replaced the reference, \
               each sampled every 0.5 s from its fix's time to its end and at its end. \
               `auv view --results` draws those flown by the slider time as thin lines.",
        columns: || table::reference(&crate::report::replanned::COLUMNS),
    },
    CsvSection {
        heading: "bench.csv",
        text: "One row per configuration of `auv bench` (sweep point × objective × guess). \
               The times are over the configuration's runs; the other measurements are of its \
               run of median time, the counters from `qp_solves` on of that plan's last SQP \
               solve. A configuration whose every run was a planner error has empty \
               measurement cells.",
        columns: || table::reference(&bench::csv::COLUMNS),
    },
];

/// The text of `docs/OUTPUTS.md`.
pub fn markdown() -> String {
    let mut s = String::from(
        "# Output files\n\n\
         <!-- Generated from the column tables in src/ (`auv::outputs::markdown`); do not \
         edit. Regenerate with `UPDATE_OUTPUTS=1 cargo test --test e2e outputs`. -->\n\n\
         Every file the `auv` commands write. `DIR` is the command's `--out` directory; \
         `<case>` a case directory in it: `DIR` itself for `auv plan`, \
         `DIR/<scenario>/<objective>` for `auv run`, `DIR/<formulation>/<case>` for `auv \
         paper`. Every CSV file has a header line with the column names below, units as \
         suffixes of the names.\n\n\
         | file | written by `auv` | content |\n|---|---|---|\n",
    );
    for f in files() {
        s.push_str(&format!(
            "| {} | {} | {} |\n",
            f.path, f.commands, f.content
        ));
    }
    for section in &CSV_SECTIONS {
        s.push_str(&format!(
            "\n## {}\n\n{}\n\n{}",
            section.heading,
            section.text,
            (section.columns)()
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reference_lists_every_column_of_every_csv_file() {
        let md = markdown();
        let mut names: Vec<&str> = table::names(&trajectory::COLUMNS);
        names.extend(table::names(&summary::run_columns()));
        names.extend(table::names(&crate::campaign::rows::case_columns()));
        names.extend(table::names(&certificates::COLUMNS));
        names.extend(table::names(&track::COLUMNS));
        names.extend(table::names(&bench::csv::COLUMNS));
        for name in names {
            assert!(md.contains(&format!("| `{name}` |")), "{name}");
        }
        // the links of the file list lead to sections (GitHub's anchors)
        for anchor in md.match_indices("](#").map(|(i, _)| {
            let rest = &md[i + 3..];
            &rest[..rest.find(')').unwrap_or(0)]
        }) {
            let heading = CSV_SECTIONS
                .iter()
                .any(|c| c.heading.to_lowercase().replace(' ', "-").replace('.', "") == anchor);
            assert!(heading, "no section for #{anchor}");
        }
    }

    #[test]
    fn the_marker_is_listed() {
        let marker = format!("`{}`", crate::output::MARKER);
        assert!(files().iter().any(|f| f.path == marker), "{marker}");
    }

    #[test]
    fn column_docs_fit_in_a_table_cell() {
        let mut docs: Vec<&str> = trajectory::COLUMNS.iter().map(|c| c.doc).collect();
        docs.extend(summary::run_columns().iter().map(|c| c.doc));
        docs.extend(crate::campaign::rows::case_columns().iter().map(|c| c.doc));
        docs.extend(certificates::COLUMNS.iter().map(|c| c.doc));
        docs.extend(costates::columns().iter().map(|c| c.doc));
        docs.extend(track::COLUMNS.iter().map(|c| c.doc));
        docs.extend(bench::csv::COLUMNS.iter().map(|c| c.doc));
        docs.extend(bench::markdown::TABLE.iter().map(|c| c.column.doc));
        for doc in docs {
            assert!(!doc.is_empty() && !doc.contains(['|', '\n']), "{doc:?}");
        }
    }
}
