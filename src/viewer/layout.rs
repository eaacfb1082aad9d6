//! Panel sizes of the viewer window, computed from the window's width: a pure function,
//! tested without a display.
//!
//! The plot panel on the right (thrust, velocities, clearance against time) is resizable,
//! and egui remembers a resizable panel's width as the width its contents used in the last
//! frame. Its first frames show only "no plan yet" while the first plan runs, so without a
//! floor the panel shrank to egui's minimum (96 px) and stayed there, its plots a strip about
//! 90 px wide. [`plot_panel_widths`] gives it a floor, a default and a ceiling from the
//! window's width, so the plane (the central panel) and the time plots share the space at
//! every window size from the smallest the viewer allows ([`MIN_WINDOW_PX`]) up.

/// The smallest window the viewer opens (width, height), px.
pub const MIN_WINDOW_PX: [f32; 2] = [900.0, 600.0];

/// Default width of the controls panel on the left, px.
pub const CONTROLS_WIDTH_PX: f32 = 300.0;

/// The plot panel is never narrower than this (unless the plane would get less than
/// [`PLANE_MIN_WIDTH_PX`]), px.
pub const PLOTS_MIN_WIDTH_PX: f32 = 320.0;

/// Width the plane keeps at least beside the default-width controls and the plot panel at
/// its floor, px.
pub const PLANE_MIN_WIDTH_PX: f32 = 240.0;

/// Floor of the plot panel as a fraction of the window's width.
pub const PLOTS_MIN_FRACTION: f32 = 0.28;

/// Default width of the plot panel as a fraction of the window's width.
pub const PLOTS_DEFAULT_FRACTION: f32 = 0.38;

/// Ceiling of the plot panel as a fraction of the window's width.
pub const PLOTS_MAX_FRACTION: f32 = 0.6;

/// Outer widths (margins included) of the plot panel, px, with `min_px ≤ default_px ≤
/// max_px`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PanelWidths {
    /// Narrowest the panel may be (dragging stops there, a remembered width is raised to it).
    pub min_px: f32,
    /// Width on the first frame.
    pub default_px: f32,
    /// Widest the panel may be dragged.
    pub max_px: f32,
}

/// The plot panel's widths in a window `window_width_px` wide:
///
/// ```text
/// room    = window − controls (300) − plane floor (240)
/// min     = min(max(0.28 · window, 320), room)
/// default = min(max(0.38 · window, min), max(room, min))
/// max     = max(0.6 · window, default)
/// ```
///
/// At 1024 px: 320 / 389 / 614 px (the plane keeps 335 px at the default); at 1400 px:
/// 392 / 532 / 840 px. A width that is not a finite positive number counts as 0 (every width
/// 0).
pub fn plot_panel_widths(window_width_px: f32) -> PanelWidths {
    let w = if window_width_px.is_finite() {
        window_width_px.max(0.0)
    } else {
        0.0
    };
    let room = (w - CONTROLS_WIDTH_PX - PLANE_MIN_WIDTH_PX).max(0.0);
    let min_px = (PLOTS_MIN_FRACTION * w).max(PLOTS_MIN_WIDTH_PX).min(room);
    let default_px = (PLOTS_DEFAULT_FRACTION * w)
        .max(min_px)
        .min(room.max(min_px));
    let max_px = (PLOTS_MAX_FRACTION * w).max(default_px);
    PanelWidths {
        min_px,
        default_px,
        max_px,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f32, b: f32) -> bool {
        (a - b).abs() < 0.01
    }

    #[test]
    fn the_plot_panel_keeps_a_usable_width_at_laptop_sizes() {
        for w in [
            900.0, 1024.0, 1280.0, 1366.0, 1400.0, 1440.0, 1920.0, 2560.0,
        ] {
            let p = plot_panel_widths(w);
            assert!(
                p.min_px <= p.default_px && p.default_px <= p.max_px,
                "{w}: {p:?}"
            );
            // far from egui's 96 px floor: a readable plot at any window from 900 px on
            assert!(p.min_px >= PLOTS_MIN_WIDTH_PX, "{w}: {p:?}");
            assert!(p.min_px >= PLOTS_MIN_FRACTION * w - 0.01, "{w}: {p:?}");
            // and the plane beside the default-width controls keeps its share
            assert!(
                w - CONTROLS_WIDTH_PX - p.default_px >= PLANE_MIN_WIDTH_PX,
                "{w}: {p:?}"
            );
            assert!(
                w - CONTROLS_WIDTH_PX - p.min_px >= PLANE_MIN_WIDTH_PX,
                "{w}: {p:?}"
            );
        }
        let p = plot_panel_widths(1024.0);
        assert!(
            close(p.min_px, 320.0) && close(p.default_px, 389.12),
            "{p:?}"
        );
        assert!(close(p.max_px, 614.4), "{p:?}");
        let p = plot_panel_widths(1400.0);
        assert!(
            close(p.min_px, 392.0) && close(p.default_px, 532.0),
            "{p:?}"
        );
        assert!(close(p.max_px, 840.0), "{p:?}");
        // grows with the window
        let (a, b) = (plot_panel_widths(1200.0), plot_panel_widths(1600.0));
        assert!(a.min_px < b.min_px && a.default_px < b.default_px && a.max_px < b.max_px);
    }

    #[test]
    fn tiny_or_bad_widths_stay_ordered_and_finite() {
        for w in [0.0, 100.0, 500.0, 600.0, -5.0, f32::NAN, f32::INFINITY] {
            let p = plot_panel_widths(w);
            assert!(p.min_px.is_finite() && p.default_px.is_finite() && p.max_px.is_finite());
            assert!(0.0 <= p.min_px, "{w}: {p:?}");
            assert!(
                p.min_px <= p.default_px && p.default_px <= p.max_px,
                "{w}: {p:?}"
            );
        }
        // below the room for a floor the plane keeps its share, the panel takes the rest
        let p = plot_panel_widths(700.0);
        assert!(close(p.min_px, 160.0), "{p:?}");
        assert_eq!(plot_panel_widths(f32::NAN), plot_panel_widths(0.0));
    }
}
