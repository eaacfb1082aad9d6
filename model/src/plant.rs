//! The plant interface: what a tracker needs from a simulated (or real) vehicle.

use crate::dynamics::{Control, State};

/// A contact between the vehicle's hull and an obstacle, as recorded by a plant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactEvent {
    /// Simulation time at which the contact started, s.
    pub time_s: f64,
    /// Index of the obstacle in the scenario's `obstacles` list.
    pub obstacle: usize,
}

/// A plant failure (for example a non-finite state).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlantError {
    /// The state became non-finite.
    #[error("non-finite state at step {step}")]
    NonFinite {
        /// Step index.
        step: u64,
    },
    /// Any other failure.
    #[error("plant failure: {0}")]
    Other(String),
}

/// A vehicle that can be driven with thrust in fixed steps.
pub trait Plant {
    /// Current time, s.
    fn time_s(&self) -> f64;
    /// Fixed step length, s.
    fn dt_s(&self) -> f64;
    /// Current state (x m, y m, ψ rad, u m/s, v m/s, r rad/s); u, v over ground.
    fn state(&self) -> State;
    /// Sets the thrust applied during the following steps (Tu N, Tv N, Tr N·m).
    fn set_thrust(&mut self, thrust: Control);
    /// Advances one step.
    ///
    /// # Errors
    /// [`PlantError`] if the plant cannot continue.
    fn step(&mut self) -> Result<(), PlantError>;
    /// Hull–obstacle contacts recorded so far, in time order.
    fn contacts(&self) -> &[ContactEvent];
}
