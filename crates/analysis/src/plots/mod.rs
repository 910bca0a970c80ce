//! Figures like the paper's (trajectories, RMSE per subject, conditions side by side), drawn
//! with plotters into SVG or PNG.
//!
//! Text is laid out with an embedded DejaVu Sans (assets/DejaVuSans.ttf, Bitstream Vera
//! licence beside it), registered with plotters' ab_glyph text engine on first use, so PNGs
//! render on a machine without system fonts.

mod bars;
mod font;
mod trajectories;

pub use bars::{ConditionSeries, GroupedBarFigure, SpreadFigure, SpreadGroup};
pub use trajectories::{TrajectoryFigure, TrajectoryPanel};

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::{AnalysisError, Result};

/// Image file format, chosen from the file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImageFormat {
    /// Scalable vector graphics (`.svg`).
    Svg,
    /// Portable network graphics (`.png`).
    Png,
}

impl ImageFormat {
    /// The format of `path` from its extension (`svg` or `png`, any case).
    pub fn from_path(path: &Path) -> Result<Self> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("svg") => Ok(Self::Svg),
            Some("png") => Ok(Self::Png),
            _ => Err(AnalysisError::InvalidParameter {
                name: "figure path".into(),
                expected: "a file name ending in .svg or .png".into(),
                got: path.display().to_string(),
            }),
        }
    }
}

/// A figure that can be drawn on any plotters backend.
pub trait Figure {
    /// Size in pixels (width, height); SVG uses it as its user-unit size.
    fn size(&self) -> (u32, u32);
    /// Draws the figure on `root`, which has [`Figure::size`].
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult;
}

/// Result of drawing: the backend's message on failure.
pub type DrawResult = std::result::Result<(), String>;

/// Formats any plotters error for [`DrawResult`].
pub(crate) fn plot_err<E: std::fmt::Display>(e: E) -> String {
    e.to_string()
}

/// Draws `figure` into `path`, as SVG or PNG by the extension.
pub fn save_figure(figure: &impl Figure, path: &Path) -> Result<()> {
    let format = ImageFormat::from_path(path)?;
    font::ensure_registered().map_err(|message| AnalysisError::Plot {
        path: path.to_path_buf(),
        message,
    })?;
    let size = figure.size();
    let wrap = |message: String| AnalysisError::Plot {
        path: path.to_path_buf(),
        message,
    };
    match format {
        ImageFormat::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            figure.draw(&root).map_err(wrap)?;
            root.present().map_err(|e| wrap(e.to_string()))
        }
        ImageFormat::Png => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            figure.draw(&root).map_err(wrap)?;
            root.present().map_err(|e| wrap(e.to_string()))
        }
    }
}

/// Renders `figure` into an in-memory RGB buffer (3 bytes per pixel, row-major); returns the
/// buffer and its size. For checks and for embedding without a file.
pub fn render_rgb(figure: &impl Figure) -> Result<(Vec<u8>, (u32, u32))> {
    let wrap = |message: String| AnalysisError::Plot {
        path: PathBuf::from("<memory>"),
        message,
    };
    font::ensure_registered().map_err(wrap)?;
    let size = figure.size();
    let mut buf = vec![0u8; size.0 as usize * size.1 as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        figure.draw(&root).map_err(wrap)?;
        root.present().map_err(|e| wrap(e.to_string()))?;
    }
    Ok((buf, size))
}

/// Draws `figure` twice, into `STEM.svg` and `STEM.png` (the two at once, on the rayon
/// pool); returns the two paths.
pub fn save_svg_and_png(figure: &(impl Figure + Sync), stem: &Path) -> Result<[PathBuf; 2]> {
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let (a, b) = rayon::join(|| save_figure(figure, &svg), || save_figure(figure, &png));
    a?;
    b?;
    Ok([svg, png])
}

/// Colours for series (conditions, traces): a colour-blind-friendly set (Okabe & Ito 2008).
pub const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(240, 228, 66),
    RGBColor(0, 0, 0),
];
