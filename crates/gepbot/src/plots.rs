//! Charts of a report (SVG and PNG, drawn with plotters): success rate, best fitness with its
//! quartile band, population mean, the Mann-Whitney p value per generation, mutation effect,
//! success against head size.

use std::path::{Path, PathBuf};
use std::sync::Once;

use anyhow::{Context, anyhow};
use gep_runfile::files;
use image::ImageEncoder;
use plotters::coord::Shift;
use plotters::prelude::*;

use crate::analysis::statistics::mutation_shares;
use crate::analysis::{Comparison, ExperimentRuns, curves};

/// DejaVu Sans (licence in assets/), so PNG charts have their text on any machine.
const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const SIZE: (u32, u32) = (800, 480);
const COLORS: [RGBColor; 4] = [
    RGBColor(30, 136, 229),
    RGBColor(229, 57, 53),
    RGBColor(67, 160, 71),
    RGBColor(142, 36, 170),
];

/// A named line, optionally with a band (x, low, high).
type Series = (String, Vec<(f64, f64)>, Option<Vec<(f64, f64, f64)>>);

/// Something drawable on any plotters backend.
trait Chart {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()>;
}

fn fail<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("drawing a chart: {e}")
}

/// Draws `chart` as `<stem>.svg` and `<stem>.png` in `dir` (a folder checked to be new or
/// `--force`d: a chart there is replaced, a link there replaced, never followed); returns the
/// SVG's path. Each chart is drawn in memory and written whole ([`files::write_new`]), so none
/// is ever left truncated under its name.
fn save(dir: &Path, stem: &str, chart: &impl Chart) -> anyhow::Result<PathBuf> {
    static FONT_ONCE: Once = Once::new();
    FONT_ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, SIZE).into_drawing_area();
        chart.draw(&root)?;
        root.present().map_err(fail)?;
    }
    let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area();
        chart.draw(&root)?;
        root.present().map_err(fail)?;
    }
    let mut encoded = Vec::new();
    image::codecs::png::PngEncoder::new(&mut encoded)
        .write_image(&rgb, SIZE.0, SIZE.1, image::ColorType::Rgb8)
        .map_err(|e| anyhow!("{}: cannot encode the chart: {e}", png.display()))?;
    files::write_new(&svg, text.as_bytes(), &[], true)?;
    files::write_new(&png, &encoded, &[], true)?;
    Ok(svg)
}

/// Lines over an x axis of whole numbers (generations, head sizes), with the legend in a
/// strip below the data.
struct Lines<'a> {
    title: &'a str,
    x_label: &'a str,
    y_label: &'a str,
    series: Vec<Series>,
    y_range: Option<(f64, f64)>,
    /// A logarithmic y axis (p values).
    log_y: bool,
    /// Said on the chart instead of data that is missing (e.g. every p undefined).
    note: Option<String>,
}

