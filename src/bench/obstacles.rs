//! Random obstacle fields for the obstacle-count sweep of `auv bench`: non-overlapping
//! circles and axis-aligned ellipses (the model's [`Ellipse`] has no orientation) in a
//! square area, from a fixed seed, with start and goal near opposite corners kept clear.
//!
//! The generator is deterministic: the obstacles depend only on the [`Layout`], the seed
//! and the count, through the workspace's own [`SplitMix64`] (`model::rng`; no
//! random-number dependency).
//! Obstacles are placed one after the other by rejection sampling from one random stream,
//! so the first n obstacles of a field of m > n obstacles are the field of n obstacles:
//! the scenarios of a sweep are nested.
//!
//! Every obstacle k (even k a circle, odd k an ellipse) satisfies, with c its centre and
//! R = max(a, b) the radius of its bounding circle:
//!
//! ```text
//! inside the area:      x_lb + wall_gap ≤ c_x − a,  c_x + a ≤ x_ub − wall_gap  (same in y)
//! apart from the others: |c − c_j| ≥ R + R_j + gap
//! start and goal clear: |c − p| ≥ R + clear_radius             (p = start, goal)
//! corridor clear:        dist(c, S) ≥ R + corridor_half_width   (S = the first and the last
//!                        corridor_length of the straight start–goal segment)
//! ```

use std::fmt;

use model::{Ellipse, Scenario};

/// The splitmix64 generator, now [`model::rng::SplitMix64`]; re-exported here so that
/// `auv::bench::obstacles::SplitMix64` keeps working.
pub use model::rng::SplitMix64;

/// Where obstacles may go. All lengths in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    /// Area `[x_lb, x_ub]`, m.
    pub x_m: [f64; 2],
    /// Area `[y_lb, y_ub]`, m.
    pub y_m: [f64; 2],
    /// Start position, m.
    pub start_m: [f64; 2],
    /// Goal position, m.
    pub goal_m: [f64; 2],
    /// Free distance from the area's edges to every obstacle, m.
    pub wall_gap_m: f64,
    /// Free distance between the bounding circles of two obstacles, m.
    pub gap_m: f64,
    /// Free distance from start and goal to every obstacle's bounding circle, m.
    pub clear_radius_m: f64,
    /// Length of the stretch of the straight start–goal line kept clear next to the start
    /// and next to the goal, m.
    pub corridor_length_m: f64,
    /// Free distance from those stretches to every obstacle's bounding circle, m.
    pub corridor_half_width_m: f64,
    /// Radius range of the circles, m.
    pub circle_radius_m: [f64; 2],
    /// Range of an ellipse's major semi-axis, m.
    pub ellipse_major_m: [f64; 2],
    /// Range of an ellipse's minor-to-major axis ratio.
    pub ellipse_ratio: [f64; 2],
    /// Placement attempts per obstacle before the area counts as full.
    pub max_attempts: usize,
}

impl Layout {
    /// The sweep's layout: 60 m × 60 m, start (3, 3) m and goal (57, 57) m, 1 m from the
    /// edges, 1.5 m between obstacles, 4 m around start and goal, the first and last 10 m
    /// of the straight line clear by 2 m; circles of radius 0.8–2.5 m, ellipses with a
    /// major semi-axis of 1.2–3 m and a minor one of 0.35–0.75 of it, along x or y.
    pub fn square_60m() -> Self {
        Self {
            x_m: [0.0, 60.0],
            y_m: [0.0, 60.0],
            start_m: [3.0, 3.0],
            goal_m: [57.0, 57.0],
            wall_gap_m: 1.0,
            gap_m: 1.5,
            clear_radius_m: 4.0,
            corridor_length_m: 10.0,
            corridor_half_width_m: 2.0,
            circle_radius_m: [0.8, 2.5],
            ellipse_major_m: [1.2, 3.0],
            ellipse_ratio: [0.35, 0.75],
            max_attempts: 20_000,
        }
    }

    /// The two stretches of the straight start–goal segment kept clear.
    fn corridors(&self) -> [([f64; 2], [f64; 2]); 2] {
        let (s, g) = (self.start_m, self.goal_m);
        let len = (g[0] - s[0]).hypot(g[1] - s[1]);
        let f = if len > 0.0 {
            (self.corridor_length_m / len).min(1.0)
        } else {
            0.0
        };
        let at = |t: f64| [s[0] + t * (g[0] - s[0]), s[1] + t * (g[1] - s[1])];
        [(s, at(f)), (at(1.0 - f), g)]
    }

