//! Output paths, font registration and the render-then-rename writer shared by all figures.

use std::ffi::OsString;
use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use std::sync::atomic::{AtomicU64, Ordering};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use super::error::PlotError;

/// The font family name every figure uses; [`ensure_fonts`] registers a face under it.
pub(crate) const FONT: &str = "sans-serif";

/// A drawing failure inside plotters, as text (the backends' error types differ).
#[derive(Debug)]
pub(crate) struct DrawError(pub(crate) String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawError {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawError(e.to_string())
    }
}

/// A figure that can be drawn on any plotters backend (once for SVG, once for PNG).
pub(crate) trait Figure {
    /// Picture size (width, height), pixels.
    fn size_px(&self) -> (u32, u32);

    /// Draws the whole picture on `root` (which covers the full size).
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawError>;
}

/// Fills `root` white and returns the area below the title (all of `root` for an empty
/// title): the common start of every figure's [`Figure::draw`].
pub(crate) fn titled_canvas<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, DrawError> {
    root.fill(&WHITE)?;
    Ok(if title.is_empty() {
        root.clone()
    } else {
        root.titled(title, super::style::title_font())?
    })
}

/// Registers the embedded font with plotters' ab_glyph text renderer, once per process.
///
/// # Errors
/// The font bytes were rejected (cannot happen with the bundled face, but is not assumed).
pub(crate) fn ensure_fonts() -> Result<(), String> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            let face = epaint_default_fonts::UBUNTU_LIGHT;
            for style in [FontStyle::Normal, FontStyle::Bold] {
                plotters::style::register_font(FONT, style, face)
                    .map_err(|_| "the embedded font (Ubuntu Light) was rejected".to_string())?;
            }
            Ok(())
        })
        .clone()
}

/// The two files a figure is written to: `<stem>.png` and `<stem>.svg`.
#[derive(Debug, Clone)]
pub(crate) struct OutputPaths {
    /// The bitmap.
    pub(crate) png: PathBuf,
    /// The vector picture.
    pub(crate) svg: PathBuf,
}

impl OutputPaths {
    /// The paths for `stem`. A trailing `.png` or `.svg` on the stem is dropped (so passing
    /// either target file works too); any other dot is part of the name (`run.v2` gives
    /// `run.v2.png`).
    ///
    /// # Errors
    /// The stem has no file name (empty, `/`, `..`).
    pub(crate) fn from_stem(stem: &Path) -> Result<Self, PlotError> {
        let stem = match stem.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("png") || e.eq_ignore_ascii_case("svg") => {
                stem.with_extension("")
            }
            _ => stem.to_path_buf(),
        };
        let with = |ext: &str| {
            let mut s: OsString = stem.clone().into_os_string();
            s.push(".");
            s.push(ext);
            PathBuf::from(s)
        };
        let paths = OutputPaths {
            png: with("png"),
            svg: with("svg"),
        };
        let named = stem
            .file_name()
            .is_some_and(|n| !n.is_empty() && n != "." && n != "..");
        if !named {
            return Err(PlotError::InvalidInput {
                file: paths.png,
                what: "output path".into(),
                reason: format!("{:?} does not name a file", stem.display().to_string()),
            });
        }
        Ok(paths)
    }

    /// An invalid-input error about this figure (named by its PNG file).
    pub(crate) fn invalid(&self, what: impl Into<String>, reason: impl Into<String>) -> PlotError {
        PlotError::InvalidInput {
            file: self.png.clone(),
            what: what.into(),
            reason: reason.into(),
        }
    }

    /// Renders `fig` as SVG (in memory) and PNG (a temporary file beside the target), then
    /// moves both into place. On any failure the temporary files are removed and the targets
    /// are left as they were (unless the failure is in the final renames).
    ///
    /// # Errors
    /// No usable font, a rendering failure, or a file that cannot be written.
    pub(crate) fn write(&self, fig: &impl Figure) -> Result<[PathBuf; 2], PlotError> {
        ensure_fonts().map_err(|reason| PlotError::Draw {
            file: self.png.clone(),
            reason,
        })?;
        self.check_directory()?;
        let size = fig.size_px();
        if size.0 == 0 || size.1 == 0 {
            return Err(self.invalid("size", format!("{} × {} px is empty", size.0, size.1)));
        }

        let mut svg_text = String::new();
        {
            let root = SVGBackend::with_string(&mut svg_text, size).into_drawing_area();
            let drawn = fig
                .draw(&root)
                .and_then(|()| root.present().map_err(DrawError::from));
            drawn.map_err(|DrawError(reason)| PlotError::Draw {
                file: self.svg.clone(),
                reason,
            })?;
        }

        let png_tmp = temp_sibling(&self.png);
        let svg_tmp = temp_sibling(&self.svg);
        let result = self.write_temps(fig, size, &svg_text, &png_tmp, &svg_tmp);
        if result.is_err() {
            // best effort: the temporaries may not exist
            let _ = fs::remove_file(&png_tmp);
            let _ = fs::remove_file(&svg_tmp);
        }
        result?;
        Ok([self.png.clone(), self.svg.clone()])
    }

    fn write_temps(
        &self,
        fig: &impl Figure,
        size: (u32, u32),
        svg_text: &str,
        png_tmp: &Path,
        svg_tmp: &Path,
    ) -> Result<(), PlotError> {
        {
            let root = BitMapBackend::new(png_tmp, size).into_drawing_area();
            let drawn = fig
                .draw(&root)
                .and_then(|()| root.present().map_err(DrawError::from));
            drawn.map_err(|DrawError(reason)| PlotError::Draw {
                file: self.png.clone(),
                reason,
            })?;
        }
        fs::write(svg_tmp, svg_text).map_err(|source| PlotError::Io {
            file: self.svg.clone(),
            action: "cannot write",
            source,
        })?;
        for (tmp, target) in [(png_tmp, &self.png), (svg_tmp, &self.svg)] {
            fs::rename(tmp, target).map_err(|source| PlotError::Io {
                file: target.clone(),
                action: "cannot move the rendered file into place",
                source,
            })?;
        }
        Ok(())
    }

    /// The directory of the targets must exist and be a directory.
    fn check_directory(&self) -> Result<(), PlotError> {
        let dir = match self.png.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        match fs::metadata(dir) {
            Ok(m) if m.is_dir() => Ok(()),
            Ok(_) => Err(self.invalid(
                "output directory",
                format!("{} is not a directory", dir.display()),
            )),
            Err(source) => Err(PlotError::Io {
                file: self.png.clone(),
                action: "cannot use the output directory",
                source,
            }),
        }
    }
}

/// A fresh hidden file name beside `target` with the same extension (the PNG encoder picks
/// the format from it), unique within the process and across processes.
fn temp_sibling(target: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = target
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = target
        .extension()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    target.with_file_name(format!(".{name}.tmp{}-{n}.{ext}", std::process::id()))
}