impl Lines<'_> {
    fn y_range(&self) -> (f64, f64) {
        self.y_range.unwrap_or_else(|| {
            let ys: Vec<f64> = self
                .series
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
            } else if lo.is_finite() {
                (lo - 1.0, lo + 1.0)
            } else {
                (0.0, 1.0)
            }
        })
    }

    fn x_range(&self) -> (f64, f64) {
        let xs = || self.series.iter().flat_map(|s| s.1.iter().map(|p| p.0));
        (
            xs().fold(f64::INFINITY, f64::min).min(0.0),
            xs().fold(1.0f64, f64::max),
        )
    }

    /// Draws axes and series into `area` on a y axis made by `y`.
    fn plot<DB: DrawingBackend, Y>(&self, area: &DrawingArea<DB, Shift>, y: Y) -> anyhow::Result<()>
    where
        Y: plotters::coord::ranged1d::AsRangedCoord<Value = f64>,
        Y::CoordDescType: plotters::coord::ranged1d::ValueFormatter<f64>,
    {
        let (x_min, x_max) = self.x_range();
        let mut chart = ChartBuilder::on(area)
            .caption(self.title, ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(x_min..x_max, y)
            .map_err(fail)?;
        let ticks = ((x_max - x_min).round() as usize + 1).clamp(2, 11);
        chart
            .configure_mesh()
            .x_desc(self.x_label)
            .y_desc(self.y_label)
            .x_labels(ticks)
            .x_label_formatter(&|x| format!("{x:.0}"))
            .draw()
            .map_err(fail)?;
        for (i, (_, points, band)) in self.series.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            if let Some(band) = band {
                let upper = band.iter().map(|b| (b.0, b.2));
                let lower = band.iter().rev().map(|b| (b.0, b.1));
                let polygon: Vec<(f64, f64)> = upper.chain(lower).collect();
                chart
                    .draw_series(std::iter::once(Polygon::new(polygon, c.mix(0.18))))
                    .map_err(fail)?;
            }
            chart
                .draw_series(LineSeries::new(points.iter().copied(), c.stroke_width(2)))
                .map_err(fail)?;
        }
        Ok(())
    }
}

impl Chart for Lines<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(fail)?;
        let rows = self.series.len().div_ceil(2) as u32;
        let (data, strip) = root.split_vertically(SIZE.1 - 8 - 22 * rows);
        let (y_min, y_max) = self.y_range();
        if self.log_y {
            self.plot(&data, (y_min.max(1e-12)..y_max).log_scale())?;
        } else {
            self.plot(&data, y_min..y_max)?;
        }
        if let Some(note) = &self.note {
            data.draw(&Text::new(
                note.clone(),
                (96, SIZE.1 as i32 / 3),
                ("sans-serif", 18).into_font().color(&BLACK),
            ))
            .map_err(fail)?;
        }
        // the legend: two entries a row, below the data
        for (i, (name, _, _)) in self.series.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            let (x, y) = (80 + (i as i32 % 2) * 360, 8 + (i as i32 / 2) * 22);
            strip
                .draw(&PathElement::new(
                    vec![(x, y + 7), (x + 24, y + 7)],
                    c.stroke_width(3),
                ))
                .map_err(fail)?;
            strip
                .draw(&Text::new(name.clone(), (x + 32, y), ("sans-serif", 15)))
                .map_err(fail)?;
        }
        Ok(())
    }
}

/// Bars of mutation-effect shares (positive, neutral, negative) per experiment.
struct Effects(Vec<(String, [f64; 3])>);

impl Chart for Effects {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> anyhow::Result<()> {
        root.fill(&WHITE).map_err(fail)?;
        let n = self.0.len() as f64;
        let mut chart = ChartBuilder::on(root)
            .caption("Mutation effect", ("sans-serif", 22))
            .margin(16)
            .x_label_area_size(40)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..(4.0 * n), 0.0..1.0)
            .map_err(fail)?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(0)
            .x_desc("positive | neutral | negative, per experiment")
            .y_desc("share of mutants")
            .draw()
            .map_err(fail)?;
        for (i, (name, s)) in self.0.iter().enumerate() {
            let c = COLORS[i % COLORS.len()];
            let x0 = i as f64 * 4.0;
            chart
                .draw_series(s.iter().enumerate().map(|(k, &v)| {
                    Rectangle::new(
                        [(x0 + k as f64 + 0.1, 0.0), (x0 + k as f64 + 0.9, v)],
                        c.filled(),
                    )
                }))
                .map_err(fail)?
                .label(name.as_str())
                .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 15, y + 5)], c.filled()));
        }
        chart
            .configure_series_labels()
            .border_style(BLACK)
            .background_style(WHITE.mix(0.8))
            .draw()
            .map_err(fail)?;
        Ok(())
    }
}

fn points(v: &[f64]) -> Vec<(f64, f64)> {
    v.iter().enumerate().map(|(g, &y)| (g as f64, y)).collect()
}

