//! The result files of a campaign, written as it runs.
//!
//! | file | one row per | columns |
//! |---|---|---|
//! | `operations.csv` | recorded operation | [`OperationRow`] |
//! | `truth.csv` | recorded operation (same rows) | [`TruthRow`] |
//! | `cycles.csv` | Experiment 1 cycle | [`CycleRow`] |
//! | `resistance.csv` | Experiment 2 resistance measurement | [`ResistanceRow`] |
//! | `faults.csv` | fault the firmware reported | [`FaultRow`] |
//! | `trace_<op>.csv` | sample of a kept trace | `t_ms,volts,amps` |
//! | `summary.json` | (one object) | written last, atomically |
//!
//! # Contract
//! - Every CSV row is flushed to the file as soon as it is written, so a run that is killed keeps every
//!   row it completed, and no row is ever half-written by this process.
//! - `summary.json` is written to a temporary file and renamed into place: it is either absent (run still
//!   going, or killed) or complete.
//! - Numbers are printed with fixed precision, so two runs with the same seed give byte-identical files.
//!   An absent value (an interval after the last bounce) is an empty field.
//! - A number's text is that of `format!("{v:.D$}")`, made by [`fixed`] without that allocation and,
//!   nearly always, without core's bignum fallback.

pub mod fixed;

use crate::path_error::{Action, PathError, WithPath};
use serde::Serialize;
use std::fs::File;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// A number printed with `D` decimals, as `format!("{v:.D$}")` would (empty when absent or not
/// finite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fixed<const D: usize>(pub Option<f64>);

impl<const D: usize> Serialize for Fixed<D> {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.0 {
            Some(v) if v.is_finite() => fixed::with_fixed(v, D, |text| s.serialize_str(text)),
            _ => s.serialize_str(""),
        }
    }
}

/// Shorthand constructors.
pub fn ms(v: f64) -> Fixed<4> {
    Fixed(Some(v))
}

/// One row of `operations.csv` (the firmware's measurement).
#[derive(Clone, Debug, Serialize)]
pub struct OperationRow {
    /// Operation number (1-based, counts unrecorded operations too).
    pub op: u32,
    /// Cycle number (1-based).
    pub cycle: u32,
    /// `mechanical` or `electrical`.
    pub kind: &'static str,
    /// `signal`, `dc` or `ac`.
    pub supply: &'static str,
    /// Load current the firmware measured once the contact closed, A.
    pub current_a: Fixed<3>,
    /// Stop setting h of the rig for this operation, mm.
    pub stop_mm: Fixed<3>,
    /// Static force the firmware read from the load cell, N.
    pub force_n: Fixed<3>,
    /// Number of bounces.
    pub bounces: u32,
    /// First impact (closed) time, ms.
    pub i1_ms: Fixed<4>,
    /// First bounce (open) time, ms.
    pub b1_ms: Fixed<4>,
    /// Second impact time, ms.
    pub i2_ms: Fixed<4>,
    /// Second bounce time, ms.
    pub b2_ms: Fixed<4>,
    /// Third impact time, ms.
    pub i3_ms: Fixed<4>,
    /// Third bounce time, ms.
    pub b3_ms: Fixed<4>,
    /// Total bounce time T (sum of open intervals), ms.
    pub total_bounce_ms: Fixed<4>,
    /// Subsequent bounce time T' = T - B1, ms.
    pub subsequent_bounce_ms: Fixed<4>,
    /// First impact to final close, ms.
    pub duration_ms: Fixed<4>,
    /// Arc energy sum(v i dt), J.
    pub arc_energy_j: Fixed<5>,
    /// Minimum arc voltage, V (empty without an arc).
    pub vmin_v: Fixed<3>,
    /// `ok` or the named per-operation status.
    pub status: String,
    /// The recorder's sample period for this record, us.
    pub sample_period_us: Fixed<3>,
    /// `pass`, or `fail` when the record exceeded one of the campaign's `[limits]`.
    pub verdict: &'static str,
    /// The limits it exceeded, `;`-separated (empty when it passed).
    pub violations: String,
}

