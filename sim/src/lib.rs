//! The AUV in a rapier2d world, and exact collision certification of planned paths.
//!
//! - [`World`] (`world.rs`): rapier2d-f64 world, no gravity, fixed step, the AUV as a
//!   dynamic body with a capsule hull, obstacles as fixed or kinematic colliders (circles exact,
//!   other shapes by a circumscribing polygon), collision events and contact pairs recorded.
//! - [`Hydro`] (`hydro.rs`): the world-frame wrench that makes the rigid body follow the
//!   one model of crate `model`:
//!
//! ```text
//! F = M_b · R(ψ) · (u̇ − v r,  v̇ + u r),   τ = I_b · ṙ,   (u̇, v̇, ṙ) = model::AuvModel::body_accel
//! ```
//!
//!   integrated per step as the average acceleration of an RK4 step of the model.
//! - [`SimAuv`] (`auv.rs`): implements [`model::Plant`] for the tracker.
//! - [`certify()`] (`certify.rs`): minimum hull clearance to every obstacle over the whole
//!   continuous path, and the first contact, with a bound that cannot miss a contact
//!   between samples.
//!
//! # Step
//!
//! One plant step is [`SimSettings::dt_s`] (default 0.01 s, allowed 1e-4 ..= 0.1 s), split
//! into [`SimSettings::substeps`] rapier steps (default 1, allowed 1 ..= 100), each with
//! [`SimSettings::solver_iterations`] solver substeps (default 4, allowed 1 ..= 64). At the
//! defaults the position follows an RK4 integration of the model to 4e-6 m over 60 s, at
//! second order in the step; measured speed and the convergence table are in
//! `docs/BENCHMARKS.md`.

#![deny(clippy::float_cmp)]

pub mod auv;
pub mod certify;
pub mod error;
pub mod hydro;
pub mod obstacles;
pub mod settings;
pub mod world;

pub use auv::SimAuv;
pub use certify::{Certificate, CertifySettings, ObstacleClearance, certify};
pub use error::SimError;
pub use hydro::{BodyState, Hydro, Wrench};
pub use obstacles::{HullShape, ObstaclePolygon, clearances_of, validate_obstacle};
pub use settings::{ForceScheme, SimSettings, THRUST_SEED_SALT};
pub use world::{CollisionRecord, ContactPairRecord, World};
