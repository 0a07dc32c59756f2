//! Design optimisation: the switch with the lowest impact energy `KE_i` at a given hand speed whose rest
//! position keeps the static contact forces of the standard switch (pivot force `F1` and main-contact
//! force `F2` no lower), the thesis' criterion of chapter 4.7; or, with a `[load]` table and
//! `optimise.objective`, the lowest pivot arc energy per make or the most makes to wear through the
//! pivot's silver inlay under the same constraints.
//!
//! Method (deterministic, no random numbers): a full grid of 4 levels per free variable over the bounds,
//! then Nelder-Mead from the three best feasible grid points in coordinates scaled to the unit box
//! (points clamped to the box), 150 iterations each. Infeasible designs (a force below the standard's,
//! or no impact) score above every feasible one, by how far they miss.
//!
//! ```
//! use contact_station::rocker::{file::SwitchFile, optimise};
//! let f = SwitchFile::parse("[drive]\nalpha_dot_rad_s = 30\n", "s.toml").unwrap();
//! let r = optimise::optimise(&f).unwrap();
//! assert!(r.best.ke_j < r.standard.ke_j);
//! assert!(r.best.forces.f1_pivot_n >= r.standard.forces.f1_pivot_n * (1.0 - 1e-9));
//! ```
//!
//! # Contract
//! - The result is feasible and no worse than the starting (base) design when that is feasible; the same
//!   file gives the same result on every run.

use super::file::{apply, key_defs, Case, KeyDef, Objective, SwitchFile};
use super::load::{under_load, LoadResult};
use rocker::bounce::{post_impact, BounceParams, PostImpact};
use rocker::{run, statics, NoTrace, Outcome, RunResult, Settings, Start, StaticForces, Switch};

/// Default bounds (file units) when `[optimise]` gives none.
pub const DEFAULT_BOUNDS: [(&str, f64, f64); 5] = [
    ("spring.k_n_per_mm", 0.5, 3.0),
    ("geometry.h_mm", 13.0, 15.0),
    ("geometry.tip_radius_mm", 0.5, 2.0),
    ("geometry.static_angle_deg", 10.0, 20.0),
    ("inertia.blade_kg_m2", 28.85e-9, 41.0e-9),
];

/// One evaluated design.
#[derive(Clone, Copy, Debug)]
pub struct Design {
    /// The case (switch + drive).
    pub case: Case,
    /// Static forces at rest.
    pub forces: StaticForces,
    /// How the run ended.
    pub outcome: Outcome,
    /// `KE_i`, J (infinite without impact).
    pub ke_j: f64,
    /// Time to make, s (infinite without impact).
    pub bm_s: f64,
    /// The motion after impact (computed when the objective or the report needs it).
    pub post: Option<PostImpact>,
    /// The make under the file's load.
    pub under: Option<LoadResult>,
}

impl Design {
    /// The pivot's arc energy per make under the load (infinite without one).
    pub fn pivot_arc_energy_j(&self) -> f64 {
        self.under.map_or(f64::INFINITY, |u| u.pivot.arc_energy_j)
    }

    /// The pivot's makes to wear through under the load (0 without one).
    pub fn makes_to_wear_through(&self) -> f64 {
        self.under.map_or(0.0, |u| u.pivot.makes_to_wear_through)
    }

    /// Adds the post-impact motion and the make under load.
    fn complete(&mut self, r: &RunResult) {
        self.post = post_impact(&self.case.switch, r, &BounceParams::standard(), &mut |_| {}).ok();
        self.under = match (&self.case.load, &self.post) {
            (Some(l), Some(p)) => Some(under_load(
                l,
                p,
                self.forces.f1_pivot_n,
                self.forces.f2_main_n,
            )),
            _ => None,
        };
    }
}

/// The optimisation result.
#[derive(Clone, Debug)]
pub struct Optimised {
    /// The best design found.
    pub best: Design,
    /// The standard switch at the same hand speed (its forces are the constraints).
    pub standard: Design,
    /// The free variables and their bounds (file units).
    pub bounds: Vec<(&'static str, f64, f64)>,
    /// The best design's free variables (file units).
    pub values: Vec<f64>,
    /// Designs evaluated.
    pub evaluations: usize,
    /// What was minimised.
    pub objective: Objective,
}

/// Why optimisation could not run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OptimiseError {
    /// No design inside the bounds meets the force constraints with an impact.
    NoFeasibleDesign,
}

