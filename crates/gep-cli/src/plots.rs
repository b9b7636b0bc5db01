//! Charts of a report (SVG, drawn with plotters): success rate, best fitness with its
//! quartile band, population mean, the Mann-Whitney p value per generation, mutation effect.

use std::path::{Path, PathBuf};

use anyhow::{Context, anyhow};
use plotters::prelude::*;

use crate::commands::report::{Experiment, curves};

const COLORS: [RGBColor; 4] = [
    RGBColor(30, 136, 229),
    RGBColor(229, 57, 53),
    RGBColor(67, 160, 71),
    RGBColor(142, 36, 170),
];

type Series = (String, Vec<(f64, f64)>, Option<Vec<(f64, f64, f64)>>);

/// A line chart of several series (each optionally with a band low..high).
fn line_chart(
    path: &Path,
    title: &str,
    y_label: &str,
    series: &[Series],
    y_range: Option<(f64, f64)>,
) -> anyhow::Result<()> {
    xy_chart(path, title, "generation", y_label, series, y_range)
}

/// Success rate against head size.
pub fn head_sweep(dir: &Path, points: &[(f64, f64)]) -> anyhow::Result<PathBuf> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create the plot folder", dir.display()))?;
    let path = dir.join("success-by-head.svg");
    let series = vec![("success rate".to_string(), points.to_vec(), None)];
    let y = Some((0.0, 1.0));
    xy_chart(
        &path,
        "Success rate against head size",
        "head size h",
        "share of runs successful",
        &series,
        y,
    )?;
    Ok(path)
}

/// A line chart with any x axis.
fn xy_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    y_range: Option<(f64, f64)>,
) -> anyhow::Result<()> {
    let root = SVGBackend::new(path, (800, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let xs = series.iter().flat_map(|s| s.1.iter().map(|p| p.0));
    let x_max = xs.fold(1.0f64, f64::max);
    let (y_min, y_max) = y_range.unwrap_or_else(|| {
        let ys: Vec<f64> = series
            .iter()
            .flat_map(|s| {
                s.1.iter()
                    .map(|p| p.1)
                    .chain(s.2.iter().flatten().flat_map(|b| [b.1, b.2]))
            })
            .filter(|v| v.is_finite())
            .collect();
        let lo = ys.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() && hi > lo {
            (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo))
        } else {
            (lo.min(0.0) - 1.0, hi.max(0.0) + 1.0)
        }
    });
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..x_max, y_min..y_max)
        .map_err(|e| anyhow!("{e}"))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    for (i, (name, points, band)) in series.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        if let Some(band) = band {
            let upper: Vec<(f64, f64)> = band.iter().map(|b| (b.0, b.2)).collect();
            let lower: Vec<(f64, f64)> = band.iter().rev().map(|b| (b.0, b.1)).collect();
            let polygon: Vec<(f64, f64)> = upper.into_iter().chain(lower).collect();
            chart
                .draw_series(std::iter::once(Polygon::new(polygon, c.mix(0.18))))
                .map_err(|e| anyhow!("{e}"))?;
        }
        chart
            .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(2)))
            .map_err(|e| anyhow!("{e}"))?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .position(SeriesLabelPosition::LowerRight)
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    root.present().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

fn points(v: &[f64]) -> Vec<(f64, f64)> {
    v.iter().enumerate().map(|(g, &y)| (g as f64, y)).collect()
}

/// Bars of mutation-effect shares (positive, neutral, negative) per experiment.
fn effect_chart(path: &Path, shares: &[(String, [f64; 3])]) -> anyhow::Result<()> {
    let root = SVGBackend::new(path, (800, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| anyhow!("{e}"))?;
    let n = shares.len() as f64;
    let mut chart = ChartBuilder::on(&root)
        .caption("Mutation effect", ("sans-serif", 22))
        .margin(16)
        .x_label_area_size(40)
        .y_label_area_size(64)
        .build_cartesian_2d(0.0..(3.0 * n + n), 0.0..1.0)
        .map_err(|e| anyhow!("{e}"))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(0)
        .x_desc("positive | neutral | negative, per experiment")
        .y_desc("share of mutants")
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    for (i, (name, s)) in shares.iter().enumerate() {
        let c = COLORS[i % COLORS.len()];
        let x0 = i as f64 * 4.0;
        chart
            .draw_series(s.iter().enumerate().map(|(k, &v)| {
                Rectangle::new(
                    [(x0 + k as f64 + 0.1, 0.0), (x0 + k as f64 + 0.9, v)],
                    c.filled(),
                )
            }))
            .map_err(|e| anyhow!("{e}"))?
            .label(name.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], c.filled()));
    }
    chart
        .configure_series_labels()
        .border_style(BLACK)
        .background_style(WHITE.mix(0.8))
        .draw()
        .map_err(|e| anyhow!("{e}"))?;
    root.present().map_err(|e| anyhow!("{e}"))?;
    Ok(())
}

