//! The simulated AUV: a [`World`] driven by the hydrodynamic wrench of [`Hydro`], behind
//! the [`model::Plant`] interface that the tracker drives.

use model::{ContactEvent, Control, Plant, PlantError, Scenario, State};

use crate::error::SimError;
use crate::hydro::{BodyState, Hydro};
use crate::settings::{ForceScheme, SimSettings};
use crate::world::World;

/// The AUV in a rapier world.
///
/// ```
/// use model::{Plant, Scenario};
/// use sim::SimAuv;
/// let sc = Scenario::paper();
/// let mut auv = SimAuv::from_scenario(&sc).unwrap();
/// auv.set_thrust([74.0, 0.0, 0.0]);
/// for _ in 0..100 {
///     auv.step().unwrap();
/// }
/// assert!((auv.time_s() - 1.0).abs() < 1e-12);
/// assert!(auv.state()[3] > 0.2); // surging forward
/// ```
pub struct SimAuv {
    world: World,
    hydro: Hydro,
    thrust: Control,
    /// Thrust of the previous rapier step (staggered scheme).
    thrust_before: Control,
    n_steps: u64,
}

impl SimAuv {
    /// The scenario's vehicle at its start state, with its obstacles, hull and `[sim]`
    /// settings (current, hydrodynamic scale, step).
    ///
    /// # Errors
    /// [`SimError`] for invalid settings or obstacles.
    pub fn from_scenario(scenario: &Scenario) -> Result<Self, SimError> {
        Self::new(scenario, SimSettings::from_spec(&scenario.sim))
    }

    /// As [`SimAuv::from_scenario`] with explicit settings (the scenario's `[sim]` table is
    /// ignored).
    ///
    /// # Errors
    /// [`SimError`] for invalid settings or obstacles.
    pub fn new(scenario: &Scenario, settings: SimSettings) -> Result<Self, SimError> {
        Self::with_start(scenario, &scenario.start, settings)
    }

    /// As [`SimAuv::new`] but starting from `start` (u, v over ground).
    ///
    /// # Errors
    /// [`SimError`] for invalid settings or obstacles or a non-finite start.
    pub fn with_start(
        scenario: &Scenario,
        start: &State,
        settings: SimSettings,
    ) -> Result<Self, SimError> {
        settings.validate()?;
        let hydro = Hydro::new(
            &scenario.vehicle,
            settings.hydro_scale,
            settings.current_mps,
        );
        let s0 = BodyState::from_model_state(start);
        let world = World::new(
            &scenario.vehicle,
            &scenario.hull,
            &scenario.obstacles,
            &hydro.staggered_initial(&s0, settings.velocity_lag_s()),
            settings,
        )?;
        Ok(Self {
            world,
            hydro,
            thrust: [0.0; 3],
            thrust_before: [0.0; 3],
            n_steps: 0,
        })
    }

    /// The underlying world (events, contact pairs, polygons).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The hydrodynamic model in force.
    pub fn hydro(&self) -> &Hydro {
        &self.hydro
    }

    /// Body state in the world frame at the current time (for the staggered scheme, the
    /// model velocity reconstructed from rapier's lagged one; see [`crate::hydro`]).
    pub fn body_state(&self) -> BodyState {
        let lag = self.world.settings().velocity_lag_s();
        self.hydro
            .staggered_state(&self.world.body_state(), &self.thrust_before, lag)
    }

    /// The thrust currently applied.
    pub fn thrust(&self) -> Control {
        self.thrust
    }

    /// Plant steps taken.
    pub fn n_steps(&self) -> u64 {
        self.n_steps
    }

    /// Advances one plant step (`substeps` rapier steps, each with a fresh wrench).
    ///
    /// # Errors
    /// [`SimError::NonFinite`] if the thrust or the state is not finite.
    pub fn try_step(&mut self) -> Result<(), SimError> {
        if !self.thrust.iter().all(|t| t.is_finite()) {
            return Err(SimError::NonFinite {
                body: "auv",
                step: self.n_steps,
            });
        }
        let settings = *self.world.settings();
        let h = settings.rapier_dt_s();
        let lag = settings.velocity_lag_s();
        for _ in 0..settings.substeps {
            let s = self.world.body_state();
            let w = match settings.scheme {
                ForceScheme::Staggered => {
                    self.hydro
                        .staggered_wrench(&s, &self.thrust_before, &self.thrust, h, lag)
                }
                scheme => self.hydro.wrench(scheme, &s, &self.thrust, h),
            };
            self.thrust_before = self.thrust;
            self.world.step(&w).map_err(|e| match e {
                SimError::NonFinite { body, .. } => SimError::NonFinite {
                    body,
                    step: self.n_steps,
                },
                other => other,
            })?;
        }
        self.n_steps += 1;
        Ok(())
    }
}

impl Plant for SimAuv {
    fn time_s(&self) -> f64 {
        self.n_steps as f64 * self.world.settings().dt_s
    }

    fn dt_s(&self) -> f64 {
        self.world.settings().dt_s
    }

    fn state(&self) -> State {
        self.body_state().to_model_state()
    }

    fn set_thrust(&mut self, thrust: Control) {
        self.thrust = thrust;
    }

    fn step(&mut self) -> Result<(), PlantError> {
        self.try_step().map_err(PlantError::from)
    }

    fn contacts(&self) -> &[ContactEvent] {
        self.world.touches()
    }
}
