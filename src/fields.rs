//! Seeded random obstacle fields: the case generator of `auv campaign` (and so of the safety
//! and portfolio campaigns of `tests/`).
//!
//! A field is a whole scenario drawn from one seed by a [`FieldSpec`]. The default spec
//! ([`random_field`]): a rectangular area of 30-60 m a side, 3-20 circles and axis-aligned
//! ellipses (semi-axes 0.5-4 m, overlaps allowed, every one inside the area), start and goal
//! at rest with random headings, at least [`START_GOAL_FREE_M`] plus the safe clearance from
//! every obstacle and from the area's edges, and at least half the shorter side apart, and
//! N = 30-80 LG points. Vehicle, bounds, objectives (`min-time`, `joint`) and settings are
//! those of the base scenario (the paper's). The same seed always gives the same scenario
//! (the workspace's own [`SplitMix64`], no random-number dependency), so a failing case is rerun
//! from its seed alone, or written out with [`scenario_toml`].

use model::{Obstacle, Scenario};
use serde::Deserialize;

use crate::bench::obstacles::SplitMix64;

/// Free distance from start and goal to every obstacle beyond the safe clearance, m (the
/// default of [`FieldSpec::start_goal_free_m`]).
pub const START_GOAL_FREE_M: f64 = 1.0;

/// Draws of start and goal before the obstacles are drawn anew.
const PLACEMENT_ATTEMPTS: usize = 1000;

/// Obstacle fields drawn before a seed is given up as impossible to place.
pub const FIELD_ATTEMPTS: usize = 10_000;

/// Most obstacles a field may have.
pub const MAX_FIELD_OBSTACLES: usize = 200;

/// Which shapes the obstacles have.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Shapes {
    /// Circles only.
    Circles,
    /// Axis-aligned ellipses only (both semi-axes drawn).
    Ellipses,
    /// Even-numbered obstacles circles, odd-numbered ellipses.
    Mixed,
}

/// How a field is drawn (the `[field]` table of a campaign spec). Every range is `[lo, hi]`,
/// drawn uniformly (lengths in [lo, hi), counts in lo..=hi).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FieldSpec {
    /// Width of the area (x), m.
    pub width_m: [f64; 2],
    /// Height of the area (y), m.
    pub height_m: [f64; 2],
    /// Number of obstacles.
    pub obstacles: [usize; 2],
    /// Semi-axis of an obstacle, m.
    pub semi_axis_m: [f64; 2],
    /// Shapes of the obstacles.
    pub shapes: Shapes,
    /// Free distance from every obstacle to the area's edges, m.
    pub wall_gap_m: f64,
    /// Free distance from start and goal to every obstacle and to the edges, beyond the
    /// base scenario's safe clearance, m.
    pub start_goal_free_m: f64,
    /// Least start-goal distance as a fraction of the area's shorter side.
    pub min_apart: f64,
    /// LG points of the plan.
    pub nodes: [usize; 2],
}

impl Default for FieldSpec {
    fn default() -> Self {
        Self {
            width_m: [30.0, 60.0],
            height_m: [30.0, 60.0],
            obstacles: [3, 20],
            semi_axis_m: [0.5, 4.0],
            shapes: Shapes::Mixed,
            wall_gap_m: 0.5,
            start_goal_free_m: START_GOAL_FREE_M,
            min_apart: 0.5,
            nodes: [30, 80],
        }
    }
}

/// A [`FieldSpec`] value out of range: the field (its key in the `[field]` table) and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BadField {
    /// The key, e.g. `semi_axis_m`.
    pub field: &'static str,
    /// What is wrong.
    pub reason: String,
}

/// A uniform count in lo..=hi.
fn count(rng: &mut SplitMix64, [lo, hi]: [usize; 2]) -> usize {
    lo + (rng.next_u64() % (hi - lo + 1) as u64) as usize
}

