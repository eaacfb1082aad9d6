//! Obstacles: P-criterion shapes (paper eq. 4), rotated, standing still or moving.
//!
//! One definition for every crate. An [`Obstacle`] is what a scenario file gives (its
//! shape at t = 0 and its motion); [`Obstacle::at`] places it at a time as a [`Shape`],
//! which has the geometry (the constraint the planner uses, the exact distance, inflation).
//!
//! Motion (time t in s from the start of the plan):
//!
//! - none: the obstacle stands at `center`;
//! - `velocity = [vx, vy]`: c(t) = center + v·t;
//! - `waypoints = [[t1, x1, y1], ...]` (t strictly increasing, t1 > 0): piecewise linear
//!   from `center` at t = 0 through each waypoint at its time, and standing at the last one
//!   after it.
//!
//! Before t = 0 every obstacle stands at `center`. The motion is a translation: the shape
//! keeps its rotation.

mod ellipse;
mod shape;

use serde::{Deserialize, Serialize};

pub use ellipse::{Ellipse, Q_EPS};
pub use shape::{DISTANCE_SAMPLES, MAX_P, Shape};

/// Most waypoints an obstacle may give.
pub const MAX_WAYPOINTS: usize = 1000;

fn default_p() -> u32 {
    2
}

fn is_default_p(p: &u32) -> bool {
    *p == 2
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// An obstacle as the scenario gives it: a superellipse (centre at t = 0, semi-axes, even
/// exponent, rotation) and an optional motion (module doc).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Obstacle {
    /// Centre at t = 0, `[x_m, y_m]`.
    #[serde(deserialize_with = "crate::de::point")]
    pub center: [f64; 2],
    /// Semi-axes `[a_m, b_m]` along the obstacle's own axes (x and y when not rotated).
    #[serde(deserialize_with = "crate::de::semi_axes")]
    pub radii: [f64; 2],
    /// Even exponent of the P-criterion, 2..=[`MAX_P`] (2: an ellipse; default 2).
    #[serde(
        default = "default_p",
        skip_serializing_if = "is_default_p",
        deserialize_with = "crate::de::exponent"
    )]
    pub p: u32,
    /// Rotation of the obstacle's first axis from the world's x axis, degrees
    /// counter-clockwise (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub rotation_deg: f64,
    /// Constant velocity `[vx, vy]`, m/s (world frame), if the obstacle moves so.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::de::opt_east_north"
    )]
    pub velocity: Option<[f64; 2]>,
    /// Waypoints `[t_s, x_m, y_m]` after t = 0, if the obstacle moves so.
    #[serde(
        default,
        skip_serializing_if = "Vec::is_empty",
        deserialize_with = "crate::de::waypoints"
    )]
    pub waypoints: Vec<[f64; 3]>,
}

impl crate::de::Table for Obstacle {
    const KEYS: &'static str = "center, radii, p, rotation_deg, velocity, waypoints";
}

impl Obstacle {
    /// A circle of radius `r_m` standing still.
    pub fn circle(center: [f64; 2], r_m: f64) -> Self {
        Self::ellipse(center, [r_m, r_m])
    }

    /// An axis-aligned ellipse standing still.
    pub fn ellipse(center: [f64; 2], radii: [f64; 2]) -> Self {
        Self {
            center,
            radii,
            p: 2,
            rotation_deg: 0.0,
            velocity: None,
            waypoints: Vec::new(),
        }
    }

    /// A superellipse of exponent `p` rotated by `rotation_deg`, standing still.
    pub fn superellipse(center: [f64; 2], radii: [f64; 2], p: u32, rotation_deg: f64) -> Self {
        Self {
            p,
            rotation_deg,
            ..Self::ellipse(center, radii)
        }
    }

    /// The same obstacle moving at a constant velocity (m/s).
    pub fn moving(self, velocity_mps: [f64; 2]) -> Self {
        Self {
            velocity: Some(velocity_mps),
            waypoints: Vec::new(),
            ..self
        }
    }

    /// The same obstacle moving through waypoints `[t_s, x_m, y_m]`.
    pub fn through(self, waypoints: Vec<[f64; 3]>) -> Self {
        Self {
            velocity: None,
            waypoints,
            ..self
        }
    }

    /// Rotation, rad.
    pub fn rotation_rad(&self) -> f64 {
        self.rotation_deg.to_radians()
    }

    /// True when the obstacle moves.
    pub fn is_moving(&self) -> bool {
        self.velocity.is_some_and(|v| v != [0.0, 0.0]) || !self.waypoints.is_empty()
    }

    /// True when the shape is a circle (rotation does not matter).
    pub fn is_circle(&self) -> bool {
        self.shape().is_circle()
    }