    /// True when `e` satisfies every rule of the module docs against `placed`.
    pub fn admits(&self, e: &Ellipse, placed: &[Ellipse]) -> bool {
        let (c, [a, b]) = (e.center, e.radii);
        let r = a.max(b);
        let inside = c[0] - a >= self.x_m[0] + self.wall_gap_m
            && c[0] + a <= self.x_m[1] - self.wall_gap_m
            && c[1] - b >= self.y_m[0] + self.wall_gap_m
            && c[1] + b <= self.y_m[1] - self.wall_gap_m;
        let dist = |p: [f64; 2]| (c[0] - p[0]).hypot(c[1] - p[1]);
        inside
            && dist(self.start_m) >= r + self.clear_radius_m
            && dist(self.goal_m) >= r + self.clear_radius_m
            && self.corridors().iter().all(|&(p0, p1)| {
                point_segment_distance(c, p0, p1) >= r + self.corridor_half_width_m
            })
            && placed.iter().all(|o| {
                let ro = o.radii[0].max(o.radii[1]);
                dist(o.center) >= r + ro + self.gap_m
            })
    }
}

/// Distance from `p` to the segment `p0`–`p1`, m.
fn point_segment_distance(p: [f64; 2], p0: [f64; 2], p1: [f64; 2]) -> f64 {
    let (dx, dy) = (p1[0] - p0[0], p1[1] - p0[1]);
    let len2 = dx * dx + dy * dy;
    let t = if len2 > 0.0 {
        (((p[0] - p0[0]) * dx + (p[1] - p0[1]) * dy) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - p0[0] - t * dx).hypot(p[1] - p0[1] - t * dy)
}

/// The area could not take `count` obstacles.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AreaFull {
    /// Obstacles asked for.
    pub count: usize,
    /// Obstacles placed before an obstacle found no room.
    pub placed: usize,
    /// Attempts made for that obstacle.
    pub attempts: usize,
}

impl fmt::Display for AreaFull {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "cannot place {} non-overlapping obstacles: obstacle {} found no room in {} attempts",
            self.count,
            self.placed + 1,
            self.attempts
        )
    }
}

impl std::error::Error for AreaFull {}

/// `count` obstacles for `seed` (see the module docs); even indices are circles, odd ones
/// ellipses.
///
/// # Errors
/// [`AreaFull`] when an obstacle finds no room in `layout.max_attempts` attempts.
pub fn generate(layout: &Layout, count: usize, seed: u64) -> Result<Vec<Ellipse>, AreaFull> {
    let mut rng = SplitMix64::new(seed);
    let mut placed: Vec<Ellipse> = Vec::with_capacity(count);
    for k in 0..count {
        let mut found = None;
        for _ in 0..layout.max_attempts {
            let radii = if k % 2 == 0 {
                let r = rng.uniform(layout.circle_radius_m[0], layout.circle_radius_m[1]);
                [r, r]
            } else {
                let major = rng.uniform(layout.ellipse_major_m[0], layout.ellipse_major_m[1]);
                let minor = major * rng.uniform(layout.ellipse_ratio[0], layout.ellipse_ratio[1]);
                if rng.next_u64() & 1 == 0 {
                    [major, minor]
                } else {
                    [minor, major]
                }
            };
            let center = [
                rng.uniform(layout.x_m[0], layout.x_m[1]),
                rng.uniform(layout.y_m[0], layout.y_m[1]),
            ];
            let e = Ellipse { center, radii };
            if layout.admits(&e, &placed) {
                found = Some(e);
                break;
            }
        }
        match found {
            Some(e) => placed.push(e),
            None => {
                return Err(AreaFull {
                    count,
                    placed: k,
                    attempts: layout.max_attempts,
                });
            }
        }
    }
    Ok(placed)
}

