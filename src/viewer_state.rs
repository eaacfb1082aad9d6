//! The state behind `auv view`, free of any GUI type so that it builds and is tested
//! without the `viewer` feature (and without a display).
//!
//! ```text
//! ViewerState
//!  ├─ scenario            the scenario file (default scenarios/paper.toml)
//!  ├─ selection           objective, guess, formulation, N   ──► PlanOptions
//!  ├─ cases               loaded from `auv run --out DIR` or planned here; one is shown
//!  ├─ job                 a plan in flight on a worker thread, polled each frame
//!  └─ playback            slider time, play/pause, speed ──► vehicle state at t
//! ```
//!
//! A re-plan runs [`crate::pipeline::run_case`] (plan, certify, track in both modes) on a
//! worker thread; [`ViewerState::poll`] picks its answer up without blocking. A failed plan
//! or an error arrives as text in [`ViewerState::error`], never as a panic of the viewer.

mod playback;
mod results;
mod series;
mod worker;

use std::path::{Path, PathBuf};

use model::{Control, Formulation, GuessKind, Scenario, State};
use planner::PlanOptions;
use tracker::Mode;

use crate::pipeline::{self, CaseResult};

pub use playback::{DEFAULT_SPEED, Playback, SPEED_RANGE, SPEEDS};
pub use results::{load as load_results, read_series};
pub use series::{MAX_DRAWN_SAMPLES, Series, hull_outline, min_clearance_m, shape_outline};
pub use worker::{Answer, Notify, PlanJob, Poll};

/// The scenario opened when none is given.
pub const DEFAULT_SCENARIO: &str = "scenarios/paper.toml";

/// Fewest and most LG points the node control offers (the planner's own range).
pub const NODES_RANGE: [usize; 2] = [model::MIN_NODES, model::MAX_NODES];

/// What to plan: the choices of the viewer's controls.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Selection {
    /// Objective name (one of the scenario's).
    pub objective: String,
    /// Built-in initial guess.
    pub guess: GuessKind,
    /// Obstacle formulation.
    pub formulation: Formulation,
    /// Number of LG points.
    pub nodes: usize,
}

impl Selection {
    /// The scenario's defaults: its first objective, `initial_guess`, formulation and `nodes`.
    pub fn defaults(sc: &Scenario) -> Self {
        Self {
            objective: sc
                .objectives
                .first()
                .map(|o| o.name.clone())
                .unwrap_or_default(),
            guess: sc.initial_guess,
            formulation: sc.planner.formulation,
            nodes: sc.nodes,
        }
    }

    /// The planner options of this selection (every field set).
    pub fn options(&self) -> PlanOptions {
        PlanOptions {
            objective: Some(self.objective.clone()),
            guess: Some(self.guess.into()),
            nodes: Some(self.nodes),
            formulation: Some(self.formulation),
            ..Default::default()
        }
    }

    /// `joint, spline guess, safe, N = 50`.
    pub fn label(&self) -> String {
        format!(
            "{}, {} guess, {}, N = {}",
            self.objective,
            self.guess.as_str(),
            self.formulation.as_str(),
            self.nodes
        )
    }
}

/// Where a case came from.
#[derive(Debug, Clone, PartialEq)]
pub enum Origin {
    /// Read from this case directory of an `auv run` output.
    Results(PathBuf),
    /// Planned in the viewer.
    Planned,
}

/// The numbers shown next to the plots; `None` where a quantity does not exist (no
/// obstacles, not tracked) or was not in the results.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Summary {
    /// Solver status (`converged`, `max_iterations`, ...).
    pub status: String,
    /// True for `converged` and `acceptable`.
    pub converged: bool,
    /// SQP iterations.
    pub iterations: Option<usize>,
    /// Solve time, s.
    pub solve_time_s: Option<f64>,
    /// Final time tf, s.
    pub tf_s: Option<f64>,
    /// Cost J.
    pub cost: Option<f64>,
    /// Thrust energy ∫(Tu² + Tv² + Tr²) dt, N²·s.
    pub energy: Option<f64>,
    /// Smallest clearance over the continuous planned path, m.
    pub min_clearance_m: Option<f64>,
    /// Collisions of each tracked run.
    pub collisions: Vec<(Mode, usize)>,
    /// The certifier's one-line finding (planned cases only).
    pub certification: Option<String>,
}