impl std::fmt::Display for OptimiseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "no design inside the bounds keeps the standard switch's contact forces and makes contact"
        )
    }
}

impl std::error::Error for OptimiseError {}

/// Evaluates one case; `full` adds the post-impact motion and the make under load.
pub fn evaluate(case: &Case, full: bool) -> Option<Design> {
    case.switch.validate_design().ok()?;
    let forces = statics::forces(&case.switch).ok()?;
    let settings = Settings {
        output_dt_s: 0.0,
        ..case.settings
    };
    let r = run(
        &case.switch,
        &case.drive,
        Start::Rest,
        &settings,
        &mut NoTrace,
    )
    .ok()?;
    let mut d = Design {
        case: *case,
        forces,
        outcome: r.outcome,
        ke_j: r.ke_impact_j().unwrap_or(f64::INFINITY),
        bm_s: r.time_to_make_s().unwrap_or(f64::INFINITY),
        post: None,
        under: None,
    };
    if full {
        d.complete(&r);
    }
    Some(d)
}

struct Problem<'a> {
    base: Case,
    defs: Vec<&'a KeyDef>,
    bounds: Vec<(&'static str, f64, f64)>,
    f1_min: f64,
    f2_min: f64,
    ke_ref: f64,
    objective: Objective,
    /// The standard design's arc energy and makes to wear through, the objective's scale.
    arc_ref: f64,
    makes_ref: f64,
    evaluations: usize,
}

impl Problem<'_> {
    fn case(&self, u: &[f64]) -> Case {
        let mut c = self.base;
        for ((d, &(_, lo, hi)), &ui) in self.defs.iter().zip(&self.bounds).zip(u) {
            apply(&mut c, d, lo + (hi - lo) * ui.clamp(0.0, 1.0));
        }
        c
    }

    /// Score: `KE_i / KE_ref` when feasible, otherwise above 10 by the size of the miss.
    fn score(&mut self, u: &[f64]) -> (f64, Option<Design>) {
        self.evaluations += 1;
        let Some(d) = evaluate(&self.case(u), self.objective != Objective::Ke) else {
            return (1e6, None);
        };
        let miss = (self.f1_min - d.forces.f1_pivot_n).max(0.0) / self.f1_min
            + (self.f2_min - d.forces.f2_main_n).max(0.0) / self.f2_min;
        if d.outcome != Outcome::Impact {
            (100.0 + miss, Some(d))
        } else if miss > 0.0 {
            (10.0 + 100.0 * miss, Some(d))
        } else {
            (self.objective_value(&d), Some(d))
        }
    }

    /// The objective of a feasible design, about 1 at the standard switch; the arc and wear
    /// objectives break ties (designs whose pivot never opens) by `KE_i`.
    fn objective_value(&self, d: &Design) -> f64 {
        let ke = d.ke_j / self.ke_ref;
        match self.objective {
            Objective::Ke => ke,
            Objective::PivotArcEnergy => d.pivot_arc_energy_j() / self.arc_ref + 1e-3 * ke,
            Objective::MakesToWearThrough => self.makes_ref / d.makes_to_wear_through() + 1e-3 * ke,
        }
    }
}

fn nelder_mead(p: &mut Problem, start: &[f64], iters: usize) -> (f64, Vec<f64>) {
    let n = start.len();
    let mut pts: Vec<Vec<f64>> = vec![start.to_vec()];
    for i in 0..n {
        let mut q = start.to_vec();
        q[i] = if q[i] > 0.5 { q[i] - 0.15 } else { q[i] + 0.15 };
        pts.push(q);
    }
    let mut vals: Vec<f64> = pts.iter().map(|q| p.score(q).0).collect();
    let clamp = |v: Vec<f64>| -> Vec<f64> { v.into_iter().map(|x| x.clamp(0.0, 1.0)).collect() };
    for _ in 0..iters {
        let mut order: Vec<usize> = (0..=n).collect();
        order.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]));
        pts = order.iter().map(|&i| pts[i].clone()).collect();
        vals = order.iter().map(|&i| vals[i]).collect();
        if vals[n] - vals[0] < 1e-9 {
            break;
        }
        let centroid: Vec<f64> = (0..n)
            .map(|j| pts[..n].iter().map(|q| q[j]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            clamp(
                (0..n)
                    .map(|j| centroid[j] + t * (pts[n][j] - centroid[j]))
                    .collect(),
            )
        };
        let xr = along(-1.0);
        let fr = p.score(&xr).0;
        if fr < vals[0] {
            let xe = along(-2.0);
            let fe = p.score(&xe).0;
            (pts[n], vals[n]) = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < vals[n - 1] {
            (pts[n], vals[n]) = (xr, fr);
        } else {
            let xc = along(0.5);
            let fc = p.score(&xc).0;
            if fc < vals[n] {
                (pts[n], vals[n]) = (xc, fc);
            } else {
                for i in 1..=n {
                    pts[i] = clamp(
                        (0..n)
                            .map(|j| pts[0][j] + 0.5 * (pts[i][j] - pts[0][j]))
                            .collect(),
                    );
                    vals[i] = p.score(&pts[i]).0;
                }
            }
        }
    }
    let best = (0..=n)
        .min_by(|&a, &b| vals[a].total_cmp(&vals[b]))
        .unwrap_or(0);
    (vals[best], pts[best].clone())
}

