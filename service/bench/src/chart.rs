//! SVG charts (plotters): grouped bars per robot and task, lines over time, and a latency
//! histogram; every chart keeps its legend in a column of its own, beside the plot.

use std::path::Path;

use anyhow::anyhow;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// Width of the legend column on the right of every chart (px).
const LEGEND_W: u32 = 150;

type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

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

/// How a legend entry is drawn: a filled box (bars) or a line (series over time).
#[derive(Clone, Copy)]
enum Key {
    Box,
    Line,
}

/// The legend, in its own column: one entry per series, top down, never over the data.
fn legend(area: &Area<'_>, names: &[&str], key: Key) -> anyhow::Result<()> {
    let font = TextStyle::from(("sans-serif", 13).into_font());
    for (s, name) in names.iter().enumerate() {
        let color = COLORS[s % COLORS.len()];
        let y = 50 + 22 * s as i32;
        match key {
            Key::Box => area
                .draw(&Rectangle::new([(10, y - 6), (24, y + 6)], color.filled()))
                .map_err(err)?,
            Key::Line => area
                .draw(&PathElement::new(
                    vec![(6, y), (26, y)],
                    color.stroke_width(3),
                ))
                .map_err(err)?,
        }
        area.draw(&Text::new(
            name.to_string(),
            (32, y),
            font.clone().pos(Pos::new(HPos::Left, VPos::Center)),
        ))
        .map_err(err)?;
    }
    Ok(())
}

/// Draws the legend of `series` in its column and writes the file.
fn finish<T>(
    plot: &Area<'_>,
    key: &Area<'_>,
    series: &[(String, T)],
    kind: Key,
) -> anyhow::Result<()> {
    let names: Vec<&str> = series.iter().map(|(name, _)| name.as_str()).collect();
    legend(key, &names, kind)?;
    plot.present().map_err(err)
}

/// Splits a chart's canvas into the plot and the legend column.
fn canvas<'a>(path: &'a Path, width: u32, height: u32) -> anyhow::Result<(Area<'a>, Area<'a>)> {
    let root = SVGBackend::new(path, (width + LEGEND_W, height)).into_drawing_area();
    root.fill(&WHITE).map_err(err)?;
    Ok(root.split_horizontally(width))
}

/// A task name broken at its dashes into lines short enough to sit under one group.
fn label_lines(name: &str) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in name.split('-') {
        match lines.last_mut() {
            Some(last) if last.len() + word.len() < 11 => {
                last.push('-');
                last.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines
}

/// Bars of every series (e.g. a condition) for every group, groups gathered in clusters
/// (e.g. the tasks of one robot): `clusters` gives each cluster's name and its groups' names,
/// and every series holds one value per group, cluster after cluster. Group names are written
/// horizontally under their bars, cluster names under their groups, and clusters are set apart
/// by a rule. With `log`, the y axis is logarithmic (values <= 0 are drawn at the axis floor).
pub fn grouped_bars(
    path: &Path,
    title: &str,
    y_label: &str,
    clusters: &[(String, Vec<String>)],
    series: &[(String, Vec<f64>)],
    log: bool,
) -> anyhow::Result<()> {
    let groups: Vec<&str> = clusters
        .iter()
        .flat_map(|(_, g)| g.iter().map(String::as_str))
        .collect();
    let n = groups.len();
    let width = (120 + 84 * n).max(640) as u32;
    let (plot, key) = canvas(path, width, 480)?;
    let max = finite(series).fold(0.0f64, f64::max);
    let positive_min = finite(series)
        .filter(|v| *v > 0.0)
        .fold(f64::INFINITY, f64::min);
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
    let y_text = |y: &f64| {
        if log {
            format!("{:.0e}", 10f64.powf(*y))
        } else {
            format!("{y:.3}")
        }
    };
    let mut chart = ChartBuilder::on(&plot)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(80)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..n.max(1) as f64, y0..y1)
        .map_err(err)?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .y_label_formatter(&y_text)
        .y_desc(if log {
            format!("{y_label} (log scale)")
        } else {
            y_label.to_string()
        })
        .draw()
        .map_err(err)?;
    for (s, (_, values)) in series.iter().enumerate() {
        let color = COLORS[s % COLORS.len()];
        chart
            .draw_series(values.iter().enumerate().map(|(g, v)| {
                let x0 = g as f64 + 0.1 + bar * s as f64;
                Rectangle::new([(x0, y0), (x0 + bar, map(*v))], color.filled())
            }))
            .map_err(err)?;
    }
    // Group labels under their bars, cluster names under their groups, rules between clusters.
    let small =
        TextStyle::from(("sans-serif", 11).into_font()).pos(Pos::new(HPos::Center, VPos::Top));
    let big = TextStyle::from(("sans-serif", 14).into_font().style(FontStyle::Bold))
        .pos(Pos::new(HPos::Center, VPos::Top));
    let mut first = 0usize;
    for (c, (cluster, members)) in clusters.iter().enumerate() {
        for (i, group) in members.iter().enumerate() {
            let (x, y) = chart.backend_coord(&((first + i) as f64 + 0.5, y0));
            for (l, line) in label_lines(group).iter().enumerate() {
                plot.draw(&Text::new(
                    line.clone(),
                    (x, y + 6 + 13 * l as i32),
                    small.clone(),
                ))
                .map_err(err)?;
            }
        }
        let mid = first as f64 + members.len() as f64 / 2.0;
        let (x, y) = chart.backend_coord(&(mid, y0));
        plot.draw(&Text::new(cluster.clone(), (x, y + 50), big.clone()))
            .map_err(err)?;
        if c > 0 {
            let (xa, ya) = chart.backend_coord(&(first as f64, y1));
            let (_, yb) = chart.backend_coord(&(first as f64, y0));
            plot.draw(&PathElement::new(
                vec![(xa, ya), (xa, yb + 66)],
                BLACK.mix(0.35).stroke_width(1),
            ))
            .map_err(err)?;
        }
        first += members.len();
    }
    finish(&plot, &key, series, Key::Box)
}

/// Lines over time: every series sampled every `dt_s`.
pub fn lines(
    path: &Path,
    title: &str,
    y_label: &str,
    dt_s: f64,
    series: &[(String, Vec<f64>)],
) -> anyhow::Result<()> {
    let points: Vec<(String, Vec<(f64, f64)>)> = series
        .iter()
        .map(|(name, v)| {
            let xy = v.iter().enumerate().map(|(k, y)| (k as f64 * dt_s, *y));
            (name.clone(), xy.collect())
        })
        .collect();
    xy_lines(path, title, "time (s)", y_label, &points)
}

/// Lines through `(x, y)` points, one per series.
pub fn xy_lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<(f64, f64)>)],
) -> anyhow::Result<()> {
    let (plot, key) = canvas(path, 720, 360)?;
    let all = || {
        series
            .iter()
            .flat_map(|(_, v)| v.iter().copied())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let x_max = all().map(|p| p.0).fold(0.0f64, f64::max).max(1e-9);
    let y_max = all().map(|p| p.1).fold(0.0f64, f64::max);
    let mut chart = ChartBuilder::on(&plot)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0.0..x_max, 0.0..(y_max * 1.1).max(1e-6))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(err)?;
    for (s, (_, values)) in series.iter().enumerate() {
        let color = COLORS[s % COLORS.len()];
        chart
            .draw_series(LineSeries::new(
                values
                    .iter()
                    .copied()
                    .filter(|(x, y)| x.is_finite() && y.is_finite()),
                color.stroke_width(2),
            ))
            .map_err(err)?;
    }
    finish(&plot, &key, series, Key::Line)
}