/// One trajectory the replanning loop flew, as a thin path.
#[derive(Debug, Clone, PartialEq)]
pub struct Replanned {
    /// When it began to be flown (its fix's time; the plan's start for the plan), s.
    pub t_from_s: f64,
    /// Its positions, m.
    pub path: Vec<[f64; 2]>,
}

impl Replanned {
    /// The paths of `replanned.csv`'s rows ([`crate::report::replanned::rows`]), in order.
    pub fn from_rows(rows: &[crate::report::replanned::Row]) -> Vec<Self> {
        let mut out: Vec<(usize, Self)> = Vec::new();
        for r in rows {
            match out.last_mut() {
                Some((k, p)) if *k == r.replan => p.path.push([r.x_m, r.y_m]),
                _ => out.push((
                    r.replan,
                    Self {
                        t_from_s: r.t_from_s,
                        path: vec![[r.x_m, r.y_m]],
                    },
                )),
            }
        }
        out.into_iter().map(|(_, p)| p).collect()
    }
}

/// One objective's plan and tracked runs, as the viewer draws them.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Objective name.
    pub objective: String,
    /// Initial guess used (`linear`, `spline` or a file name).
    pub guess: String,
    /// Formulation used (`safe`, `paper`).
    pub formulation: String,
    /// LG points, when known.
    pub nodes: Option<usize>,
    /// The planned trajectory, densely sampled, with the hull clearance.
    pub planned: Series,
    /// The tracked runs (none when the plan did not converge).
    pub tracks: Vec<(Mode, Series)>,
    /// The trajectories the replanning loop flew, in the order flown: the plan, then every
    /// accepted replan's (empty without the loop).
    pub replanned: Vec<Replanned>,
    /// The summary numbers.
    pub summary: Summary,
    /// Where it came from.
    pub origin: Origin,
}

impl Case {
    /// A case computed by [`pipeline::run_case`].
    pub fn from_result(sc: &Scenario, r: &CaseResult) -> Self {
        let p = &r.plan;
        let finite = |v: f64| v.is_finite().then_some(v);
        let summary = Summary {
            status: p.status.as_str().to_string(),
            converged: p.status.is_success(),
            iterations: Some(p.iterations),
            solve_time_s: finite(p.solve_time_s),
            tf_s: finite(p.tf_s),
            cost: finite(p.cost),
            energy: finite(p.energy),
            min_clearance_m: finite(p.min_clearance_path_m),
            collisions: r
                .tracks
                .iter()
                .map(|t| (t.metrics.mode, t.metrics.n_collisions()))
                .collect(),
            certification: Some(crate::report::certification_text(&r.certification)),
        };
        Self {
            objective: p.objective.clone(),
            guess: p.guess.clone(),
            formulation: p.formulation.as_str().to_string(),
            nodes: Some(p.nodes),
            planned: Series::with_hull_clearance(sc, p.dense(pipeline::DENSE_CSV_SAMPLES)),
            tracks: r
                .tracks
                .iter()
                .map(|t| {
                    (
                        t.metrics.mode,
                        Series::from_track(t).decimated(MAX_DRAWN_SAMPLES),
                    )
                })
                .collect(),
            replanned: r.guided.as_ref().map_or_else(Vec::new, |g| {
                Replanned::from_rows(&crate::report::replanned::rows(&g.trajectories))
            }),
            summary,
            origin: Origin::Planned,
        }
    }

    /// The replanning loop's trajectories flown by `t_s` (begun at or before it); the last
    /// is the one in force.
    pub fn replanned_by(&self, t_s: f64) -> &[Replanned] {
        let n = self.replanned.partition_point(|r| r.t_from_s <= t_s);
        &self.replanned[..n]
    }

    /// The tracked run of `mode`, if any.
    pub fn track(&self, mode: Mode) -> Option<&Series> {
        self.tracks.iter().find(|(m, _)| *m == mode).map(|(_, s)| s)
    }

    /// The last time of the plan and its tracked runs, s.
    pub fn t_end_s(&self) -> f64 {
        self.tracks
            .iter()
            .map(|(_, s)| s.t_end_s())
            .fold(self.planned.t_end_s(), f64::max)
    }

