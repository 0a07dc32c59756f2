//! The post-impact figures: the blade, pivot and main-contact motion through impact and bounce (beside
//! fig 3.8's trace), and the pivot bounce against `KE_i` on fig 4.27's axes for several springs.
//!
//! # Contract
//! - Computed around the given base case; runs without an impact are left out. Two files, always
//!   written (axes only when empty).

use super::file::Case;
use super::plots::hand_speeds;
use crate::plots::{plot_file, xy_plot, Mark, PlotFileError, Series};
use rocker::bounce::{post_impact, BounceParams, BounceSample, PostImpact};
use rocker::{run, Drive, NoTrace, RunResult, Settings, Start};
use std::path::Path;

/// The two figure files [`figures`] writes.
pub const FIGURES: [&str; 2] = ["bounce_t.svg", "pivot_bounce_vs_ke.svg"];

fn impact(case: &Case, ad: f64) -> Option<RunResult> {
    let d = Drive {
        alpha_dot_rad_s: ad,
        ..case.drive
    };
    let st = Settings {
        output_dt_s: 0.0,
        ..case.settings
    };
    let r = run(&case.switch, &d, Start::Rest, &st, &mut NoTrace).ok()?;
    r.ke_impact_j().is_some().then_some(r)
}

/// The post-impact motion of `case` at hand speed `ad`, with its samples.
fn motion(case: &Case, ad: f64) -> Option<(PostImpact, Vec<BounceSample>)> {
    let r = impact(case, ad)?;
    let mut samples = Vec::new();
    let p = post_impact(&case.switch, &r, &BounceParams::standard(), &mut |s| {
        samples.push(*s)
    })
    .ok()?;
    Some((p, samples))
}

/// Writes both figures into `dir`.
pub fn figures(case: &Case, dir: &Path) -> Result<(), PlotFileError> {
    motion_figure(case, dir)?;
    ke_figure(case, dir)
}

/// Pivot gap, main-contact gap and the rise of the blade's left end after impact, with the thesis'
/// separation (C, 148 µs) and end of the first pivot bounce (D, 1.13 ms later) marked.
fn motion_figure(case: &Case, dir: &Path) -> Result<(), PlotFileError> {
    let mut series = Vec::new();
    if let Some((_, samples)) = motion(case, case.drive.alpha_dot_rad_s) {
        let until = |s: &&BounceSample| s.t_s <= 4e-3;
        let line = |label: &str, f: &dyn Fn(&BounceSample) -> f64| Series {
            label: label.into(),
            points: samples
                .iter()
                .filter(until)
                .map(|s| (s.t_s * 1e3, f(s) * 1e3))
                .collect(),
            mark: Mark::Line,
        };
        series.push(line("pivot gap", &|s| s.pivot_gap_m));
        series.push(line("main-contact gap", &|s| s.main_gap_m));
        series.push(line("left end (X) rise / 10", &|s| s.x_end_m / 10.0));
    }
    series.push(Series {
        label: "fig 3.8: pivot opens (C), closes (D)".into(),
        points: vec![(0.148, 0.0), (0.148 + 1.13, 0.0)],
        mark: Mark::Dots,
    });
    let title = format!(
        "Blade after main-contact impact at {} rad/s (fig 3.8, fig 4.1)",
        case.drive.alpha_dot_rad_s
    );
    plot_file(dir, "bounce_t.svg", |path| {
        xy_plot(path, &title, "t after impact (ms)", "gap (mm)", &series)
    })
    .map(drop)
}

/// `T_m(P)` against `KE_i` over the hand speeds, for several springs (fig 4.27's axes).
fn ke_figure(case: &Case, dir: &Path) -> Result<(), PlotFileError> {
    let series: Vec<Series> = [1.0, 1.3, 2.0, 3.0]
        .into_iter()
        .map(|k| {
            let mut c = *case;
            c.switch.k_n_per_m = k * 1e3;
            let points = hand_speeds()
                .into_iter()
                .filter_map(|ad| {
                    let r = impact(&c, ad)?;
                    let p = post_impact(&c.switch, &r, &BounceParams::standard(), &mut |_| {});
                    Some((r.ke_impact_j()? * 1e4, p.ok()?.pivot_bounce_s() * 1e3))
                })
                .collect();
            Series {
                label: format!("K {k} N/mm"),
                points,
                mark: Mark::Line,
            }
        })
        .collect();
    plot_file(dir, "pivot_bounce_vs_ke.svg", |path| {
        xy_plot(
            path,
            "Pivot bounce vs KE_i, several springs (fig 4.27)",
            "KE_i (1e-4 J)",
            "pivot bounce T_m(P) (ms)",
            &series,
        )
    })
    .map(drop)
}
