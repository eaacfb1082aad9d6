//! The configurations of a run: every sweep point × objective × guess, checked and generated
//! before anything is planned.

use model::{Formulation, GuessKind, Scenario, SolverKind};
use planner::PlanOptions;

use super::obstacles::{self, ObstacleKind};
use super::settings::{BenchSettings, Sweep};
use crate::error::invalid_input;

/// One configuration: a scenario and the options of its plans.
#[derive(Debug, Clone)]
pub struct Case {
    /// The sweep it belongs to.
    pub sweep: Sweep,
    /// The scenario planned (the base one, or a generated one).
    pub scenario: Scenario,
    /// The kind of the generated obstacles (obstacle sweep only).
    pub obstacle_kind: Option<ObstacleKind>,
    /// Total LG points N.
    pub nodes: usize,
    /// Objective name.
    pub objective: String,
    /// Initial guess.
    pub guess: GuessKind,
    /// Obstacle formulation.
    pub formulation: Formulation,
    /// NLP solver (the same for the whole run).
    pub solver: SolverKind,
    /// The options passed to the planner.
    pub options: PlanOptions,
}

impl Case {
    /// `paper N=30 min-time spline`.
    pub fn label(&self) -> String {
        format!(
            "{} N={} {} {}",
            self.scenario.name,
            self.nodes,
            self.objective,
            self.guess.as_str()
        )
    }
}

/// The first element of `v` that appears twice.
fn duplicate<T: PartialEq>(v: &[T]) -> Option<&T> {
    v.iter()
        .enumerate()
        .find(|(i, x)| v[..*i].contains(x))
        .map(|(_, x)| x)
}

/// Checks the settings that do not depend on the base scenario: counts, limits, lists
/// without repeats, node counts and their segments.
fn check(s: &BenchSettings) -> anyhow::Result<()> {
    if s.repeats == 0 {
        return Err(invalid_input("--repeats: must be >= 1"));
    }
    if let Some(m) = s.max_iter
        && !(1..=model::scenario::MAX_ITER_LIMIT).contains(&m)
    {
        return Err(invalid_input(format!(
            "--max-iter: must be in 1..={}, got {m}",
            model::scenario::MAX_ITER_LIMIT
        )));
    }
    if s.nodes.is_empty() && s.obstacle_counts.is_empty() {
        return Err(invalid_input(
            "nothing to run: --nodes and --obstacles are both empty",
        ));
    }
    if s.guesses.is_empty() {
        return Err(invalid_input("--guesses: give at least one guess"));
    }
    if let Some(n) = duplicate(&s.nodes) {
        return Err(invalid_input(format!("--nodes: {n} is listed twice")));
    }
    if let Some(n) = duplicate(&s.obstacle_counts) {
        return Err(invalid_input(format!("--obstacles: {n} is listed twice")));
    }
    if !s.obstacle_counts.is_empty() && s.obstacle_kinds.is_empty() {
        return Err(invalid_input(format!(
            "--obstacle-kinds: give at least one kind ({})",
            ObstacleKind::NAMES
        )));
    }
    if let Some(k) = duplicate(&s.obstacle_kinds) {
        return Err(invalid_input(format!(
            "--obstacle-kinds: {k} is listed twice"
        )));
    }
    if let Some(g) = duplicate(&s.guesses) {
        return Err(invalid_input(format!(
            "--guesses: {} is listed twice",
            g.as_str()
        )));
    }
    if let Some(o) = duplicate(&s.objectives) {
        return Err(invalid_input(format!("--objectives: {o} is listed twice")));
    }
    check_node_counts(s)
}

/// Every node count of the run is a plan's, and splits into `--segments` segments.
fn check_node_counts(s: &BenchSettings) -> anyhow::Result<()> {
    let mut node_counts: Vec<(&str, usize)> = s.nodes.iter().map(|&n| ("--nodes", n)).collect();
    if !s.obstacle_counts.is_empty() {
        node_counts.push(("--obstacle-nodes", s.obstacle_nodes));
    }
    for &(option, n) in &node_counts {
        if !model::is_plan_nodes(n) {
            return Err(invalid_input(format!(
                "{option}: {n} is not in {}..={}",
                model::MIN_NODES,
                model::MAX_NODES
            )));
        }
        let k = s.segments;
        if k > 0 && n / k < 2 {
            return Err(invalid_input(format!(
                "--segments {k}: N = {n} ({option}) cannot be split into {k} segments of >= 2 \
                 LG points"
            )));
        }
    }
    Ok(())
}

