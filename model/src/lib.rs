//! Shared vocabulary of the AUV trajectory planner: the horizontal-plane vehicle model, the
//! P-criterion obstacles (rotated, standing or moving), the scenario file format, sampled trajectories, the plant
//! interface and a small seeded random-number generator ([`rng::SplitMix64`]).
//!
//! The model (paper §2, with the sway equation corrected to m_v):
//!
//! ```text
//! ẋ = u cosψ − v sinψ          m_u u̇ = m_v v r − d_u(u) u + Tu
//! ẏ = u sinψ + v cosψ          m_v v̇ = −m_u u r − d_v(v) v + Tv
//! ψ̇ = r                        m_r ṙ = m_uv u v − d_r(r) r + Tr
//! ```
//!
//! Frames: the world frame is x east, y north, ψ counter-clockwise from +x (radians); the
//! body frame has u forward and v to port. Units are SI throughout and appear in names.

#![deny(clippy::float_cmp)]

pub mod angle;
pub mod current;
mod de;
pub mod dynamics;
pub mod error;
pub mod golden;
pub mod guidance;
pub mod obstacle;
pub mod params;
pub mod plant;
pub mod rng;
pub mod scenario;
pub mod toml_file;
pub mod trajectory;

pub use angle::wrap_angle;
pub use current::{CurrentField, CurrentHessian, ShearLayer, Vortex, relative_to_water};
pub use dynamics::{AuvModel, BodyAccel, Control, DragForm, ModelInCurrent, NU, NX, State};
pub use error::ScenarioError;
pub use golden::{GoldenBracket, GoldenStop, golden_section};
pub use guidance::GuidanceSpec;
pub use obstacle::{Ellipse, MAX_P, MAX_WAYPOINTS, Obstacle, Shape};
pub use params::VehicleParams;
pub use plant::{ContactEvent, Plant, PlantError};
pub use rng::SplitMix64;
pub use scenario::{
    BoundaryVelocities, Bounds, CurrentSpec, Formulation, GuessKind, Hull, MAX_NODES, MAX_STARTS,
    MIN_NODES, MeshKind, Objective, PlannerSpec, STAGE_NODES_RULE, STARTS_RULE, Scenario, SimSpec,
    SolverKind, TrackerSpec, is_plan_nodes, is_stage_nodes,
};
pub use trajectory::Trajectory;