fn make_dir(dir: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("{}: cannot create the plot folder", dir.display()))
}

/// Success rate against head size (`points` = (head, rate)).
pub fn head_sweep(dir: &Path, points: &[(f64, f64)]) -> anyhow::Result<PathBuf> {
    make_dir(dir)?;
    let chart = Lines {
        title: "Success rate against head size",
        x_label: "head size h",
        y_label: "share of runs successful",
        series: vec![("success rate".to_string(), points.to_vec(), None)],
        y_range: Some((0.0, 1.0)),
        log_y: false,
        note: None,
    };
    save(dir, "success-by-head", &chart)
}

/// Writes every chart of the report into `dir` (SVG and PNG); returns the SVG files.
pub fn write_all(
    dir: &Path,
    exps: &[&ExperimentRuns],
    comparison: Option<&Comparison>,
) -> anyhow::Result<Vec<PathBuf>> {
    make_dir(dir)?;
    let cs: Vec<_> = exps.iter().map(|e| curves(e)).collect();
    let lines = |title, y_label, series, y_range| Lines {
        title,
        x_label: "generation",
        y_label,
        series,
        y_range,
        log_y: false,
        note: None,
    };
    let mut out = Vec::new();
    let success = exps
        .iter()
        .zip(&cs)
        .map(|(e, c)| (e.label.clone(), points(&c.success_rate), None))
        .collect();
    out.push(save(
        dir,
        "success",
        &lines(
            "Success rate",
            "share of runs successful",
            success,
            Some((0.0, 1.0)),
        ),
    )?);
    let best = exps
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
    let mut best: Vec<Series> = best;
    if let Some(e) = exps.first() {
        let last = cs.iter().map(|c| c.best.len()).max().unwrap_or(1).max(1) - 1;
        let line = vec![(0.0, e.success), (last as f64, e.success)];
        best.push((format!("success predicate {}", e.success), line, None));
    }
    out.push(save(
        dir,
        "best",
        &lines("Best fitness", "best fitness", best, None),
    )?);
    let pop = exps
        .iter()
        .zip(&cs)
        .map(|(e, c)| {
            let m: Vec<f64> = c.population_mean.iter().map(|q| q.mean).collect();
            (format!("{} (mean over runs)", e.label), points(&m), None)
        })
        .collect();
    out.push(save(
        dir,
        "population-mean",
        &lines("Population mean fitness", "mean fitness", pop, None),
    )?);
    if let Some(p) = comparison.map(|c| &c.p_per_generation) {
        let pts: Vec<(f64, f64)> = p
            .iter()
            .enumerate()
            .filter_map(|(g, v)| v.filter(|v| v.is_finite()).map(|v| (g as f64, v)))
            .collect();
        let last = p.len().max(1) - 1;
        let threshold = vec![(0.0, 0.05), (last as f64, 0.05)];
        let note = pts
            .is_empty()
            .then(|| "p is undefined in every generation (all values tied)".to_string());
        let low = pts.iter().map(|q| q.1).fold(1e-4, f64::min).max(1e-12);
        let series = vec![
            ("two-tailed p".to_string(), pts, None),
            ("p = 0.05".to_string(), threshold, None),
        ];
        out.push(save(
            dir,
            "pvalue",
            &Lines {
                log_y: true,
                note,
                ..lines(
                    "Mann-Whitney p value per generation",
                    "p (log scale)",
                    series,
                    Some((low, 1.0)),
                )
            },
        )?);
    }
    let effects: Vec<(String, [f64; 3])> = exps
        .iter()
        .filter_map(|e| {
            let m = mutation_shares(e)?;
            Some((e.label.clone(), [m.positive, m.neutral, m.negative]))
        })
        .collect();
    if !effects.is_empty() {
        out.push(save(dir, "mutation-effect", &Effects(effects))?);
    }
    Ok(out)
}
