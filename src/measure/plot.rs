//! The time-against-error plot of `raio bench error`, drawn with plotters' SVG backend: mean FLIP
//! and RMSE against render time (log-log) for the spp sweep, the adaptive thresholds, the
//! area-light sample counts, the BVH presets and the path integrator's series, all against the
//! high-quality reference, and
//! mean FLIP against time for the shading methods, against the Phong-shaded render.

use std::path::Path;

use crate::error::{Error, Result};
use crate::film::atomic_write::write_atomically;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::error_sweep::Row;

/// A point of one of the plotted sections: (seconds, error, label).
type Point = (f64, f64, String);

/// How a row's error is read for one panel.
type Metric = fn(&Row) -> Option<f64>;

type Panel<'a> = DrawingArea<SVGBackend<'a>, Shift>;

const GREEN: RGBColor = RGBColor(0, 140, 60);
const TEAL: RGBColor = RGBColor(0, 150, 170);
const ORANGE: RGBColor = RGBColor(230, 120, 0);
const PURPLE: RGBColor = RGBColor(130, 40, 170);
const GREY: RGBColor = RGBColor(110, 110, 110);
const BROWN: RGBColor = RGBColor(140, 80, 30);

/// The sections drawn against the reference: (section, colour, legend, joined by a line). A new
/// row kind is one more entry.
const SWEEPS: [(&str, RGBColor, &str, bool); 11] = [
    ("spp", BLUE, "samples per pixel", true),
    ("adaptive", ORANGE, "adaptive threshold", true),
    ("lights", PURPLE, "area-light samples", true),
    ("environment", TEAL, "environment samples", true),
    ("bvh", RED, "BVH build preset", false),
    ("path sobol", GREEN, "path: Sobol', MIS, roulette", true),
    (
        "path independent",
        ORANGE,
        "path: independent numbers",
        true,
    ),
    (
        "path light only",
        PURPLE,
        "path: light sampling alone",
        true,
    ),
    ("path bsdf only", BROWN, "path: BSDF sampling alone", true),
    ("path no roulette", GREY, "path: no Russian roulette", true),
    (
        "path power lights",
        RED,
        "path: lights by power alone",
        true,
    ),
];

fn points(rows: &[Row], section: &str, metric: Metric, positive: bool) -> Vec<Point> {
    rows.iter()
        .filter(|r| r.section == section && r.render_s > 0.0)
        .filter_map(|r| {
            let e = metric(r)?;
            (e.is_finite() && (e > 0.0 || !positive)).then(|| (r.render_s, e, r.setting.clone()))
        })
        .collect()
}

fn flip(r: &Row) -> Option<f64> {
    r.error.map(|e| e.mean_flip)
}

fn rmse(r: &Row) -> Option<f64> {
    r.error.map(|e| e.rmse)
}

/// The range around `values` on a log axis: a little margin each side, never empty.
fn log_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    if lo.is_finite() && hi > 0.0 {
        (lo / 1.6, hi * 1.6)
    } else {
        (0.1, 10.0)
    }
}

/// A time axis label: two decimals down to 0.01 s (and at 0), scientific below.
fn seconds_label(v: &f64) -> String {
    if *v >= 0.01 || *v == 0.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.1e}")
    }
}

fn failed(path: &Path, what: &str, e: impl std::fmt::Display) -> Error {
    Error::file(path, format!("cannot draw the {what}: {e}"))
}

/// Pixel offset of the label of point `i`: alternately above and below, so neighbours do not
/// collide.
fn label_offset(i: usize) -> (i32, i32) {
    (6, if i.is_multiple_of(2) { -16 } else { 6 })
}

/// Draws `pts` as labelled dots on `chart`; `None` when there is nothing to draw.
macro_rules! dots {
    ($chart:expr, $pts:expr, $color:expr, $path:expr) => {
        $chart
            .draw_series($pts.iter().enumerate().map(|(i, p)| {
                EmptyElement::at((p.0, p.1))
                    + Circle::new((0, 0), 4, $color.filled())
                    + Text::new(p.2.clone(), label_offset(i), ("sans-serif", 12))
            }))
            .map_err(|e| failed($path, "points", e))
    };
}

