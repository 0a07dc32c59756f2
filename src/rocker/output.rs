//! Result files of `station rocker run` and `station rocker optimise`: `runs.csv`, `trajectory.csv`,
//! `summary.json`, `optimised.toml`, `optimise.json`.
//!
//! ```
//! use contact_station::rocker::output::switch_toml;
//! let t = switch_toml(&rocker::Switch::standard(), &rocker::Drive::hand(30.0), "std");
//! assert!(t.contains("k_n_per_mm = 1.308"));
//! contact_station::rocker::file::SwitchFile::parse(&t, "std.toml").unwrap();
//! ```
//!
//! # Contract
//! - `switch_toml` writes every key, so its output is a complete switch file that parses back to the
//!   same switch and drive.
//! - Write errors name the path ([`OutputError`]).

use super::file::Case;
use super::load::{ContactLoad, Load, LoadKind, LoadResult};
use super::optimise::{Design, Optimised};
use rocker::bounce::{BounceError, PostImpact};
use rocker::{Actuator, Drive, RunResult, Sample, SpringSeat, StaticForces, Switch, TipArm};
use serde_json::json;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A result file could not be written.
#[derive(Debug)]
pub struct OutputError {
    /// The file.
    pub path: PathBuf,
    /// Why.
    pub source: std::io::Error,
}

impl std::fmt::Display for OutputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.source)
    }
}

impl std::error::Error for OutputError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.source)
    }
}

/// Writes `text` to `dir/name`.
pub fn write(dir: &Path, name: &str, text: &str) -> Result<PathBuf, OutputError> {
    let path = dir.join(name);
    std::fs::write(&path, text).map_err(|source| OutputError {
        path: path.clone(),
        source,
    })?;
    Ok(path)
}

/// One finished run.
#[derive(Clone, Debug)]
pub struct Row {
    /// What was run.
    pub case: Case,
    /// Swept values, file units, in axis order.
    pub swept: Vec<f64>,
    /// The result.
    pub result: RunResult,
    /// Static forces at rest (None when the rest geometry does not exist).
    pub forces: Option<StaticForces>,
    /// The post-impact motion, or why it is missing (no impact, or it could not be followed).
    pub post: Result<PostImpact, BounceError>,
    /// The make under the file's `[load]` (None without one).
    pub under: Option<LoadResult>,
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or(String::new(), |x| format!("{x:.digits$}"))
}

/// The post-impact columns of `runs.csv`.
pub const BOUNCE_COLUMNS: &str = ",post_impact,pivot_separation_ms,pivot_bounce_ms,pivot_first_bounce_ms,pivot_subsequent_bounce_ms,pivot_lift_mm,main_bounce_ms,main_lift_mm";

/// The `[load]` columns of `runs.csv`: the pivot's, then the main contact's.
pub const LOAD_COLUMNS: &str = ",electrical_pivot_bounce_ms,arc_energy_j,arc_energy_eq226_j,erosion_mm3_per_make,makes_to_wear_through,main_electrical_bounce_ms,main_arc_energy_j,main_arc_energy_eq226_j,main_erosion_mm3_per_make,main_makes_to_wear_through";

/// The `post_impact` cell: `followed`, or why the motion after impact is missing.
fn post_impact_cell(r: &Row) -> &'static str {
    match &r.post {
        Ok(_) => "followed",
        Err(BounceError::Thrown { .. }) => "thrown",
        Err(BounceError::Solver) => "stalled",
        Err(BounceError::Geometry | BounceError::Params(_)) => "no_geometry",
        Err(BounceError::NoImpact(_)) => "no_impact",
    }
}

fn bounce_cells(s: &mut String, r: &Row) {
    s.push(',');
    s.push_str(post_impact_cell(r));
    match &r.post {
        Ok(p) => {
            let _ = write!(
                s,
                ",{},{:.5},{:.5},{:.5},{:.5},{:.5},{:.5}",
                opt(p.pivot_separation_s.map(|t| t * 1e3), 5),
                p.pivot_bounce_s() * 1e3,
                p.pivot_first_bounce_s() * 1e3,
                p.pivot_subsequent_bounce_s() * 1e3,
                p.pivot_lift_m * 1e3,
                p.main_bounce_s() * 1e3,
                p.main_lift_m * 1e3,
            );
        }
        Err(_) => s.push_str(",,,,,,,"),
    }
}

