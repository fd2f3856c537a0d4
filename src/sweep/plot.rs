//! Where the tracker breaks: one PNG per key metric and swept parameter, each run a point
//! (metric against the parameter's value), with the mean of the runs in each of ten bins
//! of the parameter (or at each choice) as a line. Text parameters are placed at their
//! index with the value as the tick label.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::HarnessError;

use super::spec::Param;
use super::table::{Cell, Table};

/// The metrics plotted against every parameter.
pub const KEY_METRICS: [&str; 6] = [
    "recall",
    "precision",
    "idf1",
    "tip_error_median_mm",
    "touch_f1",
    "false_touches_per_min",
];

/// Writes the plots into `dir` (created); the files written, or `None` when no font was
/// found (nothing written).
pub fn write_plots(
    dir: &Path,
    table: &Table,
    params: &[Param],
) -> Result<Option<Vec<PathBuf>>, HarnessError> {
    let Some(font) = crate::report::font() else {
        return Ok(None);
    };
    std::fs::create_dir_all(dir).map_err(|source| HarnessError::Io {
        path: dir.into(),
        source,
    })?;
    let col = |name: &str| table.columns.iter().position(|c| c.name == name);
    let mut files = Vec::new();
    for p in params {
        let Some(pi) = col(&p.name) else { continue };
        let labels = text_labels(table, pi);
        for m in KEY_METRICS {
            let Some(mi) = col(m) else { continue };
            let points: Vec<(f64, f64)> = table
                .rows
                .iter()
                .filter_map(|r| {
                    let y = r[mi].number()?;
                    let x = match &r[pi] {
                        Cell::Text(t) => labels.iter().position(|l| l == t)? as f64,
                        c => c.number()?,
                    };
                    Some((x, y))
                })
                .collect();
            let path = dir.join(format!("{}-vs-{}.png", m, file_stem(&p.name)));
            scatter(&path, &points, &p.name, m, &labels, font)?;
            files.push(path);
        }
    }
    Ok(Some(files))
}

fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The distinct text values of column `i`, in order of first appearance (empty for a
/// numeric column).
fn text_labels(table: &Table, i: usize) -> Vec<String> {
    let mut labels: Vec<String> = Vec::new();
    for r in &table.rows {
        if let Cell::Text(t) = &r[i] {
            if !labels.contains(t) {
                labels.push(t.clone());
            }
        }
    }
    labels
}

/// The mean of `points`' y in ten equal bins of x (or at each category).
fn binned_means(points: &[(f64, f64)], categories: usize) -> Vec<(f64, f64)> {
    let (lo, hi) = extent(points.iter().map(|p| p.0));
    let bins = if categories > 0 { categories } else { 10 };
    let index = |x: f64| {
        if categories > 0 {
            x as usize
        } else {
            (((x - lo) / (hi - lo).max(1e-12) * bins as f64) as usize).min(bins - 1)
        }
    };
    let mut sums = vec![(0.0, 0.0, 0usize); bins];
    for &(x, y) in points {
        let b = &mut sums[index(x)];
        *b = (b.0 + x, b.1 + y, b.2 + 1);
    }
    sums.into_iter()
        .filter(|b| b.2 > 0)
        .map(|(sx, sy, n)| (sx / n as f64, sy / n as f64))
        .collect()
}

fn extent(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v.fold((f64::MAX, f64::MIN), |(a, b), x| (a.min(x), b.max(x)));
    if lo > hi {
        (0.0, 1.0)
    } else if lo == hi {
        (lo - 0.5, hi + 0.5)
    } else {
        let pad = (hi - lo) * 0.05;
        (lo - pad, hi + pad)
    }
}

fn scatter(
    path: &Path,
    points: &[(f64, f64)],
    x_name: &str,
    y_name: &str,
    labels: &[String],
    font: &str,
) -> Result<(), HarnessError> {
    let e = crate::report::plot_err(path);
    let root = BitMapBackend::new(path, (640, 420)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
    let (x0, x1) = extent(points.iter().map(|p| p.0));
    let (y0, y1) = extent(points.iter().map(|p| p.1));
    let mut chart = ChartBuilder::on(&root)
        .caption(
            format!("{y_name} against {x_name} ({} runs)", points.len()),
            (font, 16),
        )
        .margin(10)
        .x_label_area_size(36)
        .y_label_area_size(52)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|x| e(x.to_string()))?;
    let label = |x: &f64| {
        if labels.is_empty() {
            format!("{x:.3}")
        } else {
            let i = x.round();
            if (x - i).abs() < 1e-6 && i >= 0.0 {
                labels.get(i as usize).cloned().unwrap_or_default()
            } else {
                String::new()
            }
        }
    };
    chart
        .configure_mesh()
        .x_desc(x_name)
        .y_desc(y_name)
        .x_label_formatter(&label)
        .label_style((font, 12))
        .draw()
        .map_err(|x| e(x.to_string()))?;
    let blue = RGBColor(0, 110, 220);
    chart
        .draw_series(
            points
                .iter()
                .map(|&p| Circle::new(p, 2, blue.mix(0.5).filled())),
        )
        .map_err(|x| e(x.to_string()))?;
    chart
        .draw_series(LineSeries::new(
            binned_means(points, labels.len()),
            RGBColor(230, 120, 0).stroke_width(2),
        ))
        .map_err(|x| e(x.to_string()))?;
    root.present().map_err(|x| e(x.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bins_average_their_points() {
        let pts = [(0.0, 1.0), (0.05, 3.0), (1.0, 10.0)];
        assert_eq!(binned_means(&pts, 0), vec![(0.025, 2.0), (1.0, 10.0)]);
        let cats = [(0.0, 1.0), (1.0, 2.0), (1.0, 4.0)];
        assert_eq!(binned_means(&cats, 2), vec![(0.0, 1.0), (1.0, 3.0)]);
    }
}
