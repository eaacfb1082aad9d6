//! The scenario file format (TOML) and its validation.
//!
//! A scenario fixes the planning problem: start and goal states, state and thrust bounds,
//! the vehicle, one or more weighted objectives `J = w1·tf + w2·∫(Tu² + Tv² + Tr²) dt`, and
//! axis-aligned elliptical obstacles. Optional tables (`[hull]`, `[planner]`, `[sim]`,
//! `[tracker]`) carry settings with documented defaults. Unknown keys are errors.
//! See `scenarios/paper.toml` and the README for the full format.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::current::{CurrentField, ShearLayer, Vortex};
use crate::guidance::GuidanceSpec;

use crate::error::ScenarioError;
use crate::obstacle::{MAX_P, MAX_WAYPOINTS, Obstacle};
use crate::params::VehicleParams;

/// Which built-in initial guess the planner starts from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GuessKind {
    /// States linear in time from start to goal, zero-drag steady thrust (paper eq. 18).
    Linear,
    /// Natural cubic spline through a shortest path around the inflated obstacles (eq. 19).
    Spline,
}

impl GuessKind {
    /// Lowercase name as used in files and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            GuessKind::Linear => "linear",
            GuessKind::Spline => "spline",
        }
    }
}

/// How obstacles are enforced.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Formulation {
    /// The default: the hull (its circumscribed circle plus `margin_m`) is kept clear of every
    /// obstacle on the whole continuous path, verified after the solve and re-solved with a
    /// larger inflation where the interpolated path cuts in.
    #[default]
    Safe,
    /// The paper's formulation: a point vehicle, obstacle constraints at the LG nodes only.
    Paper,
}

impl Formulation {
    /// Lowercase name as used in files and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Formulation::Safe => "safe",
            Formulation::Paper => "paper",
        }
    }
}

/// Which NLP solver plans (`planner.solver`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SolverKind {
    /// Sequential quadratic programming with Clarabel QPs (`planner::sqp`), the paper's
    /// method.
    Sqp,
    /// The default: the primal-dual interior-point method (`planner::ipm`).
    #[default]
    Ipm,
}

impl SolverKind {
    /// Every solver, in the order error messages and help texts list them.
    pub const ALL: [SolverKind; 2] = [SolverKind::Sqp, SolverKind::Ipm];

    /// Lowercase name as used in files, on the command line and in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            SolverKind::Sqp => "sqp",
            SolverKind::Ipm => "ipm",
        }
    }

    /// The solver of a name ([`SolverKind::as_str`]), if there is one.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.as_str() == name)
    }
}

impl std::fmt::Display for SolverKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// How the planner chooses its mesh (`planner.mesh`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MeshKind {
    /// The default: the mesh of `nodes` and `planner.segments`, solved once.
    #[default]
    Fixed,
    /// Adaptive refinement (`planner::plan`, `refine.rs`): from the fixed mesh, segments whose
    /// ODE error estimate exceeds `planner.mesh_tol` get more points or are split, and the
    /// plan is solved again, until the estimate meets the tolerance or a limit.
    Adaptive,
}

impl MeshKind {
    /// Every mesh kind, in the order error messages and help texts list them.
    pub const ALL: [MeshKind; 2] = [MeshKind::Fixed, MeshKind::Adaptive];

    /// Lowercase name as used in files, on the command line and in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            MeshKind::Fixed => "fixed",
            MeshKind::Adaptive => "adaptive",
        }
    }

    /// The mesh kind of a name ([`MeshKind::as_str`]), if there is one.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.as_str() == name)
    }
}

impl std::fmt::Display for MeshKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// State bounds and thrust bounds (`[bounds]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// x range, m.
    #[serde(deserialize_with = "crate::de::range")]
    pub x: [f64; 2],
    /// y range, m.
    #[serde(deserialize_with = "crate::de::range")]
    pub y: [f64; 2],
    /// Heading range, rad.
    #[serde(deserialize_with = "crate::de::range")]
    pub psi: [f64; 2],
    /// Surge speed range, m/s.
    #[serde(deserialize_with = "crate::de::range")]
    pub u: [f64; 2],
    /// Sway speed range, m/s.
    #[serde(deserialize_with = "crate::de::range")]
    pub v: [f64; 2],
    /// Yaw-rate range, rad/s.
    #[serde(deserialize_with = "crate::de::range")]
    pub r: [f64; 2],
    /// Lower thrust bounds (Tu N, Tv N, Tr N·m).
    #[serde(deserialize_with = "crate::de::thrust")]
    pub thrust_lb: [f64; 3],
    /// Upper thrust bounds (Tu N, Tv N, Tr N·m).
    #[serde(deserialize_with = "crate::de::thrust")]
    pub thrust_ub: [f64; 3],
}

impl crate::de::Table for Bounds {
    const KEYS: &'static str = "x, y, psi, u, v, r, thrust_lb, thrust_ub";
}

impl Bounds {
    /// State bounds as (lower, upper) arrays in state order.
    pub fn state_bounds(&self) -> ([f64; 6], [f64; 6]) {
        let s = [self.x, self.y, self.psi, self.u, self.v, self.r];
        let mut lb = [0.0; 6];
        let mut ub = [0.0; 6];
        for i in 0..6 {
            lb[i] = s[i][0];
            ub[i] = s[i][1];
        }
        (lb, ub)
    }
}

/// One weighted objective (`[[objectives]]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Objective {
    /// Name used on the command line and in reports (`[a-z0-9_-]+`).
    pub name: String,
    /// Weight of the final time tf (1/s).
    pub w1: f64,
    /// Weight of the thrust energy ∫(Tu² + Tv² + Tr²) dt (1/(N²·s)).
    pub w2: f64,
}

impl crate::de::Table for Objective {
    const KEYS: &'static str = "name, w1, w2";
}

/// Hull of the vehicle (`[hull]`): a capsule (stadium) of overall `length_m` and `width_m`
/// centred on the body origin, its axis along the surge direction. `length_m = width_m = 0`
/// is a point vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Hull {
    /// Overall length, m (default 1.0).
    pub length_m: f64,
    /// Overall width (beam), m (default 0.4).
    pub width_m: f64,
}

impl crate::de::Table for Hull {
    const KEYS: &'static str = "length_m, width_m";
}

impl Default for Hull {
    fn default() -> Self {
        Self {
            length_m: 1.0,
            width_m: 0.4,
        }
    }
}

impl Hull {
    /// A point vehicle (the paper's assumption).
    pub const POINT: Hull = Hull {
        length_m: 0.0,
        width_m: 0.0,
    };

    /// Radius of the smallest circle about the body origin that contains the hull, m.
    pub fn circumradius_m(&self) -> f64 {
        0.5 * self.length_m.max(self.width_m)
    }

    /// Capsule radius (half the beam), m.
    pub fn capsule_radius_m(&self) -> f64 {
        0.5 * self.width_m
    }

    /// Half-length of the capsule's core segment along the surge axis, m.
    pub fn capsule_half_segment_m(&self) -> f64 {
        0.5 * (self.length_m - self.width_m).max(0.0)
    }
}

/// Planner settings that a scenario may set (`[planner]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerSpec {
    /// Obstacle formulation (default `"safe"`).
    pub formulation: Formulation,
    /// Safe formulation: clearance kept between the hull and every obstacle, m (default 0.05).
    pub margin_m: f64,
    /// Safe formulation: fraction of each thrust bound the plan leaves unused, so that a
    /// feedback tracker keeps authority where the plan saturates (minimum-time plans are
    /// bang-bang); in [0, 0.5), default 0.1. The paper formulation always plans with the full
    /// bounds.
    pub thrust_reserve: f64,
    /// Number of LG segments of the multi-interval transcription; 1 is the paper's single
    /// global polynomial, 0 (the default) lets the planner choose (`planner::gpm::mesh`:
    /// K = ⌊nodes / 10⌋, 5 × 10 for N = 50, segments of 5 from N = 80 on), which keeps the
    /// QP's KKT matrix sparse. When K does not divide `nodes` the segments' sizes differ by
    /// one (73 = 3 × 11 + 4 × 10).
    #[serde(deserialize_with = "segments_de")]
    pub segments: usize,
    /// LG points of a first, single-segment solve from the initial guess whose solution then
    /// warm-starts the full problem (a two-level mesh; default 10, 0 = off; used for
    /// objectives with an energy term (w2 > 0) and for minimum time from the linear guess,
    /// and ignored when not smaller than `nodes` or when the guess is read from a file).
    #[serde(deserialize_with = "stage_nodes_de")]
    pub coarse_nodes: usize,
    /// LG points of an intermediate plan whose continuous solution warm-starts plans with an
    /// energy term (w2 > 0) on at least four times as many points (a mesh sequence; default
    /// 50, 0 = off; ignored for minimum time and when the guess is read from a file). The
    /// intermediate plan is planned as `auv plan --nodes` would plan it (automatic segments,
    /// its own coarse stage) but with a single solve in the safe formulation (no re-inflation
    /// rounds: the full plan runs its own), and the full plan then starts from it instead of
    /// from the coarse stage.
    #[serde(deserialize_with = "stage_nodes_de")]
    pub intermediate_nodes: usize,
    /// The NLP solver of every solve of the plan: `"ipm"` (the interior-point method, the
    /// default) or `"sqp"` (the paper's method). `max_iter`, `time_limit_s` and `tol` apply
    /// to either.
    #[serde(deserialize_with = "solver_de")]
    pub solver: SolverKind,
    /// Starts of the multistart portfolio (`planner::multistart`): 0 = automatic (the
    /// default, 8), 1 = the single plan from `initial_guess`, up to [`MAX_STARTS`].
    #[serde(deserialize_with = "starts_de")]
    pub starts: usize,
    /// Iteration limit of each solve (SQP or interior-point iterations; default 300).
    #[serde(deserialize_with = "max_iter_de")]
    pub max_iter: usize,
    /// Wall-clock limit of the whole plan (every stage, round and fallback), s (default 20).
    pub time_limit_s: f64,
    /// Scaled KKT tolerance (the interior-point method: its scaled NLP error; default 1e-7).
    pub tol: f64,
    /// Bounds on the final time, s (default [1, 10000]).
    #[serde(deserialize_with = "crate::de::range")]
    pub tf_bounds_s: [f64; 2],
    /// Smoothing ε of the quadratic drag terms, 0 = plain |z|·z (default 0).
    pub drag_eps: f64,
    /// Nominal speed used to size the initial guess's tf, m/s (default 0.5).
    pub guess_speed_mps: f64,
    /// `"fixed"` (the default) or `"adaptive"` mesh refinement ([`MeshKind`]).
    #[serde(deserialize_with = "mesh_de")]
    pub mesh: MeshKind,
    /// Adaptive mesh: the largest relative ODE error estimate per segment the refinement
    /// aims at, in (0, 0.1] (default 1e-6; `planner::gpm::mesh_error`).
    pub mesh_tol: f64,
}

impl crate::de::Table for PlannerSpec {
    const KEYS: &'static str = "formulation, margin_m, thrust_reserve, segments, coarse_nodes, \
        intermediate_nodes, solver, starts, max_iter, time_limit_s, tol, tf_bounds_s, drag_eps, \
        guess_speed_mps, mesh, mesh_tol";
}

/// Fewest LG points of a plan (`nodes`, `--nodes`, a segment of the mesh).
pub const MIN_NODES: usize = 2;

