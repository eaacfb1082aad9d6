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
//!
//! # Obstacle kinds
//!
//! The sweep can run every field as one of several [`ObstacleKind`]s (`--obstacle-kinds`),
//! all derived from the field above (the `ellipse` field) obstacle by obstacle, so that a
//! count's fields of every kind have the same centres and spacing:
//!
//! - `ellipse`: the field above, unchanged (bit for bit: [`generate`] draws it as it always
//!   did; the kinds draw from other streams).
//! - `p<p>` (even p in 2..=[`MAX_P`], e.g. `p4`): every obstacle k a P-criterion shape of
//!   exponent p with the same centre c, rotated by a seeded angle θ_k ∈ [0°, 180°), its
//!   semi-axes (a, b) scaled by one factor s_k ≤ 1 so that its
//!   [`model::Shape::circumradius_m`] bound ρ_k is at most
//!   `min(R, R_wall)`, with R = max(a, b) the bounding radius of the `ellipse` field's
//!   obstacle and `R_wall = min(c_x − x_lb, x_ub − c_x, c_y − y_lb, y_ub − c_y) − wall_gap`
//!   ([`superellipse_within`]).
//! - `moving`: the `ellipse` field with every other obstacle (k = 0, 2, 4, …) moving in a
//!   straight line from c by a seeded distance d ∈ [`Layout::move_distance_m`] in a seeded
//!   direction over a seeded time T ∈ [`Layout::move_duration_s`], standing at the end (one
//!   waypoint `[T, c + d·(cos φ, sin φ)]`; [`moving_within`]). The odd obstacles stand still.
//!
//! **Why the spacing guarantees hold for `p<p>`.** [`model::Shape::circumradius_m`] bounds the
//! distance from the centre to every boundary point, and the shape is star-shaped about its
//! centre, so the whole shape lies in the closed disc D(c, ρ_k) with ρ_k ≤ R. Every distance
//! rule above (apart from the others, start and goal clear, corridor clear) was checked by
//! the generator for the larger disc D(c, R): a set inside D(c, R) is at least as far from a
//! point, a segment or another such set as that disc is. Two shapes k and j lie in discs whose
//! centres are at least R_k + R_j + gap apart, hence the shapes are at least `gap` apart. And
//! ρ_k ≤ R_wall puts D(c, ρ_k), hence the rotated shape, inside the area shrunk by
//! `wall_gap` (R_wall ≥ min(a, b) > 0 by the inside rule, so s_k > 0). The factor is
//! s_k = min(R, R_wall) / ρ(a, b) (the bound is homogeneous of degree 1 in the semi-axes),
//! then nudged down by a few ulps until the computed bound of the scaled shape is at most
//! the target, so the inequality holds in floating point as well.
//!
//! **Why the moving obstacles keep the rules over time.** A motion is drawn again (from the
//! same obstacle's stream, at most `max_attempts` times) until (i) the obstacle's
//! axis-aligned extent fits inside the area with `wall_gap` at the end point, so by
//! convexity of that box condition along the straight path it does at every time; (ii) the
//! path of its centre (the segment c → end) stays at least R + `clear_radius` from start and
//! goal, and (iii) at least R + `corridor_half_width` from both corridor stretches, so at
//! every time the obstacle (inside D(c(t), R)) is as clear of them as a standing one. A
//! moving obstacle may pass over the places of others (obstacles do not collide with each
//! other; each is a constraint of its own). The centre stays inside the area after the last
//! waypoint, which the scenario's horizon check needs.

use std::fmt;

use model::obstacle::MAX_P;
use model::{Ellipse, Obstacle, Scenario};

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
    /// Placement attempts per obstacle before the area counts as full (and motion draws per
    /// moving obstacle before it counts as boxed in).
    pub max_attempts: usize,
    /// Range of the distance a moving obstacle travels, m.
    pub move_distance_m: [f64; 2],
    /// Range of the time it takes to travel it, s (it stands afterwards).
    pub move_duration_s: [f64; 2],
}

