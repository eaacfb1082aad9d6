//! The viewer's plots: the plane (bounds, obstacles, paths, hull outlines, the replanning
//! loop's trajectories flown by the slider time, the vehicle at the slider time) and thrust, velocities and clearance against time with a cursor.

use egui::{Color32, Id};
use egui_plot::{Corner, HLine, Legend, Line, LineStyle, Plot, PlotPoints, Points, Polygon, VLine};
use model::{Hull, Scenario, State};
use tracker::Mode;

use crate::viewer_state::{Series, ViewerState, hull_outline, shape_outline};

const PLANNED: Color32 = Color32::from_rgb(70, 140, 230);
const OPEN_LOOP: Color32 = Color32::from_rgb(240, 150, 40);
const PD: Color32 = Color32::from_rgb(90, 190, 100);
const REPLAN: Color32 = Color32::from_rgb(40, 170, 190);
const OBSTACLE: Color32 = Color32::from_rgb(200, 70, 60);
const BOUNDS: Color32 = Color32::from_gray(150);
const OUTLINE: Color32 = Color32::from_gray(120);
const CURSOR: Color32 = Color32::from_rgb(220, 60, 200);
const CHANNELS: [Color32; 3] = [
    Color32::from_rgb(70, 140, 230),
    Color32::from_rgb(240, 150, 40),
    Color32::from_rgb(90, 190, 100),
];

/// Hull outlines drawn along the planned path.
const N_OUTLINES: usize = 16;

fn mode_color(mode: Mode) -> Color32 {
    match mode {
        Mode::OpenLoop => OPEN_LOOP,
        Mode::Pd => PD,
        Mode::Replan => REPLAN,
    }
}

fn xy(series: &Series) -> Vec<[f64; 2]> {
    series.traj.states.iter().map(|x| [x[0], x[1]]).collect()
}

/// `(t, f(sample k))` for every sample.
fn over_time(series: &Series, f: impl Fn(usize) -> Option<f64>) -> Vec<[f64; 2]> {
    (0..series.len())
        .filter_map(|k| f(k).map(|v| [series.traj.t_s[k], v]))
        .collect()
}

fn vehicle(hull: &Hull, x: &State, name: &str, color: Color32) -> Polygon<'static> {
    Polygon::new(name, PlotPoints::from(hull_outline(hull, x, 12)))
        .stroke(egui::Stroke::new(2.0, color))
        .fill_color(color.gamma_multiply(0.5))
}

/// The plane: area bounds, obstacles, planned path with hull outlines, tracked paths and
/// the vehicle (planned and tracked) at the slider time.
pub fn plane(ui: &mut egui::Ui, s: &ViewerState) {
    let sc: &Scenario = &s.scenario;
    let b = &sc.bounds;
    Plot::new("plane")
        .data_aspect(1.0)
        .legend(Legend::default().position(Corner::LeftTop))
        .x_axis_label("x [m]")
        .y_axis_label("y [m]")
        .show(ui, |p| {
            let rect = vec![
                [b.x[0], b.y[0]],
                [b.x[1], b.y[0]],
                [b.x[1], b.y[1]],
                [b.x[0], b.y[1]],
                [b.x[0], b.y[0]],
            ];
            p.line(
                Line::new("area", PlotPoints::from(rect))
                    .color(BOUNDS)
                    .style(LineStyle::dashed_dense()),
            );
            // moving obstacles where they are at the slider time
            let t_now = s.playback.t_s();
            for e in &sc.obstacles {
                p.polygon(
                    Polygon::new(
                        "obstacles",
                        PlotPoints::from(shape_outline(&e.at(t_now), 96)),
                    )
                    .stroke(egui::Stroke::new(1.5, OBSTACLE))
                    .fill_color(OBSTACLE.gamma_multiply(0.35)),
                );
            }
            p.points(
                Points::new(
                    "start / goal",
                    vec![[sc.start[0], sc.start[1]], [sc.goal[0], sc.goal[1]]],
                )
                .radius(4.0)
                .color(Color32::WHITE),
            );
            let Some(case) = s.current() else { return };
            let planned = &case.planned;
            let n = planned.len();
            if n > 0 {
                let every = (n / N_OUTLINES).max(1);
                for k in (0..n).step_by(every).chain(std::iter::once(n - 1)) {
                    let outline = hull_outline(&sc.hull, &planned.traj.states[k], 10);
                    if !outline.is_empty() {
                        p.line(
                            Line::new("hull outlines", PlotPoints::from(outline))
                                .color(OUTLINE)
                                .width(1.0),
                        );
                    }
                }
            }
            p.line(
                Line::new("planned", PlotPoints::from(xy(planned)))
                    .color(PLANNED)
                    .width(2.0),
            );
            // the replanning loop's trajectories flown by the slider time, thin; the one in
            // force a little stronger
            let flown = case.replanned_by(t_now);
            for (k, r) in flown.iter().enumerate() {
                let in_force = k + 1 == flown.len();
                p.line(
                    Line::new("replanned", PlotPoints::from(r.path.clone()))
                        .color(REPLAN.gamma_multiply(if in_force { 0.9 } else { 0.3 }))
                        .width(if in_force { 1.5 } else { 0.75 }),
                );
            }
            for (mode, series) in &case.tracks {
                p.line(
                    Line::new(format!("tracked {mode}"), PlotPoints::from(xy(series)))
                        .color(mode_color(*mode))
                        .width(1.5)
                        .style(LineStyle::dashed_loose()),
                );
            }
            for mode in Mode::WITH_REPLAN {
                if let Some(x) = s.tracked_at(mode) {
                    p.polygon(vehicle(
                        &sc.hull,
                        &x,
                        &format!("tracked {mode}"),
                        mode_color(mode),
                    ));
                }
            }
            if let Some((x, _)) = s.planned_at() {
                p.polygon(vehicle(&sc.hull, &x, "vehicle at t", PLANNED));
                p.points(
                    Points::new("vehicle at t", vec![[x[0], x[1]]])
                        .radius(3.0)
                        .color(PLANNED),
                );
            }
        });
}

