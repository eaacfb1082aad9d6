//! `auv view`: the egui desktop viewer (only with the `viewer` feature).
//!
//! The window draws what [`crate::viewer_state::ViewerState`] holds; every decision (what
//! is shown, planning in the background, the slider) lives there and is tested without a
//! display. Layout:
//!
//! ```text
//! ┌ status line / error ─────────────────────────────────────────────────┐
//! │ controls      │ plane: bounds, obstacles,       │ thrust (+ bounds)   │
//! │ objective     │ planned path + hull outlines,   │ velocities u, v, r  │
//! │ guess, form., │ tracked paths, the vehicle at t │ clearance           │
//! │ N, re-plan    │                                 │ (cursor at t)       │
//! │ summary       │                                 │                     │
//! ├ time slider, play/pause, speed ──────────────────────────────────────┤
//! ```

mod layout;
mod plots;

use std::sync::Arc;
use std::time::Duration;

use anyhow::anyhow;
use egui::{Color32, RichText};
use model::{Formulation, GuessKind};
use tracker::Mode;

use crate::viewer_state::{NODES_RANGE, Origin, SPEEDS, ViewerState};

/// Opens the window on `state` and returns when it is closed. With nothing loaded, the
/// scenario's default objective is planned right away.
///
/// # Errors
/// When no window can be opened (no display, no OpenGL).
pub fn run(mut state: ViewerState) -> anyhow::Result<()> {
    let title = format!("auv view: {}", state.scenario.name);
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title(title.clone())
            .with_inner_size([1400.0, 900.0])
            .with_min_inner_size(layout::MIN_WINDOW_PX),
        ..Default::default()
    };
    eframe::run_native(
        &title,
        options,
        Box::new(move |cc| {
            let ctx = cc.egui_ctx.clone();
            state.set_notify(Arc::new(move || ctx.request_repaint()));
            if state.current().is_none() {
                state.start_plan();
            }
            Ok(Box::new(ViewerApp { state }))
        }),
    )
    .map_err(|e| {
        anyhow!(
            "cannot open the viewer window: {e} (is a display available? DISPLAY or \
             WAYLAND_DISPLAY must be set, and OpenGL 2+ libraries installed; see README.md)"
        )
    })
}

/// The eframe application.
pub struct ViewerApp {
    state: ViewerState,
}

impl ViewerApp {
    /// The app on a state (used by [`run`]).
    pub fn new(state: ViewerState) -> Self {
        Self { state }
    }
}

impl eframe::App for ViewerApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let s = &mut self.state;
        s.poll();
        let dt = ui.input(|i| i.stable_dt);
        s.tick(f64::from(dt));
        if s.playback.is_playing() {
            ui.ctx().request_repaint();
        } else if s.is_planning() {
            // the elapsed time ticks; the worker's answer repaints at once
            ui.ctx().request_repaint_after(Duration::from_millis(250));
        }
        egui::Panel::top("status").show(ui, |ui| status_bar(ui, s));
        egui::Panel::bottom("timeline").show(ui, |ui| timeline(ui, s));
        // the window's width, before the panels take their parts of it
        let plot_widths = layout::plot_panel_widths(ui.max_rect().width());
        egui::Panel::left("controls")
            .resizable(true)
            .default_size(layout::CONTROLS_WIDTH_PX)
            .show(ui, |ui| {
                egui::ScrollArea::vertical().show(ui, |ui| controls(ui, s));
            });
        egui::Panel::right("plots")
            .resizable(true)
            .size_range(plot_widths.min_px..=plot_widths.max_px)
            .default_size(plot_widths.default_px)
            .show(ui, |ui| plots::time_plots(ui, s));
        egui::CentralPanel::default().show(ui, |ui| plots::plane(ui, s));
    }
}

fn status_bar(ui: &mut egui::Ui, s: &ViewerState) {
    ui.horizontal(|ui| {
        ui.strong(format!("scenario {}", s.scenario.name));
        ui.label(format!("({})", s.scenario_path.display()));
        if let Some(dir) = &s.results_dir {
            ui.label(format!("results {}", dir.display()));
        }
        ui.separator();
        if s.is_planning() {
            ui.spinner();
        }
        ui.label(s.status());
        if let Some(t) = s.planning_elapsed_s() {
            ui.label(format!("{t:.1} s"));
        }
    });
    if let Some(err) = s.error() {
        ui.colored_label(Color32::from_rgb(230, 80, 60), format!("error: {err}"));
    }
}

fn timeline(ui: &mut egui::Ui, s: &mut ViewerState) {
    ui.horizontal(|ui| {
        let label = if s.playback.is_playing() {
            "pause"
        } else {
            "play"
        };
        if ui
            .add_enabled(s.current().is_some(), egui::Button::new(label))
            .clicked()
        {
            s.playback.toggle();
        }
        let mut speed = s.playback.speed();
        egui::ComboBox::from_id_salt("speed")
            .selected_text(format!("{speed}×"))
            .show_ui(ui, |ui| {
                for v in SPEEDS {
                    ui.selectable_value(&mut speed, v, format!("{v}×"));
                }
            });
        s.playback.set_speed(speed);
        let end = s.playback.t_end_s();
        let mut t = s.playback.t_s();
        ui.spacing_mut().slider_width = (ui.available_width() - 260.0).max(100.0);
        let slider = egui::Slider::new(&mut t, 0.0..=end.max(1e-9))
            .text("t")
            .suffix(" s")
            .fixed_decimals(1);
        if ui.add_enabled(end > 0.0, slider).changed() {
            s.playback.set_time(t);
        }
        ui.label(format!("of {end:.1} s"));
    });
    if let Some((x, u)) = s.planned_at() {
        ui.monospace(format!(
            "planned at t = {:.2} s: x {:.3} m  y {:.3} m  ψ {:.1}°  u {:.3} m/s  v {:.3} m/s  \
             r {:.3} rad/s   Tu {:.1} N  Tv {:.1} N  Tr {:.1} N·m",
            s.playback.t_s(),
            x[0],
            x[1],
            x[2].to_degrees(),
            x[3],
            x[4],
            x[5],
            u[0],
            u[1],
            u[2]
        ));
    }
}