/// One log-log panel: every section of [`SWEEPS`] against the reference.
fn sweep_panel(panel: &Panel, path: &Path, rows: &[Row], name: &str, metric: Metric) -> Result<()> {
    let series: Vec<Vec<Point>> = SWEEPS
        .iter()
        .map(|s| points(rows, s.0, metric, true))
        .collect();
    let (x0, x1) = log_range(series.iter().flatten().map(|p| p.0));
    let (y0, y1) = log_range(series.iter().flatten().map(|p| p.1));
    let mut chart = ChartBuilder::on(panel)
        .caption(format!("{name} against the reference"), ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale())
        .map_err(|e| failed(path, "axes", e))?;
    chart
        .configure_mesh()
        .x_labels(6)
        .y_labels(6)
        .x_desc("render time (s)")
        .y_desc(name)
        .x_label_formatter(&seconds_label)
        .y_label_formatter(&|v| format!("{v:.1e}"))
        .draw()
        .map_err(|e| failed(path, "grid", e))?;
    for ((_, colour, legend, joined), pts) in SWEEPS.iter().zip(&series) {
        if pts.is_empty() {
            continue;
        }
        if *joined {
            chart
                .draw_series(LineSeries::new(pts.iter().map(|p| (p.0, p.1)), colour))
                .map_err(|e| failed(path, "curve", e))?;
        }
        let colour = *colour;
        dots!(chart, pts, colour, path)?
            .label(*legend)
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, colour.filled()));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperRight)
        .border_style(BLACK)
        .background_style(WHITE.mix(0.85))
        .draw()
        .map_err(|e| failed(path, "legend", e))
}

/// The linear panel of the shading methods against the Phong-shaded render (Phong is 0).
fn shading_panel(panel: &Panel, path: &Path, rows: &[Row]) -> Result<()> {
    let shading = points(rows, "shading", flip, false);
    let x1 = shading.iter().map(|p| p.0).fold(0.0, f64::max).max(1e-6) * 1.3;
    let y1 = shading.iter().map(|p| p.1).fold(0.0, f64::max).max(1e-6) * 1.3;
    let mut chart = ChartBuilder::on(panel)
        .caption("shading: mean FLIP against Phong", ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x1, 0.0..y1)
        .map_err(|e| failed(path, "axes", e))?;
    chart
        .configure_mesh()
        .x_labels(5)
        .y_labels(6)
        .x_desc("render time (s)")
        .y_desc("mean FLIP")
        .x_label_formatter(&seconds_label)
        .y_label_formatter(&|v| format!("{v:.1e}"))
        .draw()
        .map_err(|e| failed(path, "grid", e))?;
    dots!(chart, shading, GREEN, path)?;
    Ok(())
}

/// Draws the plot to `path` (SVG), written atomically.
pub fn draw(rows: &[Row], path: &Path, title: &str) -> Result<()> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (1500, 520)).into_drawing_area();
        root.fill(&WHITE)
            .map_err(|e| failed(path, "background", e))?;
        let root = root
            .titled(
                &format!("raio bench error: time against error, {title}"),
                ("sans-serif", 20),
            )
            .map_err(|e| failed(path, "title", e))?;
        let panels = root.split_evenly((1, 3));
        sweep_panel(&panels[0], path, rows, "mean FLIP", flip)?;
        sweep_panel(&panels[1], path, rows, "RMSE", rmse)?;
        shading_panel(&panels[2], path, rows)?;
        root.present().map_err(|e| failed(path, "file", e))?;
    }
    write_atomically(path, |temp| {
        std::fs::write(temp, &svg).map_err(|e| e.to_string())
    })
}
