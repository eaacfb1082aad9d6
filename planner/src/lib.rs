//! Trajectory planning for AUVs by the Gauss pseudospectral method (GPM) and SQP.
//!
//! The optimal control problem (paper eq. 5, with DESIGN.md's corrections):
//!
//! ```text
//! minimize    J = w1·tf + w2·∫₀^tf (Tu² + Tv² + Tr²) dt
//! subject to  Ẋ = f(X, T)                         (model::AuvModel)
//!             X(0) = X_start, X(tf) = X_goal
//!             h_i(x, y) ≥ 0                        (elliptical obstacles)
//!             state, thrust and tf bounds
//! ```
//!
//! is transcribed at N Legendre-Gauss points ([`gpm`]), solved by SQP ([`sqp`]) whose QP
//! subproblems are solved by Clarabel ([`qp`]) or by the primal-dual interior-point method
//! ([`ipm`]), starting from a linear or a spline initial guess ([`guess`]). [`plan()`] ties it
//! together for a scenario; [`testing`] holds NLP test problems with known optima.
//!
//! [`testing`] holds small NLPs with known solutions (Hock-Schittkowski, non-convex,
//! infeasible) for the tests and benchmarks of the NLP solvers ([`sqp`], [`ipm`]).

#![deny(clippy::float_cmp)]

pub mod clearance;
pub mod error;
pub mod gpm;
pub mod guess;
pub mod ipm;
pub mod linalg;
pub mod multistart;
pub mod nlp;
pub mod plan;
pub mod qp;
pub mod samples;

pub mod sqp;
pub mod testing;

pub use error::PlannerError;
pub use plan::{
    GuessChoice, MeshRound, Plan, PlanOptions, PlanSetup, PlanStatus, Refinement, RefinementEnd,
    SafeRound, WarmStart, initial_node_values, plan, plan_dynamics, plan_setup,
};
