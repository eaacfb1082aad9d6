//! Benchmarks of the sim crate (results in `docs/BENCHMARKS.md`):
//!
//! - `sim/paper_60s_default_step`: 60 s of simulated time on `scenarios/paper.toml` at the
//!   default step (6000 plant steps of 0.01 s), with a turning, speed-varying thrust. The
//!   throughput is declared as 60 elements per iteration, so criterion's `elem/s` is
//!   simulated seconds per wall second (the real-time factor).
//! - `certify/1000_samples_{4,64}_obstacles`: [`sim::certify`] of a 1000-sample path
//!   against the paper's 4 obstacles and against an 8 × 8 grid of circles and ellipses.
//! - `certify/1000_samples_64_obstacles_{rot30,p4,p4_rot30,moving}`: the same grid path
//!   with the grid's ellipses rotated by 30°, made p = 4 superellipses (unrotated and
//!   rotated), or with every obstacle moving at 5 cm/s; and
//!   `certify/1000_samples_4_obstacles_{p4_rot30,moving}` for the paper's obstacles.
//!   Their clearance evaluation counts are printed (p > 2 evaluations cost more each: the
//!   model's distance search).
//!
//! `cargo bench -p sim --bench sim`

#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{BatchSize, Criterion, Throughput, criterion_group, criterion_main};
use model::{Obstacle, Plant, Scenario, Trajectory};
use sim::{CertifySettings, HullShape, SimAuv, SimSettings, certify};

/// Simulated duration of one iteration of the simulation benchmark, s.
const SIM_SECONDS: u64 = 60;

fn paper_scenario() -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenarios/paper.toml");
    Scenario::from_file(&path).expect("scenarios/paper.toml loads")
}

/// Thrust at time `t_s`: surge between 14 and 74 N (full ahead to slow), with sway and yaw
/// that turn the vehicle both ways, all within the paper's bounds [-53, 74] N.
fn thrust_at(t_s: f64) -> [f64; 3] {
    [
        44.0 + 30.0 * (0.1 * t_s).cos(),
        10.0 * (0.3 * t_s).sin(),
        20.0 * (0.5 * t_s).sin(),
    ]
}

fn sim_paper(c: &mut Criterion) {
    let sc = paper_scenario();
    let dt_s = SimSettings::from_spec(&sc.sim).dt_s;
    assert!(
        (dt_s - SimSettings::default().dt_s).abs() < 1e-15,
        "paper scenario runs at the default step"
    );
    let n_steps = (SIM_SECONDS as f64 / dt_s).round() as usize;

    // one run outside the timing: it must stay collision-free and finite
    let mut auv = SimAuv::from_scenario(&sc).unwrap();
    for k in 0..n_steps {
        auv.set_thrust(thrust_at(k as f64 * dt_s));
        auv.step().unwrap();
    }
    let x = auv.state();
    eprintln!(
        "sim/paper: {n_steps} steps of {dt_s} s, final state {x:?}, {} collision events",
        auv.world().collision_events().len()
    );
    assert!(x.iter().all(|v| v.is_finite()));

    let mut g = c.benchmark_group("sim");
    g.throughput(Throughput::Elements(SIM_SECONDS));
    g.sample_size(20);
    g.bench_function("paper_60s_default_step", |b| {
        b.iter_batched(
            || SimAuv::from_scenario(&sc).unwrap(),
            |mut auv| {
                for k in 0..n_steps {
                    auv.set_thrust(thrust_at(k as f64 * dt_s));
                    auv.step().unwrap();
                }
                black_box(auv.state())
            },
            BatchSize::LargeInput,
        )
    });
    g.finish();
}

/// An `n`-sample path over `tf_s` seconds along the curve `f(s) = (point, d point / ds)`,
/// `s ∈ [0, 1]`, at constant parameter rate, heading along the curve.
fn path_along(n: usize, tf_s: f64, f: impl Fn(f64) -> ([f64; 2], [f64; 2])) -> Trajectory {
    let mut tr = Trajectory::default();
    for k in 0..n {
        let s = k as f64 / (n - 1) as f64;
        let ([x, y], [dx, dy]) = f(s);
        tr.t_s.push(s * tf_s);
        tr.states
            .push([x, y, dy.atan2(dx), dx.hypot(dy) / tf_s, 0.0, 0.0]);
        tr.controls.push([0.0; 3]);
    }
    tr
}

/// Clear of the paper's obstacles: a 100 s cubic Bézier from (0, 0) to (25, 25) with
/// control points (18, 12) and (20, 12), passing between (17, 14) and (20, 20).
pub fn paper_clear_path(n: usize) -> Trajectory {
    let p = [[0.0, 0.0], [18.0, 12.0], [20.0, 12.0], [25.0, 25.0]];
    path_along(n, 100.0, |s| {
        let b = [
            (1.0 - s).powi(3),
            3.0 * s * (1.0 - s).powi(2),
            3.0 * s * s * (1.0 - s),
            s.powi(3),
        ];
        let db = [
            -3.0 * (1.0 - s).powi(2),
            3.0 * (1.0 - s) * (1.0 - 3.0 * s),
            3.0 * s * (2.0 - 3.0 * s),
            3.0 * s * s,
        ];
        let comb = |w: [f64; 4], i: usize| (0..4).map(|j| w[j] * p[j][i]).sum::<f64>();
        ([comb(b, 0), comb(b, 1)], [comb(db, 0), comb(db, 1)])
    })
}