/// Every point of a 4-level grid over the unit box in `n` variables, scored, best first.
fn grid_scores(p: &mut Problem, n: usize) -> Vec<(f64, Vec<f64>)> {
    let levels = 4usize;
    let mut grid: Vec<(f64, Vec<f64>)> = Vec::new();
    for i in 0..levels.pow(n as u32) {
        let mut k = i;
        let u: Vec<f64> = (0..n)
            .map(|_| {
                let l = k % levels;
                k /= levels;
                l as f64 / (levels - 1) as f64
            })
            .collect();
        let s = p.score(&u).0;
        grid.push((s, u));
    }
    grid.sort_by(|a, b| a.0.total_cmp(&b.0));
    grid
}

/// `v` when it is finite and positive, else `fallback`.
fn positive_or(v: f64, fallback: f64) -> f64 {
    if v.is_finite() && v > 0.0 {
        v
    } else {
        fallback
    }
}

/// Runs the optimisation for a switch file (its base case gives the hand speed and the fixed values).
pub fn optimise(file: &SwitchFile) -> Result<Optimised, OptimiseError> {
    let defs_all = key_defs();
    let bounds: Vec<(&'static str, f64, f64)> = if file.bounds.is_empty() {
        DEFAULT_BOUNDS.to_vec()
    } else {
        file.bounds.clone()
    };
    let defs: Vec<&KeyDef> = bounds
        .iter()
        .filter_map(|(k, _, _)| defs_all.iter().find(|d| d.name == *k))
        .collect();
    let std_case = Case {
        switch: Switch::standard(),
        ..file.base
    };
    let standard = evaluate(&std_case, true).ok_or(OptimiseError::NoFeasibleDesign)?;
    let mut p = Problem {
        base: file.base,
        defs,
        bounds: bounds.clone(),
        f1_min: standard.forces.f1_pivot_n,
        f2_min: standard.forces.f2_main_n,
        ke_ref: if standard.ke_j.is_finite() {
            standard.ke_j
        } else {
            1e-3
        },
        objective: file.objective,
        arc_ref: positive_or(standard.pivot_arc_energy_j(), 1e-3),
        makes_ref: positive_or(standard.makes_to_wear_through(), 1e4),
        evaluations: 0,
    };
    let grid = grid_scores(&mut p, bounds.len());
    let mut best: Option<(f64, Vec<f64>)> = None;
    for (_, u) in grid.iter().take(3) {
        let (s, v) = nelder_mead(&mut p, u, 150);
        if best.as_ref().is_none_or(|b| s < b.0) {
            best = Some((s, v));
        }
    }
    let (s, u) = best.ok_or(OptimiseError::NoFeasibleDesign)?;
    if s >= 10.0 {
        return Err(OptimiseError::NoFeasibleDesign);
    }
    let (_, design) = p.score(&u);
    let best = design
        .and_then(|d| evaluate(&d.case, true))
        .ok_or(OptimiseError::NoFeasibleDesign)?;
    let values = bounds
        .iter()
        .zip(&u)
        .map(|(&(_, lo, hi), &ui)| lo + (hi - lo) * ui.clamp(0.0, 1.0))
        .collect();
    Ok(Optimised {
        best,
        standard,
        bounds,
        values,
        evaluations: p.evaluations,
        objective: file.objective,
    })
}