    /// `joint: spline guess, safe, N = 50 (from results)`.
    pub fn label(&self) -> String {
        format!(
            "{}: {} guess, {}, N = {} ({})",
            self.objective,
            self.guess,
            self.formulation,
            self.nodes
                .map(|n| n.to_string())
                .unwrap_or_else(|| "?".into()),
            match self.origin {
                Origin::Results(_) => "from results",
                Origin::Planned => "planned here",
            }
        )
    }
}

/// Everything the viewer shows and can change; see the module docs.
pub struct ViewerState {
    /// The scenario (bounds, obstacles, hull, objectives).
    pub scenario: Scenario,
    /// Its file.
    pub scenario_path: PathBuf,
    /// The results directory, when opened with one.
    pub results_dir: Option<PathBuf>,
    /// The controls' choices for the next plan.
    pub selection: Selection,
    /// Slider and play state.
    pub playback: Playback,
    cases: Vec<Case>,
    current: Option<usize>,
    job: Option<PlanJob>,
    notify: Option<Notify>,
    status: String,
    error: Option<String>,
}

impl std::fmt::Debug for ViewerState {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ViewerState")
            .field("scenario", &self.scenario.name)
            .field("selection", &self.selection)
            .field("cases", &self.cases.len())
            .field("current", &self.current)
            .field("planning", &self.is_planning())
            .field("status", &self.status)
            .field("error", &self.error)
            .finish_non_exhaustive()
    }
}

impl ViewerState {
    /// The viewer on a scenario, with nothing planned yet.
    pub fn new(scenario: Scenario, scenario_path: PathBuf) -> Self {
        let selection = Selection::defaults(&scenario);
        Self {
            status: format!("scenario {:?} loaded", scenario.name),
            scenario,
            scenario_path,
            results_dir: None,
            selection,
            playback: Playback::default(),
            cases: Vec::new(),
            current: None,
            job: None,
            notify: None,
            error: None,
        }
    }

    /// Opens a scenario file.
    ///
    /// # Errors
    /// The scenario's error (invalid input) when the file cannot be read or is invalid.
    pub fn open_scenario(path: &Path) -> anyhow::Result<Self> {
        let sc = Scenario::from_file(path)?;
        Ok(Self::new(sc, path.to_path_buf()))
    }

    /// Opens a scenario file and the results of a finished `auv run --out DIR` for it; the
    /// first objective with results is shown.
    ///
    /// # Errors
    /// Invalid input for an invalid scenario or a directory without results for it.
    pub fn open_results(scenario_path: &Path, dir: &Path) -> anyhow::Result<Self> {
        let mut s = Self::open_scenario(scenario_path)?;
        s.load_results(dir)?;
        Ok(s)
    }

    /// Adds the results of a finished `auv run --out DIR` for this scenario and shows the
    /// first objective with results.
    ///
    /// # Errors
    /// Invalid input for a directory without readable results for the scenario; nothing
    /// changes then.
    pub fn load_results(&mut self, dir: &Path) -> anyhow::Result<()> {
        let cases = results::load(&self.scenario, dir)?;
        let n = cases.len();
        let first = self.cases.len();
        self.cases.extend(cases);
        self.results_dir = Some(dir.to_path_buf());
        self.show(first);
        self.status = format!(
            "loaded {n} objective(s) of {:?} from {}",
            self.scenario.name,
            dir.display()
        );
        Ok(())
    }

    /// Sets what is called on the worker thread when a plan finishes (e.g. a repaint
    /// request of the window).
    pub fn set_notify(&mut self, notify: Notify) {
        self.notify = Some(notify);
    }

    /// The case shown, if any.
    pub fn current(&self) -> Option<&Case> {
        self.current.and_then(|k| self.cases.get(k))
    }

    /// The index of the case shown in [`Self::cases`].
    pub fn current_index(&self) -> Option<usize> {
        self.current
    }

    /// Every case loaded or planned so far.
    pub fn cases(&self) -> &[Case] {
        &self.cases
    }

    /// The status line.
    pub fn status(&self) -> &str {
        &self.status
    }

