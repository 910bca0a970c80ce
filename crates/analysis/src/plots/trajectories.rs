//! Traced hand paths over the planned path (the paper's Fig. 6 and 7): one panel per subject,
//! millimetre axes at equal scale in x and y, the same scale in every panel.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{plot_err, DrawResult, Figure, PALETTE};

/// One panel: a planned path and the hand paths traced over it (m, table frame; drawn in mm).
#[derive(Debug, Clone, Default)]
pub struct TrajectoryPanel {
    /// Panel title, e.g. the subject's name.
    pub title: String,
    /// The planned path (m), drawn wide in grey under the traces; repeat the first point to close it.
    pub reference: Vec<[f64; 2]>,
    /// The traced hand paths (m), one colour each.
    pub traces: Vec<Vec<[f64; 2]>>,
}

/// A grid of trajectory panels, filled row by row.
#[derive(Debug, Clone)]
pub struct TrajectoryFigure {
    /// Title over the grid (empty for none).
    pub title: String,
    /// The panels.
    pub panels: Vec<TrajectoryPanel>,
    /// Panels per row (at least 1).
    pub columns: usize,
    /// Size of one panel in pixels.
    pub panel_size: (u32, u32),
}

impl TrajectoryFigure {
    /// A single-panel figure.
    pub fn single(panel: TrajectoryPanel) -> Self {
        Self {
            title: String::new(),
            panels: vec![panel],
            columns: 1,
            panel_size: (640, 520),
        }
    }

    fn rows(&self) -> usize {
        self.panels.len().div_ceil(self.columns.max(1)).max(1)
    }

    fn title_height(&self) -> u32 {
        if self.title.is_empty() {
            0
        } else {
            40
        }
    }
}

const MARGIN: u32 = 12;
const X_LABEL_AREA: u32 = 42;
const Y_LABEL_AREA: u32 = 58;

/// Bounding box (mm) of all points of a panel: (min x, max x, min y, max y).
fn bounds_mm(panel: &TrajectoryPanel) -> Option<[f64; 4]> {
    let mut b = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    for p in panel.reference.iter().chain(panel.traces.iter().flatten()) {
        if p[0].is_finite() && p[1].is_finite() {
            b[0] = b[0].min(p[0] * 1e3);
            b[1] = b[1].max(p[0] * 1e3);
            b[2] = b[2].min(p[1] * 1e3);
            b[3] = b[3].max(p[1] * 1e3);
        }
    }
    (b[0] <= b[1] && b[2] <= b[3]).then_some(b)
}

impl Figure for TrajectoryFigure {
    fn size(&self) -> (u32, u32) {
        let cols = self.columns.clamp(1, self.panels.len().max(1)) as u32;
        (
            self.panel_size.0 * cols,
            self.panel_size.1 * self.rows() as u32 + self.title_height(),
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(plot_err)?;
        let body = if self.title.is_empty() {
            root.clone()
        } else {
            root.titled(&self.title, ("sans-serif", 26))
                .map_err(plot_err)?
        };
        let cols = self.columns.clamp(1, self.panels.len().max(1));
        let areas = body.split_evenly((self.rows(), cols));
        // Panel titles first, so the remaining areas give the exact plotting size.
        let mut inner = Vec::with_capacity(self.panels.len());
        for (panel, area) in self.panels.iter().zip(&areas) {
            inner.push(if panel.title.is_empty() {
                area.clone()
            } else {
                area.titled(&panel.title, ("sans-serif", 18))
                    .map_err(plot_err)?
            });
        }
        // One scale for all panels (mm per pixel from the largest span), so shapes compare;
        // the same scale on both axes, so an ellipse keeps its shape.
        let plot_size = |a: &DrawingArea<DB, Shift>| {
            let (w, h) = a.dim_in_pixel();
            (
                w.saturating_sub(2 * MARGIN + Y_LABEL_AREA).max(10) as f64,
                h.saturating_sub(2 * MARGIN + X_LABEL_AREA).max(10) as f64,
            )
        };
        let boxes: Vec<Option<[f64; 4]>> = self.panels.iter().map(bounds_mm).collect();
        let mm_per_px = boxes
            .iter()
            .zip(&inner)
            .filter_map(|(b, a)| b.map(|b| (b, plot_size(a))))
            .map(|(b, (w, h))| ((b[1] - b[0]) / w).max((b[3] - b[2]) / h))
            .fold(0.0_f64, f64::max)
            .max(1e-3)
            * 1.08; // 4 % free space on each side
        for (panel, (area, bbox)) in self.panels.iter().zip(inner.iter().zip(&boxes)) {
            let [x0, x1, y0, y1] = bbox.unwrap_or([-1.0, 1.0, -1.0, 1.0]);
            let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
            let (plot_w, plot_h) = plot_size(area);
            let (hx, hy) = (0.5 * plot_w * mm_per_px, 0.5 * plot_h * mm_per_px);
            let mut chart = ChartBuilder::on(area)
                .margin(MARGIN)
                .x_label_area_size(X_LABEL_AREA)
                .y_label_area_size(Y_LABEL_AREA)
                .build_cartesian_2d(cx - hx..cx + hx, cy - hy..cy + hy)
                .map_err(plot_err)?;
            chart
                .configure_mesh()
                .x_desc("x (mm)")
                .y_desc("y (mm)")
                .label_style(("sans-serif", 13))
                .x_labels(6)
                .y_labels(6)
                .x_label_formatter(&|v| format!("{v:.0}"))
                .y_label_formatter(&|v| format!("{v:.0}"))
                .bold_line_style(BLACK.mix(0.1))
                .light_line_style(TRANSPARENT)
                .draw()
                .map_err(plot_err)?;
            // The planned path underneath, wide and grey, so the traces stay visible.
            chart
                .draw_series(LineSeries::new(
                    panel.reference.iter().map(|p| (p[0] * 1e3, p[1] * 1e3)),
                    BLACK.mix(0.45).stroke_width(3),
                ))
                .map_err(plot_err)?
                .label("planned")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], BLACK.mix(0.45).stroke_width(3))
                });
            for (i, trace) in panel.traces.iter().enumerate() {
                let colour = PALETTE[i % (PALETTE.len() - 1)].mix(0.75);
                chart
                    .draw_series(LineSeries::new(
                        trace.iter().map(|p| (p[0] * 1e3, p[1] * 1e3)),
                        colour.stroke_width(1),
                    ))
                    .map_err(plot_err)?;
            }
            if !panel.traces.is_empty() {
                // A legend entry for the traces as a group.
                chart
                    .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())
                    .map_err(plot_err)?
                    .label(format!("traced ({})", panel.traces.len()))
                    .legend(|(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], PALETTE[0].stroke_width(1))
                    });
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK.mix(0.3))
                .label_font(("sans-serif", 12))
                .draw()
                .map_err(plot_err)?;
        }
        Ok(())
    }
}