fn load_cells(s: &mut String, l: Option<&ContactLoad>) {
    match l {
        Some(l) => {
            let makes = if l.makes_to_wear_through.is_finite() {
                format!("{:.0}", l.makes_to_wear_through)
            } else {
                String::new()
            };
            let _ = write!(
                s,
                ",{:.5},{:.6e},{:.6e},{:.6e},{makes}",
                l.electrical_bounce_s * 1e3,
                l.arc_energy_j,
                l.arc_energy_eq226_j,
                l.erosion_m3_per_make * 1e9,
            );
        }
        None => s.push_str(",,,,,"),
    }
}

/// `runs.csv`; `loaded` adds the `[load]` columns.
pub fn runs_csv(axes: &[&str], rows: &[Row], loaded: bool) -> String {
    let mut s = String::from("run");
    for a in axes {
        let _ = write!(s, ",{}", a.replace('.', "_"));
    }
    s.push_str(",k_n_per_mm,alpha_dot_rad_s,time_to_make_ms,beta_dot_impact_rad_s,ke_impact_j,outcome,end_t_ms,alpha_end_rad,alpha_dot_end_rad_s,f1_pivot_n,f2_main_n,f3_total_n");
    s.push_str(BOUNCE_COLUMNS);
    if loaded {
        s.push_str(LOAD_COLUMNS);
    }
    s.push('\n');
    for (i, r) in rows.iter().enumerate() {
        let _ = write!(s, "{}", i + 1);
        for v in &r.swept {
            let _ = write!(s, ",{v}");
        }
        let res = &r.result;
        let _ = write!(
            s,
            ",{},{},{},{},{},{},{:.5},{:.6},{:.4},{},{},{}",
            r.case.switch.k_n_per_m / 1e3,
            r.case.drive.alpha_dot_rad_s,
            opt(res.time_to_make_s().map(|t| t * 1e3), 5),
            opt(res.beta_dot_impact_rad_s(), 4),
            res.ke_impact_j()
                .map_or(String::new(), |k| format!("{k:.6e}")),
            res.outcome,
            res.end.t_s * 1e3,
            res.end.alpha_rad,
            res.end.alpha_dot_rad_s,
            opt(r.forces.map(|f| f.f1_pivot_n), 4),
            opt(r.forces.map(|f| f.f2_main_n), 4),
            opt(r.forces.map(|f| f.f3_total_n), 4),
        );
        bounce_cells(&mut s, r);
        if loaded {
            load_cells(&mut s, r.under.as_ref().map(|u| &u.pivot));
            load_cells(&mut s, r.under.as_ref().map(|u| &u.main));
        }
        s.push('\n');
    }
    s
}

/// Header of `trajectory.csv`.
pub const TRAJECTORY_HEADER: &str = "run,t_ms,alpha_rad,beta_rad,x_mm,alpha_dot_rad_s,beta_dot_rad_s,x_dot_m_s,s_mm,contact_force_n,spring_force_n,ke_j\n";

/// Appends one run's trajectory to `trajectory.csv` text.
pub fn trajectory_rows(out: &mut String, run: usize, samples: &[Sample]) {
    for p in samples {
        let _ = writeln!(
            out,
            "{run},{:.6},{:.6},{:.6},{:.6},{:.4},{:.4},{:.6},{:.6},{:.5},{:.5},{:.6e}",
            p.t_s * 1e3,
            p.alpha_rad,
            p.beta_rad,
            p.x_m * 1e3,
            p.alpha_dot_rad_s,
            p.beta_dot_rad_s,
            p.x_dot_m_s,
            p.s_m * 1e3,
            p.contact_force_n,
            p.spring_force_n,
            p.ke_j
        );
    }
}

fn stats(v: &[f64]) -> serde_json::Value {
    if v.is_empty() {
        return json!(null);
    }
    let min = v.iter().cloned().fold(f64::INFINITY, f64::min);
    let max = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    json!({ "n": v.len(), "mean": v.iter().sum::<f64>() / v.len() as f64, "min": min, "max": max })
}

