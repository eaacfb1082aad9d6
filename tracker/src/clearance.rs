//! Hull–obstacle clearance during a run.
//!
//! The tracker does not know the hull geometry of the plant (the sim crate does), so the
//! clearance is an input: anything implementing [`Clearance`], including any closure
//! `Fn(f64, &State) -> Vec<f64>` of the time (s) and the state (for example the sim's exact
//! hull-vs-obstacle distance, which moves the obstacles with the time).
//! [`CircumradiusClearance`] is a conservative fallback that needs only the scenario.

use model::{Hull, Obstacle, Scenario, State};

/// Clearance of the vehicle's hull to each obstacle at a state.
pub trait Clearance {
    /// Signed clearance to every obstacle at time `t_s` (s, on the plan's clock: moving
    /// obstacles are where they are then), m, one value per obstacle in a fixed order
    /// (negative = penetration). The length must not change between calls.
    fn clearances_m(&self, t_s: f64, state: &State) -> Vec<f64>;
}

impl<F> Clearance for F
where
    F: Fn(f64, &State) -> Vec<f64>,
{
    fn clearances_m(&self, t_s: f64, state: &State) -> Vec<f64> {
        self(t_s, state)
    }
}

/// No obstacles: the clearance list is empty.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoObstacles;

impl Clearance for NoObstacles {
    fn clearances_m(&self, _t_s: f64, _state: &State) -> Vec<f64> {
        Vec::new()
    }
}

/// Conservative clearance: the point-to-obstacle signed distance of the body origin minus
/// the hull's circumradius ([`Hull::circumradius_m`]).
///
/// The circle of that radius about the body origin contains the hull at every heading, so
/// this never over-states the true clearance; it under-states it by at most
/// `circumradius − half beam` (0.3 m for the default 1.0 m × 0.4 m hull) when the vehicle
/// is broadside-on. Use the sim's exact distance where it is available.
#[derive(Debug, Clone, PartialEq)]
pub struct CircumradiusClearance {
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Radius subtracted from the point distance, m.
    pub radius_m: f64,
}

impl CircumradiusClearance {
    /// Clearance of a hull to the given obstacles.
    pub fn new(obstacles: &[Obstacle], hull: Hull) -> Self {
        Self {
            obstacles: obstacles.to_vec(),
            radius_m: hull.circumradius_m(),
        }
    }

    /// Obstacles and hull of a scenario.
    pub fn from_scenario(scenario: &Scenario) -> Self {
        Self::new(&scenario.obstacles, scenario.hull)
    }
}

impl Clearance for CircumradiusClearance {
    fn clearances_m(&self, t_s: f64, state: &State) -> Vec<f64> {
        self.obstacles
            .iter()
            .map(|e| e.signed_distance_at(state[0], state[1], t_s) - self.radius_m)
            .collect()
    }
}
