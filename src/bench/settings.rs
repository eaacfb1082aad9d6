//! What a benchmark runs: the sweeps and their settings.

use model::{Formulation, GuessKind, SolverKind};

use super::obstacles::ObstacleKind;

/// Which sweep a configuration belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sweep {
    /// The base scenario at several node counts.
    Nodes,
    /// Generated scenarios with several obstacle counts.
    Obstacles,
}

impl Sweep {
    /// `nodes` or `obstacles`, as in the CSV.
    pub fn as_str(self) -> &'static str {
        match self {
            Sweep::Nodes => "nodes",
            Sweep::Obstacles => "obstacles",
        }
    }
}

/// What a benchmark runs. Lists are run in the order given.
#[derive(Debug, Clone, PartialEq)]
pub struct BenchSettings {
    /// Node counts N of the node sweep (each 2..=400).
    pub nodes: Vec<usize>,
    /// Obstacle counts of the obstacle sweep.
    pub obstacle_counts: Vec<usize>,
    /// Obstacle kinds of the obstacle sweep: every count is run with each (default: the
    /// ellipse field only).
    pub obstacle_kinds: Vec<ObstacleKind>,
    /// Node count N of the obstacle sweep (2..=400).
    pub obstacle_nodes: usize,
    /// Seed of the obstacle generator.
    pub seed: u64,
    /// Initial guesses.
    pub guesses: Vec<GuessKind>,
    /// Objective names; empty means every objective of the base scenario.
    pub objectives: Vec<String>,
    /// Obstacle formulation of every plan.
    pub formulation: Formulation,
    /// NLP solver of every plan; `None` takes the base scenario's `planner.solver`.
    pub solver: Option<SolverKind>,
    /// LG segments K; 0 takes the scenario's `planner.segments` (0 there: automatic).
    pub segments: usize,
    /// Plans per configuration (≥ 1).
    pub repeats: usize,
    /// SQP iteration limit replacing the scenario's `planner.max_iter`.
    pub max_iter: Option<usize>,
}

impl BenchSettings {
    /// Default node counts of the node sweep.
    pub const DEFAULT_NODES: [usize; 7] = [10, 20, 30, 50, 80, 120, 200];
    /// Default obstacle counts of the obstacle sweep.
    pub const DEFAULT_OBSTACLES: [usize; 5] = [4, 8, 16, 32, 64];
    /// Default node count of the obstacle sweep.
    pub const DEFAULT_OBSTACLE_NODES: usize = 30;
    /// Default repeats.
    pub const DEFAULT_REPEATS: usize = 5;
    /// Node counts of `--quick`.
    pub const QUICK_NODES: [usize; 2] = [10, 20];
    /// Obstacle counts of `--quick`.
    pub const QUICK_OBSTACLES: [usize; 2] = [4, 8];
}

impl Default for BenchSettings {
    /// The full default sweep: N = 10, 20, 30, 50, 80, 120, 200; 4, 8, 16, 32, 64 obstacles
    /// of the ellipse kind at N = 30, seed 1; both guesses, every objective, the paper formulation, automatic
    /// segments, 5 repeats, the scenario's solver and iteration limit.
    fn default() -> Self {
        Self {
            nodes: Self::DEFAULT_NODES.to_vec(),
            obstacle_counts: Self::DEFAULT_OBSTACLES.to_vec(),
            obstacle_kinds: vec![ObstacleKind::Ellipse],
            obstacle_nodes: Self::DEFAULT_OBSTACLE_NODES,
            seed: 1,
            guesses: vec![GuessKind::Linear, GuessKind::Spline],
            objectives: Vec::new(),
            formulation: Formulation::Paper,
            solver: None,
            segments: 0,
            repeats: Self::DEFAULT_REPEATS,
            max_iter: None,
        }
    }
}