impl Layout {
    /// The sweep's layout: 60 m × 60 m, start (3, 3) m and goal (57, 57) m, 1 m from the
    /// edges, 1.5 m between obstacles, 4 m around start and goal, the first and last 10 m
    /// of the straight line clear by 2 m; circles of radius 0.8–2.5 m, ellipses with a
    /// major semi-axis of 1.2–3 m and a minor one of 0.35–0.75 of it, along x or y; moving
    /// obstacles travel 4–8 m in 30–60 s.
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
            move_distance_m: [4.0, 8.0],
            move_duration_s: [30.0, 60.0],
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

/// What the obstacles of an obstacle-sweep field are (module docs, "Obstacle kinds").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObstacleKind {
    /// Circles and axis-aligned ellipses standing still: the field of [`generate`].
    Ellipse,
    /// Every obstacle a P-criterion shape of this even exponent (2..=[`MAX_P`]), rotated,
    /// standing still.
    P(u32),
    /// The ellipse field with every other obstacle moving through one waypoint.
    Moving,
}

impl ObstacleKind {
    /// The names `--obstacle-kinds` takes, for help and error texts.
    pub const NAMES: &'static str = "ellipse, p2, p4, …, p12 (even), moving";

    /// Parses `ellipse`, `moving` or `p<even p in 2..=12>`.
    ///
    /// # Errors
    /// A sentence saying what the name should be.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s {
            "ellipse" => return Ok(Self::Ellipse),
            "moving" => return Ok(Self::Moving),
            _ => {}
        }
        let p = s
            .strip_prefix('p')
            .filter(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
            .and_then(|d| d.parse::<u32>().ok());
        match p {
            Some(p) if (2..=MAX_P).contains(&p) && p % 2 == 0 => Ok(Self::P(p)),
            Some(p) => Err(format!(
                "the P-criterion exponent of {s:?} must be even and in 2..={MAX_P}, got {p}"
            )),
            None => Err(format!(
                "unknown obstacle kind {s:?} (known: {})",
                Self::NAMES
            )),
        }
    }

    /// The name: `ellipse`, `p4`, `moving`.
    pub fn name(self) -> String {
        match self {
            Self::Ellipse => "ellipse".to_string(),
            Self::P(p) => format!("p{p}"),
            Self::Moving => "moving".to_string(),
        }
    }

    /// What the field holds, for the tables' headings.
    pub fn describe(self) -> String {
        match self {
            Self::Ellipse => "random circles and ellipses".to_string(),
            Self::P(p) => format!("random rotated P-criterion shapes (p = {p})"),
            Self::Moving => {
                "random circles and ellipses, every other one moving (4-8 m in 30-60 s, then \
                 standing)"
                    .to_string()
            }
        }
    }

    /// The salt of this kind's random streams (distinct from each other and from the
    /// placement stream, which is `SplitMix64::new(seed)` itself).
    fn salt(self) -> u64 {
        match self {
            Self::Ellipse => 0,
            Self::P(p) => 0x5045_5243_0000_0000 | u64::from(p),
            Self::Moving => 0x4d4f_5645_0000_0000,
        }
    }
}

impl fmt::Display for ObstacleKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

impl std::str::FromStr for ObstacleKind {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::parse(s)
    }
}

/// The random stream of obstacle `k` of a kind: depends on the seed, the kind and k only,
/// so the fields of a kind stay nested like the ellipse field.
fn stream(seed: u64, kind: ObstacleKind, k: usize) -> SplitMix64 {
    let h = |x: u64| SplitMix64::new(x).next_u64();
    SplitMix64::new(h(h(seed ^ kind.salt()) ^ k as u64))
}

/// The ellipse field's obstacle `e` as a P-criterion shape of exponent `p` rotated by
/// `rotation_deg`, with its semi-axes scaled by one factor so that its
/// [`model::Shape::circumradius_m`] bound is at most min(R, R_wall) (module docs), standing still.
/// `p` must be even and in 2..=[`MAX_P`].
pub fn superellipse_within(layout: &Layout, e: &Ellipse, p: u32, rotation_deg: f64) -> Obstacle {
    let (c, [a, b]) = (e.center, e.radii);
    let r_wall = (c[0] - layout.x_m[0])
        .min(layout.x_m[1] - c[0])
        .min(c[1] - layout.y_m[0])
        .min(layout.y_m[1] - c[1])
        - layout.wall_gap_m;
    let target = a.max(b).min(r_wall);
    let unscaled = Obstacle::superellipse(c, [a, b], p, rotation_deg);
    let s = (target / unscaled.shape().circumradius_m()).min(1.0);
    let mut o = Obstacle::superellipse(c, [s * a, s * b], p, rotation_deg);
    // rounding: nudge down until the computed bound is within the target
    while o.shape().circumradius_m() > target {
        o.radii = o.radii.map(|r| r * (1.0 - 4.0 * f64::EPSILON));
    }
    o
}

