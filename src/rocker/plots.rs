//! The thesis' figure families for a switch, as SVG: KE_i and BM against hand speed for several springs
//! (figs 4.20, 4.22) and blade inertias (fig 4.21), KE_i against BM (fig 4.23), the actuator speed with
//! the real and raised rocker inertia (fig 4.16) and beta(t) over a range of hand speeds (app. 1 fig 5).
//!
//! ```no_run
//! use contact_station::rocker::{file::SwitchFile, plots};
//! let f = SwitchFile::parse("", "standard.toml").unwrap();
//! plots::figures(&f.base, "out".as_ref()).unwrap();
//! ```
//!
//! # Contract
//! - Each family is computed around the given base case (its other parameters unchanged); runs that do
//!   not impact are left out of the KE/BM curves. Six files, always written (axes only when empty).

use super::file::Case;
use crate::plots::{plot_file, xy_plot, Mark, PlotFileError, Series};
use rocker::{run, Actuator, Drive, NoTrace, Sample, Settings, Start};
use std::path::Path;

/// Hand speeds of the KE/BM curves, rad/s.
pub fn hand_speeds() -> Vec<f64> {
    (1..=16).map(|i| 5.0 * i as f64).collect()
}

fn impact(case: &Case, ad: f64) -> Option<(f64, f64)> {
    let d = Drive {
        alpha_dot_rad_s: ad,
        ..case.drive
    };
    let st = Settings {
        output_dt_s: 0.0,
        ..case.settings
    };
    let r = run(&case.switch, &d, Start::Rest, &st, &mut NoTrace).ok()?;
    Some((r.time_to_make_s()? * 1e3, r.ke_impact_j()? * 1e4))
}

fn family(
    case: &Case,
    label: &dyn Fn(f64) -> String,
    vary: &dyn Fn(&mut Case, f64),
    values: &[f64],
) -> Vec<[Series; 3]> {
    values
        .iter()
        .map(|&v| {
            let mut c = *case;
            vary(&mut c, v);
            let pts: Vec<(f64, f64, f64)> = hand_speeds()
                .into_iter()
                .filter_map(|ad| impact(&c, ad).map(|(bm, ke)| (ad, bm, ke)))
                .collect();
            let mk = |p: Vec<(f64, f64)>| Series {
                label: label(v),
                points: p,
                mark: Mark::Line,
            };
            [
                mk(pts.iter().map(|p| (p.0, p.2)).collect()),
                mk(pts.iter().map(|p| (p.0, p.1)).collect()),
                mk(pts.iter().map(|p| (p.1, p.2)).collect()),
            ]
        })
        .collect()
}

fn trace(case: &Case, drive: Drive) -> Vec<Sample> {
    let st = Settings {
        output_dt_s: 20e-6,
        ..case.settings
    };
    let mut v: Vec<Sample> = Vec::new();
    let _ = run(&case.switch, &drive, Start::Rest, &st, &mut v);
    v
}

fn plot(
    dir: &Path,
    name: &str,
    title: &str,
    x: &str,
    y: &str,
    s: &[Series],
) -> Result<(), PlotFileError> {
    plot_file(dir, name, |path| xy_plot(path, title, x, y, s)).map(drop)
}

/// The six figure files [`figures`] writes.
pub const FIGURES: [&str; 6] = [
    "ke_vs_alpha_dot.svg",
    "bm_vs_alpha_dot.svg",
    "ke_vs_alpha_dot_ib.svg",
    "ke_vs_bm.svg",
    "actuator_speed.svg",
    "beta_t.svg",
];

/// Writes the six figure files into `dir`.
pub fn figures(case: &Case, dir: &Path) -> Result<(), PlotFileError> {
    family_figures(case, dir)?;
    actuator_speed_figure(case, dir)?;
    beta_figure(case, dir)
}

