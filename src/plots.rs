//! SVG plots of a campaign's results (plotters' SVG backend: no fonts or system libraries needed):
//! the drawing ([`xy_plot`], [`stacked_plot`]) and the plots a run writes ([`campaign_plots`],
//! [`trace_plot`]).
//!
//! ```no_run
//! use contact_station::plots::{xy_plot, Mark, Series};
//! let s = Series { label: "total bounce".into(), points: vec![(1.0, 2.4), (2.0, 2.3)], mark: Mark::Dots };
//! xy_plot("bounce.svg".as_ref(), "Bounce", "operation", "ms", &[s]).unwrap();
//! ```
//!
//! # Contract
//! - Each function writes one complete SVG file or returns an error; a plot with no points is still
//!   written (axes only) so the set of output files does not depend on the data. The file is
//!   written atomically (a temporary `.NAME.tmp` beside it, then a rename): never half a plot.
//! - Non-finite points are left out.

use crate::aggregate::{self, OperationSeries, Shape};
use plotters::prelude::*;
use station_core::record::OperationRecord;
use station_sim::runner::Trace;
use std::path::{Path, PathBuf};

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// Small filled circles.
    Dots,
    /// A line through the points in order.
    Line,
    /// A filled, translucent area: the points are its outline (an aggregated series' maxima
    /// forward, then its minima back). It takes the colour of the series after it and has no
    /// legend entry of its own.
    Band,
}

/// One named data series.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// (x, y) points.
    pub points: Vec<(f64, f64)>,
    /// Dots or line.
    pub mark: Mark,
}

/// A plot error (I/O or drawing), as text for the caller to report with the file name.
pub type PlotError = Box<dyn std::error::Error>;

const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(80, 80, 80),
];

fn bounds(series: &[&Series]) -> ((f64, f64), (f64, f64)) {
    let mut xs = (f64::INFINITY, f64::NEG_INFINITY);
    let mut ys = (f64::INFINITY, f64::NEG_INFINITY);
    for s in series {
        for &(x, y) in &s.points {
            if x.is_finite() && y.is_finite() {
                xs = (xs.0.min(x), xs.1.max(x));
                ys = (ys.0.min(y), ys.1.max(y));
            }
        }
    }
    let fix = |r: (f64, f64)| {
        if !r.0.is_finite() {
            (0.0, 1.0)
        } else if r.1 - r.0 < 1e-12 {
            (
                r.0 - 0.5_f64.max(r.0.abs() * 0.1),
                r.1 + 0.5_f64.max(r.1.abs() * 0.1),
            )
        } else {
            let pad = (r.1 - r.0) * 0.05;
            (r.0 - pad, r.1 + pad)
        }
    };
    (fix(xs), fix(ys))
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[&Series],
    color_offset: usize,
) -> Result<(), PlotError>
where
    DB::ErrorType: 'static,
{
    let ((x0, x1), (y0, y1)) = bounds(series);
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()?;
    let mut i = 0;
    for s in series {
        let color = COLORS[(i + color_offset) % COLORS.len()];
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        let drawn = match s.mark {
            Mark::Dots => {
                chart.draw_series(pts.iter().map(|&p| Circle::new(p, 2, color.filled())))?
            }
            Mark::Line => chart.draw_series(LineSeries::new(pts, color.stroke_width(1)))?,
            Mark::Band => {
                chart.draw_series(std::iter::once(Polygon::new(pts, color.mix(0.25).filled())))?;
                continue;
            }
        };
        i += 1;
        drawn
            .label(s.label.clone())
            .legend(move |(x, y)| Rectangle::new([(x, y - 4), (x + 12, y + 4)], color.filled()));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}

/// One x-y plot of several series into an SVG file.
pub fn xy_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<(), PlotError> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, 560)).into_drawing_area();
        root.fill(&WHITE)?;
        let refs: Vec<&Series> = series.iter().collect();
        draw_panel(&root, title, x_label, y_label, &refs, 0)?;
        root.present()?;
    }
    write_svg(path, &svg)
}

/// Writes a drawn SVG atomically ([`crate::output::write_atomically`]): a full disk or a kill
/// leaves the old file or none, never half a plot.
fn write_svg(path: &Path, svg: &str) -> Result<(), PlotError> {
    crate::output::write_atomically(path, |w| std::io::Write::write_all(w, svg.as_bytes()))?;
    Ok(())
}

/// A plot of stacked panels sharing the x axis label (e.g. voltage over current of one operation).
pub fn stacked_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    panels: &[(&str, Vec<Series>)],
) -> Result<(), PlotError> {
    let height = 320 * panels.len().max(1) as u32;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (900, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (i, ((y_label, series), area)) in panels.iter().zip(areas.iter()).enumerate() {
            let refs: Vec<&Series> = series.iter().collect();
            let t = if i == 0 { title } else { "" };
            draw_panel(area, t, x_label, y_label, &refs, i)?;
        }
        root.present()?;
    }
    write_svg(path, &svg)
}