/// Thrust with its bounds, velocities and clearance against time, each with a cursor at
/// the slider time; the three share the time axis.
pub fn time_plots(ui: &mut egui::Ui, s: &ViewerState) {
    // claim the panel's whole width: egui remembers a resizable panel's width as the width
    // its contents used, so a short label ("no plan yet") would shrink it for good
    ui.set_min_width(ui.available_width());
    let Some(case) = s.current() else {
        ui.label("no plan yet");
        return;
    };
    let t = s.playback.t_s();
    let link = Id::unique("time-axis");
    let h = ((ui.available_height() - 3.0 * 24.0) / 3.0).max(120.0);
    let b = &s.scenario.bounds;
    let planned = &case.planned;
    let pd = case.track(Mode::Pd);

    ui.strong("thrust (planned; PD applied dashed)");
    Plot::new("thrust")
        .height(h)
        .link_axis(link, [true, false])
        .legend(Legend::default().position(Corner::RightTop))
        .y_axis_label("N, N·m")
        .show(ui, |p| {
            let names = ["Tu", "Tv", "Tr"];
            for i in 0..3 {
                p.line(
                    Line::new(
                        names[i],
                        PlotPoints::from(over_time(planned, |k| Some(planned.traj.controls[k][i]))),
                    )
                    .color(CHANNELS[i]),
                );
                if let Some(run) = pd {
                    p.line(
                        Line::new(
                            format!("{} PD", names[i]),
                            PlotPoints::from(over_time(run, |k| Some(run.traj.controls[k][i]))),
                        )
                        .color(CHANNELS[i].gamma_multiply(0.6))
                        .style(LineStyle::dashed_dense()),
                    );
                }
            }
            let mut bounds: Vec<f64> = b.thrust_lb.iter().chain(&b.thrust_ub).copied().collect();
            bounds.sort_by(f64::total_cmp);
            bounds.dedup_by(|a, b| (*a - *b).abs() < 1e-12);
            for v in bounds {
                p.hline(
                    HLine::new("bounds", v)
                        .color(BOUNDS)
                        .style(LineStyle::dashed_dense()),
                );
            }
            p.vline(VLine::new("t", t).color(CURSOR));
        });

    ui.strong("velocities (planned; PD tracked dashed)");
    Plot::new("velocity")
        .height(h)
        .link_axis(link, [true, false])
        .legend(Legend::default().position(Corner::RightTop))
        .y_axis_label("m/s, rad/s")
        .show(ui, |p| {
            let names = ["u", "v", "r"];
            for i in 0..3 {
                p.line(
                    Line::new(
                        names[i],
                        PlotPoints::from(over_time(planned, |k| {
                            Some(planned.traj.states[k][3 + i])
                        })),
                    )
                    .color(CHANNELS[i]),
                );
                if let Some(run) = pd {
                    p.line(
                        Line::new(
                            format!("{} PD", names[i]),
                            PlotPoints::from(over_time(run, |k| Some(run.traj.states[k][3 + i]))),
                        )
                        .color(CHANNELS[i].gamma_multiply(0.6))
                        .style(LineStyle::dashed_dense()),
                    );
                }
            }
            p.vline(VLine::new("t", t).color(CURSOR));
        });

    ui.strong("hull clearance to the nearest obstacle");
    Plot::new("clearance")
        .height(h)
        .link_axis(link, [true, false])
        .legend(Legend::default().position(Corner::RightTop))
        .x_axis_label("t [s]")
        .y_axis_label("m")
        .show(ui, |p| {
            p.line(
                Line::new(
                    "planned",
                    PlotPoints::from(over_time(planned, |k| {
                        planned.clearance_m.get(k).copied().flatten()
                    })),
                )
                .color(PLANNED),
            );
            for (mode, run) in &case.tracks {
                p.line(
                    Line::new(
                        format!("tracked {mode}"),
                        PlotPoints::from(over_time(run, |k| {
                            run.clearance_m.get(k).copied().flatten()
                        })),
                    )
                    .color(mode_color(*mode))
                    .style(LineStyle::dashed_loose()),
                );
            }
            p.hline(HLine::new("contact", 0.0).color(OBSTACLE));
            p.vline(VLine::new("t", t).color(CURSOR));
        });
    if let Some(c) = planned.clearance_at(t) {
        ui.label(format!("planned clearance at t = {t:.1} s: {c:.3} m"));
    } else if s.scenario.obstacles.is_empty() {
        ui.label("no obstacles");
    }
}