impl FieldSpec {
    /// Checks every range (finite, ordered, positive where it must be) and that a field can
    /// hold its largest obstacle and a start and goal apart.
    ///
    /// # Errors
    /// The first offending key.
    pub fn validate(&self) -> Result<(), BadField> {
        let bad = |field, reason: String| Err(BadField { field, reason });
        for (field, [lo, hi], least) in [
            ("width_m", self.width_m, 1.0),
            ("height_m", self.height_m, 1.0),
            ("semi_axis_m", self.semi_axis_m, 0.01),
        ] {
            if !(lo.is_finite() && hi.is_finite() && least <= lo && lo <= hi && hi <= 1e4) {
                return bad(
                    field,
                    format!("need {least} <= lo <= hi <= 10000, got [{lo}, {hi}]"),
                );
            }
        }
        for (field, v) in [
            ("wall_gap_m", self.wall_gap_m),
            ("start_goal_free_m", self.start_goal_free_m),
        ] {
            if !(v.is_finite() && (0.0..=100.0).contains(&v)) {
                return bad(field, format!("need 0 <= value <= 100 m, got {v}"));
            }
        }
        if !(self.min_apart.is_finite() && (0.0..=0.9).contains(&self.min_apart)) {
            return bad(
                "min_apart",
                format!("need a fraction in [0, 0.9], got {}", self.min_apart),
            );
        }
        let [lo, hi] = self.obstacles;
        if !(lo <= hi && hi <= MAX_FIELD_OBSTACLES) {
            return bad(
                "obstacles",
                format!("need lo <= hi <= {MAX_FIELD_OBSTACLES}, got [{lo}, {hi}]"),
            );
        }
        let [lo, hi] = self.nodes;
        if !(lo <= hi && model::is_plan_nodes(lo) && model::is_plan_nodes(hi)) {
            return bad(
                "nodes",
                format!(
                    "need {} <= lo <= hi <= {}, got [{lo}, {hi}]",
                    model::MIN_NODES,
                    model::MAX_NODES
                ),
            );
        }
        let room = 2.0 * (self.semi_axis_m[1] + self.wall_gap_m);
        let side = self.width_m[0].min(self.height_m[0]);
        if self.obstacles[1] > 0 && room >= side {
            return bad(
                "semi_axis_m",
                format!(
                    "the largest obstacle with its wall gap ({room} m across) does not fit the                      smallest area side ({side} m)"
                ),
            );
        }
        Ok(())
    }

    /// The field of `seed` on `base` (vehicle, bounds on everything but x and y, objectives
    /// and settings), named `name`, valid by [`Scenario::check`].
    ///
    /// # Errors
    /// When [`FIELD_ATTEMPTS`] fields were drawn and none had a start and goal that fit (a
    /// spec too crowded for its area, or a base scenario whose clearance is too large).
    pub fn draw(&self, base: &Scenario, seed: u64, name: &str) -> Result<Scenario, String> {
        // decorrelate neighbouring seeds' streams
        let mut rng = SplitMix64::new(seed.wrapping_mul(0xD605_BBB5_8C8A_BE1D) ^ 0x5EED);
        let clearance = base.safe_clearance_m();
        let [a_lo, a_hi] = self.semi_axis_m;
        let gap = self.wall_gap_m;
        for _ in 0..FIELD_ATTEMPTS {
            let width = rng.uniform(self.width_m[0], self.width_m[1]);
            let height = rng.uniform(self.height_m[0], self.height_m[1]);
            let n = count(&mut rng, self.obstacles);
            let obstacles: Vec<Obstacle> = (0..n)
                .map(|k| {
                    let a = rng.uniform(a_lo, a_hi);
                    let circle = match self.shapes {
                        Shapes::Circles => true,
                        Shapes::Ellipses => false,
                        Shapes::Mixed => k % 2 == 0,
                    };
                    let b = if circle { a } else { rng.uniform(a_lo, a_hi) };
                    Obstacle::ellipse(
                        [
                            rng.uniform(a + gap, width - a - gap),
                            rng.uniform(b + gap, height - b - gap),
                        ],
                        [a, b],
                    )
                })
                .collect();
            let keep = clearance + self.start_goal_free_m;
            let free = |p: [f64; 2]| {
                obstacles
                    .iter()
                    .all(|e| e.signed_distance_at(p[0], p[1], 0.0) >= keep)
            };
            if 2.0 * keep >= width.min(height) {
                continue;
            }
            let point = |rng: &mut SplitMix64| {
                [
                    rng.uniform(keep, width - keep),
                    rng.uniform(keep, height - keep),
                ]
            };
            let min_apart = self.min_apart * width.min(height);
            for _ in 0..PLACEMENT_ATTEMPTS {
                let (s, g) = (point(&mut rng), point(&mut rng));
                if !(free(s) && free(g)) || (s[0] - g[0]).hypot(s[1] - g[1]) < min_apart {
                    continue;
                }
                let pi = std::f64::consts::PI;
                let mut sc = base.clone();
                sc.name = name.to_string();
                sc.description = Some(format!(
                    "random field seed {seed}: {n} obstacles, {width:.1} m x {height:.1} m"
                ));
                sc.nodes = count(&mut rng, self.nodes);
                sc.bounds.x = [0.0, width];
                sc.bounds.y = [0.0, height];
                sc.start = [s[0], s[1], rng.uniform(-pi, pi), 0.0, 0.0, 0.0];
                sc.goal = [g[0], g[1], rng.uniform(-pi, pi), 0.0, 0.0, 0.0];
                sc.obstacles = obstacles;
                if sc.check(std::path::Path::new("<field>")).is_ok() {
                    return Ok(sc);
                }
                break;
            }
        }
        Err(format!(
            "no field of seed {seed} had a start and goal that fit after {FIELD_ATTEMPTS} \
             draws: the area is too crowded for the obstacles, start_goal_free_m and min_apart"
        ))
    }
}