/// The scenario of the obstacle sweep: `base`'s vehicle, hull, state and thrust bounds,
/// objectives and settings, in the layout's area with `obstacles`; start and goal are
/// `base`'s states moved to the layout's start and goal positions. Named
/// `random<count>-seed<seed>`.
///
/// # Errors
/// [`model::ScenarioError`] if the result is not a valid scenario (for instance a base
/// scenario whose start state breaks the new bounds).
pub fn scenario(
    base: &Scenario,
    layout: &Layout,
    obstacles: Vec<Ellipse>,
    seed: u64,
) -> Result<Scenario, model::ScenarioError> {
    let mut sc = base.clone();
    sc.name = format!("random{}-seed{seed}", obstacles.len());
    sc.description = Some(format!(
        "auv bench: {} random obstacles (seed {seed}) in {} m x {} m",
        obstacles.len(),
        layout.x_m[1] - layout.x_m[0],
        layout.y_m[1] - layout.y_m[0]
    ));
    sc.bounds.x = layout.x_m;
    sc.bounds.y = layout.y_m;
    sc.start[0] = layout.start_m[0];
    sc.start[1] = layout.start_m[1];
    sc.goal[0] = layout.goal_m[0];
    sc.goal[1] = layout.goal_m[1];
    sc.obstacles = obstacles
        .iter()
        .map(|e| model::Obstacle::ellipse(e.center, e.radii))
        .collect();
    sc.check(std::path::Path::new(&format!("<{}>", sc.name)))?;
    Ok(sc)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bits(v: &[Ellipse]) -> Vec<[u64; 4]> {
        v.iter()
            .map(|e| {
                [
                    e.center[0].to_bits(),
                    e.center[1].to_bits(),
                    e.radii[0].to_bits(),
                    e.radii[1].to_bits(),
                ]
            })
            .collect()
    }

    #[test]
    fn fields_are_deterministic_and_nested() {
        let l = Layout::square_60m();
        let a = generate(&l, 64, 1).expect("64 obstacles fit");
        let b = generate(&l, 64, 1).expect("64 obstacles fit");
        assert_eq!(bits(&a), bits(&b), "same seed, same field, bit for bit");
        let small = generate(&l, 8, 1).expect("8 fit");
        assert_eq!(
            bits(&small),
            bits(&a[..8]),
            "the first 8 of 64 are the field of 8"
        );
        let other = generate(&l, 8, 2).expect("8 fit");
        assert_ne!(bits(&small), bits(&other), "another seed, another field");
        assert!(generate(&l, 0, 1).expect("none").is_empty());
    }

    #[test]
    fn obstacles_are_apart_inside_and_keep_start_goal_and_line_clear() {
        let l = Layout::square_60m();
        for seed in [1, 2, 3, 42] {
            let obs = generate(&l, 64, seed).expect("64 obstacles fit");
            assert_eq!(obs.len(), 64);
            assert!(obs.iter().any(Ellipse::is_circle), "circles");
            assert!(obs.iter().any(|e| !e.is_circle()), "ellipses");
            for (i, e) in obs.iter().enumerate() {
                let (c, [a, b]) = (e.center, e.radii);
                assert!(a > 0.0 && b > 0.0);
                // fully inside the area
                assert!(c[0] - a >= 0.0 && c[0] + a <= 60.0, "{e:?}");
                assert!(c[1] - b >= 0.0 && c[1] + b <= 60.0, "{e:?}");
                // start and goal are outside and away from it (exact distance)
                for p in [l.start_m, l.goal_m] {
                    let (d, _) = e.signed_distance(p[0], p[1]);
                    assert!(d >= l.clear_radius_m - 1e-9, "{e:?} is {d} m from {p:?}");
                }
                // the straight line's first and last 10 m do not touch it
                let s = l.start_m;
                let g = l.goal_m;
                let len = (g[0] - s[0]).hypot(g[1] - s[1]);
                let f = l.corridor_length_m / len;
                let at = |t: f64| [s[0] + t * (g[0] - s[0]), s[1] + t * (g[1] - s[1])];
                assert!(!e.segment_enters(s, at(f)), "{e:?} on the start stretch");
                assert!(
                    !e.segment_enters(at(1.0 - f), g),
                    "{e:?} on the goal stretch"
                );
                // no two overlap: their bounding circles are at least the gap apart
                for o in &obs[..i] {
                    let d = (c[0] - o.center[0]).hypot(c[1] - o.center[1]);
                    assert!(d >= a.max(b) + o.radii[0].max(o.radii[1]) + l.gap_m - 1e-9);
                    // and no boundary point of one is inside the other
                    for k in 0..64 {
                        let th = std::f64::consts::TAU * k as f64 / 64.0;
                        let q = [c[0] + a * th.cos(), c[1] + b * th.sin()];
                        assert!(o.h(q[0], q[1]) > 0.0, "{e:?} overlaps {o:?}");
                    }
                }
            }
        }
    }

    #[test]
    fn a_full_area_is_an_error_not_a_hang() {
        let l = Layout {
            max_attempts: 200,
            ..Layout::square_60m()
        };
        let err = generate(&l, 1000, 1).expect_err("1000 obstacles do not fit");
        assert_eq!(err.count, 1000);
        assert!(err.placed < 1000);
        assert!(err.to_string().contains("cannot place 1000"), "{err}");
    }

    #[test]
    fn the_sweep_scenario_is_valid_in_both_formulations() {
        let l = Layout::square_60m();
        let base = Scenario::paper();
        let obs = generate(&l, 16, 1).expect("16 fit");
        let sc = scenario(&base, &l, obs.clone(), 1).expect("valid scenario");
        assert_eq!(sc.name, "random16-seed1");
        let as_ellipses: Vec<Ellipse> = sc
            .obstacles
            .iter()
            .map(|e| Ellipse {
                center: e.center,
                radii: e.radii,
            })
            .collect();
        assert_eq!(bits(&as_ellipses), bits(&obs));
        let b = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(b(&sc.bounds.x), b(&[0.0, 60.0]));
        assert_eq!(b(&sc.bounds.y), b(&[0.0, 60.0]));
        assert_eq!(b(&sc.start[..2]), b(&[3.0, 3.0]));
        assert_eq!(b(&sc.goal[..2]), b(&[57.0, 57.0]));
        assert_eq!(b(&sc.start[2..]), b(&base.start[2..]));
        assert_eq!(b(&sc.goal[2..]), b(&base.goal[2..]));
        assert_eq!(sc.objectives.len(), base.objectives.len());
        let mut safe = sc.clone();
        safe.planner.formulation = model::Formulation::Safe;
        safe.check(std::path::Path::new("safe"))
            .expect("valid with the safe clearance");
    }
}