/// One row of `truth.csv` (the simulator's ground truth for the same operation).
#[derive(Clone, Debug, Serialize)]
pub struct TruthRow {
    /// Operation number.
    pub op: u32,
    /// True impact velocity, m/s.
    pub impact_velocity_m_s: Fixed<4>,
    /// True first bounce, ms.
    pub true_first_bounce_ms: Fixed<4>,
    /// True total bounce, ms.
    pub true_total_bounce_ms: Fixed<4>,
    /// True arc energy, J.
    pub true_arc_energy_j: Fixed<5>,
    /// True number of bounces.
    pub true_bounces: u32,
    /// True settled contact resistance, mOhm.
    pub true_resistance_mohm: Fixed<4>,
}

/// One row of `cycles.csv` (Experiment 1 per-cycle means, ms).
#[derive(Clone, Debug, Serialize)]
pub struct CycleRow {
    /// Cycle number.
    pub cycle: u32,
    /// Stop setting of the cycle, mm.
    pub stop_mm: Fixed<3>,
    /// Mean mechanical total bounce T_m.
    pub t_m_ms: Fixed<4>,
    /// Mean electrical total bounce T_e.
    pub t_e_ms: Fixed<4>,
    /// Mean first mechanical bounce t(mb1).
    pub mb1_ms: Fixed<4>,
    /// Mean first electrical bounce t(eb1).
    pub eb1_ms: Fixed<4>,
    /// Mean subsequent mechanical bounce T'_m.
    pub tp_m_ms: Fixed<4>,
    /// Mean subsequent electrical bounce T'_e.
    pub tp_e_ms: Fixed<4>,
    /// K = T_e - T_m.
    pub k_ms: Fixed<4>,
    /// K1 = t(eb1) - t(mb1).
    pub k1_ms: Fixed<4>,
    /// K' = T'_e - T'_m.
    pub kp_ms: Fixed<4>,
}

/// One row of `resistance.csv`.
#[derive(Clone, Debug, Serialize)]
pub struct ResistanceRow {
    /// Operation number after which the resistance was measured.
    pub op: u32,
    /// Cycle number.
    pub cycle: u32,
    /// Four-wire contact volt drop, mV.
    pub volt_drop_mv: Fixed<4>,
    /// Pulse current, A.
    pub current_a: Fixed<3>,
    /// Contact resistance, mOhm (empty for contacts open at the probe).
    pub resistance_mohm: Fixed<4>,
    /// `pass`, or `fail` when the measurement exceeded one of the campaign's `[limits]`.
    pub verdict: &'static str,
    /// The limits it exceeded, `;`-separated (empty when it passed).
    pub violations: String,
    /// `exact`, or `lower` when `resistance_mohm` is a lower bound.
    pub bound: &'static str,
    /// What the probe found: `ok`, `over_range` (beyond the top range) or `open`.
    pub status: &'static str,
    /// The recorder range the volt drop was measured on (half span), mV.
    pub range_mv: Fixed<0>,
    /// One recorder step of the volt drop over the current, mOhm: the measurement's resolution.
    pub resolution_mohm: Fixed<5>,
}

/// One row of `faults.csv`.
#[derive(Clone, Debug, Serialize)]
pub struct FaultRow {
    /// Operation number.
    pub op: u32,
    /// Cycle number.
    pub cycle: u32,
    /// Virtual time of the fault, s.
    pub time_s: Fixed<6>,
    /// The named fault.
    pub fault: String,
    /// Whether the fault stopped the campaign.
    pub stopped_campaign: bool,
    /// For a retried call: `attempt/budget` (the firmware made the call again and went on);
    /// empty otherwise.
    pub retry: String,
}

struct Table {
    path: PathBuf,
    w: csv::Writer<File>,
}