/// Most LG points of a plan: every layer (scenario, command line, transcription, viewer)
/// checks against this one number. The rule strings below spell it out; a test keeps them
/// in step.
pub const MAX_NODES: usize = 400;

/// Fewest LG points of an earlier planning stage (a coarse solve of 2 points has no room
/// to move between start and goal).
pub const MIN_STAGE_NODES: usize = 3;

/// Whether `n` is a valid LG-point count of a plan: [`MIN_NODES`]..=[`MAX_NODES`].
pub fn is_plan_nodes(n: usize) -> bool {
    (MIN_NODES..=MAX_NODES).contains(&n)
}

/// Whether `n` is a valid LG-point count of an earlier planning stage
/// (`planner.coarse_nodes`, `planner.intermediate_nodes`): 0 (off) or
/// [`MIN_STAGE_NODES`]..=[`MAX_NODES`].
pub fn is_stage_nodes(n: usize) -> bool {
    n == 0 || (MIN_STAGE_NODES..=MAX_NODES).contains(&n)
}

/// The rule of [`is_stage_nodes`] as error messages state it.
pub const STAGE_NODES_RULE: &str = "must be 0 (off) or in 3..=400";

/// What `nodes` must be, as error messages state it.
pub const NODES_RULE: &str = "a whole number of LG points in 2..=400";

/// Most starts of a multistart portfolio (`planner.starts`, `--starts`).
pub const MAX_STARTS: usize = 256;

/// What `planner.starts` must be, as error messages state it.
pub const STARTS_RULE: &str = "a whole number of starts: 0 (automatic) or 1..=256";

/// Largest `planner.max_iter`.
pub const MAX_ITER_LIMIT: usize = 100_000;

fn nodes_de<'de, D: serde::Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    crate::de::whole(d, NODES_RULE)
}

fn segments_de<'de, D: serde::Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    crate::de::whole(
        d,
        "a whole number of LG segments: 0 (automatic) or 1..=nodes/2",
    )
}

/// What a stage's node count must be, as the parser states it.
const STAGE_NODES_WHOLE_RULE: &str = "a whole number of LG points: 0 (off) or 3..=400";

fn stage_nodes_de<'de, D: serde::Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    crate::de::whole(d, STAGE_NODES_WHOLE_RULE)
}

/// What `planner.solver` must be, as the parser states it.
const SOLVER_RULE: &str = "one of \"sqp\" (sequential quadratic programming), \"ipm\" \
    (interior point)";

/// What `planner.mesh` must be, as the parser states it.
const MESH_RULE: &str = "one of \"fixed\" (the mesh of nodes and segments), \"adaptive\" \
    (refined until planner.mesh_tol)";

/// `planner.mesh`: a mesh kind's name, else an error listing the names.
fn mesh_de<'de, D: serde::Deserializer<'de>>(d: D) -> Result<MeshKind, D::Error> {
    crate::de::name_of(d, MESH_RULE, MeshKind::parse)
}

/// `planner.solver`: a solver's name, else an error listing the names.
fn solver_de<'de, D: serde::Deserializer<'de>>(d: D) -> Result<SolverKind, D::Error> {
    crate::de::name_of(d, SOLVER_RULE, SolverKind::parse)
}

fn starts_de<'de, D: serde::Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    crate::de::whole(d, STARTS_RULE)
}

/// What `sim.noise_seed` must be, as the parser states it.
const SEED_RULE: &str = "a whole number >= 0 (the seed of the sensor noise)";

fn seed_de<'de, D: serde::Deserializer<'de>>(d: D) -> Result<u64, D::Error> {
    crate::de::whole(d, SEED_RULE)
}

fn max_iter_de<'de, D: serde::Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    crate::de::whole(d, "a whole number of SQP iterations in 1..=100000")
}

impl Default for PlannerSpec {
    fn default() -> Self {
        Self {
            formulation: Formulation::Safe,
            margin_m: 0.05,
            thrust_reserve: 0.1,
            segments: 0,
            coarse_nodes: 10,
            intermediate_nodes: 50,
            solver: SolverKind::Ipm,
            starts: 0,
            max_iter: 300,
            time_limit_s: 20.0,
            tol: 1e-7,
            tf_bounds_s: [1.0, 10000.0],
            drag_eps: 0.0,
            guess_speed_mps: 0.5,
            mesh: MeshKind::Fixed,
            mesh_tol: 1e-6,
        }
    }
}

/// Simulation settings (`[sim]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SimSpec {
    /// Fixed physics step, s (default 0.01; allowed 1e-4 ..= 0.1).
    pub dt_s: f64,
    /// Constant water current in the world frame `[east, north]`, m/s (default [0, 0]).
    #[serde(deserialize_with = "crate::de::east_north")]
    pub current_mps: [f64; 2],
    /// Factor on every hydrodynamic coefficient of the simulated vehicle (model mismatch;
    /// default 1).
    pub hydro_scale: f64,
    /// Factor on the simulated vehicle's rigid-body mass `m` and inertia `Iz` (model
    /// mismatch; default 1; in [1/[`MAX_MASS_SCALE`], [`MAX_MASS_SCALE`]]).
    pub mass_scale: f64,
    /// Standard deviation of the zero-mean Gaussian noise on each thrust channel the
    /// simulated thrusters produce, N and N·m (default 0; at most [`MAX_NOISE_THRUST_N`]):
    /// drawn anew every step from a stream seeded with `noise_seed`, added to the command
    /// and clipped to the thrust bounds (the thrusters saturate).
    pub noise_thrust_n: f64,
    /// Standard deviation of the zero-mean Gaussian measurement noise on x and on y (each)
    /// that the PD tracker sees, m (default 0 = exact; at most [`MAX_NOISE_POSITION_M`]).
    pub noise_position_m: f64,
    /// Standard deviation of the measurement noise on the heading ψ, rad (default 0; at
    /// most [`MAX_NOISE_HEADING_RAD`]).
    pub noise_heading_rad: f64,
    /// Standard deviation of the measurement noise on u and on v (each), m/s (default 0;
    /// at most [`MAX_NOISE_VELOCITY_MPS`]).
    pub noise_velocity_mps: f64,
    /// Standard deviation of the measurement noise on the yaw rate r, rad/s (default 0; at
    /// most [`MAX_NOISE_YAW_RATE_RADPS`]).
    pub noise_yaw_rate_radps: f64,
    /// Seed of the measurement noise's random stream (default 0): the same seed gives the
    /// same noise, bit for bit. A whole number ≥ 0 (in a file at most 2⁶³ − 1, TOML's
    /// largest integer).
    #[serde(deserialize_with = "seed_de")]
    pub noise_seed: u64,
}

impl crate::de::Table for SimSpec {
    const KEYS: &'static str = "dt_s, current_mps, hydro_scale, mass_scale, noise_thrust_n, \
        noise_position_m, noise_heading_rad, noise_velocity_mps, noise_yaw_rate_radps, noise_seed";
}

impl Default for SimSpec {
    fn default() -> Self {
        Self {
            dt_s: 0.01,
            current_mps: [0.0, 0.0],
            hydro_scale: 1.0,
            mass_scale: 1.0,
            noise_thrust_n: 0.0,
            noise_position_m: 0.0,
            noise_heading_rad: 0.0,
            noise_velocity_mps: 0.0,
            noise_yaw_rate_radps: 0.0,
            noise_seed: 0,
        }
    }
}

impl SimSpec {
    /// True when every noise standard deviation is zero: the tracker measures the exact
    /// state (the seed is then unused).
    pub fn noise_is_zero(&self) -> bool {
        [
            self.noise_position_m,
            self.noise_heading_rad,
            self.noise_velocity_mps,
            self.noise_yaw_rate_radps,
        ]
        .iter()
        .all(|&s| s == 0.0)
    }
}

/// PD tracker gains (`[tracker]`): T = T_plan + Kp·e_pose + Kd·e_vel in the body frame.
///
/// Defaults: per axis, about rest, the loop is m ë + (d + Kd) ė + Kp e = 0, so
/// Kp = m ω² and Kd = 2ζω m − d with the paper's inertias m = (215, 265, 80) and linear
/// damping d = (70, 100, 50); ω = 0.8 rad/s in surge and sway, 1.0 rad/s in yaw (heading
/// settles faster than position), ζ ≈ 0.9; rounded: kp = [140, 170, 80], kd = [240, 280, 95].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrackerSpec {
    /// Pose gains (surge N/m, sway N/m, yaw N·m/rad) (default [140, 170, 80]).
    #[serde(deserialize_with = "crate::de::gains")]
    pub kp: [f64; 3],
    /// Velocity gains (surge N·s/m, sway N·s/m, yaw N·m·s/rad) (default [240, 280, 95]).
    #[serde(deserialize_with = "crate::de::gains")]
    pub kd: [f64; 3],
}

impl crate::de::Table for TrackerSpec {
    const KEYS: &'static str = "kp, kd";
}

impl Default for TrackerSpec {
    fn default() -> Self {
        Self {
            kp: [140.0, 170.0, 80.0],
            kd: [240.0, 280.0, 95.0],
        }
    }
}

/// The water current (`[current]`): a field V_c(x, y) of optional parts
/// ([`crate::current`]), which the simulation always applies and the planner's model
/// includes when `known_to_planner`.
///
/// ```toml
/// [current]
/// known_to_planner = true      # default true
/// uniform_mps = [0.1, 0.0]     # east, north; default [0, 0]
///
/// [current.shear]              # optional
/// point_m = [15.0, 15.0]       # a point of the centre line
/// direction = [1.0, 0.0]       # the line's direction
/// speed_mps = [0.2, 0.0]       # the water far on the line's left
/// width_m = 3.0                # tanh width
/// other_side_ratio = -1.0      # far on the right: this times speed_mps (default 0)
///
/// [current.vortex]             # optional
/// center_m = [12.0, 18.0]
/// peak_speed_mps = 0.3         # > 0 counter-clockwise
/// core_radius_m = 2.0          # where the speed peaks
/// ```
///
/// The scenario's start and goal velocities (u, v) are over ground by default
/// (`boundary_velocities = "ground"`: "at rest" is holding station against the current);
/// `"water"` makes them relative to the known water ("at rest" is drifting with it).
/// `[sim] current_mps` stays a separate, extra uniform current that the planner never knows.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CurrentSpec {
    /// Whether the planner's model includes the field (default true); the simulation applies
    /// it either way.
    pub known_to_planner: bool,
    /// What the scenario's start and goal (u, v) are measured against (default over ground).
    pub boundary_velocities: BoundaryVelocities,
    /// Uniform stream `[east, north]`, m/s (default [0, 0]).
    #[serde(deserialize_with = "crate::de::east_north")]
    pub uniform_mps: [f64; 2],
    /// A shear layer (`[current.shear]`), if any.
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::de::opt_table"
    )]
    pub shear: Option<ShearLayer>,
    /// A Lamb–Oseen vortex (`[current.vortex]`), if any.
    #[serde(
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::de::opt_table"
    )]
    pub vortex: Option<Vortex>,
}

impl crate::de::Table for CurrentSpec {
    const KEYS: &'static str = "known_to_planner, boundary_velocities, uniform_mps, shear, vortex";
}

/// What a scenario's start and goal body velocities (u, v) are measured against in a
/// current the planner knows (`[current] boundary_velocities`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BoundaryVelocities {
    /// Over ground (the default): a start or goal at rest holds station against the water.
    #[default]
    Ground,
    /// Relative to the water the planner knows: at rest is drifting with the current.
    Water,
}