/// Clear of [`grid_obstacles`]: a 100 s path along the lane `y = x + 1.85` between the
/// grid's diagonals, from x = 0 to x = 27, weaving ±0.4 m across it (6 periods), so it
/// passes every obstacle beside the lane at 0.1 to 0.5 m.
pub fn grid_clear_path(n: usize) -> Trajectory {
    weave(n, [0.0, 1.85], [27.0, 28.85], 0.4, 6.0)
}

/// Through obstacles: a 100 s path from (0, 0) to (25, 25) weaving ±4 m across the diagonal
/// (1.5 periods).
pub fn weaving_path(n: usize) -> Trajectory {
    weave(n, [0.0, 0.0], [25.0, 25.0], 4.0, 1.5)
}

/// A 100 s path from `a` to `b` weaving across the straight line with amplitude `amp_m` and
/// `periods` periods.
fn weave(n: usize, a: [f64; 2], b: [f64; 2], amp_m: f64, periods: f64) -> Trajectory {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len = d[0].hypot(d[1]);
    let nrm = [-d[1] / len, d[0] / len];
    let k_w = 2.0 * std::f64::consts::PI * periods;
    path_along(n, 100.0, |s| {
        let off = amp_m * (k_w * s).sin();
        let doff = amp_m * k_w * (k_w * s).cos();
        (
            [
                a[0] + s * d[0] + off * nrm[0],
                a[1] + s * d[1] + off * nrm[1],
            ],
            [d[0] + doff * nrm[0], d[1] + doff * nrm[1]],
        )
    })
}

/// 64 obstacles: an 8 × 8 grid over the 30 m square, circles (r 0.6 m) and ellipses
/// (0.9 × 0.4 m) alternating.
pub fn grid_obstacles() -> Vec<Obstacle> {
    let mut v = Vec::new();
    for i in 0..8 {
        for j in 0..8 {
            let c = [2.0 + 3.7 * i as f64, 2.0 + 3.7 * j as f64];
            if (i + j) % 2 == 0 {
                v.push(Obstacle::circle(c, 0.6));
            } else {
                v.push(Obstacle::ellipse(c, [0.9, 0.4]));
            }
        }
    }
    v
}

/// `obstacles` with every non-circle made a superellipse of exponent `p` rotated by
/// `rot_deg`.
fn reshaped(obstacles: &[Obstacle], p: u32, rot_deg: f64) -> Vec<Obstacle> {
    obstacles
        .iter()
        .map(|o| {
            if o.is_circle() {
                o.clone()
            } else {
                Obstacle {
                    p,
                    rotation_deg: rot_deg,
                    ..o.clone()
                }
            }
        })
        .collect()
}

/// `obstacles` each moving at 5 cm/s, in directions turning by 50° from one to the next.
fn moving(obstacles: &[Obstacle]) -> Vec<Obstacle> {
    obstacles
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let a = (50.0 * i as f64).to_radians();
            o.clone().moving([0.05 * a.cos(), 0.05 * a.sin()])
        })
        .collect()
}

fn certify_paths(c: &mut Criterion) {
    let sc = paper_scenario();
    let hull = HullShape::from_hull(&sc.hull);
    let settings = CertifySettings::default();
    let mut g = c.benchmark_group("certify");
    g.sample_size(30);
    let paper = sc.obstacles.clone();
    let grid = grid_obstacles();
    let cases = [
        (
            "1000_samples_4_obstacles",
            paper_clear_path(1000),
            &paper,
            true,
        ),
        (
            "1000_samples_64_obstacles",
            grid_clear_path(1000),
            &grid,
            true,
        ),
        (
            "1000_samples_4_obstacles_contact",
            weaving_path(1000),
            &paper,
            false,
        ),
        (
            "1000_samples_64_obstacles_contact",
            weaving_path(1000),
            &grid,
            false,
        ),
    ];
    let variants = [
        (
            "1000_samples_64_obstacles_rot30",
            grid_clear_path(1000),
            reshaped(&grid, 2, 30.0),
        ),
        (
            "1000_samples_64_obstacles_p4",
            grid_clear_path(1000),
            reshaped(&grid, 4, 0.0),
        ),
        (
            "1000_samples_64_obstacles_p4_rot30",
            grid_clear_path(1000),
            reshaped(&grid, 4, 30.0),
        ),
        (
            "1000_samples_64_obstacles_moving",
            grid_clear_path(1000),
            moving(&grid),
        ),
        (
            "1000_samples_4_obstacles_p4_rot30",
            paper_clear_path(1000),
            reshaped(&paper, 4, 30.0),
        ),
        (
            "1000_samples_4_obstacles_moving",
            paper_clear_path(1000),
            moving(&paper),
        ),
    ];
    let all = cases
        .iter()
        .map(|(name, tr, obstacles, clear)| (*name, tr, obstacles.as_slice(), Some(*clear)))
        .chain(
            variants
                .iter()
                .map(|(name, tr, obstacles)| (*name, tr, obstacles.as_slice(), None)),
        );
    for (name, tr, obstacles, clear) in all {
        let cert = certify(tr, &hull, obstacles, &settings).unwrap();
        eprintln!(
            "certify/{name}: clear {}, min clearance {:?}, first contact {:?}, \
             {} clearance evaluations",
            cert.is_clear(),
            cert.min_clearance,
            cert.first_contact,
            cert.n_clearance_eval
        );
        if let Some(clear) = clear {
            assert_eq!(cert.is_clear(), clear, "{name}");
        }
        g.bench_function(name, |b| {
            b.iter(|| black_box(certify(tr, &hull, obstacles, &settings).unwrap()))
        });
    }
    g.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(10))
}

criterion_group! {
    name = benches;
    config = config();
    targets = sim_paper, certify_paths
}
criterion_main!(benches);