impl Table {
    /// Creates the file and writes the header line of `T` (taken from serialising a sample row), so
    /// that even a table with no rows names its columns.
    fn create<T: Serialize>(dir: &Path, name: &str, sample: &T) -> Result<Table, PathError> {
        let path = dir.join(name);
        let mut scratch = csv::WriterBuilder::new()
            .has_headers(true)
            .from_writer(Vec::new());
        scratch.serialize(sample).at(Action::Write, &path)?;
        let bytes = scratch
            .into_inner()
            .map_err(|e| io::Error::other(e.to_string()))
            .at(Action::Write, &path)?;
        let header_end = bytes
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |i| i + 1);
        let mut file = File::create(&path).at(Action::Create, &path)?;
        file.write_all(&bytes[..header_end])
            .at(Action::Write, &path)?;
        let w = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(file);
        Ok(Table { path, w })
    }

    /// Opens an existing table cut back to `len` bytes, to append after them (a resume).
    fn reopen(dir: &Path, name: &str, len: u64) -> Result<Table, PathError> {
        let path = dir.join(name);
        let file = std::fs::OpenOptions::new()
            .write(true)
            .open(&path)
            .at(Action::Write, &path)?;
        let have = file.metadata().at(Action::Read, &path)?.len();
        if have < len {
            return Err(PathError {
                action: Action::Read,
                path,
                source: io::Error::new(
                    io::ErrorKind::UnexpectedEof,
                    format!("{have} bytes, shorter than the {len} the checkpoint recorded"),
                ),
            });
        }
        file.set_len(len).at(Action::Write, &path)?;
        let mut file = file;
        io::Seek::seek(&mut file, io::SeekFrom::End(0)).at(Action::Write, &path)?;
        let w = csv::WriterBuilder::new()
            .has_headers(false)
            .from_writer(file);
        Ok(Table { path, w })
    }

    /// The file's length now (every row is flushed).
    fn len(&self) -> Result<u64, PathError> {
        Ok(self
            .w
            .get_ref()
            .metadata()
            .at(Action::Read, &self.path)?
            .len())
    }

    fn row<T: Serialize>(&mut self, row: &T) -> Result<(), PathError> {
        self.w.serialize(row).at(Action::Write, &self.path)?;
        self.w.flush().at(Action::Write, &self.path)
    }
}

/// The open result files of one run.
pub struct Results {
    dir: PathBuf,
    operations: Table,
    truth: Table,
    cycles: Table,
    resistance: Table,
    faults: Table,
}

fn empty_op() -> OperationRow {
    OperationRow {
        op: 0,
        cycle: 0,
        kind: "",
        supply: "",
        current_a: Fixed(None),
        stop_mm: Fixed(None),
        force_n: Fixed(None),
        bounces: 0,
        i1_ms: Fixed(None),
        b1_ms: Fixed(None),
        i2_ms: Fixed(None),
        b2_ms: Fixed(None),
        i3_ms: Fixed(None),
        b3_ms: Fixed(None),
        total_bounce_ms: Fixed(None),
        subsequent_bounce_ms: Fixed(None),
        duration_ms: Fixed(None),
        arc_energy_j: Fixed(None),
        vmin_v: Fixed(None),
        status: String::new(),
        sample_period_us: Fixed(None),
        verdict: "",
        violations: String::new(),
    }
}

impl Results {
    /// Creates `dir` (and parents) and the CSV files with their headers.
    pub fn create(dir: &Path) -> Result<Results, PathError> {
        // The output directory ([`crate::outdir::OutDir`]) has no summary.json left by then, so none
        // describes this run's partial files.
        std::fs::create_dir_all(dir).at(Action::CreateDir, dir)?;
        let n = Fixed(None);
        Ok(Results {
            dir: dir.to_path_buf(),
            operations: Table::create(dir, "operations.csv", &empty_op())?,
            truth: Table::create(
                dir,
                "truth.csv",
                &TruthRow {
                    op: 0,
                    impact_velocity_m_s: n,
                    true_first_bounce_ms: n,
                    true_total_bounce_ms: n,
                    true_arc_energy_j: Fixed(None),
                    true_bounces: 0,
                    true_resistance_mohm: n,
                },
            )?,
            cycles: Table::create(
                dir,
                "cycles.csv",
                &CycleRow {
                    cycle: 0,
                    stop_mm: Fixed(None),
                    t_m_ms: n,
                    t_e_ms: n,
                    mb1_ms: n,
                    eb1_ms: n,
                    tp_m_ms: n,
                    tp_e_ms: n,
                    k_ms: n,
                    k1_ms: n,
                    kp_ms: n,
                },
            )?,
            resistance: Table::create(
                dir,
                "resistance.csv",
                &ResistanceRow {
                    op: 0,
                    cycle: 0,
                    volt_drop_mv: n,
                    current_a: Fixed(None),
                    resistance_mohm: n,
                    verdict: "",
                    violations: String::new(),
                    bound: "",
                    status: "",
                    range_mv: Fixed(None),
                    resolution_mohm: Fixed(None),
                },
            )?,
            faults: Table::create(
                dir,
                "faults.csv",
                &FaultRow {
                    op: 0,
                    cycle: 0,
                    time_s: Fixed(None),
                    fault: String::new(),
                    stopped_campaign: false,
                    retry: String::new(),
                },
            )?,
        })
    }

