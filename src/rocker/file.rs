//! Switch files: TOML descriptions of a rocker switch, its drive and solver settings, parsed and
//! validated. Any numeric key may be a list; the lists span a cartesian sweep.
//!
//! ```
//! use contact_station::rocker::file::SwitchFile;
//! let f = SwitchFile::parse("[spring]\nk_n_per_mm = [1.3, 3.0]\n[drive]\nalpha_dot_rad_s = 30\n", "s.toml").unwrap();
//! let cases = f.cases().unwrap();
//! assert_eq!(cases.len(), 2);
//! assert_eq!(cases[1].switch.k_n_per_m, 3000.0);
//! let e = SwitchFile::parse("[spring]\nk_n_per_mm = 90\n", "bad.toml").unwrap_err();
//! assert!(e.to_string().starts_with("bad.toml:2:14: spring.k_n_per_mm"));
//! ```
//!
//! # Contract
//! - Every key is checked: unknown sections and keys, wrong types, values outside the documented range
//!   (docs/rocker.md) and invalid combinations are [`FileError`]s naming file:line:col, the key, the value
//!   and the allowed range. Keys left out take the appendix-5 standard switch's values.
//! - `[optimise]` keys are `[min, max]` bounds, not sweeps.
//! - The ranges in file units are docs/rocker.md's (both ends accepted); `spring.e_mm` and
//!   `spring.stack_mm` are alternatives, refused together; a key or table given twice is named
//!   with both lines; a sweep holds at most [`MAX_RUNS`] runs, counted without overflow.

pub use super::errors::{FileError, FileErrorKind};
pub use super::keys::apply;
use super::keys::blame;
use super::load::{Load, LoadKind};
use rocker::{Actuator, Drive, Param, Settings, Switch, TipArm};
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

/// Where a numeric key goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// A switch parameter.
    Switch(Param),
    /// `e`, fixing the spring seat.
    EFixed,
    /// The seat stack length (`e = h - b - stack`).
    Stack,
    /// `drive.alpha_dot_rad_s`.
    AlphaDot,
    /// `drive.hand_inertia_factor`.
    HandFactor,
    /// `solver.rtol`.
    Rtol,
    /// `solver.t_max_ms`.
    TMax,
    /// `solver.output_dt_ms`.
    OutputDt,
    /// `load.voltage_v`.
    LoadVoltage,
    /// `load.current_a`.
    LoadCurrent,
    /// `load.frequency_hz`.
    LoadFrequency,
}

/// One numeric key of the file format.
#[derive(Clone, Copy, Debug)]
pub struct KeyDef {
    /// `section.key`.
    pub name: &'static str,
    /// Multiply the file value by this to get SI.
    pub to_si: f64,
    /// Smallest accepted value, file units.
    pub min: f64,
    /// Largest accepted value, file units.
    pub max: f64,
    /// What it sets.
    pub target: Target,
}

const DEG: f64 = std::f64::consts::PI / 180.0;

const fn sw(name: &'static str, to_si: f64, p: Param) -> (&'static str, f64, Param) {
    (name, to_si, p)
}

const SWITCH_KEYS: [(&str, f64, Param); 17] = [
    sw("geometry.h_mm", 1e-3, Param::H),
    sw("geometry.blade_thickness_mm", 1e-3, Param::BladeThickness),
    sw("geometry.tip_radius_mm", 1e-3, Param::TipRadius),
    sw("geometry.contact_arm_mm", 1e-3, Param::ContactArm),
    sw("geometry.bmax_rad", 1.0, Param::Bmax),
    sw("geometry.beta0_rad", 1.0, Param::Beta0),
    sw("geometry.static_angle_deg", DEG, Param::StaticAngle),
    sw("spring.k_n_per_mm", 1e3, Param::K),
    sw("spring.free_length_mm", 1e-3, Param::FreeLength),
    sw("friction.mu_blade", 1.0, Param::MuBlade),
    sw("friction.mu_bore", 1.0, Param::MuBore),
    sw("inertia.blade_kg_m2", 1.0, Param::BladeInertia),
    sw("inertia.actuator_kg_m2", 1.0, Param::ActuatorInertia),
    sw("inertia.rocker_kg_m2", 1.0, Param::RockerInertia),
    sw("inertia.plunger_mass_g", 1e-3, Param::PlungerMass),
    sw("inertia.plunger_cg_mm", 1e-3, Param::PlungerCg),
    sw("spring.e_mm", 1e-3, Param::SpringLengthAtZero),
];