impl Default for CurrentSpec {
    fn default() -> Self {
        Self {
            known_to_planner: true,
            boundary_velocities: BoundaryVelocities::Ground,
            uniform_mps: [0.0, 0.0],
            shear: None,
            vortex: None,
        }
    }
}

impl CurrentSpec {
    /// True when the table gives no current (the default, also an explicit zero stream).
    pub fn is_still(&self) -> bool {
        self.field().is_none() && self.known_to_planner
    }

    /// The field the simulation applies, `None` for still water (no part, or only a zero
    /// uniform stream: no term is then added anywhere).
    pub fn field(&self) -> Option<CurrentField> {
        let zero = self.uniform_mps[0] == 0.0 && self.uniform_mps[1] == 0.0;
        (!zero || self.shear.is_some() || self.vortex.is_some()).then_some(CurrentField {
            uniform_mps: self.uniform_mps,
            shear: self.shear,
            vortex: self.vortex,
        })
    }

    /// The field the planner's model includes: [`CurrentSpec::field`] when
    /// `known_to_planner`, else `None`.
    pub fn planner_field(&self) -> Option<CurrentField> {
        self.field().filter(|_| self.known_to_planner)
    }

    /// A state of the scenario's (its start or goal) in the planner's terms: (u, v) relative
    /// to the water the planner knows. With `boundary_velocities = "ground"` and a known
    /// field V_c that is (u, v) − Rᵀ(ψ)·V_c(x, y); otherwise the state as it is.
    pub fn in_water(&self, state: &[f64; 6]) -> [f64; 6] {
        match self.planner_field() {
            Some(f) if self.boundary_velocities == BoundaryVelocities::Ground => {
                crate::current::relative_to_water(state, f.velocity_mps(state[0], state[1]))
            }
            _ => *state,
        }
    }
}

/// A planning scenario, as read from a TOML file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Scenario name (`[a-z0-9_-]+`).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: Option<String>,
    /// Number of Legendre-Gauss points N (2 ..= 400).
    #[serde(deserialize_with = "nodes_de")]
    pub nodes: usize,
    /// Default initial guess.
    pub initial_guess: GuessKind,
    /// Start state (x m, y m, ψ rad, u m/s, v m/s, r rad/s).
    #[serde(deserialize_with = "crate::de::state")]
    pub start: [f64; 6],
    /// Goal state, same units.
    #[serde(deserialize_with = "crate::de::state")]
    pub goal: [f64; 6],
    /// State and thrust bounds.
    #[serde(deserialize_with = "crate::de::table")]
    pub bounds: Bounds,
    /// Vehicle parameters (default: paper Table 1).
    #[serde(default, deserialize_with = "crate::de::table")]
    pub vehicle: VehicleParams,
    /// Objectives, one or more.
    #[serde(deserialize_with = "crate::de::tables")]
    pub objectives: Vec<Objective>,
    /// Obstacles (P-criterion shapes, rotated, standing or moving), zero or more.
    #[serde(default, deserialize_with = "crate::de::tables")]
    pub obstacles: Vec<Obstacle>,
    /// Hull of the vehicle.
    #[serde(default, deserialize_with = "crate::de::table")]
    pub hull: Hull,
    /// Planner settings.
    #[serde(default, deserialize_with = "crate::de::table")]
    pub planner: PlannerSpec,
    /// Simulation settings.
    #[serde(default, deserialize_with = "crate::de::table")]
    pub sim: SimSpec,
    /// Tracker gains.
    #[serde(default, deserialize_with = "crate::de::table")]
    pub tracker: TrackerSpec,
    /// Replanning loop settings (the `guidance` crate).
    #[serde(default, deserialize_with = "crate::de::table")]
    pub guidance: GuidanceSpec,
    /// The water current (`[current]`; default: still water).
    #[serde(
        default,
        skip_serializing_if = "CurrentSpec::is_still",
        deserialize_with = "crate::de::table"
    )]
    pub current: CurrentSpec,
}

/// The paper's scenario, built in so that `auv paper` needs no file (identical to
/// `scenarios/paper.toml`, which a test checks).
pub const PAPER_TOML: &str = include_str!("../../scenarios/paper.toml");

/// Validation failure before the file name is attached.
struct Bad {
    field: String,
    reason: String,
}

fn bad(field: impl Into<String>, reason: impl Into<String>) -> Bad {
    Bad {
        field: field.into(),
        reason: reason.into(),
    }
}

/// Longest scenario or objective name, characters: names become directory names of the
/// outputs (`reports/run/<scenario>/<objective>/`), which must stay well inside the usual
/// 255-byte file name limit.
pub const MAX_NAME_CHARS: usize = 64;

/// Longest `description`, characters.
pub const MAX_DESCRIPTION_CHARS: usize = 4096;

/// Largest scenario file, bytes (1 MiB): the largest shipped scenario is under 3 KiB, and a
/// file of 1000 obstacles about 50 KiB. A larger file is refused before it is read whole.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// Most `[[obstacles]]` entries: the planner's constraint count grows with obstacles × nodes
/// (`auv bench` measures up to 64).
pub const MAX_OBSTACLES: usize = 1000;

/// Most `[[objectives]]` entries (`auv run` plans and flies every one).
pub const MAX_OBJECTIVES: usize = 100;

/// Largest speed of the water current `sim.current_mps`, m/s: the strongest tidal streams
/// an AUV is deployed in reach about 5 m/s, five times the paper vehicle's speed bound.
pub const MAX_CURRENT_MPS: f64 = 5.0;

/// Largest `planner.time_limit_s`, s (one day).
pub const MAX_TIME_LIMIT_S: f64 = 86_400.0;

/// Largest `sim.hydro_scale` (model mismatch factor); its inverse is the smallest.
pub const MAX_HYDRO_SCALE: f64 = 10.0;

/// Largest `sim.mass_scale` (model mismatch factor); its inverse is the smallest.
pub const MAX_MASS_SCALE: f64 = 10.0;

/// Largest `sim.noise_thrust_n`, N (and N·m): the paper's thrust bound is 74 N.
pub const MAX_NOISE_THRUST_N: f64 = 50.0;

/// Largest `sim.noise_position_m`, m: a poor acoustic position fix (USBL, LBL) is a few
/// metres off; 5 m is a sixth of the paper's 30 m area.
pub const MAX_NOISE_POSITION_M: f64 = 5.0;

/// Largest `sim.noise_heading_rad`, rad (about 29°): a compass disturbed by the hull's
/// steel is a few degrees off.
pub const MAX_NOISE_HEADING_RAD: f64 = 0.5;

/// Largest `sim.noise_velocity_mps`, m/s: half the paper vehicle's speed bound (a Doppler
/// velocity log is good to about a centimetre per second).
pub const MAX_NOISE_VELOCITY_MPS: f64 = 0.5;

/// Largest `sim.noise_yaw_rate_radps`, rad/s: about the paper's yaw-rate bound π/6 (a
/// rate gyro is far better).
pub const MAX_NOISE_YAW_RATE_RADPS: f64 = 0.5;

/// Largest damping rate × `sim.dt_s` the simulation accepts (RK4's stability limit on
/// the negative real axis is about 2.79); see `Scenario::check_stiffness`.
pub const MAX_STIFFNESS: f64 = 2.5;

/// The rule of [`valid_name`] as error messages state it.
const NAME_RULE: &str = "must be 1 to 64 characters of [a-z0-9_-] (it names output directories)";

fn valid_name(s: &str) -> bool {
    !s.is_empty()
        && s.len() <= MAX_NAME_CHARS
        && s.bytes()
            .all(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || c == b'_' || c == b'-')
}

/// `"abc"`, or for a long name its length and first characters.
fn show_name(s: &str) -> String {
    let n = s.chars().count();
    if n <= MAX_NAME_CHARS {
        format!("{s:?}")
    } else {
        let head: String = s.chars().take(20).collect();
        format!("{n} characters ({head:?}...)")
    }
}

fn finite(field: &str, vals: &[f64]) -> Result<(), Bad> {
    for (i, v) in vals.iter().enumerate() {
        if !v.is_finite() {
            let f = if vals.len() > 1 {
                format!("{field}[{i}]")
            } else {
                field.to_string()
            };
            return Err(bad(f, format!("must be a finite number, got {v}")));
        }
    }
    Ok(())
}

const STATE_NAMES: [&str; 6] = ["x", "y", "psi", "u", "v", "r"];

