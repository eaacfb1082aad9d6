//! Figure files end to end: what is written, at which size, with which content, and the
//! errors for bad input.

use std::path::Path;

use model::{Ellipse, Scenario, Trajectory};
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
    sc.obstacles = vec![Ellipse::circle([30.0, 10.0], 3.0)];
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
