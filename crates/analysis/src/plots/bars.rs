//! Per-subject values with their spread (the paper's Fig. 8-10) and conditions side by side.
//!
//! Bars show the mean, whiskers plus and minus one sample standard deviation, dots the
//! individual trials (spread sideways by a fixed pattern, so the figure is deterministic).

use std::ops::Range;

use plotters::coord::ranged1d::{KeyPointHint, NoDefaultFormatting, Ranged, ValueFormatter};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::{plot_err, DrawResult, Figure, PALETTE};
use crate::stats::Summary;

/// One category (subject) of a spread figure and its trial values.
#[derive(Debug, Clone, Default)]
pub struct SpreadGroup {
    /// Category label on the x axis.
    pub label: String,
    /// The values (e.g. RMSE of each trial, mm).
    pub values: Vec<f64>,
}

/// Mean ± SD bars with trial dots, one bar per group.
#[derive(Debug, Clone)]
pub struct SpreadFigure {
    /// Title over the chart.
    pub title: String,
    /// Y axis label with unit, e.g. `"RMSE (mm)"`.
    pub y_label: String,
    /// The groups, left to right.
    pub groups: Vec<SpreadGroup>,
    /// Size in pixels.
    pub size: (u32, u32),
}

/// One series (condition) of a grouped bar figure: per category, its values.
#[derive(Debug, Clone, Default)]
pub struct ConditionSeries {
    /// Legend name, e.g. `"tc"`.
    pub name: String,
    /// `values[c]` are the values of category `c` (e.g. subject c's trial RMSEs).
    pub values: Vec<Vec<f64>>,
}

/// Grouped bars: for each category (subject) one bar per series (condition), mean ± SD.
#[derive(Debug, Clone)]
pub struct GroupedBarFigure {
    /// Title over the chart.
    pub title: String,
    /// Y axis label with unit.
    pub y_label: String,
    /// Category labels on the x axis.
    pub categories: Vec<String>,
    /// The series, drawn left to right within each category, one colour each.
    pub series: Vec<ConditionSeries>,
    /// Size in pixels.
    pub size: (u32, u32),
}

/// An x axis of categories at 0, 1, ..., n-1, ticked and labelled at each category.
#[derive(Clone)]
struct CategoryAxis {
    labels: Vec<String>,
}

impl CategoryAxis {
    fn new(labels: Vec<String>) -> Self {
        Self { labels }
    }
}

impl Ranged for CategoryAxis {
    type ValueType = f64;
    type FormatOption = NoDefaultFormatting;

    fn range(&self) -> Range<f64> {
        -0.6..self.labels.len().max(1) as f64 - 0.4
    }

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        let r = self.range();
        let frac = (value - r.start) / (r.end - r.start);
        limit.0 + (frac * (limit.1 - limit.0) as f64).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, _hint: Hint) -> Vec<f64> {
        (0..self.labels.len()).map(|i| i as f64).collect()
    }
}

impl ValueFormatter<f64> for CategoryAxis {
    fn format(value: &f64) -> String {
        format!("{value}")
    }

    fn format_ext(&self, value: &f64) -> String {
        let i = value.round();
        if (value - i).abs() < 1e-9 && i >= 0.0 {
            self.labels.get(i as usize).cloned().unwrap_or_default()
        } else {
            String::new()
        }
    }
}

/// Fixed sideways offsets (fraction of the bar half width) for the trial dots.
fn jitter(i: usize) -> f64 {
    const PATTERN: [f64; 10] = [
        0.0, 0.5, -0.5, 0.25, -0.25, 0.75, -0.75, 0.125, -0.375, 0.625,
    ];
    PATTERN[i % PATTERN.len()]
}

fn finite(values: &[f64]) -> Vec<f64> {
    values.iter().copied().filter(|v| v.is_finite()).collect()
}

/// Mean and SD of the finite values; None when there are none.
fn mean_sd(values: &[f64]) -> Option<(f64, f64)> {
    Summary::of(&finite(values)).ok().map(|s| (s.mean, s.sd))
}

