//! Draws the crate's three figure kinds from synthetic data into a directory, to look at
//! the layout: `cargo run -p pulsr-analysis --example demo_figures -- OUT_DIR`.
//! The traces are the planned ellipse with deterministic wobbles, not simulation results.

use std::f64::consts::PI;
use std::path::PathBuf;

use pulsr_analysis::plots::*;

fn ellipse(n: usize, wobble: f64, phase: f64) -> Vec<[f64; 2]> {
    // Eccentricity 0.94, semi-major axis 100 mm along y (inward/outward).
    let (a, b) = (0.1, 0.1 * (1.0f64 - 0.94 * 0.94).sqrt());
    (0..=n)
        .map(|i| {
            let th = 2.0 * PI * i as f64 / n as f64;
            let r = 1.0 + wobble * (3.0 * th + phase).sin();
            [r * b * th.cos(), 0.45 + r * a * th.sin()]
        })
        .collect()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "demo-figures".into()),
    );
    std::fs::create_dir_all(&out)?;
    let subjects = [
        "unimpaired",
        "weakness mild",
        "weakness moderate",
        "weakness severe",
        "spasticity",
        "flexion synergy",
        "extension synergy",
    ];
    let panels: Vec<TrajectoryPanel> = subjects
        .iter()
        .enumerate()
        .map(|(s, name)| TrajectoryPanel {
            title: name.to_string(),
            reference: ellipse(600, 0.0, 0.0),
            traces: (0..10)
                .map(|k| ellipse(600, 0.01 + 0.005 * s as f64, 0.4 * k as f64))
                .collect(),
        })
        .collect();
    let grid = TrajectoryFigure {
        title: "FML: ten traced hand paths per subject over the planned ellipse".into(),
        panels: panels.clone(),
        columns: 4,
        panel_size: (360, 420),
    };
    save_svg_and_png(&grid, &out.join("trajectories_grid"))?;
    save_svg_and_png(
        &TrajectoryFigure::single(panels[4].clone()),
        &out.join("trajectory_one"),
    )?;
    let values = |c: f64| -> Vec<Vec<f64>> {
        (0..7)
            .map(|s| {
                (0..10)
                    .map(|t| c + 0.3 * s as f64 + 0.08 * ((t * 7 + s) % 5) as f64)
                    .collect()
            })
            .collect()
    };
    let spread = SpreadFigure {
        title: "RMSE per subject, TC mode".into(),
        y_label: "RMSE (mm)".into(),
        groups: subjects
            .iter()
            .zip(values(2.0))
            .map(|(s, v)| SpreadGroup {
                label: s.to_string(),
                values: v,
            })
            .collect(),
        size: (1000, 520),
    };
    save_svg_and_png(&spread, &out.join("rmse_tc"))?;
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
        size: (1100, 540),
    };
    save_svg_and_png(&grouped, &out.join("rmse_conditions"))?;
    println!("figures in {}", out.display());
    Ok(())
}
