//! Tracking of a planned AUV trajectory on any [`model::Plant`], open loop or with a PD
//! corrector, and the metrics of how well the plan was followed.
//!
//! Given a plan (states X_ref(t) and thrust T_plan(t), linearly interpolated between samples)
//! and a plant stepped with a piecewise-constant thrust, each step applies
//!
//! ```text
//! open loop:  T = sat( T_plan(t_k + dt/2) )
//! PD:         T = sat( T_plan(t_k + dt/2) + K_p ∘ e_pose(t_k) + K_d ∘ e_vel(t_k) )
//!
//! e_pose = ( R(−ψ)·(p_ref − p), wrap(ψ_ref − ψ) )     body frame (surge m, sway m, yaw rad)
//! e_vel  = ( u_ref − u, v_ref − v, r_ref − r )        (m/s, m/s, rad/s)
//! sat    = clip each channel to [thrust_lb, thrust_ub]
//! ```
//!
//! with gains from [`model::TrackerSpec`]. After the plan's final time an optional settling
//! phase holds the final pose at rest with zero feed-forward ([`TrackSettings::settle_s`]).
//!
//! Sensor noise ([`SensorNoise`], [`TrackSettings::noise`], from the scenario's `sim.noise_*`
//! keys): in PD the errors e_pose and e_vel are taken from a measured state, the true state
//! plus independent zero-mean Gaussian noise on each of x, y, ψ, u, v, r, drawn afresh at
//! every step from one seeded stream per run ([`noise`]). The recorded states, clearances
//! and metrics are always the plant's true ones; open loop reads no measurement. With zero
//! noise (the default) the measured state is the true state, bit for bit.
//!
//! The run is recorded ([`TrackSample`]) and summarised ([`TrackMetrics`]): terminal position
//! and heading error, RMS and max cross-track error against the whole planned path polyline,
//! time-aligned and along-track errors, min hull clearance per obstacle (from a
//! [`Clearance`] supplied by the caller, e.g. the sim's exact distance, or the conservative
//! [`CircumradiusClearance`]), contacts recorded by the plant, applied vs planned thrust
//! energy ∫(Tu² + Tv² + Tr²) dt and the fraction of time in saturation.
//! The files of a run (time series, summary columns) are written by the `auv` package.
//!
//! The crate depends on `model` only, so it can be tested against any analytic plant.

#![deny(clippy::float_cmp)]

pub mod clearance;
pub mod error;
pub mod flight;
pub mod metrics;
pub mod noise;
pub mod open_loop;
pub mod pd;
pub mod report;
pub mod settings;
pub mod track;

pub use clearance::{CircumradiusClearance, Clearance, NoObstacles};
pub use error::TrackError;
pub use flight::Flight;
pub use metrics::{PathPolyline, TerminalError, TrackMetrics, planned_energy};
pub use noise::SensorNoise;
pub use open_loop::PlanReference;
pub use settings::{Mode, TrackSettings};
pub use track::{TrackResult, TrackSample, track};
