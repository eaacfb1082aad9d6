//! Figure files end to end: what is written, at which size, with which content, and the
//! errors for bad input.

use std::path::Path;

use model::{Obstacle, Scenario, Trajectory};
use plotters::style::RGBColor;

use super::style::{BOUND, CONVERGED, FAILED, HULL, OBSTACLE_FILL, WINNER, series_color};
use super::test_util::*;
use super::*;

fn hex(c: RGBColor) -> String {
    format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2)
}

fn read_svg(p: &Path) -> String {
    let s = std::fs::read_to_string(p).expect("SVG is UTF-8 text");
    assert!(s.starts_with("<svg"), "{}", &s[..s.len().min(80)]);
    assert!(s.trim_end().ends_with("</svg>"));
    s
}

fn assert_png(p: &Path, size: (u32, u32)) {
    let bytes = std::fs::read(p).expect("PNG written");
    assert_eq!(png_size(&bytes), Some(size), "{}", p.display());
}

fn polylines(svg: &str, c: RGBColor) -> usize {
    count_tags(svg, "polyline", "stroke", &hex(c))
}

#[test]
fn trajectory_figure_writes_both_files_with_every_element() {
    let dir = TempDir::new("traj");
    let sc = Scenario::paper();
    let a = curve(200, 20.0, 1.0, 40.0, 1.0);
    let b = curve(100, 15.0, 1.2, 30.0, 0.8);
    let planned = [
        Series {
            label: "min-time",
            traj: &a,
        },
        Series {
            label: "joint",
            traj: &b,
        },
    ];
    let tracked = [Series {
        label: "min-time run",
        traj: &b,
    }];
    let stem = dir.path().join("paper-traj");
    let paths = trajectory_figure(&stem, "Paper", &sc, &planned, &tracked, 4.0).expect("writes");
    assert_eq!(paths[0], dir.path().join("paper-traj.png"));
    assert_eq!(paths[1], dir.path().join("paper-traj.svg"));
    assert_eq!(
        dir.entries(),
        ["paper-traj.png", "paper-traj.svg"],
        "no temporaries left"
    );
    assert_png(&paths[0], (900, 900));
    let svg = read_svg(&paths[1]);
    assert!(svg.contains(r#"width="900" height="900""#));

    // planned[1]: one solid polyline plus its legend sample
    assert_eq!(polylines(&svg, series_color(1)), 2);
    // planned[0] (one polyline) + tracked[0] in the same colour, dashed (many pieces) + legends
    assert!(polylines(&svg, series_color(0)) > 10);
    // 4 obstacles filled
    assert_eq!(count_tags(&svg, "polygon", "fill", &hex(OBSTACLE_FILL)), 4);
    // hulls at t = 0, 4, 8, 12, 16, 20 s along planned[0], plus the legend sample
    assert_eq!(polylines(&svg, HULL), 6 + 1);
    let texts = svg_texts(&svg);
    for want in [
        "Paper",
        "x (m)",
        "y (m)",
        "min-time",
        "joint",
        "min-time run",
        "start",
        "goal",
        "obstacle",
        "hull every 4 s",
    ] {
        assert!(
            texts.iter().any(|t| t == want),
            "no text {want:?} in {texts:?}"
        );
    }
}

#[test]
fn trajectory_figure_has_equal_aspect() {
    let dir = TempDir::new("aspect");
    let mut sc = Scenario::paper();
    sc.bounds.x = [0.0, 60.0];
    sc.bounds.y = [0.0, 20.0];
    sc.obstacles = vec![Obstacle::circle([30.0, 10.0], 3.0)];
    let a = curve(50, 10.0, 0.9, 10.0, 1.0);
    let planned = [Series {
        label: "a",
        traj: &a,
    }];
    let [_, svg_path] =
        trajectory_figure(&dir.path().join("wide"), "", &sc, &planned, &[], 0.0).expect("writes");
    let svg = read_svg(&svg_path);
    // the area rectangle is the largest unfilled black rect
    let area = svg_tags(&svg, "rect")
        .into_iter()
        .filter(|t| attr(t, "fill") == Some("none") && attr(t, "stroke") == Some("#000000"))
        .max_by(|p, q| num(p, "width").total_cmp(&num(q, "width")))
        .expect("area rectangle drawn");
    let ratio = num(&area, "width") / num(&area, "height");
    assert!((ratio - 3.0).abs() < 0.03, "60 m × 20 m drawn as {ratio}:1");
    // the circle is as wide as it is tall
    let circle = svg_tags(&svg, "polygon")
        .into_iter()
        .find(|t| attr(t, "fill") == Some(hex(OBSTACLE_FILL).as_str()))
        .expect("obstacle drawn");
    let pts: Vec<(f64, f64)> = attr(&circle, "points")
        .unwrap_or("")
        .split_whitespace()
        .filter_map(|p| {
            let (x, y) = p.split_once(',')?;
            Some((x.parse().ok()?, y.parse().ok()?))
        })
        .collect();
    let span = |f: fn(&(f64, f64)) -> f64| {
        let v: Vec<f64> = pts.iter().map(f).collect();
        v.iter().cloned().fold(f64::MIN, f64::max) - v.iter().cloned().fold(f64::MAX, f64::min)
    };
    let (wx, wy) = (span(|p| p.0), span(|p| p.1));
    assert!(
        wx > 20.0 && (wx - wy).abs() <= 2.0,
        "circle drawn {wx} × {wy} px"
    );
    // hull_every_s = 0: no hull outlines
    assert_eq!(polylines(&svg, HULL), 0);
}

#[test]
fn hull_outlines_follow_hull_every_s() {
    let dir = TempDir::new("hulls");
    let sc = Scenario::paper();
    let a = curve(100, 10.0, 1.0, 10.0, 1.0);
    let planned = [Series {
        label: "a",
        traj: &a,
    }];
    for (every_s, n) in [(2.5, 5), (3.0, 4), (10.0, 2), (20.0, 1)] {
        let [_, svg] = trajectory_figure(&dir.path().join("h"), "", &sc, &planned, &[], every_s)
            .expect("writes");
        let svg = read_svg(&svg);
        assert_eq!(polylines(&svg, HULL), n + 1, "every {every_s} s over 10 s");
    }
    // a point hull draws none
    let mut point = sc.clone();
    point.hull = model::Hull::POINT;
    let [_, svg] =
        trajectory_figure(&dir.path().join("p"), "", &point, &planned, &[], 1.0).expect("writes");
    assert_eq!(polylines(&read_svg(&svg), HULL), 0);
}

/// Three starts of a portfolio: two converged (`linear`, `spline`), one failed (`class-3`).
fn three_starts<'a>(trajs: &'a [Trajectory; 3]) -> [StartPath<'a>; 3] {
    [
        StartPath {
            label: "linear",
            traj: &trajs[0],
            success: true,
        },
        StartPath {
            label: "spline",
            traj: &trajs[1],
            success: true,
        },
        StartPath {
            label: "class-3",
            traj: &trajs[2],
            success: false,
        },
    ]
}

fn three_curves() -> [Trajectory; 3] {
    [
        curve(200, 20.0, 1.0, 40.0, 1.0),
        curve(150, 18.0, 1.2, 30.0, 0.8),
        curve(150, 18.0, 0.8, 30.0, 0.8),
    ]
}

#[test]
fn starts_figure_writes_both_files_with_one_legend_entry_per_kind() {
    let dir = TempDir::new("starts");
    let sc = Scenario::paper();
    let trajs = three_curves();
    let starts = three_starts(&trajs);
    let stem = dir.path().join("starts");
    let paths = starts_figure(&stem, "Portfolio", &sc, &starts, Some(1)).expect("writes");
    assert_eq!(paths[0], dir.path().join("starts.png"));
    assert_eq!(paths[1], dir.path().join("starts.svg"));
    assert_eq!(
        dir.entries(),
        ["starts.png", "starts.svg"],
        "no temporaries left"
    );
    for p in &paths {
        let len = std::fs::metadata(p).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{} is empty", p.display());
    }
    assert_png(&paths[0], (900, 900));
    let svg = read_svg(&paths[1]);
    assert!(svg.contains(r#"width="900" height="900""#));
    // the winner: one thick line plus its legend sample
    assert_eq!(polylines(&svg, WINNER), 2);
    // both converged starts (the winner too, underneath) plus one legend sample
    assert_eq!(polylines(&svg, CONVERGED), 2 + 1);
    // the failed start is dashed: many pieces
    assert!(polylines(&svg, FAILED) > 10);
    assert_eq!(count_tags(&svg, "polygon", "fill", &hex(OBSTACLE_FILL)), 4);
    let texts = svg_texts(&svg);
    for want in [
        "Portfolio",
        "x (m)",
        "y (m)",
        "area",
        "obstacle",
        "start",
        "goal",
        "winner: spline",
        "converged starts",
        "failed starts",
    ] {
        assert_eq!(
            texts.iter().filter(|t| *t == want).count(),
            1,
            "text {want:?} once in {texts:?}"
        );
    }
    for label in ["linear", "spline", "class-3"] {
        assert!(
            !texts.iter().any(|t| t == label),
            "no legend entry per start: {texts:?}"
        );
    }
}

#[test]
fn starts_figure_legend_does_not_grow_with_the_starts() {
    let dir = TempDir::new("starts64");
    let sc = Scenario::paper();
    let trajs: Vec<Trajectory> = (0..64)
        .map(|k| curve(40, 10.0, 0.5 + 0.02 * k as f64, 10.0, 1.0))
        .collect();
    let labels: Vec<String> = (0..64).map(|k| format!("class-{k}")).collect();
    let starts: Vec<StartPath<'_>> = trajs
        .iter()
        .zip(&labels)
        .map(|(traj, label)| StartPath {
            label,
            traj,
            success: false,
        })
        .collect();
    let [_, svg] = starts_figure(&dir.path().join("f"), "", &sc, &starts, None).expect("writes");
    let svg = read_svg(&svg);
    let texts = svg_texts(&svg);
    assert_eq!(texts.iter().filter(|t| *t == "failed starts").count(), 1);
    assert!(
        !texts
            .iter()
            .any(|t| t.starts_with("winner") || t.starts_with("class-") || t == "converged starts"),
        "{texts:?}"
    );
    assert_eq!(polylines(&svg, WINNER), 0);
    assert_eq!(polylines(&svg, CONVERGED), 0);
}

#[test]
fn starts_figure_rejects_bad_input_and_writes_nothing() {
    let dir = TempDir::new("starts-bad");
    let sc = Scenario::paper();
    let stem = dir.path().join("f");
    let trajs = three_curves();
    let starts = three_starts(&trajs);
    let e = invalid_reason(starts_figure(&stem, "", &sc, &starts, Some(3)));
    assert!(e.contains("winner") && e.contains("out of range"), "{e}");
    assert!(
        e.contains(&dir.path().join("f.png").display().to_string()),
        "{e}"
    );
    let e = invalid_reason(starts_figure(&stem, "", &sc, &starts, Some(usize::MAX)));
    assert!(e.contains("winner"), "{e}");
    let e = invalid_reason(starts_figure(&stem, "", &sc, &starts, Some(2)));
    assert!(
        e.contains("winner") && e.contains(r#"starts[2] ("class-3") did not succeed"#),
        "{e}"
    );
    let e = invalid_reason(starts_figure(&stem, "", &sc, &[], None));
    assert!(e.contains("starts") && e.contains("no starts"), "{e}");
    let mut bad = trajs[1].clone();
    bad.states[5][0] = f64::NAN;
    let mut with_bad = starts;
    with_bad[1].traj = &bad;
    let e = invalid_reason(starts_figure(&stem, "", &sc, &with_bad, Some(0)));
    assert!(
        e.contains(r#"starts[1] ("spline")"#) && e.contains("non-finite value at sample 5"),
        "{e}"
    );
    let mut sc_bad = sc.clone();
    sc_bad.obstacles[0].radii[1] = 0.0;
    let e = invalid_reason(starts_figure(&stem, "", &sc_bad, &starts, Some(0)));
    assert!(e.contains("obstacles[0].radii"), "{e}");
    let missing = dir.path().join("no/such/dir/f");
    let e = starts_figure(&missing, "", &sc, &starts, Some(0)).expect_err("no directory");
    assert!(matches!(e, PlotError::Io { .. }), "{e:?}");
    assert!(dir.entries().is_empty(), "{:?}", dir.entries());
}

#[test]
fn thrust_figure_has_three_panels_with_bounds() {
    let dir = TempDir::new("thrust");
    let a = curve(80, 20.0, 1.0, 40.0, 1.0);
    let b = curve(60, 12.0, 1.0, 20.0, 1.0);
    let series = [
        Series {
            label: "min-time",
            traj: &a,
        },
        Series {
            label: "joint",
            traj: &b,
        },
    ];
    let paths = thrust_figure(
        &dir.path().join("thrust"),
        "Thrust",
        &series,
        [-53.0, -53.0, -53.0],
        [74.0, 74.0, 74.0],
    )
    .expect("writes");
    assert_png(&paths[0], (900, 700));
    let svg = read_svg(&paths[1]);
    // each series: one line per panel plus one legend sample
    assert_eq!(polylines(&svg, series_color(0)), 3 + 1);
    assert_eq!(polylines(&svg, series_color(1)), 3 + 1);
    // two dashed bound lines per panel: six distinct heights (plus the legend sample)
    let mut ys: Vec<String> = svg_tags(&svg, "polyline")
        .into_iter()
        .filter(|t| attr(t, "stroke") == Some(hex(BOUND).as_str()))
        .filter_map(|t| {
            let pts = attr(&t, "points")?.split_whitespace().collect::<Vec<_>>();
            let y0 = pts.first()?.split_once(',')?.1.to_string();
            pts.iter()
                .all(|p| p.split_once(',').map(|q| q.1) == Some(y0.as_str()))
                .then_some(y0)
        })
        .collect();
    ys.sort();
    ys.dedup();
    assert_eq!(ys.len(), 6 + 1, "bound heights {ys:?}");
    let texts = svg_texts(&svg);
    for want in [
        "Thrust",
        "Tu (N)",
        "Tv (N)",
        "Tr (N·m)",
        "bounds",
        "min-time",
        "joint",
    ] {
        assert!(texts.iter().any(|t| t == want), "no text {want:?}");
    }
    assert_eq!(texts.iter().filter(|t| *t == "t (s)").count(), 1);
}

#[test]
fn velocity_figure_has_three_panels() {
    let dir = TempDir::new("vel");
    let a = curve(80, 20.0, 1.0, 40.0, 1.0);
    let series = [
        Series {
            label: "plan",
            traj: &a,
        },
        Series {
            label: "",
            traj: &a,
        },
    ];
    let paths = velocity_figure(&dir.path().join("vel.v1"), "Velocities", &series).expect("writes");
    assert_eq!(paths[0], dir.path().join("vel.v1.png"));
    assert_png(&paths[0], (900, 700));
    let svg = read_svg(&paths[1]);
    assert_eq!(polylines(&svg, series_color(0)), 3 + 1);
    // an unlabelled series has no legend entry
    assert_eq!(polylines(&svg, series_color(1)), 3);
    let texts = svg_texts(&svg);
    for want in ["u (m/s)", "v (m/s)", "r (rad/s)", "t (s)", "plan"] {
        assert!(texts.iter().any(|t| t == want), "no text {want:?}");
    }
    assert!(
        !texts.iter().any(|t| t.contains('N')),
        "no thrust axes here: {texts:?}"
    );
}

#[test]
fn bar_heights_are_proportional_to_the_values() {
    let dir = TempDir::new("bars");
    let bars = [
        Bar {
            label: "paper",
            value: 10.0,
        },
        Bar {
            label: "narrow",
            value: 20.0,
        },
        Bar {
            label: "maze",
            value: 40.0,
        },
    ];
    let paths = bar_figure(
        &dir.path().join("avg"),
        "Average thrust",
        "average thrust (N)",
        &bars,
    )
    .expect("writes");
    assert_png(&paths[0], (900, 700));
    let svg = read_svg(&paths[1]);
    let heights: Vec<f64> = (0..3)
        .map(|k| {
            let tags: Vec<_> = svg_tags(&svg, "rect")
                .into_iter()
                .filter(|t| attr(t, "fill") == Some(hex(series_color(k)).as_str()))
                .collect();
            assert_eq!(tags.len(), 1, "one bar in colour {k}");
            num(&tags[0], "height")
        })
        .collect();
    assert!(heights[0] > 50.0, "{heights:?}");
    assert!((heights[1] / heights[0] - 2.0).abs() < 0.03, "{heights:?}");
    assert!((heights[2] / heights[0] - 4.0).abs() < 0.03, "{heights:?}");
    let texts = svg_texts(&svg);
    for want in [
        "paper",
        "narrow",
        "maze",
        "10.00",
        "20.00",
        "40.00",
        "average thrust (N)",
    ] {
        assert!(
            texts.iter().any(|t| t == want),
            "no text {want:?} in {texts:?}"
        );
    }
}

fn invalid_reason(r: Result<[std::path::PathBuf; 2], PlotError>) -> String {
    match r {
        Err(e @ PlotError::InvalidInput { .. }) => e.to_string(),
        other => panic!("expected InvalidInput, got {other:?}"),
    }
}

#[test]
fn empty_series_are_rejected_and_nothing_is_written() {
    let dir = TempDir::new("empty");
    let sc = Scenario::paper();
    let stem = dir.path().join("f");
    let none: [Series; 0] = [];
    let e = invalid_reason(trajectory_figure(&stem, "", &sc, &none, &none, 1.0));
    assert!(e.contains("no planned or tracked series"), "{e}");
    assert!(
        e.contains(&dir.path().join("f.png").display().to_string()),
        "{e}"
    );
    let e = invalid_reason(thrust_figure(&stem, "", &none, [-1.0; 3], [1.0; 3]));
    assert!(e.contains("no series"), "{e}");
    let e = invalid_reason(velocity_figure(&stem, "", &none));
    assert!(e.contains("no series"), "{e}");
    let e = invalid_reason(bar_figure(&stem, "", "y", &[]));
    assert!(e.contains("no bars"), "{e}");
    // a series whose trajectory has no samples
    let empty = Trajectory::default();
    let s = [Series {
        label: "void",
        traj: &empty,
    }];
    let e = invalid_reason(trajectory_figure(&stem, "", &sc, &s, &none, 1.0));
    assert!(
        e.contains(r#"planned[0] ("void")"#) && e.contains("no samples"),
        "{e}"
    );
    let e = invalid_reason(velocity_figure(&stem, "", &s));
    assert!(e.contains(r#"series[0] ("void")"#), "{e}");
    assert!(dir.entries().is_empty(), "{:?}", dir.entries());
}

#[test]
fn non_finite_input_is_rejected() {
    let dir = TempDir::new("nan");
    let sc = Scenario::paper();
    let stem = dir.path().join("f");
    let good = curve(20, 5.0, 1.0, 10.0, 1.0);
    let mut bad = good.clone();
    bad.states[7][1] = f64::NAN;
    let g = [Series {
        label: "good",
        traj: &good,
    }];
    let b = [Series {
        label: "bad",
        traj: &bad,
    }];
    let e = invalid_reason(trajectory_figure(&stem, "", &sc, &g, &b, 1.0));
    assert!(
        e.contains(r#"tracked[0] ("bad")"#) && e.contains("non-finite value at sample 7"),
        "{e}"
    );
    let e = invalid_reason(velocity_figure(&stem, "", &b));
    assert!(e.contains("non-finite"), "{e}");
    let mut bad_u = good.clone();
    bad_u.controls[3][2] = f64::INFINITY;
    let bu = [Series {
        label: "u",
        traj: &bad_u,
    }];
    let e = invalid_reason(thrust_figure(&stem, "", &bu, [-1.0; 3], [1.0; 3]));
    assert!(e.contains("non-finite value at sample 3"), "{e}");
    let e = invalid_reason(thrust_figure(
        &stem,
        "",
        &g,
        [-1.0, f64::NAN, -1.0],
        [1.0; 3],
    ));
    assert!(e.contains("lb_n[1]"), "{e}");
    let e = invalid_reason(thrust_figure(&stem, "", &g, [-1.0; 3], [1.0, 1.0, -2.0]));
    assert!(e.contains("lb_n[2]") && e.contains("exceeds"), "{e}");
    let e = invalid_reason(bar_figure(
        &stem,
        "",
        "y",
        &[Bar {
            label: "x",
            value: f64::NAN,
        }],
    ));
    assert!(e.contains(r#"bars[0] ("x").value"#), "{e}");
    let e = invalid_reason(trajectory_figure(&stem, "", &sc, &g, &[], f64::NAN));
    assert!(e.contains("hull_every_s"), "{e}");
    let e = invalid_reason(trajectory_figure(&stem, "", &sc, &g, &[], -1.0));
    assert!(e.contains("hull_every_s"), "{e}");
    let mut sc_bad = sc.clone();
    sc_bad.obstacles[2].radii[0] = f64::NAN;
    let e = invalid_reason(trajectory_figure(&stem, "", &sc_bad, &g, &[], 1.0));
    assert!(e.contains("obstacles[2].radii[0]"), "{e}");
    let mut sc_bad = sc.clone();
    sc_bad.bounds.y = [5.0, 5.0];
    let e = invalid_reason(trajectory_figure(&stem, "", &sc_bad, &g, &[], 1.0));
    assert!(e.contains("bounds.y"), "{e}");
    // times that do not increase
    let mut back = good.clone();
    back.t_s[4] = back.t_s[3];
    let e = invalid_reason(velocity_figure(
        &stem,
        "",
        &[Series {
            label: "t",
            traj: &back,
        }],
    ));
    assert!(e.contains("time not increasing"), "{e}");
    // too many hull outlines
    let e = invalid_reason(trajectory_figure(&stem, "", &sc, &g, &[], 1e-4));
    assert!(e.contains("hull outlines"), "{e}");
    assert!(dir.entries().is_empty(), "{:?}", dir.entries());
}

#[test]
fn missing_directory_is_an_error_naming_the_path() {
    let dir = TempDir::new("missing");
    let stem = dir.path().join("no/such/dir/fig");
    let sample = Sample {
        label: "a",
        values: &[1.0, 2.0],
    };
    let a = curve(20, 5.0, 1.0, 10.0, 1.0);
    let s = [Series {
        label: "a",
        traj: &a,
    }];
    for r in [
        velocity_figure(&stem, "", &s),
        thrust_figure(&stem, "", &s, [-1.0; 3], [1.0; 3]),
        trajectory_figure(&stem, "", &Scenario::paper(), &s, &[], 1.0),
        bar_figure(
            &stem,
            "",
            "y",
            &[Bar {
                label: "a",
                value: 1.0,
            }],
        ),
        cdf_figure(&stem, "", "x", &[sample], true),
        histogram_figure(&stem, "", "x", &[sample], 5),
    ] {
        let e = r.expect_err("the directory does not exist");
        assert!(matches!(e, PlotError::Io { .. }), "{e:?}");
        let msg = e.to_string();
        assert!(msg.contains(&stem.display().to_string()), "{msg}");
        assert!(e.file().starts_with(dir.path().join("no/such/dir")));
    }
    assert!(dir.entries().is_empty());
}

#[test]
fn a_file_in_place_of_the_directory_is_an_error() {
    let dir = TempDir::new("notdir");
    std::fs::write(dir.path().join("plain"), b"x").expect("write");
    let a = curve(20, 5.0, 1.0, 10.0, 1.0);
    let s = [Series {
        label: "a",
        traj: &a,
    }];
    let e = velocity_figure(&dir.path().join("plain/fig"), "", &s).expect_err("not a dir");
    assert!(e.to_string().contains("plain"), "{e}");
    assert_eq!(dir.entries(), ["plain"]);
}

#[test]
fn a_failed_call_leaves_earlier_files_untouched() {
    let dir = TempDir::new("keep");
    let stem = dir.path().join("v");
    let a = curve(20, 5.0, 1.0, 10.0, 1.0);
    let paths = velocity_figure(
        &stem,
        "",
        &[Series {
            label: "a",
            traj: &a,
        }],
    )
    .expect("writes");
    let before = (std::fs::read(&paths[0]).ok(), std::fs::read(&paths[1]).ok());
    let mut bad = a.clone();
    bad.t_s[2] = f64::NAN;
    assert!(
        velocity_figure(
            &stem,
            "",
            &[Series {
                label: "b",
                traj: &bad
            }]
        )
        .is_err()
    );
    let after = (std::fs::read(&paths[0]).ok(), std::fs::read(&paths[1]).ok());
    assert!(before.0.is_some() && before == after);
    assert_eq!(dir.entries(), ["v.png", "v.svg"]);
}

#[test]
fn stem_extensions_and_names() {
    let dir = TempDir::new("stem");
    let a = curve(20, 5.0, 1.0, 10.0, 1.0);
    let s = [Series {
        label: "a",
        traj: &a,
    }];
    let paths = velocity_figure(&dir.path().join("fig.svg"), "", &s).expect("writes");
    assert_eq!(paths[0], dir.path().join("fig.png"));
    assert_eq!(paths[1], dir.path().join("fig.svg"));
    let e = invalid_reason(velocity_figure(Path::new(""), "", &s));
    assert!(e.contains("does not name a file"), "{e}");
    let e = invalid_reason(velocity_figure(&dir.path().join(".."), "", &s));
    assert!(e.contains("does not name a file"), "{e}");
}

/// The pixel position of the tick label `text`: (x, y) of its anchor, which is the tick.
fn tick_at(svg: &str, text: &str) -> (f64, f64) {
    let hits: Vec<(f64, f64)> = svg_text_positions(svg)
        .into_iter()
        .filter(|t| t.0 == text)
        .map(|t| (t.1, t.2))
        .collect();
    assert_eq!(hits.len(), 1, "one tick label {text:?}");
    hits[0]
}

/// The points of the longest polyline in colour `c` (a data curve, not its legend mark).
fn longest_polyline(svg: &str, c: RGBColor) -> Vec<(f64, f64)> {
    svg_tags(svg, "polyline")
        .into_iter()
        .filter(|t| attr(t, "stroke") == Some(hex(c).as_str()))
        .map(|t| points(&t))
        .max_by_key(Vec::len)
        .unwrap_or_default()
}

/// The vertical pieces of a step curve: (x, y before, y after) of each rise.
fn rises(line: &[(f64, f64)]) -> Vec<(f64, f64, f64)> {
    line.windows(2)
        .filter(|w| (w[0].0 - w[1].0).abs() < 0.5 && (w[0].1 - w[1].1).abs() > 0.5)
        .map(|w| (w[0].0, w[0].1, w[1].1))
        .collect()
}

fn assert_near(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= 1.0,
        "{what}: {got} px, want {want} px"
    );
}

#[test]
fn cdf_figure_writes_both_files_with_a_legend_of_counts() {
    let dir = TempDir::new("cdf");
    let s = [
        Sample {
            label: "min-time",
            values: &[0.4, 0.1, 0.2, 0.9],
        },
        Sample {
            label: "joint",
            values: &[0.3, 0.5, 0.3],
        },
        Sample {
            label: "none",
            values: &[],
        },
    ];
    let stem = dir.path().join("solve-cdf");
    let paths = cdf_figure(&stem, "Solve time", "solve time (s)", &s, false).expect("writes");
    assert_eq!(paths[0], dir.path().join("solve-cdf.png"));
    assert_eq!(paths[1], dir.path().join("solve-cdf.svg"));
    assert_eq!(
        dir.entries(),
        ["solve-cdf.png", "solve-cdf.svg"],
        "no temporaries left"
    );
    assert_png(&paths[0], (900, 700));
    let svg = read_svg(&paths[1]);
    assert!(svg.contains(r#"width="900" height="700""#));
    // each non-empty sample: its curve and its legend mark; the empty one the mark only
    assert_eq!(polylines(&svg, series_color(0)), 2);
    assert_eq!(polylines(&svg, series_color(1)), 2);
    assert_eq!(polylines(&svg, series_color(2)), 1);
    let texts = svg_texts(&svg);
    for want in [
        "Solve time",
        "solve time (s)",
        "fraction of values ≤ x",
        "min-time (n = 4)",
        "joint (n = 3)",
        "none (n = 0)",
        "0.0",
        "1.0",
    ] {
        assert_eq!(
            texts.iter().filter(|t| *t == want).count(),
            1,
            "text {want:?} once in {texts:?}"
        );
    }
}

#[test]
fn cdf_steps_rise_at_the_values_by_their_share() {
    let dir = TempDir::new("cdf-steps");
    let s = [Sample {
        label: "a",
        values: &[8.0, 4.0, 2.0, 4.0],
    }];
    let [_, svg] = cdf_figure(&dir.path().join("c"), "", "x (m)", &s, false).expect("writes");
    let svg = read_svg(&svg);
    let line = longest_polyline(&svg, series_color(0));
    let (_, y0) = tick_at(&svg, "0.0");
    let (_, y1) = tick_at(&svg, "1.0");
    let level = |f: f64| y0 + f * (y1 - y0);
    // flat at 0 from the left edge, at 1 to the right edge
    let (first, last) = (line[0], line[line.len() - 1]);
    assert_near(first.1, y0, "start level");
    assert_near(last.1, y1, "end level");
    assert!(
        last.0 > tick_at(&svg, "8").0 + 10.0,
        "runs on past the maximum"
    );
    // the first rise is at the minimum, 2 m; 4 m occurs twice
    let r = rises(&line);
    assert_eq!(r.len(), 3, "{line:?}");
    for ((x, from, to), (at, f0, f1)) in
        r.into_iter()
            .zip([("2", 0.0, 0.25), ("4", 0.25, 0.75), ("8", 0.75, 1.0)])
    {
        assert_near(x, tick_at(&svg, at).0, &format!("rise at {at} m"));
        assert_near(from, level(f0), &format!("level before {at} m"));
        assert_near(to, level(f1), &format!("level after {at} m"));
    }
}

#[test]
fn cdf_on_a_log_axis_spaces_decades_evenly() {
    let dir = TempDir::new("cdf-log");
    let s = [Sample {
        label: "t",
        values: &[1000.0, 1.0, 10.0, 100.0],
    }];
    let [_, svg] = cdf_figure(&dir.path().join("c"), "", "t (ms)", &s, true).expect("writes");
    let svg = read_svg(&svg);
    let r = rises(&longest_polyline(&svg, series_color(0)));
    let xs: Vec<f64> = r.iter().map(|q| q.0).collect();
    assert_eq!(xs.len(), 4, "{r:?}");
    for (x, at) in xs.iter().zip(["1", "10", "100", "1000"]) {
        assert_near(*x, tick_at(&svg, at).0, &format!("rise at {at} ms"));
    }
    let gap = xs[1] - xs[0];
    assert!(gap > 100.0, "{xs:?}");
    assert_near(xs[2] - xs[1], gap, "second decade");
    assert_near(xs[3] - xs[2], gap, "third decade");
}

/// The bars of a histogram in colour `c`, left to right, without the legend mark (14 px
/// wide): `(x, y, width, height)` px.
fn bars_of(svg: &str, c: RGBColor) -> Vec<[f64; 4]> {
    let mut v: Vec<[f64; 4]> = svg_tags(svg, "rect")
        .into_iter()
        .filter(|t| attr(t, "fill") == Some(hex(c).as_str()))
        .map(|t| {
            [
                num(&t, "x"),
                num(&t, "y"),
                num(&t, "width"),
                num(&t, "height"),
            ]
        })
        .filter(|r| r[2] > 20.0)
        .collect();
    v.sort_by(|a, b| a[0].total_cmp(&b[0]));
    v
}

#[test]
fn histogram_bars_are_as_tall_as_their_counts() {
    let dir = TempDir::new("hist");
    let s = [
        Sample {
            label: "min-time",
            values: &[0.0, 1.0, 1.0, 2.0, 2.0, 2.0, 3.0, 3.0, 3.0, 3.0],
        },
        Sample {
            label: "none",
            values: &[],
        },
        Sample {
            label: "joint",
            values: &[3.0],
        },
    ];
    let paths =
        histogram_figure(&dir.path().join("h"), "Cases", "solve time (s)", &s, 4).expect("writes");
    assert_eq!(dir.entries(), ["h.png", "h.svg"]);
    assert_png(&paths[0], (900, 700));
    let svg = read_svg(&paths[1]);
    let a = bars_of(&svg, series_color(0));
    assert_eq!(a.len(), 4, "one bar per bin: {a:?}");
    // bins [0, 0.75), [0.75, 1.5), [1.5, 2.25), [2.25, 3]: 1, 2, 3 and 4 cases
    let (_, zero) = tick_at(&svg, "0");
    for (bar, n) in a.iter().zip([1, 2, 3, 4]) {
        assert_near(bar[1] + bar[3], zero, "bar foot");
        assert_near(
            bar[1],
            tick_at(&svg, &n.to_string()).1,
            &format!("top of {n}"),
        );
    }
    // the single joint case is in the last bin, right beside min-time's bar
    let b = bars_of(&svg, series_color(2));
    assert_eq!(b.len(), 1, "{b:?}");
    assert_near(b[0][0], a[3][0] + a[3][2], "side by side");
    assert_near(b[0][1], tick_at(&svg, "1").1, "top of 1");
    assert!(
        bars_of(&svg, series_color(1)).is_empty(),
        "nothing drawn of none"
    );
    let texts = svg_texts(&svg);
    for want in [
        "Cases",
        "solve time (s)",
        "cases",
        "min-time (n = 10)",
        "none (n = 0)",
        "joint (n = 1)",
    ] {
        assert!(
            texts.iter().any(|t| t == want),
            "no text {want:?} in {texts:?}"
        );
    }
}

#[test]
fn histogram_of_equal_values_draws_one_bar_on_them() {
    let dir = TempDir::new("hist-flat");
    let s = [Sample {
        label: "a",
        values: &[5.0; 3],
    }];
    let [_, svg] = histogram_figure(&dir.path().join("h"), "", "x (m)", &s, 10).expect("writes");
    let svg = read_svg(&svg);
    let a = bars_of(&svg, series_color(0));
    assert_eq!(a.len(), 1, "{a:?}");
    assert_near(
        a[0][0] + 0.5 * a[0][2],
        tick_at(&svg, "5.0").0,
        "bar centre",
    );
    assert_near(a[0][1], tick_at(&svg, "3").1, "top of 3");
}

#[test]
fn distribution_figures_reject_bad_input_naming_the_field() {
    let dir = TempDir::new("dist-bad");
    let stem = dir.path().join("f");
    let ok = [0.5, 1.0, 2.0];
    let good = |values| Sample { label: "a", values };
    type Figure = fn(&Path, &[Sample<'_>]) -> Result<[std::path::PathBuf; 2], PlotError>;
    let cdf: Figure = |p, s| cdf_figure(p, "", "x", s, false);
    let hist: Figure = |p, s| histogram_figure(p, "", "x", s, 10);
    for (name, fig) in [("cdf", cdf), ("histogram", hist)] {
        let e = invalid_reason(fig(&stem, &[]));
        assert!(e.contains("samples: no samples"), "{name}: {e}");
        assert!(
            e.contains(&dir.path().join("f.png").display().to_string()),
            "{e}"
        );
        let nine = [good(&ok); 9];
        let e = invalid_reason(fig(&stem, &nine));
        assert!(e.contains("9 samples, at most 8"), "{name}: {e}");
        assert_eq!(MAX_SAMPLES, 8);
        let e = invalid_reason(fig(&stem, &[good(&[]), good(&[])]));
        assert!(e.contains("every sample is empty"), "{name}: {e}");
        let bad = [0.1, 0.2, 0.3, 0.4, f64::NAN];
        let joint = Sample {
            label: "joint",
            values: &bad,
        };
        let e = invalid_reason(fig(&stem, &[good(&ok), joint]));
        assert!(
            e.contains(r#"samples[1] ("joint").values[4]: must be finite, got NaN"#),
            "{name}: {e}"
        );
        let e = invalid_reason(fig(&stem, &[good(&[f64::NEG_INFINITY])]));
        assert!(e.contains(r#"samples[0] ("a").values[0]"#), "{name}: {e}");
        let e = invalid_reason(fig(Path::new(""), &[good(&ok)]));
        assert!(e.contains("does not name a file"), "{name}: {e}");
        let e = invalid_reason(fig(&stem, &[good(&[-1.7e308, 1.7e308])]));
        assert!(
            e.contains("samples: the values are too large"),
            "{name}: {e}"
        );
        // zero and negative values are fine on a linear axis
        fig(&dir.path().join(name), &[good(&[-1.0, 0.0, 2.0])]).expect("linear axis");
    }
    let e = invalid_reason(cdf_figure(&stem, "", "x", &[good(&[1.0, 2.0, 0.0])], true));
    assert!(
        e.contains(r#"samples[0] ("a").values[2]: must be > 0 on a log x axis, got 0"#),
        "{e}"
    );
    let e = invalid_reason(cdf_figure(&stem, "", "x", &[good(&[-3.0])], true));
    assert!(e.contains(r#"samples[0] ("a").values[0]"#), "{e}");
    for bins in [0, MAX_BINS + 1] {
        let e = invalid_reason(histogram_figure(&stem, "", "x", &[good(&ok)], bins));
        assert!(
            e.contains("bins") && e.contains("need 1 to 200"),
            "{bins}: {e}"
        );
    }
    // nothing of the failed calls was written
    assert_eq!(
        dir.entries(),
        ["cdf.png", "cdf.svg", "histogram.png", "histogram.svg"]
    );
    histogram_figure(&stem, "", "x", &[good(&ok)], MAX_BINS).expect("200 bins draw");
}