/// Distance between the segments `p0`–`p1` and `q0`–`q1`, m (0 when they cross).
fn segment_segment_distance(p0: [f64; 2], p1: [f64; 2], q0: [f64; 2], q1: [f64; 2]) -> f64 {
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let (d1, d2) = (cross(q0, q1, p0), cross(q0, q1, p1));
    let (d3, d4) = (cross(p0, p1, q0), cross(p0, p1, q1));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return 0.0;
    }
    point_segment_distance(p0, q0, q1)
        .min(point_segment_distance(p1, q0, q1))
        .min(point_segment_distance(q0, p0, p1))
        .min(point_segment_distance(q1, p0, p1))
}

impl Layout {
    /// True when `e` moving in a straight line from its centre to `end` keeps the rules of
    /// the module docs ("Why the moving obstacles keep the rules over time") at every time.
    pub fn admits_motion(&self, e: &Ellipse, end: [f64; 2]) -> bool {
        let (c, [a, b]) = (e.center, e.radii);
        let r = a.max(b);
        let inside = end[0] - a >= self.x_m[0] + self.wall_gap_m
            && end[0] + a <= self.x_m[1] - self.wall_gap_m
            && end[1] - b >= self.y_m[0] + self.wall_gap_m
            && end[1] + b <= self.y_m[1] - self.wall_gap_m;
        inside
            && [self.start_m, self.goal_m]
                .iter()
                .all(|&p| point_segment_distance(p, c, end) >= r + self.clear_radius_m)
            && self.corridors().iter().all(|&(p0, p1)| {
                segment_segment_distance(p0, p1, c, end) >= r + self.corridor_half_width_m
            })
    }
}

/// The ellipse field's obstacle `e` moving: distance, direction and duration drawn from
/// `rng` until [`Layout::admits_motion`] accepts the motion; `None` after
/// `layout.max_attempts` draws.
pub fn moving_within(layout: &Layout, e: &Ellipse, rng: &mut SplitMix64) -> Option<Obstacle> {
    for _ in 0..layout.max_attempts {
        let d = rng.uniform(layout.move_distance_m[0], layout.move_distance_m[1]);
        let phi = rng.uniform(0.0, std::f64::consts::TAU);
        let t = rng.uniform(layout.move_duration_s[0], layout.move_duration_s[1]);
        let end = [e.center[0] + d * phi.cos(), e.center[1] + d * phi.sin()];
        if layout.admits_motion(e, end) {
            return Some(Obstacle::ellipse(e.center, e.radii).through(vec![[t, end[0], end[1]]]));
        }
    }
    None
}

/// Why a field could not be made.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FieldError {
    /// The area could not take the obstacles.
    AreaFull(AreaFull),
    /// No motion drawn for a moving obstacle kept the rules.
    Boxed {
        /// Index of the obstacle.
        obstacle: usize,
        /// Motions drawn for it.
        attempts: usize,
    },
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::AreaFull(e) => e.fmt(f),
            Self::Boxed { obstacle, attempts } => write!(
                f,
                "obstacle {obstacle} found no motion that keeps it in the area and clear of \
                 start, goal and the corridors in {attempts} attempts"
            ),
        }
    }
}

impl std::error::Error for FieldError {}

impl From<AreaFull> for FieldError {
    fn from(e: AreaFull) -> Self {
        Self::AreaFull(e)
    }
}

