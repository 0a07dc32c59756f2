//! The report as text (an aligned table), CSV or JSON.

use super::{Report, Row};
use serde::Serialize;

/// The report's formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// An aligned table with a line per figure.
    Text,
    /// One CSV row per figure, the per-seed values joined by `;`.
    Csv,
    /// One JSON document.
    Json,
}

/// `x` with `digits` decimals (`n/a` when not finite).
fn num(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        "n/a".into()
    }
}

/// The row's result in words.
pub fn verdict(row: &Row) -> &'static str {
    match (row.mean_ok, row.spread_ok) {
        (true, true) => "pass",
        (false, true) => "FAIL (mean)",
        (true, false) => "FAIL (spread)",
        (false, false) => "FAIL (mean, spread)",
    }
}

/// The thesis column: the statement, or the value with its unit.
fn thesis(row: &Row) -> String {
    let f = row.figure;
    if !f.thesis_text.is_empty() {
        f.thesis_text.to_string()
    } else {
        num(f.thesis, f.digits)
    }
}

/// `mean ± sd (min..max)`.
pub fn model(row: &Row) -> String {
    let d = row.figure.digits;
    let s = &row.stats;
    format!(
        "{} ± {} ({}..{})",
        num(s.mean, d),
        num(s.sd, d.max(1) + 1),
        num(s.min, d),
        num(s.max, d)
    )
}

/// The report as an aligned text table.
pub fn text(report: &Report) -> String {
    let header = [
        "figure", "thesis", "model", "unit", "tol", "sd bound", "result", "on", "what",
    ];
    let mut lines: Vec<[String; 9]> = vec![header.map(String::from)];
    for row in &report.rows {
        let f = row.figure;
        lines.push([
            f.name.to_string(),
            thesis(row),
            model(row),
            f.unit.to_string(),
            f.tolerance.describe(),
            num(row.spread_bound, f.digits.max(1) + 1),
            verdict(row).to_string(),
            f.source.to_string(),
            f.label.to_string(),
        ]);
    }
    let mut widths = [0usize; 9];
    for l in &lines {
        for (w, cell) in widths.iter_mut().zip(l.iter()) {
            *w = (*w).max(cell.chars().count());
        }
    }
    let mut out = String::new();
    for l in &lines {
        let cells: Vec<String> = l
            .iter()
            .zip(widths)
            .map(|(c, w)| format!("{c}{}", " ".repeat(w - c.chars().count())))
            .collect();
        out.push_str(cells.join("  ").trim_end());
        out.push('\n');
    }
    let passed = report.rows.iter().filter(|r| r.pass()).count();
    out.push_str(&format!(
        "{passed} of {} figures pass over {} seeds ({}); mean ± sd (min..max) over the seeds; {:.1} s\n",
        report.rows.len(),
        report.seeds.len(),
        seeds_text(&report.seeds),
        report.wall_time_s
    ));
    out
}

fn seeds_text(seeds: &[u64]) -> String {
    let list: Vec<String> = seeds.iter().map(u64::to_string).collect();
    format!("seeds {}", list.join(","))
}

/// A row as CSV and JSON carry it.
#[derive(Serialize)]
struct Flat<'a> {
    name: &'a str,
    label: &'a str,
    unit: &'a str,
    thesis: Option<f64>,
    thesis_text: &'a str,
    tolerance: String,
    mean: f64,
    sd: f64,
    min: f64,
    max: f64,
    spread_bound: f64,
    spread_reason: &'a str,
    mean_ok: bool,
    spread_ok: bool,
    pass: bool,
    source: &'a str,
    /// The per-seed values joined by `;` (CSV; JSON has them as an array).
    #[serde(skip_serializing_if = "Option::is_none")]
    values: Option<String>,
}

fn flat(row: &Row, joined: bool) -> Flat<'_> {
    let f = row.figure;
    let values: Vec<String> = row.values.iter().map(|v| format!("{v}")).collect();
    Flat {
        name: f.name,
        label: f.label,
        unit: f.unit,
        thesis: f.thesis.is_finite().then_some(f.thesis),
        thesis_text: f.thesis_text,
        tolerance: f.tolerance.describe(),
        mean: row.stats.mean,
        sd: row.stats.sd,
        min: row.stats.min,
        max: row.stats.max,
        spread_bound: row.spread_bound,
        spread_reason: f.spread_reason,
        mean_ok: row.mean_ok,
        spread_ok: row.spread_ok,
        pass: row.pass(),
        source: f.source,
        values: joined.then(|| values.join(";")),
    }
}

/// The report as CSV: a header and one row per figure.
pub fn csv(report: &Report) -> Result<String, String> {
    let mut w = csv::Writer::from_writer(Vec::new());
    for row in &report.rows {
        w.serialize(flat(row, true)).map_err(|e| e.to_string())?;
    }
    let bytes = w.into_inner().map_err(|e| e.to_string())?;
    String::from_utf8(bytes).map_err(|e| e.to_string())
}

/// The report as one JSON document.
pub fn json(report: &Report) -> Result<String, String> {
    #[derive(Serialize)]
    struct Figure<'a> {
        #[serde(flatten)]
        flat: Flat<'a>,
        values: &'a [f64],
    }
    #[derive(Serialize)]
    struct Doc<'a> {
        seeds: &'a [u64],
        wall_time_s: f64,
        passed: usize,
        figures: Vec<Figure<'a>>,
    }
    let doc = Doc {
        seeds: &report.seeds,
        wall_time_s: report.wall_time_s,
        passed: report.rows.iter().filter(|r| r.pass()).count(),
        figures: report
            .rows
            .iter()
            .map(|r| Figure {
                flat: flat(r, false),
                values: &r.values,
            })
            .collect(),
    };
    serde_json::to_string_pretty(&doc).map_err(|e| e.to_string())
}