fn controls(ui: &mut egui::Ui, s: &mut ViewerState) {
    ui.heading("Plan");
    let mut objective = s.selection.objective.clone();
    let names: Vec<String> = s
        .scenario
        .objectives
        .iter()
        .map(|o| o.name.clone())
        .collect();
    egui::Grid::new("choices").num_columns(2).show(ui, |ui| {
        ui.label("objective");
        egui::ComboBox::from_id_salt("objective")
            .selected_text(objective.as_str())
            .show_ui(ui, |ui| {
                for n in &names {
                    ui.selectable_value(&mut objective, n.clone(), n.as_str());
                }
            });
        ui.end_row();
        ui.label("guess");
        egui::ComboBox::from_id_salt("guess")
            .selected_text(s.selection.guess.as_str())
            .show_ui(ui, |ui| {
                for g in [GuessKind::Linear, GuessKind::Spline] {
                    ui.selectable_value(&mut s.selection.guess, g, g.as_str());
                }
            });
        ui.end_row();
        ui.label("formulation");
        egui::ComboBox::from_id_salt("formulation")
            .selected_text(s.selection.formulation.as_str())
            .show_ui(ui, |ui| {
                for f in [Formulation::Safe, Formulation::Paper] {
                    ui.selectable_value(&mut s.selection.formulation, f, f.as_str());
                }
            });
        ui.end_row();
        ui.label("N (LG points)");
        let mut n = s.selection.nodes;
        ui.add(egui::DragValue::new(&mut n).range(NODES_RANGE[0]..=NODES_RANGE[1]));
        s.set_nodes(n);
        ui.end_row();
    });
    if objective != s.selection.objective {
        // an unknown name cannot be picked here; the error would be shown in the window
        let _ = s.select_objective(&objective);
    }
    ui.horizontal(|ui| {
        let label = if s.is_planning() {
            "re-plan (restart)"
        } else {
            "re-plan"
        };
        if ui.button(label).clicked() {
            s.start_plan();
        }
        if s.is_planning() {
            ui.spinner();
        }
    });
    ui.small("planning runs in the background: plan, certify, track open loop and PD");
    ui.separator();
    ui.heading("Cases");
    let current = s.current_index();
    let mut pick = None;
    for (k, case) in s.cases().iter().enumerate() {
        if ui
            .selectable_label(current == Some(k), case.label())
            .clicked()
        {
            pick = Some(k);
        }
    }
    if let Some(k) = pick {
        s.show(k);
    }
    if s.cases().is_empty() {
        ui.label("nothing yet");
    }
    ui.separator();
    summary(ui, s);
}

fn opt(v: Option<f64>, digits: usize, unit: &str) -> String {
    v.map(|v| format!("{v:.digits$}{unit}"))
        .unwrap_or_else(|| "—".into())
}

fn summary(ui: &mut egui::Ui, s: &ViewerState) {
    ui.heading("Summary");
    let Some(case) = s.current() else {
        ui.label("no plan shown");
        return;
    };
    let status_color = if case.summary.converged {
        Color32::from_rgb(80, 180, 90)
    } else {
        Color32::from_rgb(230, 80, 60)
    };
    egui::Grid::new("summary")
        .num_columns(2)
        .striped(true)
        .show(ui, |ui| {
            let sm = &case.summary;
            ui.label("status");
            ui.label(RichText::new(&sm.status).color(status_color).strong());
            ui.end_row();
            let rows = [
                (
                    "iterations",
                    sm.iterations
                        .map(|n| n.to_string())
                        .unwrap_or_else(|| "—".into()),
                ),
                ("solve time", opt(sm.solve_time_s, 3, " s")),
                ("tf", opt(sm.tf_s, 3, " s")),
                ("cost J", opt(sm.cost, 4, "")),
                ("energy", opt(sm.energy, 1, " N²·s")),
                ("min clearance", opt(sm.min_clearance_m, 4, " m")),
            ];
            for (k, v) in rows {
                ui.label(k);
                ui.label(v);
                ui.end_row();
            }
            for mode in Mode::WITH_REPLAN {
                if mode == Mode::Replan && !sm.collisions.iter().any(|(m, _)| *m == mode) {
                    continue; // flown only with `auv run --tracker replan`
                }
                ui.label(format!("collisions {mode}"));
                let n = sm.collisions.iter().find(|(m, _)| *m == mode);
                ui.label(n.map(|(_, n)| n.to_string()).unwrap_or_else(|| {
                    if sm.converged {
                        "—".into()
                    } else {
                        "not tracked".into()
                    }
                }));
                ui.end_row();
            }
        });
    if let Some(c) = &case.summary.certification {
        ui.label(format!("certifier: {c}"));
    }
    match &case.origin {
        Origin::Results(dir) => ui.small(format!("from {}", dir.display())),
        Origin::Planned => ui.small("planned in this window"),
    };
}