/// Parameters of a case as JSON (file units).
pub fn case_json(c: &Case) -> serde_json::Value {
    let s = &c.switch;
    json!({
        "h_mm": s.h_m * 1e3, "blade_thickness_mm": s.blade_thickness_m * 1e3,
        "tip_radius_mm": s.tip_radius_m * 1e3, "k_n_per_mm": s.k_n_per_m / 1e3,
        "free_length_mm": s.free_length_m * 1e3, "e_mm": s.spring_length_at_zero_m() * 1e3,
        "bmax_rad": s.bmax_rad, "beta0_rad": s.beta0_rad, "mu_blade": s.mu_blade, "mu_bore": s.mu_bore,
        "blade_kg_m2": s.blade_inertia_kg_m2, "actuator_kg_m2": s.actuator_inertia_kg_m2,
        "rocker_kg_m2": s.rocker_inertia_kg_m2, "plunger_mass_g": s.plunger_mass_kg * 1e3,
        "plunger_cg_mm": s.plunger_cg_m * 1e3, "contact_arm_mm": s.contact_arm_m * 1e3,
        "static_angle_deg": s.static_angle_rad.to_degrees(),
        "tip_arm": match s.tip_arm { TipArm::Listing => "listing", TipArm::Eq45 => "eq45" },
        "alpha_dot_rad_s": c.drive.alpha_dot_rad_s, "actuator": actuator_name(&c.drive.actuator),
    })
}

fn actuator_name(a: &Actuator) -> &'static str {
    match a {
        Actuator::Hand { .. } => "hand",
        Actuator::Free => "free",
        Actuator::Prescribed => "prescribed",
    }
}

/// `summary.json` of a run command.
pub fn summary_json(name: &str, file: &str, axes: &[&str], rows: &[Row], wall_s: f64) -> String {
    let (mut outcomes, mut after_impact) = (serde_json::Map::new(), serde_json::Map::new());
    let count = |m: &mut serde_json::Map<String, serde_json::Value>, key: &str| {
        let e = m.entry(key).or_insert(json!(0));
        *e = json!(e.as_u64().unwrap_or(0) + 1);
    };
    for r in rows {
        count(&mut outcomes, r.result.outcome.name());
        if r.result.outcome == rocker::Outcome::Impact {
            count(&mut after_impact, post_impact_cell(r));
        }
    }
    let get = |f: &dyn Fn(&RunResult) -> Option<f64>| -> Vec<f64> {
        rows.iter().filter_map(|r| f(&r.result)).collect()
    };
    let best = rows
        .iter()
        .enumerate()
        .filter(|(_, r)| r.result.ke_impact_j().is_some())
        .min_by(|a, b| a.1.result.end.ke_j.total_cmp(&b.1.result.end.ke_j));
    let v = json!({
        "name": name, "file": file, "runs": rows.len(), "swept": axes, "outcomes": outcomes,
        "post_impact": after_impact,
        "time_to_make_ms": stats(&get(&|r| r.time_to_make_s().map(|t| t * 1e3))),
        "beta_dot_impact_rad_s": stats(&get(&|r| r.beta_dot_impact_rad_s())),
        "ke_impact_j": stats(&get(&|r| r.ke_impact_j())),
        "pivot_bounce_ms": stats(&rows.iter().filter_map(|r| r.post.as_ref().ok().map(|p| p.pivot_bounce_s() * 1e3)).collect::<Vec<_>>()),
        "pivot_lift_mm": stats(&rows.iter().filter_map(|r| r.post.as_ref().ok().map(|p| p.pivot_lift_m * 1e3)).collect::<Vec<_>>()),
        "pivot_arc_energy_j": stats(&rows.iter().filter_map(|r| r.under.map(|u| u.pivot.arc_energy_j)).collect::<Vec<_>>()),
        "lowest_ke": best.map(|(i, r)| json!({ "run": i + 1, "ke_impact_j": r.result.end.ke_j,
            "time_to_make_ms": r.result.end.t_s * 1e3, "parameters": case_json(&r.case) })),
        "base": rows.first().map(|r| case_json(&r.case)),
        "ke_formula": "Eq 4.19: KE_i = IB beta_dot_i^2 / 2",
        "wall_time_s": wall_s,
    });
    serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
}

fn design_json(d: &Design) -> serde_json::Value {
    let finite = |v: f64| v.is_finite().then_some(v);
    json!({
        "ke_impact_j": d.ke_j, "time_to_make_ms": d.bm_s * 1e3, "outcome": d.outcome.name(),
        "pivot_bounce_ms": d.post.map(|p| p.pivot_bounce_s() * 1e3),
        "pivot_lift_mm": d.post.map(|p| p.pivot_lift_m * 1e3),
        "pivot_arc_energy_j": d.under.map(|u| u.pivot.arc_energy_j),
        "makes_to_wear_through": d.under.and_then(|u| finite(u.pivot.makes_to_wear_through)),
        "f1_pivot_n": d.forces.f1_pivot_n, "f2_main_n": d.forces.f2_main_n, "f3_total_n": d.forces.f3_total_n,
        "parameters": case_json(&d.case),
    })
}