    /// Opens the CSV files of an interrupted run, each cut back to its length in `lengths` (in the
    /// order of `crate::checkpoint::CSV_FILES`), to continue after them.
    pub fn reopen(dir: &Path, lengths: &[u64; 5]) -> Result<Results, PathError> {
        let [o, t, c, r, f] = *lengths;
        Ok(Results {
            dir: dir.to_path_buf(),
            operations: Table::reopen(dir, "operations.csv", o)?,
            truth: Table::reopen(dir, "truth.csv", t)?,
            cycles: Table::reopen(dir, "cycles.csv", c)?,
            resistance: Table::reopen(dir, "resistance.csv", r)?,
            faults: Table::reopen(dir, "faults.csv", f)?,
        })
    }

    /// Each CSV file's length now, in the order of `crate::checkpoint::CSV_FILES`.
    pub fn lengths(&self) -> Result<[u64; 5], PathError> {
        Ok([
            self.operations.len()?,
            self.truth.len()?,
            self.cycles.len()?,
            self.resistance.len()?,
            self.faults.len()?,
        ])
    }

    /// Makes every CSV row durable (fsync), before a checkpoint that counts them.
    pub fn sync(&self) -> Result<(), PathError> {
        for t in [
            &self.operations,
            &self.truth,
            &self.cycles,
            &self.resistance,
            &self.faults,
        ] {
            t.w.get_ref().sync_data().at(Action::Write, &t.path)?;
        }
        Ok(())
    }

    /// The output directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Appends a recorded operation and, when known, its truth.
    pub fn operation(
        &mut self,
        row: &OperationRow,
        truth: Option<&TruthRow>,
    ) -> Result<(), PathError> {
        self.operations.row(row)?;
        if let Some(t) = truth {
            self.truth.row(t)?;
        }
        Ok(())
    }

    /// Appends a cycle's means.
    pub fn cycle(&mut self, row: &CycleRow) -> Result<(), PathError> {
        self.cycles.row(row)
    }

    /// Appends a resistance measurement.
    pub fn resistance(&mut self, row: &ResistanceRow) -> Result<(), PathError> {
        self.resistance.row(row)
    }

    /// Appends a fault.
    pub fn fault(&mut self, row: &FaultRow) -> Result<(), PathError> {
        self.faults.row(row)
    }

    /// Writes one operation's trace as `trace_<op>.csv` (time with 4 decimals, volts and amps with 3),
    /// each line built in one reused buffer.
    pub fn trace(
        &self,
        op: u32,
        sample_period_s: f64,
        pretrigger: usize,
        volts: &[f32],
        amps: &[f32],
    ) -> Result<PathBuf, PathError> {
        write_atomically(&self.dir.join(format!("trace_{op}.csv")), |w| {
            writeln!(w, "t_ms,volts,amps")?;
            let mut line = Vec::with_capacity(64);
            for (i, (v, a)) in volts.iter().zip(amps).enumerate() {
                let t_ms = (i as f64 - pretrigger as f64) * sample_period_s * 1e3;
                line.clear();
                fixed::push_fixed(&mut line, t_ms, 4);
                line.push(b',');
                // An f32 widens to f64 exactly, so its printed decimals are the same.
                fixed::push_fixed(&mut line, f64::from(*v), 3);
                line.push(b',');
                fixed::push_fixed(&mut line, f64::from(*a), 3);
                line.push(b'\n');
                w.write_all(&line)?;
            }
            Ok(())
        })
    }