/// Writes every chart of the report into `dir`; returns the files written.
pub fn write_all(
    dir: &Path,
    exps: &[&Experiment],
    comparison: Option<&serde_json::Value>,
) -> anyhow::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create the plot folder", dir.display()))?;
    let cs: Vec<_> = exps.iter().map(|e| curves(e)).collect();
    let mut out = Vec::new();
    let file = |name: &str| dir.join(name);
    let success: Vec<Series> = exps
        .iter()
        .zip(&cs)
        .map(|(e, c)| (e.label.clone(), points(&c.success_rate), None))
        .collect();
    line_chart(
        &file("success.svg"),
        "Success rate",
        "share of runs successful",
        &success,
        Some((0.0, 1.0)),
    )?;
    out.push(file("success.svg"));
    let best: Vec<Series> = exps
        .iter()
        .zip(&cs)
        .map(|(e, c)| {
            let med: Vec<f64> = c.best.iter().map(|q| q.median).collect();
            let band = c
                .best
                .iter()
                .enumerate()
                .map(|(g, q)| (g as f64, q.q1, q.q3))
                .collect();
            (
                format!("{} (median, Q1–Q3)", e.label),
                points(&med),
                Some(band),
            )
        })
        .collect();
    line_chart(
        &file("best.svg"),
        "Best fitness",
        "best fitness",
        &best,
        None,
    )?;
    out.push(file("best.svg"));
    let pop: Vec<Series> = exps
        .iter()
        .zip(&cs)
        .map(|(e, c)| {
            (
                format!("{} (mean over runs)", e.label),
                points(&c.population_mean.iter().map(|q| q.mean).collect::<Vec<_>>()),
                None,
            )
        })
        .collect();
    line_chart(
        &file("population-mean.svg"),
        "Population mean fitness",
        "mean fitness",
        &pop,
        None,
    )?;
    out.push(file("population-mean.svg"));
    if let Some(p) = comparison.and_then(|c| c["p_per_generation"].as_array()) {
        let pts: Vec<(f64, f64)> = p
            .iter()
            .enumerate()
            .filter_map(|(g, v)| v.as_f64().map(|v| (g as f64, v)))
            .collect();
        let threshold: Vec<(f64, f64)> = pts.iter().map(|&(g, _)| (g, 0.05)).collect();
        let series = vec![
            ("two-tailed p".to_string(), pts, None),
            ("p = 0.05".to_string(), threshold, None),
        ];
        line_chart(
            &file("pvalue.svg"),
            "Mann-Whitney p value per generation",
            "p",
            &series,
            Some((0.0, 1.0)),
        )?;
        out.push(file("pvalue.svg"));
    }
    let effects: Vec<(String, [f64; 3])> = exps
        .iter()
        .filter_map(|e| {
            let (mut p, mut z, mut n) = (0usize, 0usize, 0usize);
            for g in e.runs.iter().flat_map(|r| &r.generations) {
                if let Some(m) = g.mutation_effect {
                    p += m.positive;
                    z += m.neutral;
                    n += m.negative;
                }
            }
            let t = (p + z + n) as f64;
            (t > 0.0).then(|| (e.label.clone(), [p as f64 / t, z as f64 / t, n as f64 / t]))
        })
        .collect();
    if !effects.is_empty() {
        effect_chart(&file("mutation-effect.svg"), &effects)?;
        out.push(file("mutation-effect.svg"));
    }
    Ok(out)
}