/// The random field of `seed` (see the module docs) on the paper scenario, named
/// `field-<seed>`, valid by [`Scenario::check`].
pub fn random_field(seed: u64) -> Scenario {
    FieldSpec::default()
        .draw(&Scenario::paper(), seed, &format!("field-{seed}"))
        .expect("invariant: the default spec always places its fields")
}

/// A scenario as a scenario file, every key written out (so planner, simulation and tracker
/// settings travel with it), so a case can be rerun with `auv run`.
/// [`Scenario::from_toml_str`] reads it back to the same scenario (floats are written in
/// their shortest round-trip form).
///
/// # Errors
/// The TOML writer's (an internal error: every scenario has a TOML form).
pub fn scenario_toml(sc: &Scenario) -> Result<String, toml::ser::Error> {
    let body = toml::to_string(sc)?;
    Ok(format!(
        "# {}\n# Units: m, rad, m/s, rad/s, N, N*m.\n{body}",
        sc.description.as_deref().unwrap_or("random field")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_are_reproducible_valid_and_within_the_ranges() {
        for seed in 0..200 {
            let sc = random_field(seed);
            let again = random_field(seed);
            assert_eq!(format!("{sc:?}"), format!("{again:?}"), "seed {seed}");
            assert!(sc.check(std::path::Path::new("<t>")).is_ok());
            let (w, h) = (sc.bounds.x[1], sc.bounds.y[1]);
            assert!((30.0..60.0).contains(&w) && (30.0..60.0).contains(&h));
            assert!((3..=20).contains(&sc.obstacles.len()));
            assert!((30..=80).contains(&sc.nodes));
            for e in &sc.obstacles {
                assert!(e.radii.iter().all(|r| (0.5..4.0).contains(r)));
                assert!(e.center[0] - e.radii[0] >= 0.0 && e.center[0] + e.radii[0] <= w);
                assert!(e.center[1] - e.radii[1] >= 0.0 && e.center[1] + e.radii[1] <= h);
            }
            for p in [sc.start, sc.goal] {
                assert!(p[3..].iter().all(|v| v.to_bits() == 0), "at rest");
                for e in &sc.obstacles {
                    let d = e.signed_distance_at(p[0], p[1], 0.0);
                    assert!(d >= sc.safe_clearance_m() + START_GOAL_FREE_M - 1e-12);
                }
            }
            let apart = (sc.start[0] - sc.goal[0]).hypot(sc.start[1] - sc.goal[1]);
            assert!(apart >= 0.5 * w.min(h));
        }
        // the scenario file reads back to the same scenario
        for seed in [0, 11, 26] {
            let sc = random_field(seed);
            let back = Scenario::from_toml_str(
                &scenario_toml(&sc).expect("toml"),
                std::path::Path::new("<f>"),
            )
            .expect("the written field is a valid scenario");
            assert_eq!(format!("{back:?}"), format!("{sc:?}"), "seed {seed}");
        }
        // different seeds, different fields
        assert_ne!(
            format!("{:?}", random_field(1).obstacles),
            format!("{:?}", random_field(2).obstacles)
        );
    }
}