/// `count` obstacles of `kind` for `seed` (module docs): the [`generate`] field, as it is
/// (`ellipse`), as rotated P-criterion shapes (`p<p>`), or with every other obstacle moving
/// (`moving`). Nested like [`generate`]'s: the first n of a field of m > n obstacles are the
/// field of n.
///
/// # Errors
/// [`FieldError`] when the area is full, or a moving obstacle finds no motion.
pub fn field(
    layout: &Layout,
    kind: ObstacleKind,
    count: usize,
    seed: u64,
) -> Result<Vec<Obstacle>, FieldError> {
    let base = generate(layout, count, seed)?;
    base.iter()
        .enumerate()
        .map(|(k, e)| match kind {
            ObstacleKind::Ellipse => Ok(Obstacle::ellipse(e.center, e.radii)),
            ObstacleKind::P(p) => {
                let rotation_deg = stream(seed, kind, k).uniform(0.0, 180.0);
                Ok(superellipse_within(layout, e, p, rotation_deg))
            }
            ObstacleKind::Moving if k % 2 == 0 => {
                moving_within(layout, e, &mut stream(seed, kind, k)).ok_or(FieldError::Boxed {
                    obstacle: k,
                    attempts: layout.max_attempts,
                })
            }
            ObstacleKind::Moving => Ok(Obstacle::ellipse(e.center, e.radii)),
        })
        .collect()
}

/// The name of a generated scenario: `random<count>-seed<seed>` for the ellipse field
/// (as it always was), `random<count>-<kind>-seed<seed>` for the others.
pub fn scenario_name(kind: ObstacleKind, count: usize, seed: u64) -> String {
    match kind {
        ObstacleKind::Ellipse => format!("random{count}-seed{seed}"),
        _ => format!("random{count}-{kind}-seed{seed}"),
    }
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
    let obstacles = obstacles
        .iter()
        .map(|e| Obstacle::ellipse(e.center, e.radii))
        .collect();
    scenario_of(base, layout, ObstacleKind::Ellipse, obstacles, seed)
}