/// `optimise.json`.
pub fn optimise_json(o: &Optimised, wall_s: f64) -> String {
    let bounds: Vec<_> = o
        .bounds
        .iter()
        .zip(&o.values)
        .map(|(&(k, lo, hi), v)| json!({ "key": k, "min": lo, "max": hi, "value": v }))
        .collect();
    let v = json!({
        "objective": o.objective.name(),
        "constraints": { "f1_pivot_n_min": o.standard.forces.f1_pivot_n, "f2_main_n_min": o.standard.forces.f2_main_n },
        "standard": design_json(&o.standard), "optimised": design_json(&o.best),
        "ke_reduction_percent": (1.0 - o.best.ke_j / o.standard.ke_j) * 100.0,
        "variables": bounds, "evaluations": o.evaluations, "wall_time_s": wall_s,
    });
    serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
}

/// `v` rounded to 9 significant digits (no `14.350000000000001` in written files).
pub fn tidy(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let mag = 10f64.powi(8 - v.abs().log10().floor() as i32);
    (v * mag).round() / mag
}

/// The `[load]` table of a switch file.
pub fn load_toml(l: &Load) -> String {
    let kind = match l.kind {
        LoadKind::Dc => "dc",
        LoadKind::Ac => "ac",
    };
    format!(
        "\n[load]\nkind = \"{kind}\"\nvoltage_v = {}\ncurrent_a = {}\nfrequency_hz = {}\n",
        tidy(l.voltage_v),
        tidy(l.current_a),
        tidy(l.frequency_hz)
    )
}

/// A complete switch file for a switch and drive.
pub fn switch_toml(s: &Switch, d: &Drive, name: &str) -> String {
    let mut t = format!("name = \"{name}\"\n\n[geometry]\n");
    let _ = writeln!(t, "h_mm = {}", tidy(s.h_m * 1e3));
    let _ = writeln!(
        t,
        "blade_thickness_mm = {}",
        tidy(s.blade_thickness_m * 1e3)
    );
    let _ = writeln!(t, "tip_radius_mm = {}", tidy(s.tip_radius_m * 1e3));
    let _ = writeln!(t, "contact_arm_mm = {}", tidy(s.contact_arm_m * 1e3));
    let _ = writeln!(t, "bmax_rad = {}", tidy(s.bmax_rad));
    let _ = writeln!(t, "beta0_rad = {}", tidy(s.beta0_rad));
    let _ = writeln!(
        t,
        "static_angle_deg = {}",
        tidy(s.static_angle_rad.to_degrees())
    );
    let _ = writeln!(t, "\n[spring]\nk_n_per_mm = {}", tidy(s.k_n_per_m / 1e3));
    let _ = writeln!(t, "free_length_mm = {}", tidy(s.free_length_m * 1e3));
    match s.seat {
        SpringSeat::Fixed { e_m } => writeln!(t, "e_mm = {}", tidy(e_m * 1e3)),
        SpringSeat::FollowsH { stack_m } => writeln!(t, "stack_mm = {}", tidy(stack_m * 1e3)),
    }
    .ok();
    let _ = writeln!(
        t,
        "\n[friction]\nmu_blade = {}\nmu_bore = {}",
        s.mu_blade, s.mu_bore
    );
    let _ = writeln!(
        t,
        "\n[inertia]\nblade_kg_m2 = {:e}",
        tidy(s.blade_inertia_kg_m2)
    );
    let _ = writeln!(t, "actuator_kg_m2 = {:e}", tidy(s.actuator_inertia_kg_m2));
    let _ = writeln!(t, "rocker_kg_m2 = {:e}", tidy(s.rocker_inertia_kg_m2));
    let _ = writeln!(t, "plunger_mass_g = {}", tidy(s.plunger_mass_kg * 1e3));
    let _ = writeln!(t, "plunger_cg_mm = {}", tidy(s.plunger_cg_m * 1e3));
    let _ = writeln!(
        t,
        "\n[drive]\nalpha_dot_rad_s = {}\nactuator = \"{}\"",
        d.alpha_dot_rad_s,
        actuator_name(&d.actuator)
    );
    if let Actuator::Hand { inertia_factor } = d.actuator {
        let _ = writeln!(t, "hand_inertia_factor = {inertia_factor:e}");
    }
    let arm = match s.tip_arm {
        TipArm::Listing => "listing",
        TipArm::Eq45 => "eq45",
    };
    let _ = writeln!(t, "\n[model]\ntip_arm = \"{arm}\"");
    t
}