/// A plot file that could not be written: the campaign's plots, a kept trace's, a switch's
/// figures. Its text is `PATH: WHY`.
#[derive(Debug)]
pub struct PlotFileError {
    /// The plot file.
    pub path: PathBuf,
    /// What went wrong.
    pub source: PlotError,
}

impl std::fmt::Display for PlotFileError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.source)
    }
}

impl std::error::Error for PlotFileError {}

/// One plot into `dir/file`, its failure naming the file; `file` on success.
pub(crate) fn plot_file(
    dir: &Path,
    file: &str,
    draw: impl FnOnce(&Path) -> Result<(), PlotError>,
) -> Result<String, PlotFileError> {
    let path = dir.join(file);
    draw(&path).map_err(|source| PlotFileError { path, source })?;
    Ok(file.to_string())
}

/// The series of a campaign's plots: the bounce times of the recorded operations with status ok,
/// (T'm, T'e) ms of each cycle, the resistance measurements (exact ones and lower bounds) against
/// the operation number.
pub struct CampaignPoints<'a> {
    /// Total and first bounce of the recorded operations, ms.
    pub operations: &'a OperationSeries,
    /// Cycle means.
    pub cycles: &'a [(f64, f64)],
    /// Contact resistance, exact measurements, mOhm.
    pub resistance: &'a aggregate::Series,
    /// Contact resistance, lower bounds (over range), mOhm.
    pub resistance_bounds: &'a aggregate::Series,
    /// The campaign's resistance bound, mOhm (its `resistance_mohm` limit, or the first
    /// measurement plus its `resistance_rise_mohm` limit; the lower of the two).
    pub resistance_limit_mohm: Option<f64>,
    /// The end of life of a resistance limit: (operation, mOhm) of the measurement that reached it.
    pub resistance_failure: Option<(f64, f64)>,
    /// The fresh contact's resistance band, mOhm ([`crate::life`]).
    pub initial_band_mohm: Option<[f64; 2]>,
    /// Where the resistance left it: (operation, mOhm).
    pub band_exit: Option<(f64, f64)>,
}

/// The campaign's three plots in `dir` (bounce_times.svg, subsequent_bounce.svg,
/// resistance.svg): their file names, in that order.
pub fn campaign_plots(dir: &Path, p: &CampaignPoints<'_>) -> Result<Vec<String>, PlotFileError> {
    Ok(vec![
        plot_file(dir, "bounce_times.svg", |path| {
            bounce_times_plot(path, p.operations)
        })?,
        plot_file(dir, "subsequent_bounce.svg", |path| {
            subsequent_bounce_plot(path, p.cycles)
        })?,
        plot_file(dir, "resistance.svg", |path| resistance_plot(path, p))?,
    ])
}

/// Resistance against operations, with the campaign's limit as a line, the fresh contact's band,
/// where the resistance left it, and the measurement that ended the switch's life marked.
fn resistance_plot(path: &Path, p: &CampaignPoints<'_>) -> Result<(), PlotError> {
    let mut series = drawn("four-wire R = U/I", p.resistance);
    if !p.resistance_bounds.is_empty() {
        series.extend(drawn(
            "lower bound (beyond the top range)",
            p.resistance_bounds,
        ));
    }
    let span = x_span(&[p.resistance, p.resistance_bounds]);
    if let (Some(limit), Some((first, last))) = (p.resistance_limit_mohm, span) {
        let end = p.resistance_failure.map_or(last, |(op, _)| op.max(last));
        series.push(line(
            &format!("limit {limit:.3} mOhm"),
            vec![(first, limit), (end, limit)],
        ));
    }
    if let (Some([lo, hi]), Some((first, last)), Some((op, r))) =
        (p.initial_band_mohm, span, p.band_exit)
    {
        series.push(line(
            &format!("initial band {lo:.3}-{hi:.3} mOhm"),
            vec![(first, hi), (last, hi), (last, lo), (first, lo)],
        ));
        series.push(Series {
            label: format!("left the initial band: operation {op:.0}, {r:.3} mOhm"),
            points: vec![(op, r)],
            mark: Mark::Dots,
        });
    }
    if let Some((op, r)) = p.resistance_failure {
        series.push(Series {
            label: format!("end of life: operation {op:.0}"),
            points: vec![(op, r)],
            mark: Mark::Dots,
        });
    }
    xy_plot(
        path,
        "Contact resistance against operations",
        "operation",
        "resistance (mOhm)",
        &series,
    )
}