impl Scenario {
    /// Reads, parses and validates a scenario file.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the file, the field and the reason.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = crate::toml_file::read_text(path)?;
        Self::from_toml_str(&text, path)
    }

    /// The built-in paper scenario.
    ///
    /// # Panics
    /// Never in practice: the embedded file is checked by a test.
    pub fn paper() -> Self {
        Self::from_toml_str(PAPER_TOML, Path::new("<built-in paper.toml>"))
            .expect("invariant: the built-in paper scenario is valid")
    }

    /// Parses and validates scenario text; `file` is used in error messages only.
    ///
    /// # Errors
    /// [`ScenarioError::Parse`] for TOML syntax, types, missing or unknown keys;
    /// [`ScenarioError::Invalid`] for values out of range or inconsistent.
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Self, ScenarioError> {
        let sc: Scenario = crate::toml_file::parse(text, file)?;
        sc.validate().map_err(|b| ScenarioError::Invalid {
            file: file.to_path_buf(),
            field: b.field,
            reason: b.reason,
        })?;
        Ok(sc)
    }

    /// Checks a scenario built in code (files are checked on load).
    ///
    /// # Errors
    /// [`ScenarioError::Invalid`] with `file` as given.
    pub fn check(&self, file: &Path) -> Result<(), ScenarioError> {
        self.validate().map_err(|b| ScenarioError::Invalid {
            file: file.to_path_buf(),
            field: b.field,
            reason: b.reason,
        })
    }

    /// The start in the planner's terms: (u, v) relative to the water the planner knows
    /// ([`CurrentSpec::in_water`]; the start itself without a known current).
    pub fn start_in_water(&self) -> [f64; 6] {
        self.current.in_water(&self.start)
    }

    /// The goal in the planner's terms, as [`Scenario::start_in_water`].
    pub fn goal_in_water(&self) -> [f64; 6] {
        self.current.in_water(&self.goal)
    }

    /// Looks an objective up by name.
    pub fn objective(&self, name: &str) -> Option<&Objective> {
        self.objectives.iter().find(|o| o.name == name)
    }

    /// Clearance the safe formulation keeps between the vehicle's reference point and each
    /// obstacle: the hull's circumradius plus `planner.margin_m`, m.
    pub fn safe_clearance_m(&self) -> f64 {
        self.hull.circumradius_m() + self.planner.margin_m
    }

    /// Straight-line distance from start to goal, m.
    pub fn straight_distance_m(&self) -> f64 {
        (self.goal[0] - self.start[0]).hypot(self.goal[1] - self.start[1])
    }

    /// The shapes of the obstacles that stand still (the geometric guesses route around
    /// these; moving obstacles are left to the optimization).
    pub fn static_shapes(&self) -> Vec<crate::Shape> {
        self.obstacles
            .iter()
            .filter(|o| !o.is_moving())
            .map(Obstacle::shape)
            .collect()
    }

    /// Indices of the obstacles that the straight start–goal segment enters (at t = 0).
    pub fn blocking_obstacles(&self) -> Vec<usize> {
        let p0 = [self.start[0], self.start[1]];
        let p1 = [self.goal[0], self.goal[1]];
        (0..self.obstacles.len())
            .filter(|&i| self.obstacles[i].shape().segment_enters(p0, p1))
            .collect()
    }

    /// The simulation integrates the model with fixed steps of `sim.dt_s` (RK4 targets;
    /// stable for damping rates λ with λ·dt ≲ 2.8): each axis's damping rate at the
    /// largest speed it can see, λ = (|linear| + 2·|quadratic|·s) / inertia with the
    /// coefficients scaled by `sim.hydro_scale` and s the largest speed bound of the axis
    /// plus the current's speed (`sim.current_mps` plus the `[current]` field's largest;
    /// yaw: the largest |r| bound), must satisfy λ·dt ≤ [`MAX_STIFFNESS`].
    fn check_stiffness(&self) -> Result<(), Bad> {
        let v = self
            .vehicle
            .with_hydro_scaled(self.sim.hydro_scale)
            .with_mass_scaled(self.sim.mass_scale);
        let current = self.sim.current_mps[0].hypot(self.sim.current_mps[1])
            + self.current.field().map_or(0.0, |f| f.max_speed_mps());
        let b = &self.bounds;
        let most = |r: [f64; 2]| r[0].abs().max(r[1].abs());
        let speed = most(b.u).max(most(b.v)) + current;
        let dt = self.sim.dt_s;
        for (axis, lin, quad, inertia, s) in [
            (("Xu", "Xuu"), v.x_u, v.x_uu, v.m_u(), speed),
            (("Yv", "Yvv"), v.y_v, v.y_vv, v.m_v(), speed),
            (("Nr", "Nrr"), v.n_r, v.n_rr, v.m_r(), most(b.r)),
        ] {
            let rate = (lin.abs() + 2.0 * quad.abs() * s) / inertia;
            if rate * dt > MAX_STIFFNESS {
                let field = if 2.0 * quad.abs() * s > lin.abs() {
                    axis.1
                } else {
                    axis.0
                };
                return Err(bad(
                    format!("vehicle.{field}"),
                    format!(
                        "damping too stiff for the simulation: rate (|{}| + 2|{}|·s)/inertia = \
                         {rate:.4e} 1/s at s = {s} (the largest speed bound plus the current; \
                         coefficients times sim.hydro_scale = {}, mass and inertia times \
                         sim.mass_scale = {}), times sim.dt_s = {dt} s is {:.3}, more than \
                         {MAX_STIFFNESS}; reduce the coefficient or sim.dt_s",
                        axis.0,
                        axis.1,
                        self.sim.hydro_scale,
                        self.sim.mass_scale,
                        rate * dt
                    ),
                ));
            }
        }
        Ok(())
    }

    fn validate(&self) -> Result<(), Bad> {
        self.validate_header()?;
        self.validate_bounds()?;
        self.validate_lists()?;
        self.validate_hull_planner()?;
        self.validate_sim_tracker()?;
        self.guidance
            .validate(self.sim.dt_s)
            .map_err(|(field, reason)| bad(field, reason))?;
        self.validate_endpoints()?;
        Ok(())
    }

    /// The name, the description, the node count, finite start and goal.
    fn validate_header(&self) -> Result<(), Bad> {
        if !valid_name(&self.name) {
            return Err(bad(
                "name",
                format!("{NAME_RULE}, got {}", show_name(&self.name)),
            ));
        }
        if let Some(d) = &self.description {
            let n = d.chars().count();
            if n > MAX_DESCRIPTION_CHARS {
                return Err(bad(
                    "description",
                    format!("must be at most {MAX_DESCRIPTION_CHARS} characters, got {n}"),
                ));
            }
        }
        if !is_plan_nodes(self.nodes) {
            return Err(bad(
                "nodes",
                format!("expected {NODES_RULE}, got {}", self.nodes),
            ));
        }
        finite("start", &self.start)?;
        finite("goal", &self.goal)?;
        Ok(())
    }

    /// The state and thrust bounds, and start and goal inside them.
    fn validate_bounds(&self) -> Result<(), Bad> {
        let b = &self.bounds;
        let (lb, ub) = b.state_bounds();
        for i in 0..6 {
            let f = format!("bounds.{}", STATE_NAMES[i]);
            finite(&f, &[lb[i], ub[i]])?;
            if lb[i] >= ub[i] {
                return Err(bad(
                    f,
                    format!("lower bound {} must be < upper bound {}", lb[i], ub[i]),
                ));
            }
        }
        finite("bounds.thrust_lb", &b.thrust_lb)?;
        finite("bounds.thrust_ub", &b.thrust_ub)?;
        for i in 0..3 {
            if b.thrust_lb[i] >= b.thrust_ub[i] {
                return Err(bad(
                    format!("bounds.thrust_lb[{i}]"),
                    format!(
                        "lower bound {} must be < upper bound {}",
                        b.thrust_lb[i], b.thrust_ub[i]
                    ),
                ));
            }
            if b.thrust_lb[i] > 0.0 {
                return Err(bad(
                    format!("bounds.thrust_lb[{i}]"),
                    format!(
                        "thrust bounds must include zero, lower bound is {}",
                        b.thrust_lb[i]
                    ),
                ));
            }
            if b.thrust_ub[i] < 0.0 {
                return Err(bad(
                    format!("bounds.thrust_ub[{i}]"),
                    format!(
                        "thrust bounds must include zero, upper bound is {}",
                        b.thrust_ub[i]
                    ),
                ));
            }
        }
        for (what, st) in [("start", &self.start), ("goal", &self.goal)] {
            for i in 0..6 {
                if st[i] < lb[i] || st[i] > ub[i] {
                    return Err(bad(
                        format!("{what}[{i}]"),
                        format!(
                            "{} = {} is outside bounds.{} = [{}, {}]",
                            STATE_NAMES[i], st[i], STATE_NAMES[i], lb[i], ub[i]
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The vehicle, the objectives and the obstacles.
    fn validate_lists(&self) -> Result<(), Bad> {
        if let Err((name, reason)) = self.vehicle.check() {
            return Err(bad(format!("vehicle.{name}"), reason));
        }
        if self.objectives.is_empty() {
            return Err(bad(
                "objectives",
                "at least one [[objectives]] entry is required",
            ));
        }
        if self.objectives.len() > MAX_OBJECTIVES {
            return Err(bad(
                "objectives",
                format!(
                    "at most {MAX_OBJECTIVES} [[objectives]] entries are allowed, got {}",
                    self.objectives.len()
                ),
            ));
        }
        if self.obstacles.len() > MAX_OBSTACLES {
            return Err(bad(
                "obstacles",
                format!(
                    "at most {MAX_OBSTACLES} [[obstacles]] entries are allowed, got {}",
                    self.obstacles.len()
                ),
            ));
        }
        for (k, o) in self.objectives.iter().enumerate() {
            if !valid_name(&o.name) {
                return Err(bad(
                    format!("objectives[{k}].name"),
                    format!("{NAME_RULE}, got {}", show_name(&o.name)),
                ));
            }
            finite(&format!("objectives[{k}].w1"), &[o.w1])?;
            finite(&format!("objectives[{k}].w2"), &[o.w2])?;
            if o.w1 < 0.0 {
                return Err(bad(
                    format!("objectives[{k}].w1"),
                    format!("weight must be >= 0, got {}", o.w1),
                ));
            }
            if o.w2 < 0.0 {
                return Err(bad(
                    format!("objectives[{k}].w2"),
                    format!("weight must be >= 0, got {}", o.w2),
                ));
            }
            if o.w1 == 0.0 && o.w2 == 0.0 {
                return Err(bad(
                    format!("objectives[{k}]"),
                    "w1 and w2 are both zero: nothing to minimize",
                ));
            }
            if let Some(j) = self.objectives[..k].iter().position(|p| p.name == o.name) {
                return Err(bad(
                    format!("objectives[{k}].name"),
                    format!(
                        "duplicate objective name {:?} (also objectives[{j}])",
                        o.name
                    ),
                ));
            }
        }
        for (k, e) in self.obstacles.iter().enumerate() {
            self.validate_obstacle(k, e)?;
        }
        Ok(())
    }

    /// One obstacle: its shape, and its motion inside the x/y bounds over the horizon
    /// (t from 0 to `planner.tf_bounds_s` upper).
    fn validate_obstacle(&self, k: usize, e: &Obstacle) -> Result<(), Bad> {
        finite(&format!("obstacles[{k}].center"), &e.center)?;
        finite(&format!("obstacles[{k}].radii"), &e.radii)?;
        if e.radii[0] <= 0.0 || e.radii[1] <= 0.0 {
            return Err(bad(
                format!("obstacles[{k}].radii"),
                format!(
                    "semi-axes must be > 0 m, got [{}, {}]",
                    e.radii[0], e.radii[1]
                ),
            ));
        }
        if e.p < 2 || e.p > MAX_P || !e.p.is_multiple_of(2) {
            return Err(bad(
                format!("obstacles[{k}].p"),
                format!(
                    "the P-criterion's exponent must be even and in 2..={MAX_P} (2: an ellipse, \
                     4, 6, 8: towards a rectangle), got {}",
                    e.p
                ),
            ));
        }
        if !(e.rotation_deg.is_finite() && e.rotation_deg.abs() <= 360.0) {
            return Err(bad(
                format!("obstacles[{k}].rotation_deg"),
                format!(
                    "must be finite and in -360..=360 degrees, got {}",
                    e.rotation_deg
                ),
            ));
        }
        if let Some(v) = &e.velocity {
            finite(&format!("obstacles[{k}].velocity"), v)?;
            if !e.waypoints.is_empty() {
                return Err(bad(
                    format!("obstacles[{k}].velocity"),
                    "give either velocity or waypoints, not both".to_string(),
                ));
            }
        }
        if e.waypoints.len() > MAX_WAYPOINTS {
            return Err(bad(
                format!("obstacles[{k}].waypoints"),
                format!(
                    "at most {MAX_WAYPOINTS} waypoints are allowed, got {}",
                    e.waypoints.len()
                ),
            ));
        }
        let mut t_prev = 0.0;
        for (j, w) in e.waypoints.iter().enumerate() {
            finite(&format!("obstacles[{k}].waypoints[{j}]"), w)?;
            if w[0] <= t_prev {
                return Err(bad(
                    format!("obstacles[{k}].waypoints[{j}]"),
                    format!(
                        "times must increase strictly from t = 0 (the obstacle is at center \
                         then), got t = {} s after {t_prev} s",
                        w[0]
                    ),
                ));
            }
            t_prev = w[0];
        }
        if e.is_moving() {
            // the centre moves linearly between the breaks, so the bounds hold over the
            // horizon when they hold at the breaks and at the horizon's end
            let horizon = self.planner.tf_bounds_s[1];
            let times = e
                .motion_breaks_s()
                .into_iter()
                .filter(|t| *t <= horizon)
                .chain(std::iter::once(horizon));
            for t in times {
                let c = e.center_at(t);
                let b = &self.bounds;
                if !(b.x[0] <= c[0] && c[0] <= b.x[1] && b.y[0] <= c[1] && c[1] <= b.y[1]) {
                    return Err(bad(
                        format!("obstacles[{k}]"),
                        format!(
                            "the moving obstacle's centre leaves the bounds (x {:?}, y {:?}) \
                             within the horizon: at t = {t} s it is at ({}, {}); the horizon is \
                             planner.tf_bounds_s's upper value ({horizon} s): lower it, or give \
                             waypoints that stay inside",
                            b.x, b.y, c[0], c[1]
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The hull and the `[planner]` table.
    fn validate_hull_planner(&self) -> Result<(), Bad> {
        let h = &self.hull;
        finite("hull.length_m", &[h.length_m])?;
        finite("hull.width_m", &[h.width_m])?;
        if h.width_m < 0.0 {
            return Err(bad(
                "hull.width_m",
                format!("must be >= 0 m, got {}", h.width_m),
            ));
        }
        if h.length_m < h.width_m {
            return Err(bad(
                "hull.length_m",
                format!(
                    "must be >= hull.width_m ({} m), got {}",
                    h.width_m, h.length_m
                ),
            ));
        }
        let p = &self.planner;
        finite("planner.margin_m", &[p.margin_m])?;
        if p.margin_m < 0.0 {
            return Err(bad(
                "planner.margin_m",
                format!("must be >= 0 m, got {}", p.margin_m),
            ));
        }
        finite("planner.thrust_reserve", &[p.thrust_reserve])?;
        if !(0.0..0.5).contains(&p.thrust_reserve) {
            return Err(bad(
                "planner.thrust_reserve",
                format!("must be a fraction in [0, 0.5), got {}", p.thrust_reserve),
            ));
        }
        if p.segments > 1 && p.segments > self.nodes / 2 {
            return Err(bad(
                "planner.segments",
                format!(
                    "must be 0 (auto) or 1..=nodes/2 (segments of >= 2 LG points; nodes = {}), \
                     got {}",
                    self.nodes, p.segments
                ),
            ));
        }
        if p.starts > MAX_STARTS {
            return Err(bad(
                "planner.starts",
                format!("{STARTS_RULE}, got {}", p.starts),
            ));
        }
        if !(1..=MAX_ITER_LIMIT).contains(&p.max_iter) {
            return Err(bad(
                "planner.max_iter",
                format!("must be in 1..={MAX_ITER_LIMIT}, got {}", p.max_iter),
            ));
        }
        finite("planner.time_limit_s", &[p.time_limit_s])?;
        if !(p.time_limit_s > 0.0 && p.time_limit_s <= MAX_TIME_LIMIT_S) {
            return Err(bad(
                "planner.time_limit_s",
                format!(
                    "must be > 0 s and at most {MAX_TIME_LIMIT_S} s (one day), got {}",
                    p.time_limit_s
                ),
            ));
        }
        finite("planner.tol", &[p.tol])?;
        if !(p.tol > 0.0 && p.tol < 1.0) {
            return Err(bad(
                "planner.tol",
                format!("must be in (0, 1), got {}", p.tol),
            ));
        }
        finite("planner.tf_bounds_s", &p.tf_bounds_s)?;
        if !(p.tf_bounds_s[0] > 0.0 && p.tf_bounds_s[0] < p.tf_bounds_s[1]) {
            return Err(bad(
                "planner.tf_bounds_s",
                format!(
                    "need 0 < lower < upper, got [{}, {}]",
                    p.tf_bounds_s[0], p.tf_bounds_s[1]
                ),
            ));
        }
        finite("planner.drag_eps", &[p.drag_eps])?;
        if p.drag_eps < 0.0 {
            return Err(bad(
                "planner.drag_eps",
                format!("must be >= 0, got {}", p.drag_eps),
            ));
        }
        for (field, n) in [
            ("planner.coarse_nodes", p.coarse_nodes),
            ("planner.intermediate_nodes", p.intermediate_nodes),
        ] {
            if !is_stage_nodes(n) {
                return Err(bad(field, format!("{STAGE_NODES_RULE}, got {n}")));
            }
        }
        finite("planner.mesh_tol", &[p.mesh_tol])?;
        if !(p.mesh_tol > 0.0 && p.mesh_tol <= 0.1) {
            return Err(bad(
                "planner.mesh_tol",
                format!("must be in (0, 0.1], got {}", p.mesh_tol),
            ));
        }
        finite("planner.guess_speed_mps", &[p.guess_speed_mps])?;
        if p.guess_speed_mps <= 0.0 {
            return Err(bad(
                "planner.guess_speed_mps",
                format!("must be > 0 m/s, got {}", p.guess_speed_mps),
            ));
        }
        Ok(())
    }

    /// The `[sim]` and `[tracker]` tables.
    fn validate_sim_tracker(&self) -> Result<(), Bad> {
        let s = &self.sim;
        finite("sim.dt_s", &[s.dt_s])?;
        if !(1e-4..=0.1).contains(&s.dt_s) {
            return Err(bad(
                "sim.dt_s",
                format!("must be in [1e-4, 0.1] s, got {}", s.dt_s),
            ));
        }
        finite("sim.current_mps", &s.current_mps)?;
        let speed = s.current_mps[0].hypot(s.current_mps[1]);
        if speed > MAX_CURRENT_MPS {
            return Err(bad(
                "sim.current_mps",
                format!(
                    "the current's speed must be at most {MAX_CURRENT_MPS} m/s, got {speed} m/s \
                     ([{}, {}])",
                    s.current_mps[0], s.current_mps[1]
                ),
            ));
        }
        finite("sim.hydro_scale", &[s.hydro_scale])?;
        if !(s.hydro_scale >= 1.0 / MAX_HYDRO_SCALE && s.hydro_scale <= MAX_HYDRO_SCALE) {
            return Err(bad(
                "sim.hydro_scale",
                format!(
                    "must be in [{}, {MAX_HYDRO_SCALE}], got {}",
                    1.0 / MAX_HYDRO_SCALE,
                    s.hydro_scale
                ),
            ));
        }
        for (field, sigma, max, unit) in [
            (
                "sim.noise_position_m",
                s.noise_position_m,
                MAX_NOISE_POSITION_M,
                "m",
            ),
            (
                "sim.noise_heading_rad",
                s.noise_heading_rad,
                MAX_NOISE_HEADING_RAD,
                "rad",
            ),
            (
                "sim.noise_velocity_mps",
                s.noise_velocity_mps,
                MAX_NOISE_VELOCITY_MPS,
                "m/s",
            ),
            (
                "sim.noise_yaw_rate_radps",
                s.noise_yaw_rate_radps,
                MAX_NOISE_YAW_RATE_RADPS,
                "rad/s",
            ),
        ] {
            finite(field, &[sigma])?;
            if !(0.0..=max).contains(&sigma) {
                return Err(bad(
                    field,
                    format!("a noise standard deviation must be in [0, {max}] {unit}, got {sigma}"),
                ));
            }
        }
        self.validate_sim_mismatch()?;
        self.validate_current()?;
        self.check_stiffness()?;
        self.validate_boundary_in_water()?;
        finite("tracker.kp", &self.tracker.kp)?;
        finite("tracker.kd", &self.tracker.kd)?;
        for (f, g) in [
            ("tracker.kp", &self.tracker.kp),
            ("tracker.kd", &self.tracker.kd),
        ] {
            if let Some(i) = g.iter().position(|&v| v < 0.0) {
                return Err(bad(
                    format!("{f}[{i}]"),
                    format!("gain must be >= 0, got {}", g[i]),
                ));
            }
        }
        Ok(())
    }

    /// Start and goal over ground in a known current: their velocities relative to the water,
    /// which the planner bounds, inside the state bounds too.
    fn validate_boundary_in_water(&self) -> Result<(), Bad> {
        let (lb, ub) = self.bounds.state_bounds();
        for (what, st) in [("start", &self.start), ("goal", &self.goal)] {
            let w = self.current.in_water(st);
            for i in 3..5 {
                if w[i] < lb[i] || w[i] > ub[i] {
                    return Err(bad(
                        format!("{what}[{i}]"),
                        format!(
                            "relative to the known current ([current] boundary_velocities = \
                             \"ground\") {} = {} is outside bounds.{} = [{}, {}]",
                            STATE_NAMES[i], w[i], STATE_NAMES[i], lb[i], ub[i]
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The `[current]` table: finite parts, positive width and radius, a line direction, the
    /// field's largest speed at most [`MAX_CURRENT_MPS`] and its largest gradient times
    /// `sim.dt_s` at most [`MAX_STIFFNESS`] (the simulation's RK4 steps see the rate
    /// |∂V_c/∂p| in the position equations).
    fn validate_current(&self) -> Result<(), Bad> {
        let c = &self.current;
        finite("current.uniform_mps", &c.uniform_mps)?;
        if let Some(sh) = &c.shear {
            finite("current.shear.point_m", &sh.point_m)?;
            finite("current.shear.direction", &sh.direction)?;
            finite("current.shear.speed_mps", &sh.speed_mps)?;
            finite("current.shear.width_m", &[sh.width_m])?;
            finite("current.shear.other_side_ratio", &[sh.other_side_ratio])?;
            if sh.direction[0].hypot(sh.direction[1]) < 1e-9 {
                return Err(bad(
                    "current.shear.direction",
                    format!(
                        "the line's direction must not be zero, got [{}, {}]",
                        sh.direction[0], sh.direction[1]
                    ),
                ));
            }
            if sh.width_m <= 0.0 {
                return Err(bad(
                    "current.shear.width_m",
                    format!("must be > 0 m, got {}", sh.width_m),
                ));
            }
            if !(-1.0..=1.0).contains(&sh.other_side_ratio) {
                return Err(bad(
                    "current.shear.other_side_ratio",
                    format!("must be in [-1, 1], got {}", sh.other_side_ratio),
                ));
            }
        }
        if let Some(v) = &c.vortex {
            finite("current.vortex.center_m", &v.center_m)?;
            finite("current.vortex.peak_speed_mps", &[v.peak_speed_mps])?;
            finite("current.vortex.core_radius_m", &[v.core_radius_m])?;
            if v.core_radius_m <= 0.0 {
                return Err(bad(
                    "current.vortex.core_radius_m",
                    format!("must be > 0 m, got {}", v.core_radius_m),
                ));
            }
        }
        let Some(field) = c.field() else {
            return Ok(());
        };
        let speed = field.max_speed_mps();
        if speed > MAX_CURRENT_MPS {
            return Err(bad(
                "current",
                format!(
                    "the field's largest speed (|uniform_mps| + |shear.speed_mps| + \
                     |vortex.peak_speed_mps|) must be at most {MAX_CURRENT_MPS} m/s, got \
                     {speed} m/s"
                ),
            ));
        }
        let rate = field.max_gradient_per_s();
        if rate * self.sim.dt_s > MAX_STIFFNESS {
            let field_name = match (&c.shear, &c.vortex) {
                (Some(sh), Some(v)) if v.max_gradient_per_s() < sh.max_gradient_per_s() => {
                    "current.shear.width_m"
                }
                (_, Some(_)) => "current.vortex.core_radius_m",
                _ => "current.shear.width_m",
            };
            return Err(bad(
                field_name,
                format!(
                    "the current changes too fast for the simulation: its largest gradient \
                     {rate:.4e} 1/s times sim.dt_s = {} s is {:.3}, more than {MAX_STIFFNESS}; \
                     widen the shear layer or the vortex core, or reduce sim.dt_s",
                    self.sim.dt_s,
                    rate * self.sim.dt_s
                ),
            ));
        }
        Ok(())
    }

    /// `sim.mass_scale` and `sim.noise_thrust_n`.
    fn validate_sim_mismatch(&self) -> Result<(), Bad> {
        let s = &self.sim;
        finite("sim.mass_scale", &[s.mass_scale])?;
        if !(s.mass_scale >= 1.0 / MAX_MASS_SCALE && s.mass_scale <= MAX_MASS_SCALE) {
            return Err(bad(
                "sim.mass_scale",
                format!(
                    "must be in [{}, {MAX_MASS_SCALE}], got {}",
                    1.0 / MAX_MASS_SCALE,
                    s.mass_scale
                ),
            ));
        }
        finite("sim.noise_thrust_n", &[s.noise_thrust_n])?;
        if !(0.0..=MAX_NOISE_THRUST_N).contains(&s.noise_thrust_n) {
            return Err(bad(
                "sim.noise_thrust_n",
                format!(
                    "a noise standard deviation must be in [0, {MAX_NOISE_THRUST_N}] N, got {}",
                    s.noise_thrust_n
                ),
            ));
        }
        Ok(())
    }

    /// Start and goal free of every obstacle (by the safe clearance in the safe formulation).
    fn validate_endpoints(&self) -> Result<(), Bad> {
        // start and goal must be free; in the safe formulation, clear by the safe clearance
        let clear = match self.planner.formulation {
            Formulation::Safe => self.safe_clearance_m(),
            Formulation::Paper => 0.0,
        };
        for (what, st) in [("start", &self.start), ("goal", &self.goal)] {
            for (k, e) in self.obstacles.iter().enumerate() {
                // the start meets every obstacle at t = 0; the goal is checked against
                // the obstacles that stand still and against where a waypoint-moving one
                // comes to rest (when the vehicle arrives is not known before planning)
                let t = match what {
                    "start" => 0.0,
                    _ if e.velocity.is_some_and(|v| v != [0.0, 0.0]) => continue,
                    _ => e.waypoints.last().map_or(0.0, |w| w[0]),
                };
                let (d, _) = e.at(t).signed_distance(st[0], st[1]);
                if d < 0.0 {
                    return Err(bad(
                        what,
                        format!("position ({}, {}) is inside obstacles[{k}]", st[0], st[1]),
                    ));
                }
                if d < clear {
                    return Err(bad(
                        what,
                        format!(
                            "position ({}, {}) is {d:.3} m from obstacles[{k}], closer than the safe \
                             clearance {clear:.3} m (hull circumradius + planner.margin_m); move it or \
                             set planner.formulation = \"paper\"",
                            st[0], st[1]
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Scenario, ScenarioError> {
        Scenario::from_toml_str(text, Path::new("t.toml"))
    }

    /// The paper file with `old` replaced by `new` (which must occur).
    fn paper_with(old: &str, new: &str) -> String {
        assert!(PAPER_TOML.contains(old), "{old:?} not in paper.toml");
        PAPER_TOML.replacen(old, new, 1)
    }

    fn invalid(sc: &Scenario) -> (String, String) {
        match sc.check(Path::new("t.toml")) {
            Err(ScenarioError::Invalid { field, reason, .. }) => (field, reason),
            other => panic!("expected Invalid, got {other:?}"),
        }
    }

    /// The paper scenario with a `[current]` table of `body`.
    fn with_current(body: &str) -> Result<Scenario, ScenarioError> {
        parse(&format!("{PAPER_TOML}\n[current]\n{body}\n"))
    }

    const EVERY_PART: &str = "known_to_planner = false\nuniform_mps = [0.1, -0.1]\n\
        [current.shear]\npoint_m = [15, 15]\ndirection = [1, 1]\nspeed_mps = [0.2, 0]\n\
        width_m = 3\nother_side_ratio = -1\n\
        [current.vortex]\ncenter_m = [5, 20]\npeak_speed_mps = -0.3\ncore_radius_m = 2";

    #[test]
    fn the_current_table_is_read_with_every_part() {
        let sc = with_current(EVERY_PART).expect("valid");
        let c = sc.current;
        assert!(!c.known_to_planner);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&c.uniform_mps), bits(&[0.1, -0.1]));
        let sh = c.shear.expect("shear");
        assert_eq!(
            bits(&[sh.point_m, sh.direction, sh.speed_mps].concat()),
            bits(&[15.0, 15.0, 1.0, 1.0, 0.2, 0.0])
        );
        assert!((sh.width_m - 3.0).abs() < 1e-15 && (sh.other_side_ratio + 1.0).abs() < 1e-15);
        let v = c.vortex.expect("vortex");
        assert_eq!(bits(&v.center_m), bits(&[5.0, 20.0]));
        assert!((v.peak_speed_mps + 0.3).abs() < 1e-15 && (v.core_radius_m - 2.0).abs() < 1e-15);
        assert!(c.field().is_some() && c.planner_field().is_none());
        // the defaults: known, still; a table of only a stream
        let sc = with_current("uniform_mps = [0.2, 0]").expect("valid");
        assert!(sc.current.known_to_planner && sc.current.shear.is_none());
        let uniform = sc.current.planner_field().map(|f| bits(&f.uniform_mps));
        assert_eq!(uniform, Some(bits(&[0.2, 0.0])));
        assert_eq!(Scenario::paper().current, CurrentSpec::default());
        assert!(Scenario::paper().current.field().is_none());
        let sh = with_current(
            "[current.shear]\npoint_m = [0, 0]\ndirection = [1, 0]\n\
            speed_mps = [0.1, 0]\nwidth_m = 1",
        )
        .expect("valid");
        assert!(sh.current.shear.expect("shear").other_side_ratio.abs() < 1e-300);
    }

    /// Over ground, a start or goal at rest is moving against the known water: R(ψ)·(u, v)
    /// in the planner's terms plus V_c is the velocity over ground, zero; relative to the
    /// water (or in a current the planner does not know) the state is as given.
    #[test]
    fn boundary_velocities_over_ground_move_against_the_known_water() {
        let mut sc = with_current("uniform_mps = [0.12, -0.05]").expect("valid");
        assert_eq!(sc.current.boundary_velocities, BoundaryVelocities::Ground);
        sc.goal[2] = 0.7;
        sc.goal[3] = 0.3;
        sc.goal[4] = -0.1;
        let w = sc.goal_in_water();
        let (sin, cos) = sc.goal[2].sin_cos();
        // R(ψ)·(u, v) in the world frame: relative to the water plus the water is the given
        let world = |b: &[f64; 6]| [cos * b[3] - sin * b[4], sin * b[3] + cos * b[4]];
        let (relative, given) = (world(&w), world(&sc.goal));
        assert!(
            (relative[0] + 0.12 - given[0]).abs() < 1e-15,
            "{relative:?}"
        );
        assert!(
            (relative[1] - 0.05 - given[1]).abs() < 1e-15,
            "{relative:?}"
        );
        let same = |a: &[f64; 6], b: &[f64; 6]| a.map(f64::to_bits) == b.map(f64::to_bits);
        assert!(same(&[w[0], w[1], w[2], 0.0, 0.0, w[5]], &{
            let mut g = sc.goal;
            g[3] = 0.0;
            g[4] = 0.0;
            g
        }));
        let rest = sc.start_in_water();
        assert!((rest[3].hypot(rest[4]) - 0.13).abs() < 1e-15, "{rest:?}");
        let mut water = sc.clone();
        water.current.boundary_velocities = BoundaryVelocities::Water;
        assert!(same(&water.goal_in_water(), &water.goal));
        let mut unknown = sc.clone();
        unknown.current.known_to_planner = false;
        assert!(same(&unknown.goal_in_water(), &unknown.goal));
        assert!(same(
            &Scenario::paper().goal_in_water(),
            &Scenario::paper().goal
        ));
        let read = with_current("uniform_mps = [0.1, 0]\nboundary_velocities = \"water\"");
        assert_eq!(
            read.expect("valid").current.boundary_velocities,
            BoundaryVelocities::Water
        );
        let e = with_current("uniform_mps = [0.1, 0]\nboundary_velocities = \"sea\"")
            .expect_err("unknown frame");
        assert!(e.to_string().contains("current.boundary_velocities"), "{e}");
        // a start at rest over ground in a current faster than the sway bound allows
        let fast = with_current("uniform_mps = [0, 1.9]").expect_err("outside the bounds");
        assert!(
            fast.to_string().contains("relative to the known current"),
            "{fast}"
        );
    }

    #[test]
    fn a_scenario_without_current_serializes_as_before() {
        let sc = Scenario::paper();
        let text = toml::to_string(&sc).expect("serializes");
        assert!(!text.contains("current]"), "{text}");
        let back = parse(&text).expect("reads back");
        assert_eq!(back, sc);
        let sc = with_current(EVERY_PART).expect("valid");
        let back = parse(&toml::to_string(&sc).expect("serializes")).expect("reads back");
        assert_eq!(back, sc);
    }

    #[test]
    fn unknown_and_malformed_current_keys_name_the_field() {
        for (body, field, fragment) in [
            ("speed = 1", "current.speed", "unknown field `speed`"),
            (
                "[current.vortex]\ncenter_m = [1, 1]\npeak_speed_mps = 0.1\ncore_radius_m = 1\n\
                 radius_m = 2",
                "current.vortex.radius_m",
                "unknown field `radius_m`",
            ),
            (
                "[current.vortex]\ncenter_m = [1, 1]\npeak_speed_mps = 0.1",
                "current.vortex.core_radius_m",
                "missing field `core_radius_m`",
            ),
            (
                "uniform_mps = [0.1]",
                "current.uniform_mps",
                "expected 2 numbers (east, north), got 1",
            ),
            (
                "shear = 3",
                "current.shear",
                "must be a table with keys point_m",
            ),
            ("known_to_planner = 1", "current.known_to_planner", ""),
        ] {
            let e = with_current(body).expect_err(body);
            assert_eq!(e.field(), Some(field), "{body}: {e}");
            assert!(
                e.reason().is_some_and(|r| r.contains(fragment)),
                "{body}: {e}"
            );
        }
    }

    #[test]
    fn current_values_out_of_range_are_invalid() {
        let base = with_current(EVERY_PART).expect("valid");
        let cases: Vec<(Edit, &str, &str)> = vec![
            (
                |s| s.current.uniform_mps = [f64::NAN, 0.0],
                "current.uniform_mps[0]",
                "finite",
            ),
            (
                |s| s.current.vortex.as_mut().expect("v").core_radius_m = 0.0,
                "current.vortex.core_radius_m",
                "> 0 m, got 0",
            ),
            (
                |s| s.current.vortex.as_mut().expect("v").peak_speed_mps = f64::INFINITY,
                "current.vortex.peak_speed_mps",
                "finite",
            ),
            (
                |s| s.current.shear.as_mut().expect("s").width_m = -1.0,
                "current.shear.width_m",
                "> 0 m, got -1",
            ),
            (
                |s| s.current.shear.as_mut().expect("s").direction = [0.0, 0.0],
                "current.shear.direction",
                "must not be zero",
            ),
            (
                |s| s.current.shear.as_mut().expect("s").other_side_ratio = -1.5,
                "current.shear.other_side_ratio",
                "[-1, 1]",
            ),
            (
                |s| s.current.vortex.as_mut().expect("v").peak_speed_mps = 4.8,
                "current",
                "at most 5 m/s",
            ),
            (
                |s| s.current.vortex.as_mut().expect("v").core_radius_m = 1e-4,
                "current.vortex.core_radius_m",
                "changes too fast for the simulation",
            ),
            (
                |s| s.current.shear.as_mut().expect("s").width_m = 1e-4,
                "current.shear.width_m",
                "changes too fast for the simulation",
            ),
        ];
        assert_each_invalid(&base, cases);
        // the field's speed counts in the stiffness check: fine in still water, too stiff
        // with a 4.5 m/s stream
        let mut sc = Scenario::paper();
        sc.vehicle.x_uu = -10_000.0;
        sc.check(Path::new("t")).expect("valid in still water");
        sc.current.uniform_mps = [4.5, 0.0];
        let (f, r) = invalid(&sc);
        assert_eq!(f, "vehicle.Xuu", "{r}");
        assert!(r.contains("damping too stiff"), "{r}");
    }

    #[test]
    fn the_node_rules_state_the_node_limits() {
        let plan = format!("{MIN_NODES}..={MAX_NODES}");
        let stage = format!("{MIN_STAGE_NODES}..={MAX_NODES}");
        assert!(NODES_RULE.ends_with(&plan), "{NODES_RULE}");
        assert!(STAGE_NODES_RULE.ends_with(&stage), "{STAGE_NODES_RULE}");
        assert!(STAGE_NODES_WHOLE_RULE.ends_with(&stage));
        assert!(is_plan_nodes(MAX_NODES) && !is_plan_nodes(MAX_NODES + 1));
        assert!(is_plan_nodes(MIN_NODES) && !is_plan_nodes(MIN_NODES - 1));
        assert!(is_stage_nodes(0) && is_stage_nodes(MIN_STAGE_NODES));
        assert!(!is_stage_nodes(MIN_STAGE_NODES - 1) && !is_stage_nodes(MAX_NODES + 1));
    }

    #[test]
    fn paper_is_valid_and_matches_design() {
        let sc = Scenario::paper();
        assert_eq!(sc.nodes, 50);
        assert_eq!(sc.obstacles.len(), 4);
        assert!(sc.check(Path::new("paper")).is_ok());
    }

    #[test]
    fn missing_top_level_key_names_the_key_without_a_line() {
        let text = paper_with("nodes = 50\n", "");
        match parse(&text) {
            Err(ScenarioError::Parse {
                field,
                reason,
                line,
                ..
            }) => {
                assert_eq!(field, "nodes");
                assert!(reason.contains("missing field"), "{reason}");
                assert_eq!(line, None);
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn missing_key_in_a_table_names_the_dotted_path() {
        let text = paper_with("thrust_ub = [74.0, 74.0, 74.0]\n", "");
        let e = parse(&text).expect_err("must fail");
        assert_eq!(e.field(), Some("bounds.thrust_ub"));
    }

    #[test]
    fn unknown_key_in_a_table_names_the_key() {
        let text = paper_with("Nrr = -100.0\n", "Nrr = -100.0\nNrrr = 1.0\n");
        let e = parse(&text).expect_err("must fail");
        assert_eq!(e.field(), Some("vehicle.Nrrr"));
        assert!(e.reason().is_some_and(|r| r.contains("unknown field")));
    }

    #[test]
    fn duplicate_key_is_named() {
        let text = paper_with("nodes = 50\n", "nodes = 50\nnodes = 60\n");
        match parse(&text) {
            Err(ScenarioError::Parse {
                field,
                reason,
                line,
                ..
            }) => {
                assert_eq!(field, ".");
                assert!(reason.contains("duplicate key `nodes`"), "{reason}");
                assert!(line.is_some());
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn integers_are_accepted_for_floats() {
        let text = paper_with("x = [0.0, 30.0]", "x = [0, 30]");
        let sc = parse(&text).expect("integers in float fields are fine");
        assert!(sc.bounds.x[0].abs() < 1e-15 && (sc.bounds.x[1] - 30.0).abs() < 1e-15);
    }

    #[test]
    fn optional_tables_default() {
        let sc = Scenario::paper();
        assert_eq!(sc.hull, Hull::default());
        assert_eq!(sc.planner, PlannerSpec::default());
        assert_eq!(sc.sim, SimSpec::default());
        assert_eq!(sc.tracker, TrackerSpec::default());
        assert!((sc.safe_clearance_m() - 0.55).abs() < 1e-12);
    }

    #[test]
    fn the_adaptive_mesh_is_read_with_its_tolerance() {
        let sc = Scenario::from_toml_str(
            &format!("{PAPER_TOML}\n[planner]\nmesh = \"adaptive\"\nmesh_tol = 1e-5\n"),
            Path::new("adaptive.toml"),
        )
        .expect("valid");
        assert_eq!(sc.planner.mesh, MeshKind::Adaptive);
        assert!((sc.planner.mesh_tol - 1e-5).abs() < 1e-20);
        assert_eq!(Scenario::paper().planner.mesh, MeshKind::Fixed);
    }

    #[test]
    fn settings_out_of_range_are_invalid() {
        let base = Scenario::paper();
        let cases: Vec<(Edit, &str, &str)> = vec![
            (|s| s.planner.segments = 26, "planner.segments", "nodes/2"),
            (|s| s.planner.segments = 50, "planner.segments", "nodes/2"),
            (|s| s.planner.mesh_tol = 0.0, "planner.mesh_tol", "(0, 0.1]"),
            (|s| s.planner.mesh_tol = 0.2, "planner.mesh_tol", "(0, 0.1]"),
            (
                |s| s.planner.mesh_tol = f64::NAN,
                "planner.mesh_tol",
                "finite",
            ),
            (
                |s| s.planner.coarse_nodes = 2,
                "planner.coarse_nodes",
                "3..=400",
            ),
            (
                |s| s.planner.intermediate_nodes = 401,
                "planner.intermediate_nodes",
                "3..=400",
            ),
            (|s| s.planner.max_iter = 0, "planner.max_iter", "1..=100000"),
            (
                |s| s.planner.max_iter = 100_001,
                "planner.max_iter",
                "1..=100000",
            ),
            (
                |s| s.planner.time_limit_s = 86_401.0,
                "planner.time_limit_s",
                "at most 86400 s",
            ),
            (
                |s| s.sim.current_mps = [3.0, 4.1],
                "sim.current_mps",
                "at most 5 m/s",
            ),
            (|s| s.sim.hydro_scale = 0.09, "sim.hydro_scale", "[0.1, 10]"),
            (
                |s| s.vehicle.y_vv = -1e7,
                "vehicle.Yvv",
                "damping too stiff for the simulation",
            ),
            (
                |s| s.vehicle.n_r = -1e6,
                "vehicle.Nr",
                "damping too stiff for the simulation",
            ),
            (|s| s.name = "a".repeat(65), "name", "65 characters"),
            (
                |s| s.objectives[1].name = "b".repeat(65),
                "objectives[1].name",
                "1 to 64 characters",
            ),
            (
                |s| s.description = Some("d".repeat(4097)),
                "description",
                "at most 4096 characters",
            ),
            (
                |s| s.obstacles = vec![Obstacle::circle([100.0, 100.0], 1.0); 1001],
                "obstacles",
                "at most 1000",
            ),
            (
                |s| {
                    let o = s.objectives[0].clone();
                    s.objectives = (0..101)
                        .map(|k| Objective {
                            name: format!("o{k}"),
                            ..o.clone()
                        })
                        .collect();
                },
                "objectives",
                "at most 100",
            ),
            (|s| s.planner.tol = 0.0, "planner.tol", "(0, 1)"),
            (|s| s.planner.margin_m = -0.1, "planner.margin_m", ">= 0"),
            (
                |s| s.planner.thrust_reserve = 0.5,
                "planner.thrust_reserve",
                "[0, 0.5)",
            ),
            (
                |s| s.planner.time_limit_s = f64::NAN,
                "planner.time_limit_s",
                "finite",
            ),
            (
                |s| s.planner.tf_bounds_s = [5.0, 5.0],
                "planner.tf_bounds_s",
                "lower < upper",
            ),
            (
                |s| s.planner.guess_speed_mps = 0.0,
                "planner.guess_speed_mps",
                "> 0",
            ),
            (|s| s.sim.hydro_scale = 0.0, "sim.hydro_scale", "[0.1, 10]"),
            (
                |s| s.sim.current_mps = [0.0, f64::INFINITY],
                "sim.current_mps[1]",
                "finite",
            ),
            (|s| s.tracker.kd[2] = -1.0, "tracker.kd[2]", ">= 0"),
            (|s| s.hull.width_m = -0.1, "hull.width_m", ">= 0"),
            (|s| s.objectives.clear(), "objectives", "at least one"),
            (
                |s| s.bounds.thrust_ub[2] = -60.0,
                "bounds.thrust_lb[2]",
                "< upper",
            ),
            (
                |s| s.bounds.thrust_ub = [74.0, -1.0, 74.0],
                "bounds.thrust_ub[1]",
                "include zero",
            ),
            (|s| s.goal[5] = 1.0, "goal[5]", "outside bounds.r"),
            (|s| s.vehicle.x_udot = 200.0, "vehicle.Xudot", "> 0"),
        ];
        assert_each_invalid(&base, cases);
    }

    /// An edit of a scenario.
    type Edit = fn(&mut Scenario);

    /// Each edit of `base` makes it invalid, naming the field, with the fragment in the reason.
    fn assert_each_invalid(base: &Scenario, cases: Vec<(Edit, &str, &str)>) {
        for (edit, field, fragment) in cases {
            let mut sc = base.clone();
            edit(&mut sc);
            let (f, r) = invalid(&sc);
            assert_eq!(f, field, "reason was {r:?}");
            assert!(r.contains(fragment), "{field}: {r:?} lacks {fragment:?}");
        }
    }

    #[test]
    fn sensor_noise_out_of_range_is_invalid() {
        let base = Scenario::paper();
        let cases: Vec<(Edit, &str, &str)> = vec![
            (
                |s| s.sim.noise_position_m = -0.1,
                "sim.noise_position_m",
                "must be in [0, 5] m, got -0.1",
            ),
            (
                |s| s.sim.noise_position_m = 5.01,
                "sim.noise_position_m",
                "[0, 5] m",
            ),
            (
                |s| s.sim.noise_heading_rad = 0.6,
                "sim.noise_heading_rad",
                "[0, 0.5] rad, got 0.6",
            ),
            (
                |s| s.sim.noise_velocity_mps = -1e-9,
                "sim.noise_velocity_mps",
                "[0, 0.5] m/s",
            ),
            (
                |s| s.sim.noise_yaw_rate_radps = 1.0,
                "sim.noise_yaw_rate_radps",
                "[0, 0.5] rad/s, got 1",
            ),
            (
                |s| s.sim.noise_position_m = f64::NAN,
                "sim.noise_position_m",
                "finite",
            ),
            (
                |s| s.sim.noise_yaw_rate_radps = f64::INFINITY,
                "sim.noise_yaw_rate_radps",
                "finite",
            ),
        ];
        assert_each_invalid(&base, cases);
    }

    #[test]
    fn limits_themselves_are_accepted() {
        let mut sc = Scenario::paper();
        sc.name = "a".repeat(MAX_NAME_CHARS);
        sc.description = Some("d".repeat(MAX_DESCRIPTION_CHARS));
        sc.sim.current_mps = [3.0, 4.0];
        sc.sim.hydro_scale = MAX_HYDRO_SCALE;
        sc.sim.noise_position_m = MAX_NOISE_POSITION_M;
        sc.sim.noise_heading_rad = MAX_NOISE_HEADING_RAD;
        sc.sim.noise_velocity_mps = MAX_NOISE_VELOCITY_MPS;
        sc.sim.noise_yaw_rate_radps = MAX_NOISE_YAW_RATE_RADPS;
        sc.sim.noise_seed = u64::MAX;
        sc.planner.max_iter = MAX_ITER_LIMIT;
        sc.planner.time_limit_s = MAX_TIME_LIMIT_S;
        sc.check(Path::new("t"))
            .expect("every value at its limit is valid");
        sc.sim.hydro_scale = 0.1;
        sc.check(Path::new("t"))
            .expect("the smallest hydro_scale is valid");
    }

    /// `(field, the paper text to edit, its value with one number too many, expected
    /// length, the names in the message)` for every array of the format.
    const ARRAYS: &[(&str, &str, &str, usize, &str)] = &[
        (
            "start",
            "start = [0.0, 0.0, 1.0471975511965976, 0.0, 0.0, 0.0]",
            "start = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0, nan]",
            6,
            "x, y, psi, u, v, r",
        ),
        (
            "goal",
            "goal = [25.0, 25.0, 0.5235987755982988, 0.0, 0.0, 0.0]",
            "goal = [25.0, 25.0, 0.5, 0.0, 0.0, 0.0, 0.0]",
            6,
            "x, y, psi, u, v, r",
        ),
        (
            "bounds.x",
            "x = [0.0, 30.0]",
            "x = [0.0, 30.0, 1.0]",
            2,
            "lower, upper",
        ),
        (
            "bounds.y",
            "y = [0.0, 30.0]",
            "y = [0.0, 30.0, 1.0]",
            2,
            "lower, upper",
        ),
        (
            "bounds.u",
            "u = [-1.0, 1.0]",
            "u = [-1.0, 1.0, 1.0]",
            2,
            "lower, upper",
        ),
        (
            "bounds.v",
            "v = [-1.0, 1.0]",
            "v = [-1.0, 1.0, 1.0]",
            2,
            "lower, upper",
        ),
        (
            "bounds.thrust_lb",
            "thrust_lb = [-53.0, -53.0, -53.0]",
            "thrust_lb = [-53.0, -53.0, -53.0, -53.0]",
            3,
            "Tu, Tv, Tr",
        ),
        (
            "bounds.thrust_ub",
            "thrust_ub = [74.0, 74.0, 74.0]",
            "thrust_ub = [74.0, 74.0, 74.0, 74.0]",
            3,
            "Tu, Tv, Tr",
        ),
        (
            "obstacles[0].center",
            "center = [10.0, 10.0]",
            "center = [10.0, 10.0, 0.0]",
            2,
            "x, y",
        ),
        (
            "obstacles[0].radii",
            "radii = [2.0, 2.0]",
            "radii = [2.0, 2.0, 2.0]",
            2,
            "a along x, b along y",
        ),
    ];

    /// Arrays of the optional tables: (table, key, a valid value, its length, names).
    const TABLE_ARRAYS: &[(&str, &str, &str, usize, &str)] = &[
        ("planner", "tf_bounds_s", "1.0, 100.0", 2, "lower, upper"),
        ("sim", "current_mps", "0.1, 0.0", 2, "east, north"),
        ("tracker", "kp", "1.0, 1.0, 1.0", 3, "surge, sway, yaw"),
        ("tracker", "kd", "1.0, 1.0, 1.0", 3, "surge, sway, yaw"),
    ];

    #[test]
    fn every_array_must_have_its_exact_length() {
        let check = |text: &str, field: &str, n: usize, got: usize, names: &str| {
            let e = parse(text).expect_err(field);
            assert_eq!(e.field(), Some(field), "{e}");
            let want = format!("expected {n} numbers ({names}), got {got}");
            assert_eq!(e.reason(), Some(want.as_str()), "{e}");
        };
        for (field, old, long, n, names) in ARRAYS {
            check(&paper_with(old, long), field, *n, n + 1, names);
            // and one too few: the long value without its last two entries
            let cut = long.rfind(',').expect("a comma");
            let short = format!("{}]", &long[..long[..cut].rfind(',').expect("two")]);
            check(&paper_with(old, &short), field, *n, n - 1, names);
        }
        for (table, key, value, n, names) in TABLE_ARRAYS {
            let field = format!("{table}.{key}");
            let ok = format!("{PAPER_TOML}\n[{table}]\n{key} = [{value}]\n");
            parse(&ok).unwrap_or_else(|e| panic!("{field}: {e}"));
            let long = format!("{PAPER_TOML}\n[{table}]\n{key} = [{value}, 0.0]\n");
            check(&long, &field, *n, n + 1, names);
            let short = format!("{PAPER_TOML}\n[{table}]\n{key} = [0.0]\n");
            check(&short, &field, *n, 1, names);
            let scalar = format!("{PAPER_TOML}\n[{table}]\n{key} = 1.0\n");
            let e = parse(&scalar).expect_err("a scalar");
            assert!(
                e.reason()
                    .is_some_and(|r| r.contains("got the single number")),
                "{e}"
            );
        }
    }

    #[test]
    fn tables_must_be_tables_and_integers_whole_numbers() {
        for (text, field, fragment) in [
            (
                paper_with("nodes = 50\n", "nodes = 50\nhull = [1.0]\n"),
                "hull",
                "must be a table with keys length_m, width_m, got an array",
            ),
            (
                paper_with("nodes = 50\n", "nodes = 50\nplanner = \"fast\"\n"),
                "planner",
                "must be a table with keys formulation, margin_m",
            ),
            (
                paper_with(
                    "nodes = 50\n",
                    "nodes = 50\nobjectives = { name = \"x\" }\n",
                )
                .replace("[[objectives]]", "[[objectives_]]"),
                "objectives",
                "must be an array of tables, each with keys name, w1, w2, got a single table",
            ),
            (
                format!("{PAPER_TOML}\n[planner]\nmesh = \"dense\"\n"),
                "planner.mesh",
                "one of \"fixed\"",
            ),
            (
                format!("{PAPER_TOML}\n[planner]\nintermediate_nodes = -3\n"),
                "planner.intermediate_nodes",
                "expected a whole number of LG points: 0 (off) or 3..=400, got -3",
            ),
            (
                format!("{PAPER_TOML}\n[planner]\nmax_iter = true\n"),
                "planner.max_iter",
                "expected a whole number of SQP iterations in 1..=100000, got true",
            ),
            (
                paper_with("x = [0.0, 30.0]", "x = [0.0, \"30\"]"),
                "bounds.x[1]",
                "expected a number, got the string \"30\"",
            ),
        ] {
            let e = parse(&text).expect_err(field);
            assert_eq!(e.field(), Some(field), "{e}");
            assert!(
                e.reason().is_some_and(|r| r.contains(fragment)),
                "{field}: {e} lacks {fragment:?}"
            );
        }
    }

    #[test]
    fn the_noise_keys_parse_and_default_to_exact_measurements() {
        let sim = Scenario::paper().sim;
        assert!(sim.noise_is_zero());
        assert_eq!(sim.noise_seed, 0);
        let text = format!(
            "{PAPER_TOML}\n[sim]\nnoise_position_m = 0.05\nnoise_heading_rad = 0.01\n\
             noise_velocity_mps = 0.02\nnoise_yaw_rate_radps = 0\nnoise_seed = 9223372036854775807\n"
        );
        let sim = parse(&text).expect("valid noise").sim;
        assert_eq!(sim.noise_position_m.to_bits(), 0.05f64.to_bits());
        assert_eq!(sim.noise_heading_rad.to_bits(), 0.01f64.to_bits());
        assert_eq!(sim.noise_velocity_mps.to_bits(), 0.02f64.to_bits());
        assert_eq!(sim.noise_yaw_rate_radps.to_bits(), 0.0f64.to_bits());
        assert_eq!(sim.noise_seed, i64::MAX as u64);
        assert!(!sim.noise_is_zero());
        // only the seed: still exact
        let text = format!("{PAPER_TOML}\n[sim]\nnoise_seed = 3\n");
        assert!(parse(&text).expect("a seed alone").sim.noise_is_zero());
        for (value, got) in [
            ("-1", "-1"),
            ("1.5", "1.5"),
            ("\"7\"", "the string \"7\""),
            ("true", "true"),
        ] {
            let text = format!("{PAPER_TOML}\n[sim]\nnoise_seed = {value}\n");
            let e = parse(&text).expect_err(value);
            assert_eq!(e.field(), Some("sim.noise_seed"), "{e}");
            let want = format!("expected {SEED_RULE}, got {got}");
            assert_eq!(e.reason(), Some(want.as_str()), "{e}");
        }
        let text = format!("{PAPER_TOML}\n[sim]\nnoise_heading_rad = -0.1\n");
        let e = parse(&text).expect_err("negative noise");
        assert_eq!(e.field(), Some("sim.noise_heading_rad"), "{e}");
        let text = format!("{PAPER_TOML}\n[sim]\nnoise = 0.1\n");
        let e = parse(&text).expect_err("unknown key");
        assert_eq!(e.field(), Some("sim.noise"), "{e}");
    }

    #[test]
    fn the_solver_is_one_of_its_names() {
        assert_eq!(Scenario::paper().planner.solver, SolverKind::Ipm);
        assert_eq!(Scenario::paper().planner.starts, 0);
        for kind in SolverKind::ALL {
            let text = format!("{PAPER_TOML}\n[planner]\nsolver = \"{kind}\"\n");
            let sc = parse(&text).unwrap_or_else(|e| panic!("{kind}: {e}"));
            assert_eq!(sc.planner.solver, kind);
            assert_eq!(SolverKind::parse(kind.as_str()), Some(kind));
        }
        for (value, got) in [
            ("\"bogus\"", "the string \"bogus\""),
            ("\"SQP\"", "the string \"SQP\""),
            ("1", "the number 1"),
            ("[\"sqp\"]", "an array"),
        ] {
            let text = format!("{PAPER_TOML}\n[planner]\nsolver = {value}\n");
            let e = parse(&text).expect_err(value);
            assert_eq!(e.field(), Some("planner.solver"), "{e}");
            let want = format!("expected {SOLVER_RULE}, got {got}");
            assert_eq!(e.reason(), Some(want.as_str()), "{e}");
            assert!(e.to_string().contains("t.toml"), "{e}");
        }
    }

    #[test]
    fn start_inside_an_obstacle_is_invalid_in_both_formulations() {
        let mut sc = Scenario::paper();
        sc.start[0] = 10.5;
        sc.start[1] = 10.5;
        let (f, r) = invalid(&sc);
        assert_eq!(f, "start");
        assert!(r.contains("inside obstacles[0]"), "{r}");
        sc.planner.formulation = Formulation::Paper;
        assert_eq!(invalid(&sc).0, "start");
    }

    #[test]
    fn clearance_applies_to_the_safe_formulation_only() {
        let mut sc = Scenario::paper();
        // 0.2 m outside obstacles[0] (centre (10, 10), r 2)
        sc.goal[0] = 12.2;
        sc.goal[1] = 10.0;
        let (f, r) = invalid(&sc);
        assert_eq!(f, "goal");
        assert!(r.contains("closer than the safe clearance"), "{r}");
        sc.planner.formulation = Formulation::Paper;
        assert!(sc.check(Path::new("t")).is_ok());
    }
}