    /// The shape at t = 0.
    pub fn shape(&self) -> Shape {
        self.at(0.0)
    }

    /// The shape at time `t_s`.
    pub fn at(&self, t_s: f64) -> Shape {
        Shape {
            center: self.center_at(t_s),
            radii: self.radii,
            p: self.p,
            rotation_rad: self.rotation_rad(),
        }
    }

    /// Centre at time `t_s`, m.
    pub fn center_at(&self, t_s: f64) -> [f64; 2] {
        if t_s <= 0.0 {
            return self.center;
        }
        if let Some(v) = self.velocity {
            return [self.center[0] + v[0] * t_s, self.center[1] + v[1] * t_s];
        }
        let mut prev = [0.0, self.center[0], self.center[1]];
        for w in &self.waypoints {
            if t_s < w[0] {
                let s = (t_s - prev[0]) / (w[0] - prev[0]);
                return [
                    prev[1] + s * (w[1] - prev[1]),
                    prev[2] + s * (w[2] - prev[2]),
                ];
            }
            prev = *w;
        }
        [prev[1], prev[2]]
    }

    /// Velocity of the centre at time `t_s` (the right derivative at a waypoint), m/s.
    pub fn velocity_at(&self, t_s: f64) -> [f64; 2] {
        if t_s < 0.0 {
            return [0.0, 0.0];
        }
        if let Some(v) = self.velocity {
            return v;
        }
        let mut prev = [0.0, self.center[0], self.center[1]];
        for w in &self.waypoints {
            if t_s < w[0] {
                let dt = w[0] - prev[0];
                return [(w[1] - prev[1]) / dt, (w[2] - prev[2]) / dt];
            }
            prev = *w;
        }
        [0.0, 0.0]
    }

    /// The largest speed of the centre over all time, m/s.
    pub fn max_speed_mps(&self) -> f64 {
        if let Some(v) = self.velocity {
            return v[0].hypot(v[1]);
        }
        let mut prev = [0.0, self.center[0], self.center[1]];
        let mut vmax: f64 = 0.0;
        for w in &self.waypoints {
            vmax = vmax.max((w[1] - prev[1]).hypot(w[2] - prev[2]) / (w[0] - prev[0]));
            prev = *w;
        }
        vmax
    }

    /// The times at which the velocity changes (the waypoints' times and t = 0 for a moving
    /// obstacle), s; empty for one standing still.
    pub fn motion_breaks_s(&self) -> Vec<f64> {
        if !self.is_moving() {
            return Vec::new();
        }
        std::iter::once(0.0)
            .chain(self.waypoints.iter().map(|w| w[0]))
            .collect()
    }

    /// The same obstacle with its shape inflated by `margin_m` ([`Shape::inflated`]) and the
    /// same motion.
    pub fn inflated(&self, margin_m: f64) -> Self {
        let s = self.shape().inflated(margin_m);
        Self {
            radii: s.radii,
            ..self.clone()
        }
    }

    /// The same obstacle on a clock that starts at `t0_s` of this one's: where it is then,
    /// moving on as it would (a replan from `t0_s` plans with these).
    pub fn from_time(&self, t0_s: f64) -> Self {
        if !self.is_moving() || t0_s <= 0.0 {
            return self.clone();
        }
        Self {
            center: self.center_at(t0_s),
            waypoints: self
                .waypoints
                .iter()
                .filter(|w| w[0] > t0_s)
                .map(|w| [w[0] - t0_s, w[1], w[2]])
                .collect(),
            ..self.clone()
        }
    }

    /// Signed distance (m) from a point to the obstacle at time `t_s`, positive outside.
    pub fn signed_distance_at(&self, x: f64, y: f64, t_s: f64) -> f64 {
        self.at(t_s).signed_distance(x, y).0
    }

    /// One line for `auv check`: shape, size, rotation and motion.
    pub fn describe(&self) -> String {
        let kind = if self.p != 2 {
            format!("superellipse p={}", self.p)
        } else if self.is_circle() {
            "circle".to_string()
        } else {
            "ellipse".to_string()
        };
        let mut s = format!(
            "{kind} at ({}, {}) m, semi-axes {} x {} m",
            self.center[0], self.center[1], self.radii[0], self.radii[1]
        );
        if self.rotation_deg != 0.0 && !self.is_circle() {
            s.push_str(&format!(", rotated {} deg", self.rotation_deg));
        }
        if let Some(v) = self.velocity {
            s.push_str(&format!(", moving at ({}, {}) m/s", v[0], v[1]));
        }
        if let Some(last) = self.waypoints.last() {
            s.push_str(&format!(
                ", moving through {} waypoints to ({}, {}) m at {} s",
                self.waypoints.len(),
                last[1],
                last[2],
                last[0]
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests;