/// All numeric keys with their ranges in file units.
pub fn key_defs() -> Vec<KeyDef> {
    let mut out: Vec<KeyDef> = SWITCH_KEYS
        .iter()
        .map(|&(name, to_si, p)| {
            let r = rocker::params::range_of(p);
            // In file units, to the digits docs/rocker.md gives (12 significant: 10 mm, not
            // 10.000000000000002).
            let file_units = |si: f64| crate::show::num(si / to_si).parse().unwrap_or(si / to_si);
            KeyDef {
                name,
                to_si,
                min: file_units(r.min),
                max: file_units(r.max),
                target: if p == Param::SpringLengthAtZero {
                    Target::EFixed
                } else {
                    Target::Switch(p)
                },
            }
        })
        .collect();
    let extra = [
        ("spring.stack_mm", 1e-3, 2.0, 14.0, Target::Stack),
        ("drive.alpha_dot_rad_s", 1.0, 0.0, 500.0, Target::AlphaDot),
        (
            "drive.hand_inertia_factor",
            1.0,
            1.0,
            1e7,
            Target::HandFactor,
        ),
        ("solver.rtol", 1.0, 1e-12, 1e-4, Target::Rtol),
        ("solver.t_max_ms", 1e-3, 0.1, 100.0, Target::TMax),
        ("solver.output_dt_ms", 1e-3, 0.0, 1.0, Target::OutputDt),
        ("load.voltage_v", 1.0, 1.0, 1000.0, Target::LoadVoltage),
        ("load.current_a", 1.0, 0.01, 100.0, Target::LoadCurrent),
        ("load.frequency_hz", 1.0, 0.0, 1000.0, Target::LoadFrequency),
    ];
    for (name, to_si, min, max, target) in extra {
        out.push(KeyDef {
            name,
            to_si,
            min,
            max,
            target,
        });
    }
    out
}

/// The keys `[optimise]` accepts (bounds `[min, max]` in file units of the same-named key).
pub const OPTIMISE_KEYS: [&str; 6] = [
    "spring.k_n_per_mm",
    "geometry.h_mm",
    "geometry.tip_radius_mm",
    "geometry.static_angle_deg",
    "inertia.blade_kg_m2",
    "spring.free_length_mm",
];

/// What `station rocker optimise` minimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Objective {
    /// The impact energy `KE_i` (the thesis' criterion, 4.7.2).
    Ke,
    /// The pivot's arc energy per make under the file's load.
    PivotArcEnergy,
    /// The pivot's makes to wear through its silver inlay under the file's load (maximised).
    MakesToWearThrough,
}

impl Objective {
    /// The switch-file spelling.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Ke => "ke",
            Objective::PivotArcEnergy => "pivot_arc_energy",
            Objective::MakesToWearThrough => "makes_to_wear_through",
        }
    }
}

/// The largest switch file read: 1 MiB, as a campaign file ([`crate::input::MAX_BYTES`]).
pub const MAX_FILE_BYTES: u64 = crate::input::MAX_BYTES;

/// Largest sweep accepted.
pub const MAX_RUNS: usize = 100_000;

/// One point of a sweep: everything a run needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Case {
    /// The switch.
    pub switch: Switch,
    /// The drive.
    pub drive: Drive,
    /// Solver settings.
    pub settings: Settings,
    /// The `[load]` table, if any.
    pub load: Option<Load>,
}