/// The KE_i and BM families over springs and blade inertias (figs 4.20 to 4.23).
fn family_figures(case: &Case, dir: &Path) -> Result<(), PlotFileError> {
    let springs = family(
        case,
        &|k| format!("K {k} N/mm"),
        &|c, k| c.switch.k_n_per_m = k * 1e3,
        &[1.0, 1.3, 2.0, 3.0],
    );
    let inertias = family(
        case,
        &|ib| format!("IB {ib} e-9"),
        &|c, ib| c.switch.blade_inertia_kg_m2 = ib * 1e-9,
        &[20.5, 28.85, 41.0, 60.0],
    );
    let pick = |fam: &[[Series; 3]], i: usize| -> Vec<Series> {
        fam.iter().map(|f| f[i].clone()).collect()
    };
    let ad = "hand speed alpha_dot (rad/s)";
    plot(
        dir,
        "ke_vs_alpha_dot.svg",
        "KE_i vs hand speed, several springs (fig 4.20)",
        ad,
        "KE_i (1e-4 J)",
        &pick(&springs, 0),
    )?;
    plot(
        dir,
        "bm_vs_alpha_dot.svg",
        "BM time vs hand speed, several springs (fig 4.22)",
        ad,
        "time to make (ms)",
        &pick(&springs, 1),
    )?;
    plot(
        dir,
        "ke_vs_alpha_dot_ib.svg",
        "KE_i vs hand speed, several blade inertias (fig 4.21)",
        ad,
        "KE_i (1e-4 J)",
        &pick(&inertias, 0),
    )?;
    plot(
        dir,
        "ke_vs_bm.svg",
        "KE_i vs BM time, several springs (fig 4.23)",
        "time to make (ms)",
        "KE_i (1e-4 J)",
        &pick(&springs, 2),
    )
}

/// The actuator speed with the real and raised rocker inertia (fig 4.16), at the base case's hand
/// speed (35.76 rad/s when it has none).
fn actuator_speed_figure(case: &Case, dir: &Path) -> Result<(), PlotFileError> {
    let ad0 = if case.drive.alpha_dot_rad_s > 0.0 {
        case.drive.alpha_dot_rad_s
    } else {
        35.76
    };
    let speeds: Vec<Series> = [
        ("IR-7 (real)", Actuator::Free),
        (
            "IR-6",
            Actuator::Hand {
                inertia_factor: 10.0,
            },
        ),
        (
            "IR-5",
            Actuator::Hand {
                inertia_factor: 100.0,
            },
        ),
        ("IR-2 (thesis hand)", Actuator::THESIS_HAND),
    ]
    .into_iter()
    .map(|(l, a)| Series {
        label: l.into(),
        points: trace(
            case,
            Drive {
                alpha_dot_rad_s: ad0,
                actuator: a,
            },
        )
        .iter()
        .map(|p| (p.t_s * 1e3, p.alpha_dot_rad_s))
        .collect(),
        mark: Mark::Line,
    })
    .collect();
    plot(
        dir,
        "actuator_speed.svg",
        "Actuator speed, real and raised rocker inertia (fig 4.16)",
        "t (ms)",
        "alpha_dot (rad/s)",
        &speeds,
    )
}

/// The blade angle beta(t) to impact over a range of hand speeds (app. 1 fig 5).
fn beta_figure(case: &Case, dir: &Path) -> Result<(), PlotFileError> {
    let betas: Vec<Series> = [15.0, 30.0, 45.0, 65.5, 80.0]
        .into_iter()
        .map(|v| Series {
            label: format!("{v} rad/s"),
            points: trace(
                case,
                Drive {
                    alpha_dot_rad_s: v,
                    ..case.drive
                },
            )
            .iter()
            .map(|p| (p.t_s * 1e3, p.beta_rad))
            .collect(),
            mark: Mark::Line,
        })
        .collect();
    plot(
        dir,
        "beta_t.svg",
        "Blade angle beta(t) to impact, several hand speeds (app. 1 fig 5)",
        "t (ms)",
        "beta (rad)",
        &betas,
    )
}
