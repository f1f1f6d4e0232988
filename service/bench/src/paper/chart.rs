//! SVG charts of the report (plotters): grouped bars per robot and task, lines over time.

use std::path::Path;

use anyhow::anyhow;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("chart: {e}")
}

/// The finite values of every series.
fn finite(series: &[(String, Vec<f64>)]) -> impl Iterator<Item = f64> + '_ {
    series
        .iter()
        .flat_map(|(_, v)| v.iter().copied())
        .filter(|v| v.is_finite())
}

type Chart<'a> = ChartContext<'a, SVGBackend<'a>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws the legend and writes the file.
fn finish(mut chart: Chart<'_>, root: &DrawingArea<SVGBackend<'_>, Shift>) -> anyhow::Result<()> {
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    root.present().map_err(err)
}

/// Bars of every series (e.g. a condition) for every group (e.g. a robot-task pair). With
/// `log`, the y axis is logarithmic (values <= 0 are drawn at the axis floor).
pub fn grouped_bars(
    path: &Path,
    title: &str,
    y_label: &str,
    groups: &[String],
    series: &[(String, Vec<f64>)],
    log: bool,
) -> anyhow::Result<()> {
    let width = (160 + 70 * groups.len()).max(640) as u32;
    let root = SVGBackend::new(path, (width, 440)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let max = finite(series).fold(0.0f64, f64::max);
    let positive_min = finite(series)
        .filter(|v| *v > 0.0)
        .fold(f64::INFINITY, f64::min);
    let n = groups.len();
    let k = series.len().max(1);
    let bar = 0.8 / k as f64;
    // A log axis is drawn as log10 of the values on a linear axis, labelled in powers of 10.
    let floor = if log && positive_min.is_finite() {
        positive_min / 3.0
    } else {
        1e-3
    };
    let map = |v: f64| -> f64 {
        let v = if v.is_finite() { v } else { 0.0 };
        if log { v.max(floor).log10() } else { v }
    };
    let (y0, y1) = if log {
        (floor.log10(), (max * 3.0).max(floor * 10.0).log10())
    } else {
        (0.0, if max > 0.0 { max * 1.1 } else { 1.0 })
    };
    let labels = |x: &f64| {
        let i = x.floor() as usize;
        if (x - x.floor() - 0.5).abs() < 1e-6 && i < n {
            groups[i].clone()
        } else {
            String::new()
        }
    };
    let y_text = |y: &f64| {
        if log {
            format!("{:.0e}", 10f64.powf(*y))
        } else {
            format!("{y:.3}")
        }
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(90)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..n as f64, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(2 * n + 1)
        .x_label_formatter(&labels)
        .y_label_formatter(&y_text)
        .x_label_style(
            ("sans-serif", 11)
                .into_font()
                .transform(FontTransform::Rotate90),
        )
        .y_desc(if log {
            format!("{y_label} (log scale)")
        } else {
            y_label.to_string()
        })
        .draw()
        .map_err(err)?;
    for (s, (name, values)) in series.iter().enumerate() {
        let color = COLORS[s % COLORS.len()];
        chart
            .draw_series(values.iter().enumerate().map(|(g, v)| {
                let x0 = g as f64 + 0.1 + bar * s as f64;
                Rectangle::new([(x0, y0), (x0 + bar, map(*v))], color.filled())
            }))
            .map_err(err)?
            .label(name.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], color.filled()));
    }
    finish(chart, &root)
}

/// Lines over time: every series sampled every `dt_s`.
pub fn lines(
    path: &Path,
    title: &str,
    y_label: &str,
    dt_s: f64,
    series: &[(String, Vec<f64>)],
) -> anyhow::Result<()> {
    let root = SVGBackend::new(path, (720, 360)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    let len = series
        .iter()
        .map(|(_, v)| v.len())
        .max()
        .unwrap_or(1)
        .max(1);
    let max = finite(series).fold(0.0f64, f64::max);
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..len as f64 * dt_s, 0.0..(max * 1.1).max(1e-6))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("time (s)")
        .y_desc(y_label)
        .draw()
        .map_err(err)?;
    for (s, (name, values)) in series.iter().enumerate() {
        let color = COLORS[s % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                values
                    .iter()
                    .enumerate()
                    .map(|(k, v)| (k as f64 * dt_s, *v)),
                color.stroke_width(2),
            ))
            .map_err(err)?
            .label(name.clone())
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
            });
    }
    finish(chart, &root)
}