/// Y axis top: above every value and every mean + sd, with `headroom` (e.g. 1.12).
fn y_top<'a>(all: impl Iterator<Item = &'a [f64]>, headroom: f64) -> f64 {
    let mut top = 0.0_f64;
    for v in all {
        if let Some((m, s)) = mean_sd(v) {
            top = top.max(m + s);
        }
        top = top.max(finite(v).into_iter().fold(0.0, f64::max));
    }
    if top > 0.0 {
        top * headroom
    } else {
        1.0
    }
}

/// Draws mean bar, ±SD whisker and dots for one set of values centred at `x`.
fn draw_bar<DB: DrawingBackend, CT>(
    chart: &mut ChartContext<'_, DB, CT>,
    x: f64,
    half_width: f64,
    values: &[f64],
    colour: RGBColor,
) -> DrawResult
where
    CT: CoordTranslate<From = (f64, f64)>,
{
    let Some((m, s)) = mean_sd(values) else {
        return Ok(());
    };
    chart
        .draw_series(std::iter::once(Rectangle::new(
            [(x - half_width, 0.0), (x + half_width, m)],
            colour.mix(0.55).filled(),
        )))
        .map_err(plot_err)?;
    let cap = half_width * 0.35;
    let lo = (m - s).max(0.0);
    let hi = m + s;
    chart
        .draw_series([
            PathElement::new(vec![(x, lo), (x, hi)], BLACK.stroke_width(1)),
            PathElement::new(vec![(x - cap, lo), (x + cap, lo)], BLACK.stroke_width(1)),
            PathElement::new(vec![(x - cap, hi), (x + cap, hi)], BLACK.stroke_width(1)),
        ])
        .map_err(plot_err)?;
    chart
        .draw_series(
            finite(values).into_iter().enumerate().map(|(i, v)| {
                Circle::new((x + jitter(i) * half_width * 0.7, v), 2, colour.filled())
            }),
        )
        .map_err(plot_err)?;
    Ok(())
}

impl Figure for SpreadFigure {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(plot_err)?;
        let top = y_top(self.groups.iter().map(|g| g.values.as_slice()), 1.12);
        let labels: Vec<String> = self.groups.iter().map(|g| g.label.clone()).collect();
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(14)
            .x_label_area_size(46)
            .y_label_area_size(64)
            .build_cartesian_2d(CategoryAxis::new(labels), 0.0..top)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .bold_line_style(BLACK.mix(0.1))
            .light_line_style(TRANSPARENT)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(plot_err)?;
        for (i, g) in self.groups.iter().enumerate() {
            draw_bar(&mut chart, i as f64, 0.32, &g.values, PALETTE[0])?;
        }
        Ok(())
    }
}

impl Figure for GroupedBarFigure {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult {
        root.fill(&WHITE).map_err(plot_err)?;
        let n = self.categories.len().max(1);
        let k = self.series.len().max(1);
        let labels = self.categories.clone();
        let top = y_top(
            self.series
                .iter()
                .flat_map(|s| s.values.iter().map(|v| v.as_slice())),
            // Room for the legend above the bars.
            1.3,
        );
        let mut chart = ChartBuilder::on(root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(14)
            .x_label_area_size(46)
            .y_label_area_size(64)
            .build_cartesian_2d(CategoryAxis::new(labels), 0.0..top)
            .map_err(plot_err)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .bold_line_style(BLACK.mix(0.1))
            .light_line_style(TRANSPARENT)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(plot_err)?;
        // Each category spans 0.8 of its unit, shared by k bars.
        let slot = 0.8 / k as f64;
        for (j, series) in self.series.iter().enumerate() {
            let colour = PALETTE[j % PALETTE.len()];
            for (c, values) in series.values.iter().enumerate().take(n) {
                let x = c as f64 - 0.4 + slot * (j as f64 + 0.5);
                draw_bar(&mut chart, x, slot * 0.42, values, colour)?;
            }
            chart
                .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
                .map_err(plot_err)?
                .label(&series.name)
                .legend(move |(x, y)| {
                    Rectangle::new([(x, y - 6), (x + 14, y + 6)], colour.mix(0.55).filled())
                });
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK.mix(0.3))
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(plot_err)?;
        Ok(())
    }
}
