//! Helpers for the figure tests: temporary directories, synthetic trajectories, and light
//! readers for the PNG header and the SVG text.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use model::Trajectory;
use plotters::prelude::*;

use super::output::{Figure, ensure_fonts};

/// A fresh directory under the system temp dir, removed on drop.
pub(crate) struct TempDir(PathBuf);

impl TempDir {
    pub(crate) fn new(name: &str) -> Self {
        static N: AtomicU64 = AtomicU64::new(0);
        let n = N.fetch_add(1, Ordering::Relaxed);
        let dir = std::env::temp_dir().join(format!("auv-plots-{}-{name}-{n}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("invariant: the temp dir is writable");
        TempDir(dir)
    }

    pub(crate) fn path(&self) -> &Path {
        &self.0
    }

    /// Names of the entries in the directory, sorted.
    pub(crate) fn entries(&self) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(&self.0)
            .expect("invariant: the temp dir exists")
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `n` samples over `[0, t_end_s]` of a smooth path from (1, 1) curving to
/// (1 + 20·scale, 1 + 20·scale), heading along the path, with sinusoidal thrust of
/// amplitude `thrust_n` and surge speed ramping to `speed_mps`.
pub(crate) fn curve(
    n: usize,
    t_end_s: f64,
    scale: f64,
    thrust_n: f64,
    speed_mps: f64,
) -> Trajectory {
    let mut tr = Trajectory::default();
    for k in 0..n {
        let s = k as f64 / (n - 1) as f64;
        let t = s * t_end_s;
        let (x, y) = (1.0 + 20.0 * scale * s, 1.0 + 20.0 * scale * s * s);
        let psi = (2.0 * s).atan2(1.0);
        let u = speed_mps * (std::f64::consts::PI * s).sin();
        tr.t_s.push(t);
        tr.states
            .push([x, y, psi, u, 0.1 * u, 0.05 * (2.0 * s - 1.0)]);
        tr.controls.push([
            thrust_n * (3.0 * s).sin(),
            -0.5 * thrust_n * (2.0 * s).cos(),
            0.2 * thrust_n * s,
        ]);
    }
    tr
}

/// `fig` drawn by the bitmap backend (what the PNG file gets), as RGB bytes.
pub(crate) fn render_rgb(fig: &impl Figure) -> Vec<u8> {
    ensure_fonts().expect("invariant: the embedded font registers");
    let (w, h) = fig.size_px();
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        fig.draw(&root).expect("the figure draws");
        root.present().expect("the bitmap presents");
    }
    buf
}

/// How many pixels of an RGB buffer from [`render_rgb`] have exactly colour `c`.
pub(crate) fn count_pixels(rgb: &[u8], c: RGBColor) -> usize {
    rgb.chunks_exact(3)
        .filter(|p| p[0] == c.0 && p[1] == c.1 && p[2] == c.2)
        .count()
}

/// Width and height from a PNG file's signature and IHDR chunk, or `None` if it is not one.
pub(crate) fn png_size(bytes: &[u8]) -> Option<(u32, u32)> {
    const SIG: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];
    if bytes.len() < 33 || bytes[..8] != SIG || &bytes[12..16] != b"IHDR" {
        return None;
    }
    let be = |i: usize| u32::from_be_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
    Some((be(16), be(20)))
}

/// The tags `<name .../>` of an SVG text, as attribute lists.
pub(crate) fn svg_tags(svg: &str, name: &str) -> Vec<Vec<(String, String)>> {
    let open = format!("<{name} ");
    svg.match_indices(&open)
        .filter_map(|(i, _)| {
            let rest = &svg[i + open.len()..];
            let end = rest.find('>')?;
            Some(parse_attrs(&rest[..end]))
        })
        .collect()
}

fn parse_attrs(s: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let mut rest = s;
    while let Some(eq) = rest.find("=\"") {
        let key = rest[..eq].trim().to_string();
        let after = &rest[eq + 2..];
        let Some(close) = after.find('"') else { break };
        out.push((key, after[..close].to_string()));
        rest = &after[close + 1..];
    }
    out
}

/// The value of attribute `key` in a tag from [`svg_tags`].
pub(crate) fn attr<'a>(tag: &'a [(String, String)], key: &str) -> Option<&'a str> {
    tag.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
}

/// A numeric attribute.
pub(crate) fn num(tag: &[(String, String)], key: &str) -> f64 {
    attr(tag, key)
        .and_then(|v| v.parse().ok())
        .unwrap_or(f64::NAN)
}

/// How many `<name>` tags have attribute `key` equal to `value`.
pub(crate) fn count_tags(svg: &str, name: &str, key: &str, value: &str) -> usize {
    svg_tags(svg, name)
        .iter()
        .filter(|t| attr(t, key) == Some(value))
        .count()
}

/// The texts of all `<text>` elements.
pub(crate) fn svg_texts(svg: &str) -> Vec<String> {
    svg.match_indices("<text ")
        .filter_map(|(i, _)| {
            let rest = &svg[i..];
            let start = rest.find('>')? + 1;
            let end = rest.find("</text>")?;
            Some(rest[start..end].trim().to_string())
        })
        .collect()
}

/// The `<text>` elements with their anchor position: `(text, x, y)`.
pub(crate) fn svg_text_positions(svg: &str) -> Vec<(String, f64, f64)> {
    svg.match_indices("<text ")
        .filter_map(|(i, _)| {
            let rest = &svg[i + "<text ".len()..];
            let open = rest.find('>')?;
            let end = rest.find("</text>")?;
            let tag = parse_attrs(&rest[..open]);
            let text = rest[open + 1..end].trim().to_string();
            Some((text, num(&tag, "x"), num(&tag, "y")))
        })
        .collect()
}

/// The `points` of a `<polyline>` or `<polygon>` tag from [`svg_tags`], as pixel pairs.
pub(crate) fn points(tag: &[(String, String)]) -> Vec<(f64, f64)> {
    attr(tag, "points")
        .unwrap_or("")
        .split_whitespace()
        .filter_map(|p| {
            let (x, y) = p.split_once(',')?;
            Some((x.parse().ok()?, y.parse().ok()?))
        })
        .collect()
}
