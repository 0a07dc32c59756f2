//! `station rocker`: the rocker-switch dynamics model of thesis chapter 4 (crate `rocker`) on switch
//! files: single runs, sweeps, the thesis' figures and design optimisation.
//!
//! ```no_run
//! use contact_station::rocker::{execute, RockerCommand};
//! let code = execute(RockerCommand::Run {
//!     file: "switches/standard.toml".into(),
//!     out: None,
//!     quiet: true,
//!     replace: false,
//! });
//! assert_eq!(code, 0);
//! ```
//!
//! - [`file`](mod@file): switch files (TOML), validated with file:line:col errors; lists make sweeps.
//! - [`output`]: runs.csv, trajectory.csv, summary.json, optimised.toml, optimise.json.
//! - [`plots`]: the figure families (figs 4.16, 4.20-4.23, app. 1 fig 5); [`plots_bounce`]: the
//!   motion after impact (fig 3.8, 4.1) and the pivot bounce against KE_i (fig 4.27).
//! - [`load`]: the make under a `[load]` table (electrical bounce, arc energy, erosion, wear).
//! - [`optimise`]: lowest KE_i under the standard switch's static contact forces.
//!
//! # Contract
//! - [`execute`] returns the process exit code: 0 done, 1 an output file could not be written (the message
//!   names it), 2 a bad switch file (`error: file:line:col: key ...` on stderr), no feasible design
//!   or an output directory holding another run's results, 4 an output directory in use ([`dir`]).
//! - It prints through [`crate::console`]: a closed or full standard output never stops the work
//!   (every file is still written) and the CLI reports a full one once at the end.

pub mod dir;
mod errors;
pub mod file;
mod keys;
pub mod load;
pub mod optimise;
pub mod output;
pub mod plots;
pub mod plots_bounce;

use crate::{errln, outln};
use file::SwitchFile;
use output::Row;
use rocker::bounce::{self, BounceParams};
use rocker::{run, statics, Outcome, Sample, Start};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The `station rocker` subcommands.
#[derive(clap::Subcommand, Debug, Clone)]
pub enum RockerCommand {
    /// Run a switch file (a sweep when any key is a list) and write runs.csv, trajectory.csv,
    /// summary.json and the SVG figures.
    Run {
        /// The switch file (TOML; see docs/rocker.md and switches/).
        file: PathBuf,
        /// Output directory [default: out/rocker-NAME].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
        /// Remove an earlier run's results from the output directory first (only the files the
        /// station wrote there, unchanged); without it such a directory is refused.
        #[arg(long)]
        replace: bool,
    },
    /// Search spring, geometry and blade inertia for the lowest KE_i (or, with `optimise.objective` and a
    /// `[load]`, the lowest pivot arc energy or the most makes to wear through) at the file's hand speed,
    /// keeping the standard switch's static pivot and main-contact forces; writes optimised.toml and
    /// optimise.json.
    Optimise {
        /// The switch file; its `[optimise]` table sets the bounds.
        file: PathBuf,
        /// Output directory [default: out/rocker-NAME-optimised].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Print nothing but errors.
        #[arg(long, short)]
        quiet: bool,
        /// Remove an earlier run's results from the output directory first (only the files the
        /// station wrote there, unchanged); without it such a directory is refused.
        #[arg(long)]
        replace: bool,
    },
}

/// Most runs whose trajectories go into trajectory.csv.
pub const MAX_TRAJECTORIES: usize = 200;

/// Runs a subcommand; returns the exit code.
pub fn execute(cmd: RockerCommand) -> u8 {
    let (path, out, quiet, replace, optimise) = match cmd {
        RockerCommand::Run {
            file,
            out,
            quiet,
            replace,
        } => (file, out, quiet, replace, false),
        RockerCommand::Optimise {
            file,
            out,
            quiet,
            replace,
        } => (file, out, quiet, replace, true),
    };
    let f = match SwitchFile::load(&path) {
        Ok(f) => f,
        Err(e) => {
            errln!("error: {e}");
            return 2;
        }
    };
    let suffix = if optimise { "-optimised" } else { "" };
    let out =
        out.unwrap_or_else(|| PathBuf::from("out").join(format!("rocker-{}{suffix}", f.name)));
    let writes = if optimise {
        dir::optimise_files()
    } else {
        dir::run_files()
    };
    let mut out_dir = match dir::prepare(&f, &out, replace, optimise, &writes) {
        Ok(d) => d,
        Err(code) => return code,
    };
    if let Err(e) = out_dir.expect(&writes) {
        errln!("error: {e}");
        return 1;
    }
    let res = if optimise {
        optimise_cmd(&f, &out, quiet)
    } else {
        run_cmd(&f, &out, quiet).map(|_| 0)
    };
    // Every file written is listed in the marker (one not written no longer is), so a later run
    // may replace it.
    if let Err(e) = out_dir.record(&writes) {
        errln!("error: {e}");
        return 1;
    }
    match res {
        Ok(code) => code,
        Err(e) => {
            errln!("error: {e}");
            1
        }
    }
}