/// One swept key and its values (file units).
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    /// `section.key`.
    pub key: &'static str,
    /// Values in file units.
    pub values: Vec<f64>,
    span: Range<usize>,
}

/// A parsed switch file.
#[derive(Clone, Debug)]
pub struct SwitchFile {
    /// `name` (default: the file stem).
    pub name: String,
    /// The case with every list replaced by its first value.
    pub base: Case,
    /// The swept keys, in file order of sections then keys.
    pub axes: Vec<Axis>,
    /// `[optimise]` bounds, file units.
    pub bounds: Vec<(&'static str, f64, f64)>,
    /// `optimise.objective`.
    pub objective: Objective,
    file: String,
    text: String,
    spans: BTreeMap<&'static str, Range<usize>>,
    load_table_start: Option<usize>,
}

type RawSection = BTreeMap<String, Spanned<toml::Value>>;

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    name: Option<Spanned<String>>,
    geometry: Option<RawSection>,
    spring: Option<RawSection>,
    friction: Option<RawSection>,
    inertia: Option<RawSection>,
    drive: Option<RawSection>,
    model: Option<RawSection>,
    solver: Option<RawSection>,
    load: Option<RawSection>,
    optimise: Option<RawSection>,
}

fn position(text: &str, at: usize) -> (usize, usize) {
    let upto = &text[..at.min(text.len())];
    let line = upto.matches('\n').count() + 1;
    let col = upto.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// The error of text that does not parse; a key or table given twice is named with both lines.
fn syntax_error(text: &str, file: &str, e: toml::de::Error) -> FileError {
    let position = e.span().map(|s| position(text, s.start));
    let name = e.span().and_then(|s| text.get(s));
    if let (true, Some((line, _)), Some(name)) =
        (e.message().starts_with("duplicate key"), position, name)
    {
        let d = crate::campaign::value::Duplicate::find(text, line, name);
        return FileError {
            file: file.to_string(),
            position,
            key: d.key.clone(),
            kind: FileErrorKind::Duplicate(Box::new(d)),
        };
    }
    FileError {
        file: file.to_string(),
        position,
        key: String::new(),
        kind: FileErrorKind::Syntax(Box::new(e)),
    }
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

impl SwitchFile {
    /// Reads and parses a file.
    pub fn load(path: &Path) -> Result<Self, FileError> {
        let name = path.display().to_string();
        let bytes =
            crate::input::read_bounded(path, "a switch file", MAX_FILE_BYTES).map_err(|e| {
                FileError {
                    file: name.clone(),
                    position: None,
                    key: String::new(),
                    kind: FileErrorKind::Read(e.reason()),
                }
            })?;
        let text = crate::campaign::text_of(bytes, &name).map_err(|e| FileError {
            file: name.clone(),
            position: e.position,
            key: String::new(),
            kind: FileErrorKind::NotText,
        })?;
        let mut f = Self::parse(&text, &name)?;
        if f.name.is_empty() {
            f.name = path
                .file_stem()
                .map_or("switch".into(), |s| s.to_string_lossy().into_owned());
        }
        Ok(f)
    }

    fn err(&self, span: Option<&Range<usize>>, key: &str, kind: FileErrorKind) -> FileError {
        FileError {
            file: self.file.clone(),
            position: span.map(|s| position(&self.text, s.start)),
            key: key.to_string(),
            kind,
        }
    }

    /// Parses file text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self, FileError> {
        let raw: RawFile = toml::from_str(text).map_err(|e| syntax_error(text, file, e))?;
        let mut out = SwitchFile {
            name: raw
                .name
                .as_ref()
                .map_or(String::new(), |n| n.get_ref().clone()),
            base: Case {
                switch: Switch::standard(),
                drive: Drive::hand(35.76),
                settings: Settings {
                    output_dt_s: 10e-6,
                    ..Settings::default()
                },
                load: None,
            },
            axes: Vec::new(),
            bounds: Vec::new(),
            objective: Objective::Ke,
            file: file.to_string(),
            text: text.to_string(),
            spans: BTreeMap::new(),
            load_table_start: None,
        };
        if let Some(n) = &raw.name {
            // The name makes the default output directory out/rocker-<name>: one plain component.
            if !crate::campaign::name::is_plain(n.get_ref()) {
                let kind = FileErrorKind::BadName(n.get_ref().clone());
                return Err(out.err(Some(&n.span()), "name", kind));
            }
        }
        let defs = key_defs();
        let sections = [
            ("geometry", &raw.geometry),
            ("spring", &raw.spring),
            ("friction", &raw.friction),
            ("inertia", &raw.inertia),
            ("drive", &raw.drive),
            ("model", &raw.model),
            ("solver", &raw.solver),
            ("load", &raw.load),
        ];
        if let Some(table) = &raw.load {
            out.base.load = Some(Load {
                kind: LoadKind::Dc,
                voltage_v: 0.0,
                current_a: 0.0,
                frequency_hz: 0.0,
            });
            out.load_table_start = table.values().map(|v| v.span().start).min();
        }
        for (sec, table) in sections {
            for (k, v) in table.iter().flatten() {
                out.key(&defs, sec, k, v)?;
            }
        }
        out.alternatives("spring.e_mm", "spring.stack_mm")?;
        out.check_load()?;
        for (k, v) in raw.optimise.iter().flatten() {
            out.bound(&defs, k, v)?;
        }
        let n = out.runs().filter(|&n| n <= MAX_RUNS);
        if n.is_none() {
            let span = out.axes.first().map(|a| a.span.clone());
            let kind = FileErrorKind::TooManyRuns(out.runs());
            return Err(out.err(span.as_ref(), "", kind));
        }
        out.cases()?;
        Ok(out)
    }

    fn key(
        &mut self,
        defs: &[KeyDef],
        sec: &str,
        k: &str,
        v: &Spanned<toml::Value>,
    ) -> Result<(), FileError> {
        let full = format!("{sec}.{k}");
        let span = v.span();
        if self.choice(&full, v)? {
            return Ok(());
        }
        let Some(def) = defs.iter().find(|d| d.name == full) else {
            return Err(self.err(Some(&span), &full, FileErrorKind::UnknownKey));
        };
        let values: Vec<f64> = match v.get_ref() {
            toml::Value::Array(a) if !a.is_empty() => {
                let nums: Option<Vec<f64>> = a.iter().map(number).collect();
                nums.ok_or_else(|| {
                    self.err(
                        Some(&span),
                        &full,
                        FileErrorKind::WrongType {
                            expected: "a number or a non-empty list of numbers",
                        },
                    )
                })?
            }
            other => vec![number(other).ok_or_else(|| {
                self.err(
                    Some(&span),
                    &full,
                    FileErrorKind::WrongType {
                        expected: "a number or a non-empty list of numbers",
                    },
                )
            })?],
        };
        for &x in &values {
            if !(x.is_finite() && x >= def.min && x <= def.max) {
                return Err(self.err(
                    Some(&span),
                    &full,
                    FileErrorKind::OutOfRange {
                        value: x,
                        min: def.min,
                        max: def.max,
                    },
                ));
            }
        }
        apply(&mut self.base, def, values[0]);
        self.spans.insert(def.name, span.clone());
        if values.len() > 1 {
            self.axes.push(Axis {
                key: def.name,
                values,
                span,
            });
        }
        Ok(())
    }

    /// Refuses two keys that set the same thing in two ways (`e_mm` fixes `e`, `stack_mm` makes it
    /// follow `h`), at the later one.
    fn alternatives(&self, a: &'static str, b: &'static str) -> Result<(), FileError> {
        let (Some(sa), Some(sb)) = (self.spans.get(a), self.spans.get(b)) else {
            return Ok(());
        };
        let ((first, fs), (second, ss)) = if sa.start <= sb.start {
            ((a, sa), (b, sb))
        } else {
            ((b, sb), (a, sa))
        };
        let (line, _) = position(&self.text, fs.start);
        Err(self.err(
            Some(ss),
            second,
            FileErrorKind::Alternatives { first, line },
        ))
    }

    /// String-valued keys; `Ok(false)` when `full` is not one of them.
    fn choice(&mut self, full: &str, v: &Spanned<toml::Value>) -> Result<bool, FileError> {
        let allowed = match full {
            "drive.actuator" => "\"hand\", \"free\", \"prescribed\"",
            "model.tip_arm" => "\"listing\", \"eq45\"",
            "load.kind" => "\"dc\", \"ac\"",
            _ => return Ok(false),
        };
        let key: &'static str = match full {
            "drive.actuator" => "drive.actuator",
            "load.kind" => "load.kind",
            _ => "model.tip_arm",
        };
        let span = v.span();
        let Some(s) = v.get_ref().as_str() else {
            return Err(self.err(
                Some(&span),
                full,
                FileErrorKind::WrongType {
                    expected: "a string",
                },
            ));
        };
        let bad = || FileErrorKind::BadChoice {
            value: s.to_string(),
            allowed,
        };
        match (key, s) {
            ("drive.actuator", "hand") => {
                let f = match self.base.drive.actuator {
                    Actuator::Hand { inertia_factor } => inertia_factor,
                    _ => 1e5,
                };
                self.base.drive.actuator = Actuator::Hand { inertia_factor: f };
            }
            ("drive.actuator", "free") => self.base.drive.actuator = Actuator::Free,
            ("drive.actuator", "prescribed") => self.base.drive.actuator = Actuator::Prescribed,
            ("model.tip_arm", "listing") => self.base.switch.tip_arm = TipArm::Listing,
            ("model.tip_arm", "eq45") => self.base.switch.tip_arm = TipArm::Eq45,
            ("load.kind", "dc" | "ac") => {
                if let Some(l) = &mut self.base.load {
                    l.kind = if s == "dc" {
                        LoadKind::Dc
                    } else {
                        LoadKind::Ac
                    };
                }
            }
            _ => return Err(self.err(Some(&span), full, bad())),
        }
        self.spans.insert(key, span);
        Ok(true)
    }

    /// A `[load]` table names its kind, voltage and current; an a.c. load gets 50 Hz unless it says
    /// otherwise, a d.c. load takes no frequency.
    fn check_load(&mut self) -> Result<(), FileError> {
        let Some(load) = self.base.load else {
            return Ok(());
        };
        for key in ["load.kind", "load.voltage_v", "load.current_a"] {
            if !self.spans.contains_key(key) {
                let at = self.load_table_start.map(|s| s..s);
                return Err(self.err(at.as_ref(), key, FileErrorKind::Missing));
            }
        }
        let freq = self.spans.get("load.frequency_hz").cloned();
        let swept_freq = self.axes.iter().find(|a| a.key == "load.frequency_hz");
        let freqs: Vec<f64> = swept_freq.map_or(vec![load.frequency_hz], |a| a.values.clone());
        match (load.kind, freq) {
            (LoadKind::Dc, Some(span)) if freqs.iter().any(|&f| f != 0.0) => Err(self.err(
                Some(&span),
                "load.frequency_hz",
                FileErrorKind::LoadMismatch("must be 0 (or left out) for a d.c. load"),
            )),
            (LoadKind::Ac, Some(span)) if freqs.iter().any(|&f| f < 1.0) => Err(self.err(
                Some(&span),
                "load.frequency_hz",
                FileErrorKind::LoadMismatch("must be at least 1 Hz for an a.c. load"),
            )),
            (LoadKind::Ac, None) => {
                if let Some(l) = &mut self.base.load {
                    l.frequency_hz = 50.0;
                }
                Ok(())
            }
            _ => Ok(()),
        }
    }

    /// `optimise.objective`: what the optimiser minimises; the arc and wear objectives need a
    /// `[load]` table.
    fn objective(&mut self, v: &Spanned<toml::Value>) -> Result<(), FileError> {
        let span = v.span();
        let key = "optimise.objective";
        let allowed = "\"ke\", \"pivot_arc_energy\", \"makes_to_wear_through\"";
        let o = match v.get_ref().as_str() {
            Some("ke") => Objective::Ke,
            Some("pivot_arc_energy") => Objective::PivotArcEnergy,
            Some("makes_to_wear_through") => Objective::MakesToWearThrough,
            Some(s) => {
                let kind = FileErrorKind::BadChoice {
                    value: s.to_string(),
                    allowed,
                };
                return Err(self.err(Some(&span), key, kind));
            }
            None => {
                let kind = FileErrorKind::WrongType {
                    expected: "a string",
                };
                return Err(self.err(Some(&span), key, kind));
            }
        };
        if o != Objective::Ke && self.base.load.is_none() {
            let kind = FileErrorKind::LoadMismatch(
                "needs a [load] table: the arc energy and the wear are those of the load",
            );
            return Err(self.err(Some(&span), key, kind));
        }
        self.objective = o;
        Ok(())
    }

    fn bound(
        &mut self,
        defs: &[KeyDef],
        k: &str,
        v: &Spanned<toml::Value>,
    ) -> Result<(), FileError> {
        let full = format!("optimise.{k}");
        let span = v.span();
        if k == "objective" {
            return self.objective(v);
        }
        let Some(name) = OPTIMISE_KEYS
            .iter()
            .find(|n| n.rsplit('.').next() == Some(k))
        else {
            return Err(self.err(Some(&span), &full, FileErrorKind::UnknownKey));
        };
        let def = defs.iter().find(|d| d.name == *name);
        let pair: Option<(f64, f64)> = match v.get_ref() {
            toml::Value::Array(a) if a.len() == 2 => number(&a[0]).zip(number(&a[1])),
            _ => None,
        };
        match (pair, def) {
            (Some((lo, hi)), Some(d)) if lo < hi && lo >= d.min && hi <= d.max => {
                self.bounds.push((name, lo, hi));
                Ok(())
            }
            _ => Err(self.err(Some(&span), &full, FileErrorKind::BadBounds)),
        }
    }

    /// How many runs the lists make (their lengths multiplied); `None` beyond `usize`.
    pub fn runs(&self) -> Option<usize> {
        self.axes
            .iter()
            .try_fold(1usize, |n, a| n.checked_mul(a.values.len()))
    }

    /// Every sweep point (the cartesian product of the lists, last axis fastest), validated.
    pub fn cases(&self) -> Result<Vec<Case>, FileError> {
        let defs = key_defs();
        let n = match self.runs() {
            Some(n) if n <= MAX_RUNS => n,
            n => {
                let span = self.axes.first().map(|a| &a.span);
                return Err(self.err(span, "", FileErrorKind::TooManyRuns(n)));
            }
        };
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let mut c = self.base;
            for (ax, idx) in self.axes.iter().zip(self.indices(i)) {
                if let Some(d) = defs.iter().find(|d| d.name == ax.key) {
                    apply(&mut c, d, ax.values[idx]);
                }
            }
            if let Err(e) = c.switch.validate_design() {
                let key = blame(&e, &self.spans);
                let span = key.and_then(|k| self.spans.get(k));
                return Err(self.err(span, key.unwrap_or(""), FileErrorKind::Invalid(e)));
            }
            out.push(c);
        }
        Ok(out)
    }

    /// Index into each axis for sweep point `i`.
    pub fn indices(&self, mut i: usize) -> Vec<usize> {
        let mut idx = vec![0; self.axes.len()];
        for (slot, ax) in idx.iter_mut().zip(&self.axes).rev() {
            *slot = i % ax.values.len();
            i /= ax.values.len();
        }
        idx
    }

    /// The file's text.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// The file name as given.
    pub fn file(&self) -> &str {
        &self.file
    }
}
