//! Figures render to SVG and PNG, with text, at the requested size.

use std::f64::consts::PI;

use pulsr_analysis::plots::*;

fn ellipse(n: usize, wobble: f64, phase: f64) -> Vec<[f64; 2]> {
    let (a, b) = (0.1, 0.1 * (1.0f64 - 0.94 * 0.94).sqrt());
    (0..=n)
        .map(|i| {
            let th = 2.0 * PI * i as f64 / n as f64;
            let r = 1.0 + wobble * (5.0 * th + phase).sin();
            [0.05 + r * b * th.cos(), 0.45 + r * a * th.sin()]
        })
        .collect()
}

fn panel(title: &str) -> TrajectoryPanel {
    TrajectoryPanel {
        title: title.into(),
        reference: ellipse(400, 0.0, 0.0),
        traces: (0..10)
            .map(|k| ellipse(400, 0.03, k as f64 * 0.6))
            .collect(),
    }
}

/// Fraction of pixels in the rows `y0..y1` that are not white.
fn ink(buf: &[u8], size: (u32, u32), y0: u32, y1: u32) -> f64 {
    let w = size.0 as usize;
    let rows = &buf[y0 as usize * w * 3..y1 as usize * w * 3];
    let dark = rows
        .chunks(3)
        .filter(|p| p.iter().any(|&c| c < 200))
        .count();
    dark as f64 / (rows.len() / 3) as f64
}

#[test]
fn trajectory_grid_renders_svg_and_png_with_text() {
    let dir = tempfile::tempdir().unwrap();
    let fig = TrajectoryFigure {
        title: "FML: traced hand paths".into(),
        panels: vec![
            panel("unimpaired"),
            panel("spasticity"),
            panel("flexion synergy"),
        ],
        columns: 2,
        panel_size: (420, 360),
    };
    assert_eq!(fig.size(), (840, 760));
    let [svg, png] = save_svg_and_png(&fig, &dir.path().join("fig6")).unwrap();
    let svg_text = std::fs::read_to_string(&svg).unwrap();
    for label in [
        "FML: traced hand paths",
        "spasticity",
        "x (mm)",
        "y (mm)",
        "planned",
    ] {
        assert!(svg_text.contains(label), "svg lacks {label}");
    }
    let png_bytes = std::fs::read(&png).unwrap();
    assert_eq!(&png_bytes[..8], b"\x89PNG\r\n\x1a\n");
    // Width and height in the IHDR chunk.
    let w = u32::from_be_bytes(png_bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(png_bytes[20..24].try_into().unwrap());
    assert_eq!((w, h), (840, 760));
    // The title band has glyphs drawn with the embedded font.
    let (buf, size) = render_rgb(&fig).unwrap();
    let title_ink = ink(&buf, size, 5, 35);
    assert!(title_ink > 0.01, "title band nearly empty: {title_ink}");
}

#[test]
fn spread_and_grouped_bars_render() {
    let dir = tempfile::tempdir().unwrap();
    let subjects = [
        "unimpaired",
        "weak mild",
        "weak mod",
        "weak sev",
        "spastic",
        "flex syn",
        "ext syn",
    ];
    let values = |c: f64| -> Vec<Vec<f64>> {
        (0..7)
            .map(|s| {
                (0..10)
                    .map(|t| c + 0.3 * s as f64 + 0.05 * ((t * 7 + s) % 5) as f64)
                    .collect()
            })
            .collect()
    };
    let spread = SpreadFigure {
        title: "RMSE per subject, TC".into(),
        y_label: "RMSE (mm)".into(),
        groups: subjects
            .iter()
            .zip(values(2.0))
            .map(|(s, v)| SpreadGroup {
                label: s.to_string(),
                values: v,
            })
            .collect(),
        size: (900, 500),
    };
    let [svg, png] = save_svg_and_png(&spread, &dir.path().join("fig9")).unwrap();
    let text = std::fs::read_to_string(svg).unwrap();
    assert!(text.contains("ext syn") && text.contains("RMSE (mm)"));
    assert!(std::fs::metadata(png).unwrap().len() > 5_000);
    let grouped = GroupedBarFigure {
        title: "RMSE per subject and condition".into(),
        y_label: "RMSE (mm)".into(),
        categories: subjects.iter().map(|s| s.to_string()).collect(),
        series: ["fml", "tc", "tc-long-links"]
            .iter()
            .zip([3.0, 2.0, 2.1])
            .map(|(n, c)| ConditionSeries {
                name: n.to_string(),
                values: values(c),
            })
            .collect(),
        size: (1000, 520),
    };
    let [svg, _png] = save_svg_and_png(&grouped, &dir.path().join("conditions")).unwrap();
    let text = std::fs::read_to_string(svg).unwrap();
    assert!(text.contains("tc-long-links") && text.contains("unimpaired"));
    let (buf, size) = render_rgb(&grouped).unwrap();
    // Bars fill a good part of the plot.
    assert!(ink(&buf, size, 200, 450) > 0.1);
}

#[test]
fn figure_path_needs_a_known_extension() {
    let fig = TrajectoryFigure::single(panel(""));
    let err = save_figure(&fig, std::path::Path::new("/tmp/x.jpg")).unwrap_err();
    assert!(err.to_string().contains(".svg or .png"), "{err}");
    let err = save_figure(&fig, std::path::Path::new("/nonexistent-dir/x.png")).unwrap_err();
    assert!(err.to_string().contains("/nonexistent-dir/x.png"), "{err}");
}
