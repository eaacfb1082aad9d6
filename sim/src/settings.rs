//! Simulation settings.

use model::SimSpec;

use crate::error::SimError;

/// XORed into `sim.noise_seed` for the thrust noise's random stream.
pub const THRUST_SEED_SALT: u64 = 0xD1B5_4A32_D192_ED03;

/// How the hydrodynamic wrench of one step is computed (see [`crate::hydro`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ForceScheme {
    /// The model's accelerations at the start of the step (DESIGN §5 formula as is):
    /// first order; kept for comparison.
    Explicit,
    /// The average acceleration over the step of an RK4 step of the model from the body's
    /// current state: the velocity follows the model to RK4 accuracy, the pose is first
    /// order (rapier's position update); kept for comparison.
    Rk4Target,
    /// As `Rk4Target`, with rapier's velocity read as the model's velocity half a solver
    /// substep earlier, which makes rapier's position update second order (default).
    #[default]
    Staggered,
}

/// Settings of a [`crate::World`] / [`crate::SimAuv`].
///
/// Callers override fields with struct-update syntax:
/// `SimSettings { dt_s: 0.005, ..Default::default() }`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Fixed plant step, s (default 0.01; allowed 1e-4 ..= 0.1).
    pub dt_s: f64,
    /// rapier pipeline steps per plant step, each of `dt_s / substeps` with its own wrench
    /// (default 1; allowed 1 ..= 100).
    pub substeps: usize,
    /// rapier `num_solver_iterations`: internal solver substeps of one pipeline step, over
    /// which the wrench is constant (default 4, rapier's default; allowed 1 ..= 64).
    pub solver_iterations: usize,
    /// Hydrodynamic wrench scheme (default [`ForceScheme::Staggered`]).
    pub scheme: ForceScheme,
    /// Extra constant water current in the world frame `[east, north]`, m/s (default
    /// `[0, 0]`): `sim.current_mps`, a disturbance the planner never knows. It adds to the
    /// scenario's `[current]` field, which [`crate::SimAuv`] takes from the scenario itself.
    pub current_mps: [f64; 2],
    /// Factor on every hydrodynamic coefficient of the simulated vehicle, model mismatch
    /// (default 1; must be > 0).
    pub hydro_scale: f64,
    /// Factor on the simulated vehicle's rigid-body mass and inertia, model mismatch
    /// (default 1; must be > 0).
    pub mass_scale: f64,
    /// Standard deviation of the Gaussian noise on each thrust channel, N and N·m (default
    /// 0: the thrust as commanded); see [`crate::SimAuv`].
    pub thrust_noise_n: f64,
    /// Seed of the thrust noise's random stream.
    pub thrust_noise_seed: u64,
    /// Vertices of the convex polygon that stands in for a non-circular obstacle in the
    /// rapier world (default 128; allowed 8 ..= 4096; [`crate::ObstaclePolygon`]). Worst
    /// over-size for an ellipse `max(a, b)·(1/cos(π/n) − 1)`: 0.60 mm for a 2 m semi-axis at
    /// 128; for p > 2 computed per obstacle ([`crate::World::obstacle_polygon`]).
    pub ellipse_vertices: usize,
    /// Hull–obstacle distance at or below which a touch is recorded as a
    /// [`model::ContactEvent`], m (default 1e-3).
    pub touch_tol_m: f64,
    /// rapier's speculative contact distance, m (default 0.02, rapier's default).
    pub prediction_distance_m: f64,
}

impl Default for SimSettings {
    fn default() -> Self {
        Self {
            dt_s: 0.01,
            substeps: 1,
            solver_iterations: 4,
            scheme: ForceScheme::Staggered,
            current_mps: [0.0, 0.0],
            hydro_scale: 1.0,
            mass_scale: 1.0,
            thrust_noise_n: 0.0,
            thrust_noise_seed: 0,
            ellipse_vertices: 128,
            touch_tol_m: 1e-3,
            prediction_distance_m: 0.02,
        }
    }
}

impl SimSettings {
    /// Settings from a scenario's `[sim]` table (other fields at their defaults; the thrust
    /// noise's seed is `sim.noise_seed` XOR [`THRUST_SEED_SALT`], a stream apart from the
    /// sensor noise's).
    pub fn from_spec(spec: &SimSpec) -> Self {
        Self {
            dt_s: spec.dt_s,
            current_mps: spec.current_mps,
            hydro_scale: spec.hydro_scale,
            mass_scale: spec.mass_scale,
            thrust_noise_n: spec.noise_thrust_n,
            thrust_noise_seed: spec.noise_seed ^ THRUST_SEED_SALT,
            ..Default::default()
        }
    }

    /// rapier step length, s.
    pub fn rapier_dt_s(&self) -> f64 {
        self.dt_s / self.substeps as f64
    }

    /// Lag θ of rapier's velocity behind the model's in the staggered scheme: half a
    /// solver substep, `rapier_dt_s / (2 · solver_iterations)` (0 for the other schemes), s.
    pub fn velocity_lag_s(&self) -> f64 {
        match self.scheme {
            ForceScheme::Staggered => 0.5 * self.rapier_dt_s() / self.solver_iterations as f64,
            _ => 0.0,
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`SimError::InvalidSettings`] naming the first bad field.
    pub fn validate(&self) -> Result<(), SimError> {
        let bad =
            |field: &'static str, reason: String| Err(SimError::InvalidSettings { field, reason });
        if !(self.dt_s.is_finite() && (1e-4..=0.1).contains(&self.dt_s)) {
            return bad(
                "dt_s",
                format!("must be in [1e-4, 0.1] s, got {}", self.dt_s),
            );
        }
        if !(1..=100).contains(&self.substeps) {
            return bad(
                "substeps",
                format!("must be in 1..=100, got {}", self.substeps),
            );
        }
        if !(1..=64).contains(&self.solver_iterations) {
            return bad(
                "solver_iterations",
                format!("must be in 1..=64, got {}", self.solver_iterations),
            );
        }
        if !self.current_mps.iter().all(|c| c.is_finite()) {
            return bad(
                "current_mps",
                format!("must be finite, got {:?}", self.current_mps),
            );
        }
        if !(self.hydro_scale.is_finite() && self.hydro_scale > 0.0) {
            return bad(
                "hydro_scale",
                format!("must be finite and > 0, got {}", self.hydro_scale),
            );
        }
        if !(self.mass_scale.is_finite() && self.mass_scale > 0.0) {
            return bad(
                "mass_scale",
                format!("must be finite and > 0, got {}", self.mass_scale),
            );
        }
        if !(self.thrust_noise_n.is_finite() && self.thrust_noise_n >= 0.0) {
            return bad(
                "thrust_noise_n",
                format!("must be finite and >= 0, got {}", self.thrust_noise_n),
            );
        }
        if !(8..=4096).contains(&self.ellipse_vertices) {
            return bad(
                "ellipse_vertices",
                format!("must be in 8..=4096, got {}", self.ellipse_vertices),
            );
        }
        if !(self.touch_tol_m.is_finite() && self.touch_tol_m >= 0.0) {
            return bad(
                "touch_tol_m",
                format!("must be finite and >= 0, got {}", self.touch_tol_m),
            );
        }
        if !(self.prediction_distance_m.is_finite() && self.prediction_distance_m > 0.0) {
            return bad(
                "prediction_distance_m",
                format!("must be finite and > 0, got {}", self.prediction_distance_m),
            );
        }
        Ok(())
    }
}
