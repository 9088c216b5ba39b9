//! PNG figures with plotters and a bundled font (DejaVu Sans, `assets/`), so no system font
//! library is needed: multi-panel time series like the paper's Fig. 4 and 6, time-lapse
//! drawings of the robot in the x-z plane like Fig. 3 and 5, and Fig. 7's bars and boxes.

use std::sync::Once;

use plotters::prelude::*;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        let bytes: &'static [u8] = include_bytes!("../../assets/DejaVuSans.ttf");
        // The font is bundled and known good; a failure here would only lose labels.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, bytes);
    });
}

/// One curve of a panel.
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// One panel: title, axis labels and curves.
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn bounds(points: impl Iterator<Item = (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in points.filter(|(x, y)| x.is_finite() && y.is_finite()) {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    if !x0.is_finite() {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    let pad = |a: f64, b: f64| {
        let span = (b - a).max(1e-9);
        (a - 0.05 * span, b + 0.05 * span)
    };
    (pad(x0, x1), pad(y0, y1))
}

/// Panels in a grid of `columns`, written to `path`.
pub fn panels(path: &std::path::Path, title: &str, panels: &[Panel], columns: usize) -> Result<(), String> {
    register_font();
    let rows = panels.len().div_ceil(columns);
    let root = BitMapBackend::new(path, (560 * columns as u32, 380 * rows as u32 + 40)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let root = root.titled(title, ("sans-serif", 24)).map_err(|e| e.to_string())?;
    let areas = root.split_evenly((rows, columns));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        let ((x0, x1), (y0, y1)) = bounds(panel.series.iter().flat_map(|s| s.points.iter().copied()));
        let mut chart = ChartBuilder::on(area)
            .caption(&panel.title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(panel.x_label.as_str())
            .y_desc(panel.y_label.as_str())
            .label_style(("sans-serif", 13))
            .draw()
            .map_err(|e| e.to_string())?;
        for (i, s) in panel.series.iter().enumerate() {
            let color = COLORS[i % COLORS.len()];
            chart
                .draw_series(LineSeries::new(s.points.iter().copied(), color.stroke_width(2)))
                .map_err(|e| e.to_string())?
                .label(s.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2)));
        }
        if panel.series.len() > 1 {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 13))
                .draw()
                .map_err(|e| e.to_string())?;
        }
    }
    root.present().map_err(|e| e.to_string())
}

/// A snapshot of the robot in the x-z plane: the platform as a bar through its rotor disk,
/// the arm as a polyline from the mount through every joint to the end-effector.
pub struct Pose2d {
    pub platform: [(f64, f64); 2],
    pub arm: Vec<(f64, f64)>,
}