/// Runs every case of a file; returns the rows and the trajectory CSV text.
pub fn run_cases(f: &SwitchFile) -> Result<(Vec<Row>, String), file::FileError> {
    let cases = f.cases()?;
    let mut rows = Vec::with_capacity(cases.len());
    let mut traj = String::from(output::TRAJECTORY_HEADER);
    for (i, c) in cases.iter().enumerate() {
        let mut samples: Vec<Sample> = Vec::new();
        let r = if i < MAX_TRAJECTORIES {
            run(&c.switch, &c.drive, Start::Rest, &c.settings, &mut samples)
        } else {
            run(
                &c.switch,
                &c.drive,
                Start::Rest,
                &c.settings,
                &mut rocker::NoTrace,
            )
        };
        // cases() validated every switch and the drive range, so run() cannot refuse; skip defensively.
        let Ok(result) = r else { continue };
        output::trajectory_rows(&mut traj, i + 1, &samples);
        let swept = f
            .axes
            .iter()
            .zip(f.indices(i))
            .map(|(a, j)| a.values[j])
            .collect();
        let forces = statics::forces(&c.switch).ok();
        let post = bounce::post_impact(&c.switch, &result, &BounceParams::standard(), &mut |_| {});
        let under = match (&c.load, &post, &forces) {
            (Some(l), Ok(p), Some(f)) => Some(load::under_load(l, p, f.f1_pivot_n, f.f2_main_n)),
            _ => None,
        };
        rows.push(Row {
            case: *c,
            swept,
            result,
            forces,
            post,
            under,
        });
    }
    Ok((rows, traj))
}

fn run_cmd(f: &SwitchFile, out: &Path, quiet: bool) -> Result<(), Box<dyn std::error::Error>> {
    let t0 = Instant::now();
    let (rows, traj) = run_cases(f)?;
    let axes: Vec<&str> = f.axes.iter().map(|a| a.key).collect();
    let loaded = f.base.load.is_some();
    output::write(out, "runs.csv", &output::runs_csv(&axes, &rows, loaded))?;
    output::write(out, "trajectory.csv", &traj)?;
    plots::figures(&f.base, out)?;
    plots_bounce::figures(&f.base, out)?;
    let wall = t0.elapsed().as_secs_f64();
    output::write(
        out,
        "summary.json",
        &output::summary_json(&f.name, f.file(), &axes, &rows, wall),
    )?;
    if !quiet {
        outln!("{}: {} run(s) into {}", f.name, rows.len(), out.display());
        for (i, r) in rows.iter().enumerate().take(20) {
            let res = &r.result;
            match (res.time_to_make_s(), res.ke_impact_j()) {
                (Some(t), Some(ke)) => outln!(
                    "  run {:>3}: K {:.3} N/mm, alpha_dot {:.2} rad/s: BM {:.3} ms, beta_dot_i {:.1} rad/s, KE_i {:.3e} J",
                    i + 1,
                    r.case.switch.k_n_per_m / 1e3,
                    r.case.drive.alpha_dot_rad_s,
                    t * 1e3,
                    res.end.beta_dot_rad_s,
                    ke
                ),
                _ => outln!("  run {:>3}: {} at {:.3} ms", i + 1, res.outcome, res.end.t_s * 1e3),
            }
            if let (Err(e), Outcome::Impact) = (&r.post, res.outcome) {
                outln!("           after impact: {e}; its bounce columns are empty");
            }
        }
        if rows.len() > 20 {
            outln!("  ... {} more in runs.csv", rows.len() - 20);
        }
    }
    Ok(())
}

fn optimise_cmd(f: &SwitchFile, out: &Path, quiet: bool) -> Result<u8, Box<dyn std::error::Error>> {
    let t0 = Instant::now();
    let o = match optimise::optimise(f) {
        Ok(o) => o,
        Err(e) => {
            errln!("error: {}: {e}", f.file());
            return Ok(2);
        }
    };
    let name = format!("{}-optimised", f.name);
    let mut toml = output::switch_toml(&o.best.case.switch, &o.best.case.drive, &name);
    if let Some(l) = &o.best.case.load {
        toml.push_str(&output::load_toml(l));
    }
    output::write(out, "optimised.toml", &toml)?;
    output::write(
        out,
        "optimise.json",
        &output::optimise_json(&o, t0.elapsed().as_secs_f64()),
    )?;
    if !quiet {
        let (b, s) = (&o.best, &o.standard);
        outln!(
            "at {:.2} rad/s: KE_i {:.3e} J (standard {:.3e} J, {:.1} % lower), BM {:.3} ms (standard {:.3} ms)",
            b.case.drive.alpha_dot_rad_s,
            b.ke_j,
            s.ke_j,
            (1.0 - b.ke_j / s.ke_j) * 100.0,
            b.bm_s * 1e3,
            s.bm_s * 1e3
        );
        let show = |d: &optimise::Design| match (d.post, d.under) {
            (Some(p), Some(u)) => format!(
                "T_m(P) {:.3} ms, pivot arc {:.3e} J/make, {:.0} makes to wear through",
                p.pivot_bounce_s() * 1e3,
                u.pivot.arc_energy_j,
                u.pivot.makes_to_wear_through
            ),
            (Some(p), None) => format!("T_m(P) {:.3} ms", p.pivot_bounce_s() * 1e3),
            _ => String::new(),
        };
        outln!(
            "objective {}: {} (standard {})",
            o.objective.name(),
            show(b),
            show(s)
        );
        outln!(
            "forces F1 pivot {:.3} N (>= {:.3}), F2 main {:.3} N (>= {:.3}), F3 {:.3} N",
            b.forces.f1_pivot_n,
            s.forces.f1_pivot_n,
            b.forces.f2_main_n,
            s.forces.f2_main_n,
            b.forces.f3_total_n
        );
        for (&(k, lo, hi), v) in o.bounds.iter().zip(&o.values) {
            // significant digits, not decimals: the blade inertia is of order 1e-8
            outln!("  {k} = {}   (bounds {lo} .. {hi})", output::tidy(*v));
        }
        outln!(
            "wrote {} and {}",
            out.join("optimised.toml").display(),
            out.join("optimise.json").display()
        );
    }
    Ok(0)
}