/// [`scenario`] with obstacles of any kind (from [`field`]), named by [`scenario_name`].
///
/// # Errors
/// [`model::ScenarioError`] if the result is not a valid scenario.
pub fn scenario_of(
    base: &Scenario,
    layout: &Layout,
    kind: ObstacleKind,
    obstacles: Vec<Obstacle>,
    seed: u64,
) -> Result<Scenario, model::ScenarioError> {
    let mut sc = base.clone();
    sc.name = scenario_name(kind, obstacles.len(), seed);
    let what = match kind {
        ObstacleKind::Ellipse => "random obstacles".to_string(),
        _ => format!("random obstacles of kind {kind}"),
    };
    sc.description = Some(format!(
        "auv bench: {} {what} (seed {seed}) in {} m x {} m",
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
    sc.obstacles = obstacles;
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

#[cfg(test)]
mod kind_tests {
    use super::*;

    /// Boundary samples per obstacle in the dense checks.
    const SAMPLES: usize = 720;

    fn dist(p: [f64; 2], q: [f64; 2]) -> f64 {
        (p[0] - q[0]).hypot(p[1] - q[1])
    }

    fn obstacle_bits(o: &Obstacle) -> Vec<u64> {
        let mut v = vec![
            o.center[0].to_bits(),
            o.center[1].to_bits(),
            o.radii[0].to_bits(),
            o.radii[1].to_bits(),
            u64::from(o.p),
            o.rotation_deg.to_bits(),
        ];
        v.extend(o.waypoints.iter().flatten().map(|x| x.to_bits()));
        v
    }

    #[test]
    fn the_ellipse_kind_is_the_field_as_before_bit_for_bit() {
        let l = Layout::square_60m();
        // the first six obstacles of seed 1, as the generator drew them before the kinds
        // existed (centre x, y, semi-axes a, b)
        let before: [[u64; 4]; 6] = [
            [
                0x403aa7e7e2d0fc65,
                0x4046e30767f2e276,
                0x3ff8e2f64c32ea4c,
                0x3ff8e2f64c32ea4c,
            ],
            [
                0x4047d1e4d8b1a369,
                0x40383f9fabe45039,
                0x40063bdbb2ec1b0c,
                0x3ff8de14823b6b2e,
            ],
            [
                0x403b4bd8a469bbed,
                0x403fce036e49f28a,
                0x3ffd44768e9702da,
                0x3ffd44768e9702da,
            ],
            [
                0x404875e47996371e,
                0x4044737e8399b492,
                0x3fea78f78274bc7f,
                0x3fffc17c56d2ebc9,
            ],
            [
                0x401d8bcf5d0b03d0,
                0x403136f55a5d2403,
                0x3ffa49b6165fd762,
                0x3ffa49b6165fd762,
            ],
            [
                0x403a56d60f1513c4,
                0x402e648d14a6025c,
                0x3ff54a9b4b8cf1d1,
                0x40023585b2390e54,
            ],
        ];
        let f = field(&l, ObstacleKind::Ellipse, 6, 1).expect("6 fit");
        let got: Vec<Vec<u64>> = f.iter().map(obstacle_bits).collect();
        let want: Vec<Vec<u64>> = before
            .iter()
            .map(|b| vec![b[0], b[1], b[2], b[3], 2, 0.0f64.to_bits()])
            .collect();
        assert_eq!(got, want);
        assert!(f.iter().all(|o| !o.is_moving()));
        // and the whole field and its scenario are those of `generate` and `scenario`
        let base = Scenario::paper();
        let e = generate(&l, 32, 1).expect("32 fit");
        let old = scenario(&base, &l, e, 1).expect("valid");
        let new = scenario_of(
            &base,
            &l,
            ObstacleKind::Ellipse,
            field(&l, ObstacleKind::Ellipse, 32, 1).expect("32 fit"),
            1,
        )
        .expect("valid");
        assert_eq!(new, old);
        assert_eq!(new.name, "random32-seed1");
        assert_eq!(
            new.description.as_deref(),
            Some("auv bench: 32 random obstacles (seed 1) in 60 m x 60 m")
        );
    }

    #[test]
    fn kinds_parse_and_name_themselves() {
        for (s, k) in [
            ("ellipse", ObstacleKind::Ellipse),
            ("p2", ObstacleKind::P(2)),
            ("p4", ObstacleKind::P(4)),
            ("p12", ObstacleKind::P(12)),
            ("moving", ObstacleKind::Moving),
        ] {
            assert_eq!(ObstacleKind::parse(s), Ok(k));
            assert_eq!(k.name(), s);
        }
        for bad in ["p3", "p14", "p0"] {
            let e = ObstacleKind::parse(bad).expect_err(bad);
            assert!(e.contains("even and in 2..=12"), "{e}");
        }
        for bad in ["hexagon", "P4", "p", "p-4", "", "ellipses"] {
            let e = ObstacleKind::parse(bad).expect_err(bad);
            assert!(e.contains("unknown obstacle kind"), "{e}");
        }
        assert_eq!(scenario_name(ObstacleKind::P(4), 8, 1), "random8-p4-seed1");
        assert_eq!(
            scenario_name(ObstacleKind::Moving, 8, 3),
            "random8-moving-seed3"
        );
        assert_eq!(scenario_name(ObstacleKind::Ellipse, 8, 1), "random8-seed1");
    }

    #[test]
    fn every_kind_is_nested_deterministic_and_a_valid_scenario() {
        let l = Layout::square_60m();
        let base = Scenario::paper();
        for kind in [ObstacleKind::P(4), ObstacleKind::P(2), ObstacleKind::Moving] {
            let big = field(&l, kind, 64, 1).expect("64 fit");
            let again = field(&l, kind, 64, 1).expect("64 fit");
            let bits = |v: &[Obstacle]| v.iter().map(obstacle_bits).collect::<Vec<_>>();
            assert_eq!(bits(&big), bits(&again), "{kind}: deterministic");
            let small = field(&l, kind, 8, 1).expect("8 fit");
            assert_eq!(bits(&small), bits(&big[..8]), "{kind}: nested");
            let other = field(&l, kind, 8, 2).expect("8 fit");
            assert_ne!(bits(&small), bits(&other), "{kind}: another seed");
            let sc = scenario_of(&base, &l, kind, field(&l, kind, 16, 1).expect("16"), 1)
                .expect("valid scenario");
            assert_eq!(sc.name, format!("random16-{kind}-seed1"));
            let mut safe = sc.clone();
            safe.planner.formulation = model::Formulation::Safe;
            safe.check(std::path::Path::new("safe"))
                .expect("valid with the safe clearance");
        }
    }

    #[test]
    fn p_fields_keep_every_gap_with_the_true_shapes() {
        let l = Layout::square_60m();
        let corridors = l.corridors();
        for p in [4, 12, 2] {
            for seed in [1, 2, 3, 42] {
                let ellipses = generate(&l, 64, seed).expect("64 fit");
                let obs = field(&l, ObstacleKind::P(p), 64, seed).expect("64 fit");
                let shapes: Vec<model::Shape> = obs.iter().map(Obstacle::shape).collect();
                let outlines: Vec<Vec<[f64; 2]>> =
                    shapes.iter().map(|s| s.outline(SAMPLES)).collect();
                // the farthest sampled boundary point of each (a little more: the samples'
                // spacing), for skipping pairs that are clearly far apart
                let reach: Vec<f64> = outlines
                    .iter()
                    .zip(&shapes)
                    .map(|(o, s)| o.iter().map(|&q| dist(q, s.center)).fold(0.0, f64::max) * 1.01)
                    .collect();
                for (k, (o, e)) in obs.iter().zip(&ellipses).enumerate() {
                    let s = &shapes[k];
                    assert_eq!(o.p, p);
                    assert_eq!(o.center.map(f64::to_bits), e.center.map(f64::to_bits));
                    assert!((0.0..180.0).contains(&o.rotation_deg), "{o:?}");
                    assert!(!o.is_moving());
                    // the bound is at most R, and the true shape inside the disc of radius R
                    let big_r = e.radii[0].max(e.radii[1]);
                    assert!(s.circumradius_m() <= big_r, "{o:?} vs R = {big_r}");
                    assert!(reach[k] / 1.01 <= big_r + 1e-12, "{o:?}");
                    // same aspect ratio, and not shrunk more than the bound asks
                    let ratio = |r: [f64; 2]| r[0] / r[1];
                    assert!((ratio(o.radii) - ratio(e.radii)).abs() <= 1e-9 * ratio(e.radii));
                    for q in &outlines[k] {
                        // inside the area with the wall gap
                        assert!(
                            q[0] >= l.wall_gap_m - 1e-9 && q[0] <= 60.0 - l.wall_gap_m + 1e-9,
                            "{o:?} at {q:?}"
                        );
                        assert!(
                            q[1] >= l.wall_gap_m - 1e-9 && q[1] <= 60.0 - l.wall_gap_m + 1e-9,
                            "{o:?} at {q:?}"
                        );
                        // start, goal and the corridors clear
                        for st in [l.start_m, l.goal_m] {
                            assert!(dist(*q, st) >= l.clear_radius_m - 1e-9, "{o:?} near {st:?}");
                        }
                        for &(c0, c1) in &corridors {
                            let d = point_segment_distance(*q, c0, c1);
                            assert!(d >= l.corridor_half_width_m - 1e-9, "{o:?} on a corridor");
                        }
                    }
                    for st in [l.start_m, l.goal_m] {
                        let (d, _) = s.signed_distance(st[0], st[1]);
                        assert!(d >= l.clear_radius_m - 1e-9, "{o:?} is {d} m from {st:?}");
                    }
                    // every other shape at least the gap away (boundary samples of this one
                    // against the exact distance to that one), none inside the other
                    for j in 0..k {
                        if dist(s.center, shapes[j].center) > reach[k] + reach[j] + l.gap_m + 0.5 {
                            continue;
                        }
                        for q in &outlines[k] {
                            let (d, _) = shapes[j].signed_distance(q[0], q[1]);
                            assert!(
                                d >= l.gap_m - 1e-6,
                                "p{p} seed {seed}: obstacles {j} and {k} are {d} m apart"
                            );
                        }
                        for q in &outlines[j] {
                            assert!(s.h(q[0], q[1]) > 0.0, "{j} reaches into {k}");
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_shrink_meets_the_bound_and_no_more() {
        let l = Layout::square_60m();
        // a circle far from the walls: the p4 bound of a circle of radius a is a·2^(1/4)
        let e = Ellipse {
            center: [30.0, 30.0],
            radii: [2.0, 2.0],
        };
        let o = superellipse_within(&l, &e, 4, 30.0);
        let bound = o.shape().circumradius_m();
        assert!((2.0 * (1.0 - 1e-12)..=2.0).contains(&bound), "{bound}");
        assert!((o.radii[0] - 2.0 / 2f64.powf(0.25)).abs() < 1e-12, "{o:?}");
        // next to a wall: the bound is the room to the wall minus the gap
        let e = Ellipse {
            center: [1.0 + 0.8, 30.0],
            radii: [0.8, 2.4],
        };
        let o = superellipse_within(&l, &e, 2, 90.0);
        let bound = o.shape().circumradius_m();
        assert!((0.8 * (1.0 - 1e-12)..=0.8).contains(&bound), "{bound}");
        let half = o.shape().half_extents_m();
        assert!(o.center[0] - half[0] >= l.wall_gap_m - 1e-12, "{o:?}");
    }

    #[test]
    fn moving_fields_stay_in_the_area_and_clear_of_start_and_goal_at_all_times() {
        let l = Layout::square_60m();
        let corridors = l.corridors();
        for seed in [1, 2, 3, 42] {
            let ellipses = generate(&l, 64, seed).expect("64 fit");
            let obs = field(&l, ObstacleKind::Moving, 64, seed).expect("64 fit");
            for (k, (o, e)) in obs.iter().zip(&ellipses).enumerate() {
                assert_eq!(o.p, 2);
                assert_eq!(o.center.map(f64::to_bits), e.center.map(f64::to_bits));
                assert_eq!(o.radii.map(f64::to_bits), e.radii.map(f64::to_bits));
                if k % 2 == 1 {
                    assert!(!o.is_moving(), "odd obstacles stand: {o:?}");
                    continue;
                }
                // one waypoint, 4-8 m away, reached in 30-60 s
                assert_eq!(o.waypoints.len(), 1, "{o:?}");
                assert!(o.velocity.is_none());
                let [t, x, y] = o.waypoints[0];
                assert!((30.0..60.0).contains(&t), "{o:?}");
                assert!((4.0..8.0).contains(&dist([x, y], e.center)), "{o:?}");
                // sampled every 0.1 s up to 100 s (standing after the waypoint)
                for i in 0..=1000 {
                    let ts = 0.1 * f64::from(i);
                    let s = o.at(ts);
                    let half = s.half_extents_m();
                    let c = s.center;
                    assert!(
                        c[0] - half[0] >= l.wall_gap_m - 1e-9
                            && c[0] + half[0] <= 60.0 - l.wall_gap_m + 1e-9
                            && c[1] - half[1] >= l.wall_gap_m - 1e-9
                            && c[1] + half[1] <= 60.0 - l.wall_gap_m + 1e-9,
                        "{o:?} leaves the area at t = {ts}"
                    );
                    for st in [l.start_m, l.goal_m] {
                        let d = o.signed_distance_at(st[0], st[1], ts);
                        assert!(
                            d >= l.clear_radius_m - 1e-9,
                            "{o:?} is {d} m from {st:?} at t = {ts}"
                        );
                    }
                    for &(c0, c1) in &corridors {
                        assert!(!s.segment_enters(c0, c1), "{o:?} on a corridor at {ts}");
                    }
                }
                assert_eq!(o.center_at(1e4).map(f64::to_bits), [x, y].map(f64::to_bits));
            }
        }
    }

    #[test]
    fn a_boxed_in_obstacle_is_an_error() {
        // a move of 70-80 m cannot stay in a 60 m area: the field cannot be made
        let l = Layout {
            move_distance_m: [70.0, 80.0],
            max_attempts: 50,
            ..Layout::square_60m()
        };
        let err = field(&l, ObstacleKind::Moving, 4, 1).expect_err("no motion fits");
        assert_eq!(
            err,
            FieldError::Boxed {
                obstacle: 0,
                attempts: 50
            }
        );
        assert!(err.to_string().contains("found no motion"), "{err}");
        // the area itself full: the generator's error
        let l = Layout {
            max_attempts: 200,
            ..Layout::square_60m()
        };
        let err = field(&l, ObstacleKind::P(4), 1000, 1).expect_err("full");
        assert!(err.to_string().contains("cannot place 1000"), "{err}");
    }

    #[test]
    fn segment_distances() {
        let d = segment_segment_distance([0.0, 0.0], [2.0, 0.0], [1.0, 1.0], [1.0, 3.0]);
        assert!((d - 1.0).abs() < 1e-15);
        let d = segment_segment_distance([0.0, 0.0], [2.0, 2.0], [0.0, 2.0], [2.0, 0.0]);
        assert!(d.abs() < 1e-15, "crossing");
        let d = segment_segment_distance([0.0, 0.0], [1.0, 0.0], [3.0, 4.0], [3.0, 4.0]);
        assert!((d - 20f64.sqrt()).abs() < 1e-12, "a point");
    }
}