/// A histogram of latencies (us) on a logarithmic time axis: per series, the fraction of its
/// samples in each of `bins` bins between the smallest and the largest sample, drawn as a step
/// line so that several series can be compared in one chart.
pub fn latency_histogram(
    path: &Path,
    title: &str,
    series: &[(String, Vec<f64>)],
    bins: usize,
) -> anyhow::Result<()> {
    let positive = || finite(series).filter(|v| *v > 0.0);
    let lo = positive().fold(f64::INFINITY, f64::min);
    let hi = positive().fold(0.0f64, f64::max);
    let (lo, hi) = if lo.is_finite() && hi > lo {
        (lo.log10(), hi.log10() + 1e-9)
    } else {
        (0.0, 1.0)
    };
    let bins = bins.max(1);
    let width = (hi - lo) / bins as f64;
    let steps: Vec<(String, Vec<(f64, f64)>)> = series
        .iter()
        .map(|(name, v)| {
            let mut count = vec![0usize; bins];
            let mut total = 0usize;
            for x in v.iter().filter(|x| x.is_finite() && **x > 0.0) {
                let b = (((x.log10() - lo) / width) as usize).min(bins - 1);
                count[b] += 1;
                total += 1;
            }
            let mut pts = Vec::with_capacity(2 * bins);
            for (b, c) in count.iter().enumerate() {
                let f = *c as f64 / total.max(1) as f64;
                pts.push((lo + width * b as f64, f));
                pts.push((lo + width * (b + 1) as f64, f));
            }
            (name.clone(), pts)
        })
        .collect();
    let (plot, key) = canvas(path, 720, 360)?;
    let y_max = steps
        .iter()
        .flat_map(|(_, p)| p.iter().map(|q| q.1))
        .fold(0.0f64, f64::max);
    let mut chart = ChartBuilder::on(&plot)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(lo..hi, 0.0..(y_max * 1.1).max(1e-6))
        .map_err(err)?;
    // Two significant digits: the ticks of a log axis fall between round numbers.
    let x_text = |x: &f64| {
        let v = 10f64.powf(*x);
        let unit = 10f64.powi(v.log10().floor() as i32 - 1);
        format!("{}", (v / unit).round() * unit)
    };
    chart
        .configure_mesh()
        .x_label_formatter(&x_text)
        .x_desc("latency (us, log scale)")
        .y_desc("fraction of samples")
        .draw()
        .map_err(err)?;
    for (s, (_, pts)) in steps.iter().enumerate() {
        let color = COLORS[s % COLORS.len()];
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), color.stroke_width(2)))
            .map_err(err)?;
    }
    finish(&plot, &key, series, Key::Line)
}