/// The objectives of the run: those asked for, which the base scenario must have, or all of
/// its own.
fn objectives(base: &Scenario, s: &BenchSettings) -> anyhow::Result<Vec<String>> {
    if s.objectives.is_empty() {
        return Ok(base.objectives.iter().map(|o| o.name.clone()).collect());
    }
    for o in &s.objectives {
        if base.objective(o).is_none() {
            return Err(invalid_input(format!(
                "--objectives: the base scenario {:?} has no objective {o:?} (it has: {})",
                base.name,
                base.objectives
                    .iter()
                    .map(|o| o.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    Ok(s.objectives.clone())
}

/// A scenario of the run: its sweep, the scenario, its node count and, in the obstacle
/// sweep, the kind of its obstacles.
type SweepPoint = (Sweep, Scenario, usize, Option<ObstacleKind>);

/// The scenarios of the run with their sweep and node count: the base scenario per node
/// count, then per obstacle kind (in the order given) one generated scenario per obstacle
/// count.
fn scenarios(base: &Scenario, s: &BenchSettings) -> anyhow::Result<Vec<SweepPoint>> {
    let layout = obstacles::Layout::square_60m();
    let mut out: Vec<SweepPoint> = s
        .nodes
        .iter()
        .map(|&n| (Sweep::Nodes, base.clone(), n, None))
        .collect();
    for &kind in &s.obstacle_kinds {
        for &count in &s.obstacle_counts {
            // the ellipse field's messages are those of the sweep before it had kinds
            let option = match kind {
                ObstacleKind::Ellipse => format!("--obstacles {count}"),
                _ => format!("--obstacles {count} --obstacle-kinds {kind}"),
            };
            let obs = obstacles::field(&layout, kind, count, s.seed).map_err(|e| {
                invalid_input(format!("{option}: {e} (60 m x 60 m area, seed {})", s.seed))
            })?;
            let sc = obstacles::scenario_of(base, &layout, kind, obs, s.seed).map_err(|e| {
                invalid_input(format!("{option}: the generated scenario is invalid: {e}"))
            })?;
            out.push((Sweep::Obstacles, sc, s.obstacle_nodes, Some(kind)));
        }
    }
    Ok(out)
}

/// The planner's options of one configuration.
fn options(
    objective: &str,
    guess: GuessKind,
    nodes: usize,
    solver: SolverKind,
    s: &BenchSettings,
) -> PlanOptions {
    PlanOptions {
        objective: Some(objective.to_string()),
        guess: Some(guess.into()),
        nodes: Some(nodes),
        segments: (s.segments > 0).then_some(s.segments),
        formulation: Some(s.formulation),
        solver: Some(solver),
        ..Default::default()
    }
}

/// The configurations of a run, in run order: the node sweep (N × objective × guess), then
/// the obstacle sweep (kind × count × objective × guess), all with one solver (`s.solver`, else
/// the base scenario's). Every argument is checked and every scenario generated here,
/// before anything is planned.
///
/// # Errors
/// Invalid input naming the option: an empty run, a repeated list entry, a node count out
/// of 2..=400, a segment count that does not divide a node count, an objective the base
/// scenario does not have, zero repeats or iterations, an obstacle count that does not fit
/// the area, no or a repeated obstacle kind.
pub fn cases(base: &Scenario, s: &BenchSettings) -> anyhow::Result<Vec<Case>> {
    check(s)?;
    let objectives = objectives(base, s)?;
    let solver = s.solver.unwrap_or(base.planner.solver);
    let mut base = base.clone();
    if let Some(m) = s.max_iter {
        base.planner.max_iter = m;
    }
    let mut out = Vec::new();
    for (sweep, sc, nodes, obstacle_kind) in scenarios(&base, s)? {
        for objective in &objectives {
            for &guess in &s.guesses {
                out.push(Case {
                    sweep,
                    scenario: sc.clone(),
                    obstacle_kind,
                    nodes,
                    objective: objective.clone(),
                    guess,
                    formulation: s.formulation,
                    solver,
                    options: options(objective, guess, nodes, solver, s),
                });
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::is_user_error;

    #[test]
    fn cases_cover_the_sweeps_in_order() {
        let settings = BenchSettings {
            nodes: vec![10, 20],
            obstacle_counts: vec![4],
            obstacle_nodes: 20,
            guesses: vec![GuessKind::Linear, GuessKind::Spline],
            max_iter: Some(7),
            ..Default::default()
        };
        let cs = cases(&Scenario::paper(), &settings).expect("cases");
        // 2 node counts + 1 obstacle count, x 2 objectives x 2 guesses
        assert_eq!(cs.len(), 12);
        assert!(cs[..8].iter().all(|c| c.sweep == Sweep::Nodes));
        assert!(cs[8..].iter().all(|c| c.sweep == Sweep::Obstacles));
        assert_eq!(cs[0].label(), "paper N=10 min-time linear");
        assert_eq!(cs[8].scenario.obstacles.len(), 4);
        assert_eq!(cs[8].nodes, 20);
        assert!(cs.iter().all(|c| c.scenario.planner.max_iter == 7));
        assert!(
            cs.iter()
                .all(|c| c.options.formulation == Some(Formulation::Paper))
        );
        // one solver for the whole run: the scenario's (the default, ipm), or the one asked for
        assert!(
            cs.iter()
                .all(|c| c.solver == SolverKind::Ipm && c.options.solver == Some(SolverKind::Ipm))
        );
        let sqp = BenchSettings {
            solver: Some(SolverKind::Sqp),
            ..settings
        };
        let cs = cases(&Scenario::paper(), &sqp).expect("cases");
        assert!(
            cs.iter()
                .all(|c| c.solver == SolverKind::Sqp && c.options.solver == Some(SolverKind::Sqp))
        );
    }

    #[test]
    fn the_obstacle_sweep_runs_every_kind_at_every_count() {
        let settings = BenchSettings {
            nodes: Vec::new(),
            obstacle_counts: vec![4, 8],
            obstacle_kinds: vec![
                ObstacleKind::Ellipse,
                ObstacleKind::P(4),
                ObstacleKind::Moving,
            ],
            objectives: vec!["min-time".into()],
            guesses: vec![GuessKind::Spline],
            ..Default::default()
        };
        let cs = cases(&Scenario::paper(), &settings).expect("cases");
        let names: Vec<&str> = cs.iter().map(|c| c.scenario.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "random4-seed1",
                "random8-seed1",
                "random4-p4-seed1",
                "random8-p4-seed1",
                "random4-moving-seed1",
                "random8-moving-seed1"
            ]
        );
        let kinds: Vec<Option<ObstacleKind>> = cs.iter().map(|c| c.obstacle_kind).collect();
        assert_eq!(
            kinds,
            [
                Some(ObstacleKind::Ellipse),
                Some(ObstacleKind::Ellipse),
                Some(ObstacleKind::P(4)),
                Some(ObstacleKind::P(4)),
                Some(ObstacleKind::Moving),
                Some(ObstacleKind::Moving)
            ]
        );
        assert!(cs[2].scenario.obstacles.iter().all(|o| o.p == 4));
        assert_eq!(
            cs[5]
                .scenario
                .obstacles
                .iter()
                .filter(|o| o.is_moving())
                .count(),
            4
        );
        // the default: the ellipse field only, as before the kinds; the node sweep has none
        let cs = cases(&Scenario::paper(), &BenchSettings::default()).expect("cases");
        assert!(cs.iter().all(|c| match c.sweep {
            Sweep::Nodes => c.obstacle_kind.is_none(),
            Sweep::Obstacles => c.obstacle_kind == Some(ObstacleKind::Ellipse),
        }));
    }

    #[test]
    fn bad_settings_name_their_option() {
        let sc = Scenario::paper();
        let bad = |s: BenchSettings, option: &str| {
            let err = cases(&sc, &s).expect_err("invalid");
            assert!(is_user_error(&err), "{err}");
            assert!(err.to_string().contains(option), "{err} lacks {option}");
        };
        let d = BenchSettings::default;
        bad(
            BenchSettings {
                objectives: vec!["fastest".into()],
                ..d()
            },
            "--objectives",
        );
        bad(BenchSettings { segments: 6, ..d() }, "--segments 6");
        bad(
            BenchSettings {
                nodes: vec![10, 10],
                ..d()
            },
            "--nodes",
        );
        bad(
            BenchSettings {
                nodes: vec![1],
                ..d()
            },
            "--nodes",
        );
        bad(
            BenchSettings {
                obstacle_counts: vec![1000],
                ..d()
            },
            "--obstacles 1000",
        );
        bad(BenchSettings { repeats: 0, ..d() }, "--repeats");
        bad(
            BenchSettings {
                obstacle_kinds: vec![ObstacleKind::P(4), ObstacleKind::P(4)],
                ..d()
            },
            "--obstacle-kinds: p4 is listed twice",
        );
        bad(
            BenchSettings {
                obstacle_kinds: Vec::new(),
                ..d()
            },
            "--obstacle-kinds: give at least one kind",
        );
        bad(
            BenchSettings {
                obstacle_counts: vec![1000],
                obstacle_kinds: vec![ObstacleKind::Moving],
                ..d()
            },
            "--obstacles 1000 --obstacle-kinds moving",
        );
        bad(
            BenchSettings {
                nodes: Vec::new(),
                obstacle_counts: Vec::new(),
                ..d()
            },
            "nothing to run",
        );
    }
}