    /// The last error (a failed plan, a bad choice), until the next successful action.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// Shows case `k` (ignored when out of range) and fits the slider to it.
    pub fn show(&mut self, k: usize) {
        if let Some(case) = self.cases.get(k) {
            self.current = Some(k);
            self.selection.objective = case.objective.clone();
            self.playback.set_end(case.t_end_s());
        }
    }

    /// Switches the objective: shows the latest case of that objective (from the results
    /// or planned earlier), or starts planning it with the current choices.
    ///
    /// # Errors
    /// Invalid input when the scenario has no such objective (also kept in
    /// [`Self::error`]); nothing changes then.
    pub fn select_objective(&mut self, name: &str) -> anyhow::Result<()> {
        if self.scenario.objective(name).is_none() {
            let msg = format!(
                "the scenario has no objective {name:?} (it has: {})",
                self.scenario
                    .objectives
                    .iter()
                    .map(|o| o.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
            self.error = Some(msg.clone());
            return Err(crate::error::invalid_input(msg));
        }
        self.selection.objective = name.to_string();
        self.error = None;
        match self.cases.iter().rposition(|c| c.objective == name) {
            Some(k) => {
                self.show(k);
                self.status = format!("showing {}", self.cases[k].label());
            }
            None => self.start_plan(),
        }
        Ok(())
    }

    /// Sets the node count, clamped to [`NODES_RANGE`] (the planner checks what it needs
    /// beyond that, e.g. the segment split, and reports it as an error).
    pub fn set_nodes(&mut self, nodes: usize) {
        self.selection.nodes = nodes.clamp(NODES_RANGE[0], NODES_RANGE[1]);
    }

    /// Starts planning the current selection on a worker thread; a plan still in flight is
    /// abandoned (its answer is dropped when it arrives).
    pub fn start_plan(&mut self) {
        let label = self.selection.label();
        match PlanJob::spawn(
            self.scenario.clone(),
            self.selection.options(),
            label.clone(),
            self.notify.clone(),
        ) {
            Ok(job) => {
                self.job = Some(job);
                self.error = None;
                self.status = format!("planning {label} ...");
            }
            Err(e) => {
                self.error = Some(e);
            }
        }
    }

    /// True while a plan is in flight.
    pub fn is_planning(&self) -> bool {
        self.job.is_some()
    }

    /// Seconds the plan in flight has been running.
    pub fn planning_elapsed_s(&self) -> Option<f64> {
        self.job.as_ref().map(|j| j.elapsed().as_secs_f64())
    }

    /// Picks up the answer of the plan in flight, without blocking. Returns true when one
    /// arrived: the new case is shown, or the error is in [`Self::error`].
    pub fn poll(&mut self) -> bool {
        let Some(job) = &self.job else { return false };
        let answer = match job.poll() {
            Poll::Running => return false,
            Poll::Done(answer) => answer,
        };
        let label = job.label.clone();
        let secs = job.elapsed().as_secs_f64();
        self.job = None;
        match answer {
            Ok(case) => {
                let converged = case.summary.converged;
                let status = case.summary.status.clone();
                self.cases.push(*case);
                self.show(self.cases.len() - 1);
                self.playback.set_time(0.0);
                if converged {
                    self.error = None;
                    self.status = format!("planned {label} in {secs:.1} s: {status}");
                } else {
                    self.status = format!("planned {label} in {secs:.1} s");
                    self.error = Some(format!(
                        "the plan did not converge (status {status}); it is shown but was not \
                         tracked"
                    ));
                }
            }
            Err(e) => {
                self.status = format!("planning {label} failed");
                self.error = Some(e);
            }
        }
        true
    }

    /// The planned state and thrust at the slider time; `None` with nothing shown.
    pub fn planned_at(&self) -> Option<(State, Control)> {
        self.current()?.planned.at(self.playback.t_s())
    }

    /// The state of the tracked run of `mode` at the slider time.
    pub fn tracked_at(&self, mode: Mode) -> Option<State> {
        Some(self.current()?.track(mode)?.at(self.playback.t_s())?.0)
    }

    /// Advances playback by `wall_dt_s` of real time; true when the time shown changed.
    pub fn tick(&mut self, wall_dt_s: f64) -> bool {
        self.playback.advance(wall_dt_s)
    }
}

#[cfg(test)]
mod tests;