/// Time-lapse drawing of `poses` (oldest lightest), with optional obstacles (x, z, radius)
/// and the desired end-effector path.
pub fn time_lapse(
    path: &std::path::Path,
    title: &str,
    poses: &[Pose2d],
    obstacles: &[(f64, f64, f64)],
    desired: &[(f64, f64)],
) -> Result<(), String> {
    register_font();
    let root = BitMapBackend::new(path, (1100, 650)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let all = poses
        .iter()
        .flat_map(|p| p.platform.iter().chain(&p.arm).copied())
        .chain(desired.iter().copied())
        .chain(obstacles.iter().map(|o| (o.0, o.1)));
    let ((x0, x1), (y0, y1)) = bounds(all);
    // Equal scales on both axes, so angles look like angles.
    let (w, h) = (x1 - x0, y1 - y0);
    let aspect = 1000.0 / 560.0;
    let (x0, x1, y0, y1) = if w / h > aspect {
        let c = 0.5 * (y0 + y1);
        (x0, x1, c - 0.5 * w / aspect, c + 0.5 * w / aspect)
    } else {
        let c = 0.5 * (x0 + x1);
        (c - 0.5 * h * aspect, c + 0.5 * h * aspect, y0, y1)
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(55)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| e.to_string())?;
    chart.configure_mesh().x_desc("x [m]").y_desc("z [m]").label_style(("sans-serif", 13)).draw().map_err(|e| e.to_string())?;
    chart.draw_series(LineSeries::new(desired.iter().copied(), BLUE.stroke_width(2))).map_err(|e| e.to_string())?;
    for &(x, z, r) in obstacles {
        let circle: Vec<(f64, f64)> = (0..=40)
            .map(|k| {
                let a = k as f64 / 40.0 * std::f64::consts::TAU;
                (x + r * a.cos(), z + r * a.sin())
            })
            .collect();
        chart.draw_series(std::iter::once(Polygon::new(circle, RGBColor(120, 120, 120).filled()))).map_err(|e| e.to_string())?;
    }
    let n = poses.len().max(1);
    for (i, p) in poses.iter().enumerate() {
        let shade = 0.25 + 0.75 * (i + 1) as f64 / n as f64;
        let platform = RGBColor(20, 20, 20).mix(shade);
        let arm = RGBColor(214, 39, 40).mix(shade);
        chart.draw_series(LineSeries::new(p.platform.iter().copied(), platform.stroke_width(5))).map_err(|e| e.to_string())?;
        chart.draw_series(LineSeries::new(p.arm.iter().copied(), arm.stroke_width(3))).map_err(|e| e.to_string())?;
        if let Some(&e) = p.arm.last() {
            chart.draw_series(std::iter::once(Circle::new(e, 4, RED.filled()))).map_err(|e| e.to_string())?;
        }
    }
    root.present().map_err(|e| e.to_string())
}

/// Fig. 7: unstable trials per condition (bars, above) and box plots of the per-trial
/// position errors of the stable trials (below).
pub fn monte_carlo(path: &std::path::Path, conditions: &[(f64, usize, usize, Vec<f64>)], error_label: &str) -> Result<(), String> {
    register_font();
    let root = BitMapBackend::new(path, (1000, 800)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let (top, bottom) = root.split_vertically(330);
    let labels: Vec<String> = conditions.iter().map(|c| format!("k={}", c.0)).collect();
    let n = conditions.len();
    let max_trials = conditions.iter().map(|c| c.1).max().unwrap_or(1) as f64;
    let mut chart = ChartBuilder::on(&top)
        .caption("Unstable trials per condition", ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(55)
        .build_cartesian_2d(-0.5..(n as f64 - 0.5), 0.0..max_trials)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_labels(n)
        .x_label_formatter(&|x| labels.get(x.round() as usize).cloned().unwrap_or_default())
        .y_desc("unstable trials")
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())?;
    chart
        .draw_series(
            conditions
                .iter()
                .enumerate()
                .map(|(i, c)| Rectangle::new([(i as f64 - 0.3, 0.0), (i as f64 + 0.3, c.2 as f64)], RGBColor(214, 39, 40).filled())),
        )
        .map_err(|e| e.to_string())?;
    let max_err = conditions.iter().flat_map(|c| c.3.iter().copied()).fold(1e-6, f64::max) * 1.1;
    let mut chart = ChartBuilder::on(&bottom)
        .caption("Position error of the stable trials", ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(35)
        .y_label_area_size(70)
        .build_cartesian_2d(-0.5..(n as f64 - 0.5), 0.0..max_err)
        .map_err(|e| e.to_string())?;
    chart
        .configure_mesh()
        .x_labels(n)
        .x_label_formatter(&|x| labels.get(x.round() as usize).cloned().unwrap_or_default())
        .y_desc(error_label)
        .label_style(("sans-serif", 13))
        .draw()
        .map_err(|e| e.to_string())?;
    for (i, c) in conditions.iter().enumerate() {
        if c.3.is_empty() {
            continue;
        }
        let q = crate::experiments::stats::quartiles(&c.3);
        let x = i as f64;
        let style = RGBColor(31, 119, 180);
        chart
            .draw_series(std::iter::once(Rectangle::new([(x - 0.25, q.q1), (x + 0.25, q.q3)], style.stroke_width(2))))
            .map_err(|e| e.to_string())?;
        for (a, b) in [
            ((x - 0.25, q.median), (x + 0.25, q.median)),
            ((x, q.q3), (x, q.max)),
            ((x, q.min), (x, q.q1)),
            ((x - 0.12, q.max), (x + 0.12, q.max)),
            ((x - 0.12, q.min), (x + 0.12, q.min)),
        ] {
            chart.draw_series(LineSeries::new([a, b], style.stroke_width(2))).map_err(|e| e.to_string())?;
        }
    }
    root.present().map_err(|e| e.to_string())
}