    /// Writes `summary.json` atomically (temporary file, then rename).
    pub fn summary<T: Serialize>(&self, summary: &T) -> Result<PathBuf, PathError> {
        write_atomically(&self.dir.join("summary.json"), |w| {
            serde_json::to_writer_pretty(&mut *w, summary).map_err(io::Error::other)?;
            writeln!(w)
        })
    }
}

/// Creates (or truncates) the temporary file `path`, never through a symbolic link (`O_NOFOLLOW`:
/// a link planted there is an error, its target untouched).
pub fn create_temporary(path: &Path) -> io::Result<File> {
    let mut o = std::fs::OpenOptions::new();
    o.write(true).create(true).truncate(true);
    #[cfg(unix)]
    std::os::unix::fs::OpenOptionsExt::custom_flags(&mut o, libc::O_NOFOLLOW);
    o.open(path)
}

/// Writes a file through a temporary sibling `.NAME.tmp` and a rename, so readers see all of it or
/// none; an error names the file it happened on.
pub fn write_atomically(
    path: &Path,
    f: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<PathBuf, PathError> {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    let written = create_temporary(&tmp)
        .at(Action::Create, &tmp)
        .and_then(|file| {
            let mut w = io::BufWriter::new(file);
            f(&mut w).at(Action::Write, &tmp)?;
            w.flush().at(Action::Write, &tmp)
        })
        .and_then(|()| std::fs::rename(&tmp, path).at(Action::Rename, path));
    if written.is_err() {
        // A full disk leaves no half-written temporary behind.
        let _ = std::fs::remove_file(&tmp);
    }
    written?;
    Ok(path.to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_rows_and_summary() {
        let dir = std::env::temp_dir().join(format!("results-test-{}", std::process::id()));
        let mut r = Results::create(&dir).unwrap();
        let mut row = empty_op();
        row.op = 3;
        row.kind = "mechanical";
        row.b1_ms = ms(1.7);
        row.status = "ok".into();
        r.operation(&row, None).unwrap();
        let text = std::fs::read_to_string(dir.join("operations.csv")).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next().unwrap(),
            "op,cycle,kind,supply,current_a,stop_mm,force_n,bounces,i1_ms,b1_ms,i2_ms,b2_ms,i3_ms,b3_ms,\
             total_bounce_ms,subsequent_bounce_ms,duration_ms,arc_energy_j,vmin_v,status,sample_period_us,\
             verdict,violations"
        );
        assert_eq!(
            lines.next().unwrap(),
            "3,0,mechanical,,,,,0,,1.7000,,,,,,,,,,ok,,,"
        );
        assert_eq!(lines.next(), None);
        let hdr = std::fs::read_to_string(dir.join("truth.csv")).unwrap();
        assert!(hdr.starts_with(
            "op,impact_velocity_m_s,true_first_bounce_ms,true_total_bounce_ms,true_arc_energy_j,true_bounces,true_resistance_mohm\n"
        ));
        let res = std::fs::read_to_string(dir.join("resistance.csv")).unwrap();
        assert_eq!(
            res,
            "op,cycle,volt_drop_mv,current_a,resistance_mohm,verdict,violations,bound,status,range_mv,\
             resolution_mohm\n"
        );
        r.summary(&serde_json::json!({"a": 1})).unwrap();
        assert!(std::fs::read_to_string(dir.join("summary.json"))
            .unwrap()
            .contains("\"a\": 1"));
        assert!(!dir.join(".summary.json.tmp").exists());
        let p = r.trace(5, 2e-6, 1, &[1.0, 2.0], &[0.5, 0.25]).unwrap();
        assert_eq!(
            std::fs::read_to_string(p).unwrap(),
            "t_ms,volts,amps\n-0.0020,1.000,0.500\n0.0000,2.000,0.250\n"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
