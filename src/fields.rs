//! Seeded random obstacle fields: the cases of the safety campaign (`tests/safety.rs`).
//!
//! A field is a whole scenario drawn from one seed: a rectangular area of 30-60 m a side,
//! 3-20 circles and axis-aligned ellipses (semi-axes 0.5-4 m, overlaps allowed, every one
//! inside the area), start and goal at rest with random headings, at least
//! [`START_GOAL_FREE_M`] plus the safe clearance from every obstacle and at least half the
//! shorter side apart, and N = 30-80 LG points. Vehicle, bounds, objectives (`min-time`,
//! `joint`) and settings are the paper scenario's. The same seed always gives the same
//! scenario (the workspace's own [`SplitMix64`], no random-number dependency), so a failing
//! case is rerun from its seed alone, or written out with [`model::Scenario`]'s TOML form.

use model::{Ellipse, Scenario};

use crate::bench::obstacles::SplitMix64;

/// Free distance from start and goal to every obstacle beyond the safe clearance, m.
pub const START_GOAL_FREE_M: f64 = 1.0;

/// Draws of start and goal before the obstacles are drawn anew.
const PLACEMENT_ATTEMPTS: usize = 1000;

/// The random field of `seed` (see the module docs), valid by [`Scenario::check`].
pub fn random_field(seed: u64) -> Scenario {
    // decorrelate neighbouring seeds' streams
    let mut rng = SplitMix64::new(seed.wrapping_mul(0xD605_BBB5_8C8A_BE1D) ^ 0x5EED);
    let base = Scenario::paper();
    let clearance = base.safe_clearance_m();
    loop {
        let width = rng.uniform(30.0, 60.0);
        let height = rng.uniform(30.0, 60.0);
        let count = 3 + (rng.next_u64() % 18) as usize;
        let obstacles: Vec<Ellipse> = (0..count)
            .map(|k| {
                let a = rng.uniform(0.5, 4.0);
                let b = if k % 2 == 0 { a } else { rng.uniform(0.5, 4.0) };
                Ellipse {
                    center: [
                        rng.uniform(a + 0.5, width - a - 0.5),
                        rng.uniform(b + 0.5, height - b - 0.5),
                    ],
                    radii: [a, b],
                }
            })
            .collect();
        let free = |p: [f64; 2]| {
            obstacles
                .iter()
                .all(|e| e.signed_distance(p[0], p[1]).0 >= clearance + START_GOAL_FREE_M)
        };
        let edge = clearance + 1.0;
        let point = |rng: &mut SplitMix64| {
            [
                rng.uniform(edge, width - edge),
                rng.uniform(edge, height - edge),
            ]
        };
        let min_apart = 0.5 * width.min(height);
        for _ in 0..PLACEMENT_ATTEMPTS {
            let (s, g) = (point(&mut rng), point(&mut rng));
            if !(free(s) && free(g)) || (s[0] - g[0]).hypot(s[1] - g[1]) < min_apart {
                continue;
            }
            let pi = std::f64::consts::PI;
            let mut sc = base.clone();
            sc.name = format!("field-{seed}");
            sc.description = Some(format!(
                "random field seed {seed}: {count} obstacles, {width:.1} m x {height:.1} m"
            ));
            sc.nodes = 30 + (rng.next_u64() % 51) as usize;
            sc.bounds.x = [0.0, width];
            sc.bounds.y = [0.0, height];
            sc.start = [s[0], s[1], rng.uniform(-pi, pi), 0.0, 0.0, 0.0];
            sc.goal = [g[0], g[1], rng.uniform(-pi, pi), 0.0, 0.0, 0.0];
            sc.obstacles = obstacles;
            if sc.check(std::path::Path::new("<field>")).is_ok() {
                return sc;
            }
            break;
        }
    }
}

/// A field as a scenario file (the keys the generator sets; the rest are the defaults), so a
/// failing case can be rerun with `auv run`. [`Scenario::from_toml_str`] reads it back to the
/// same scenario (floats are written in Rust's shortest round-trip form).
pub fn scenario_toml(sc: &Scenario) -> String {
    use std::fmt::Write as _;
    let list = |v: &[f64]| {
        let cells: Vec<String> = v.iter().map(|x| format!("{x:?}")).collect();
        format!("[{}]", cells.join(", "))
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# {}\n# Units: m, rad, m/s, rad/s, N, N*m.",
        sc.description.as_deref().unwrap_or("random field")
    );
    let _ = writeln!(s, "name = {:?}", sc.name);
    if let Some(d) = &sc.description {
        let _ = writeln!(s, "description = {d:?}");
    }
    let _ = writeln!(s, "nodes = {}", sc.nodes);
    let guess = match sc.initial_guess {
        model::GuessKind::Linear => "linear",
        model::GuessKind::Spline => "spline",
    };
    let _ = writeln!(s, "initial_guess = {guess:?}");
    let _ = writeln!(s, "start = {}", list(&sc.start));
    let _ = writeln!(s, "goal = {}\n\n[bounds]", list(&sc.goal));
    let b = &sc.bounds;
    for (k, v) in [
        ("x", &b.x[..]),
        ("y", &b.y[..]),
        ("psi", &b.psi[..]),
        ("u", &b.u[..]),
        ("v", &b.v[..]),
        ("r", &b.r[..]),
        ("thrust_lb", &b.thrust_lb[..]),
        ("thrust_ub", &b.thrust_ub[..]),
    ] {
        let _ = writeln!(s, "{k} = {}", list(v));
    }
    for o in &sc.objectives {
        let _ = writeln!(
            s,
            "\n[[objectives]]\nname = {:?}\nw1 = {:?}\nw2 = {:?}",
            o.name, o.w1, o.w2
        );
    }
    for e in &sc.obstacles {
        let _ = writeln!(
            s,
            "\n[[obstacles]]\ncenter = {}\nradii = {}",
            list(&e.center),
            list(&e.radii)
        );
    }
    s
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
                    let d = e.signed_distance(p[0], p[1]).0;
                    assert!(d >= sc.safe_clearance_m() + START_GOAL_FREE_M - 1e-12);
                }
            }
            let apart = (sc.start[0] - sc.goal[0]).hypot(sc.start[1] - sc.goal[1]);
            assert!(apart >= 0.5 * w.min(h));
        }
        // the scenario file reads back to the same scenario
        for seed in [0, 11, 26] {
            let sc = random_field(seed);
            let back = Scenario::from_toml_str(&scenario_toml(&sc), std::path::Path::new("<f>"))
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
