//! The simulated AUV: a [`World`] driven by the hydrodynamic wrench of [`Hydro`], behind
//! the [`model::Plant`] interface that the tracker drives.
//!
//! # Velocities in a current
//!
//! The water moves with the scenario's `[current]` field plus the extra `sim.current_mps`
//! ([`crate::hydro`]). The velocities (u, v) of the start state and of [`Plant::state`] are
//! relative to the water *the planner knows*: the `[current]` field when
//! `current.known_to_planner` (the default), else none, i.e. over ground. So a plan's start
//! "at rest" drifts with the known current, a replan starts from a state in the planner's own
//! terms, and the unknown `sim.current_mps` (and an unknown field) shows in the measured
//! velocity as a disturbance. Without a `[current]` table (u, v) are over ground, as before.

use model::{ContactEvent, Control, CurrentField, Plant, PlantError, Scenario, SplitMix64, State};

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
    /// The thrust commanded.
    thrust: Control,
    /// Thrust noise: its standard deviation, N, and stream (`None` without noise).
    thrust_noise: Option<(f64, SplitMix64)>,
    /// Thrust bounds the noisy thrust is clipped to (the scenario's).
    thrust_lb: [f64; 3],
    thrust_ub: [f64; 3],
    /// Thrust of the previous rapier step (staggered scheme).
    thrust_before: Control,
    n_steps: u64,
    /// The water the start and the reported (u, v) are relative to: the `[current]` field
    /// when the planner knows it (see the module docs).
    known_water: Option<CurrentField>,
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
        Self::with_start(scenario, &scenario.start_in_water(), settings)
    }

    /// As [`SimAuv::new`] but starting from `start` (u, v over ground, or relative to the
    /// `[current]` field when the planner knows it: see the module docs).
    ///
    /// # Errors
    /// [`SimError`] for invalid settings or obstacles or a non-finite start.
    pub fn with_start(
        scenario: &Scenario,
        start: &State,
        settings: SimSettings,
    ) -> Result<Self, SimError> {
        settings.validate()?;
        let vehicle = scenario.vehicle.with_mass_scaled(settings.mass_scale);
        let hydro = Hydro::new(&vehicle, settings.hydro_scale, settings.current_mps)
            .with_field(scenario.current.field());
        let known_water = scenario.current.planner_field();
        let mut s0 = BodyState::from_model_state(start);
        if let Some(f) = &known_water {
            let w = f.velocity_mps(s0.x_m, s0.y_m);
            s0.vx_mps += w[0];
            s0.vy_mps += w[1];
        }
        let world = World::new(
            &vehicle,
            &scenario.hull,
            &scenario.obstacles,
            &hydro.staggered_initial(&s0, settings.velocity_lag_s()),
            settings,
        )?;
        let thrust_noise = (settings.thrust_noise_n > 0.0).then(|| {
            (
                settings.thrust_noise_n,
                SplitMix64::new(settings.thrust_noise_seed),
            )
        });
        Ok(Self {
            world,
            hydro,
            thrust: [0.0; 3],
            thrust_noise,
            thrust_lb: scenario.bounds.thrust_lb,
            thrust_ub: scenario.bounds.thrust_ub,
            thrust_before: [0.0; 3],
            n_steps: 0,
            known_water,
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

    /// Body state in the world frame at the current time, velocities over ground (for the
    /// staggered scheme, the model velocity reconstructed from rapier's lagged one; see
    /// [`crate::hydro`]).
    pub fn body_state(&self) -> BodyState {
        let lag = self.world.settings().velocity_lag_s();
        self.hydro
            .staggered_state(&self.world.body_state(), &self.thrust_before, lag)
    }

    /// The thrust currently commanded (with thrust noise, what the thrusters produce over a
    /// step differs: see [`SimAuv::try_step`]).
    pub fn thrust(&self) -> Control {
        self.thrust
    }

    /// The thrust the thrusters produce over the next step: the command, or with thrust noise
    /// (`sim.noise_thrust_n` = σ) the command plus N(0, σ²) per channel, drawn anew every
    /// step from one seeded stream, clipped to the scenario's thrust bounds.
    fn produced_thrust(&mut self) -> Control {
        let Some((sigma, rng)) = self.thrust_noise.as_mut() else {
            return self.thrust;
        };
        let mut t = self.thrust;
        for i in 0..3 {
            t[i] = (t[i] + *sigma * rng.normal()).clamp(self.thrust_lb[i], self.thrust_ub[i]);
        }
        t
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
        let thrust = self.produced_thrust();
        for _ in 0..settings.substeps {
            let s = self.world.body_state();
            let w = match settings.scheme {
                ForceScheme::Staggered => {
                    self.hydro
                        .staggered_wrench(&s, &self.thrust_before, &thrust, h, lag)
                }
                scheme => self.hydro.wrench(scheme, &s, &thrust, h),
            };
            self.thrust_before = thrust;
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
        let mut s = self.body_state();
        if let Some(f) = &self.known_water {
            let w = f.velocity_mps(s.x_m, s.y_m);
            s.vx_mps -= w[0];
            s.vy_mps -= w[1];
        }
        s.to_model_state()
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper scenario without obstacles, with `edit` applied to its `[sim]` table.
    fn open_water(edit: impl Fn(&mut model::SimSpec)) -> SimAuv {
        let mut sc = Scenario::paper();
        sc.obstacles.clear();
        edit(&mut sc.sim);
        SimAuv::from_scenario(&sc).expect("valid")
    }

    /// Surge speed after `steps` steps of `tu` N from rest.
    fn surge_after(auv: &mut SimAuv, tu: f64, steps: usize) -> f64 {
        auv.set_thrust([tu, 0.0, 0.0]);
        for _ in 0..steps {
            auv.step().expect("steps");
        }
        auv.state()[3]
    }

    #[test]
    fn a_heavier_vehicle_accelerates_slower_by_its_inertia() {
        let p = Scenario::paper().vehicle;
        let u1 = surge_after(&mut open_water(|_| {}), 50.0, 5);
        let u2 = surge_after(&mut open_water(|s| s.mass_scale = 2.0), 50.0, 5);
        // from rest, over 0.05 s the drag is small: u ≈ T t / m_u
        let (m1, m2) = (p.m_u(), p.with_mass_scaled(2.0).m_u());
        assert!((u1 - 50.0 * 0.05 / m1).abs() < 0.01 * u1, "{u1}");
        assert!(((u1 / u2) / (m2 / m1) - 1.0).abs() < 0.01, "{u1} {u2}");
    }

    #[test]
    fn thrust_noise_is_seeded_zero_mean_and_clipped_to_the_bounds() {
        let still = surge_after(&mut open_water(|_| {}), 30.0, 1000);
        let noisy = |seed: u64| {
            surge_after(
                &mut open_water(|s| {
                    s.noise_thrust_n = 5.0;
                    s.noise_seed = seed;
                }),
                30.0,
                1000,
            )
        };
        let (a, b, c) = (noisy(1), noisy(1), noisy(2));
        assert_eq!(a.to_bits(), b.to_bits(), "the same seed, the same run");
        assert_ne!(a.to_bits(), c.to_bits());
        assert_ne!(a.to_bits(), still.to_bits());
        // 1000 draws of σ = 5 N average to within 0.5 N: the speed stays close
        assert!((a - still).abs() < 0.02 * still, "{a} against {still}");
        // near a bound the thrusters saturate: never beyond it
        let mut auv = open_water(|s| s.noise_thrust_n = 50.0);
        auv.set_thrust([70.0, -50.0, 0.0]);
        let mut at_bound = 0;
        for _ in 0..1000 {
            let t = auv.produced_thrust();
            assert!((-53.0..=74.0).contains(&t[0]) && (-53.0..=74.0).contains(&t[1]));
            at_bound += usize::from(t[0] >= 74.0);
        }
        assert!(at_bound > 300, "{at_bound} of 1000 draws clipped");
    }
}