/// The first and last x of the series' points or bins.
fn x_span(series: &[&aggregate::Series]) -> Option<(f64, f64)> {
    let mut span: Option<(f64, f64)> = None;
    for s in series {
        let xs: Vec<f64> = match s.shape() {
            Shape::Points(p) => p.iter().map(|p| p.0).collect(),
            Shape::Bins(b) => b.iter().map(|b| b.x).collect(),
        };
        for x in xs {
            span = Some(span.map_or((x, x), |(a, b)| (a.min(x), b.max(x))));
        }
    }
    span
}

/// How an aggregated series is drawn: its points as dots while there are few, else its bins'
/// min-max band and a line through their means.
fn drawn(label: &str, s: &aggregate::Series) -> Vec<Series> {
    match s.shape() {
        Shape::Points(p) => vec![dots(label, p.to_vec())],
        Shape::Bins(bins) => {
            let per_bin = s.len() as f64 / bins.len().max(1) as f64;
            let mut outline: Vec<(f64, f64)> = bins.iter().map(|b| (b.x, b.max)).collect();
            outline.extend(bins.iter().rev().map(|b| (b.x, b.min)));
            vec![
                Series {
                    label: String::new(),
                    points: outline,
                    mark: Mark::Band,
                },
                line(
                    &format!("{label}: mean and min-max of {per_bin:.0} a bin"),
                    bins.iter().map(|b| (b.x, b.mean())).collect(),
                ),
            ]
        }
    }
}

fn dots(label: &str, points: Vec<(f64, f64)>) -> Series {
    Series {
        label: label.into(),
        points,
        mark: Mark::Dots,
    }
}

fn line(label: &str, points: Vec<(f64, f64)>) -> Series {
    Series {
        label: label.into(),
        points,
        mark: Mark::Line,
    }
}

/// Total and first bounce of each kind against the operation number.
fn bounce_times_plot(path: &Path, ops: &OperationSeries) -> Result<(), PlotError> {
    let mut series = Vec::new();
    for (label, s) in [
        ("total, mechanical", &ops.total_mechanical),
        ("total, electrical", &ops.total_electrical),
        ("first bounce, mechanical", &ops.first_mechanical),
        ("first bounce, electrical", &ops.first_electrical),
    ] {
        series.extend(drawn(label, s));
    }
    xy_plot(
        path,
        "Bounce times against operation number",
        "operation",
        "time (ms)",
        &series,
    )
}

/// The cycle means T'e against T'm, with the line T'e = T'm.
fn subsequent_bounce_plot(path: &Path, cycles: &[(f64, f64)]) -> Result<(), PlotError> {
    let top = cycles.iter().map(|c| c.0).fold(0.5f64, f64::max);
    xy_plot(
        path,
        "Subsequent bounce per cycle: electrical T'e against mechanical T'm",
        "T'm (ms)",
        "T'e (ms)",
        &[
            dots("cycle means", cycles.to_vec()),
            line("T'e = T'm", vec![(0.0, 0.0), (top, top)]),
        ],
    )
}

/// The contact voltage over the current of one kept trace, against the time from the trigger.
pub fn trace_plot(path: &Path, record: &OperationRecord, trace: &Trace) -> Result<(), PlotError> {
    let t_ms = |i: usize| (i as f64 - trace.pretrigger as f64) * trace.sample_period_s * 1e3;
    let points = |samples: &[f32]| -> Vec<(f64, f64)> {
        samples
            .iter()
            .enumerate()
            .map(|(i, &x)| (t_ms(i), x as f64))
            .collect()
    };
    stacked_plot(
        path,
        &format!(
            "Operation {} ({}, {}): contact voltage and current",
            record.op,
            crate::rows::kind_name(record.kind),
            crate::rows::supply_name(record.supply)
        ),
        "time from trigger (ms)",
        &[
            (
                "contact voltage (V)",
                vec![line("voltage", points(&trace.volts))],
            ),
            ("current (A)", vec![line("current", points(&trace.amps))]),
        ],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_an_svg_with_the_series_and_labels() {
        let dir = std::env::temp_dir().join(format!("plots-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("a.svg");
        let s = Series {
            label: "mechanical".into(),
            points: vec![(1.0, 2.0), (2.0, f64::NAN), (3.0, 2.5)],
            mark: Mark::Dots,
        };
        xy_plot(&p, "Bounce times", "operation", "ms", &[s]).unwrap();
        let text = std::fs::read_to_string(&p).unwrap();
        assert!(text.starts_with("<svg"), "{}", &text[..40]);
        assert!(text.contains("Bounce times") && text.contains("mechanical"));
        assert_eq!(
            text.matches("<circle").count(),
            2,
            "NaN point must be left out"
        );
        let q = dir.join("b.svg");
        stacked_plot(&q, "Trace", "ms", &[("V", vec![]), ("A", vec![])]).unwrap();
        assert!(std::fs::read_to_string(&q).unwrap().contains("Trace"));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
