//! `station serve DIR`: the live view of a run's directory, finished or still being written by
//! another process, fed from its files.
//!
//! # Contract
//! - The campaign comes from the directory's marker ([`crate::marker`]) or its `summary.json`; a
//!   directory with neither holds no run ([`LiveError::NoRun`]).
//! - The CSVs are read as they grow, complete lines only, every [`POLL_EVERY`]; a file that
//!   shrinks (the run replaced, or resumed and cut back) starts the view again from the top.
//! - `summary.json`, written last and whole, says the run has ended; the newest `trace_<op>.csv`
//!   is the trace shown (a run keeps no others).
//! - The run's status file ([`crate::run::status`]) gives the operations done, the simulated and
//!   the wall time; one not rewritten for [`super::state::STATUS_QUIET_S`] stops the clocks.

use super::{Access, Hub, Live, LiveError, Update};
use crate::campaign::CampaignFile;
use csv::StringRecord;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Duration;

/// How often the directory is looked at.
pub const POLL_EVERY: Duration = Duration::from_millis(500);

/// Serves the view of the run in `dir` on `access` (the tailing thread runs for the rest of
/// the process).
pub fn serve_dir(dir: &Path, access: Access) -> Result<Live, LiveError> {
    let campaign = campaign_of(dir)?;
    let (hub, _) = Hub::new(&campaign, dir, false);
    let live = Live::start(access, Arc::clone(&hub), None)?;
    let dir = dir.to_path_buf();
    let spawned = std::thread::Builder::new()
        .name("live-dir".into())
        .spawn(move || follow(&dir, &hub, &campaign));
    if let Err(e) = spawned {
        crate::errln!("warning: the live view cannot follow the directory: {e}");
    }
    Ok(live)
}

/// The campaign of the run in `dir`.
fn campaign_of(dir: &Path) -> Result<CampaignFile, LiveError> {
    let no_run = |why: String| LiveError::NoRun(format!("{}: {why}", dir.display()));
    if let Ok(text) = std::fs::read_to_string(dir.join("summary.json")) {
        let summary: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| no_run(format!("summary.json is not a run's summary: {e}")))?;
        return serde_json::from_value(summary["campaign"].clone())
            .map_err(|e| no_run(format!("summary.json names no campaign: {e}")));
    }
    match crate::marker::Marker::read(dir) {
        Ok(Some(m)) => serde_json::from_str(&m.identity)
            .map_err(|_| no_run("its marker is not a campaign run's".into())),
        Ok(None) => Err(no_run(
            "no run's results here (no marker, no summary.json)".into(),
        )),
        Err(e) => Err(no_run(e.to_string())),
    }
}

/// Follows `dir` for the rest of the process.
fn follow(dir: &Path, hub: &Hub, campaign: &CampaignFile) {
    let mut files = Files::new(dir);
    loop {
        match files.updates() {
            Some(updates) => hub.apply(updates),
            None => {
                hub.reset(campaign);
                files = Files::new(dir);
                continue;
            }
        }
        hub.render_if_due();
        std::thread::sleep(POLL_EVERY);
    }
}

/// The directory's files, as far as they have been read.
struct Files {
    dir: PathBuf,
    tails: Vec<Tail>,
    trace: Option<(u32, std::time::SystemTime)>,
    /// The status file read last: when it was written, and whether it was fresh then.
    status: Option<(std::time::SystemTime, bool)>,
    ended: bool,
}

impl Files {
    fn new(dir: &Path) -> Self {
        Files {
            dir: dir.to_path_buf(),
            tails: [
                "operations.csv",
                "cycles.csv",
                "resistance.csv",
                "faults.csv",
            ]
            .map(Tail::new)
            .into(),
            trace: None,
            status: None,
            ended: false,
        }
    }

    /// What is new since the last call; `None` when a file shrank.
    fn updates(&mut self) -> Option<Vec<Update>> {
        let mut out = Vec::new();
        for tail in &mut self.tails {
            let (header, rows) = tail.read(&self.dir)?;
            out.extend(
                rows.iter()
                    .filter_map(|r| row_update(tail.name, &header, r)),
            );
        }
        if let Some(t) = self.newest_trace() {
            out.push(t);
        }
        if let Some(s) = self.status() {
            out.push(s);
        }
        if !self.ended {
            let summary = std::fs::read_to_string(self.dir.join("summary.json")).ok();
            if let Some(s) = summary.and_then(|t| serde_json::from_str(&t).ok()) {
                self.ended = true;
                out.push(Update::Finished(s));
            }
        }
        Some(out)
    }

    /// The status file, when it is there and newer than the one read last.
    fn status(&mut self) -> Option<Update> {
        if self.ended {
            return None;
        }
        let path = self.dir.join(crate::run::status::STATUS_FILE);
        let modified = std::fs::metadata(&path).ok()?.modified().ok()?;
        let age_s = modified.elapsed().map_or(0.0, |d| d.as_secs_f64());
        // An unchanged file is read again only to tell that it has gone quiet.
        let fresh = age_s <= super::state::STATUS_QUIET_S;
        if self.status == Some((modified, fresh)) {
            return None;
        }
        let status = crate::run::status::Status::read(&self.dir)?;
        self.status = Some((modified, fresh));
        Some(Update::Status { status, age_s })
    }

    /// The newest trace when it is not the one shown.
    fn newest_trace(&mut self) -> Option<Update> {
        let newest = std::fs::read_dir(&self.dir)
            .ok()?
            .flatten()
            .filter_map(|e| {
                let name = e.file_name().into_string().ok()?;
                let op = name
                    .strip_prefix("trace_")?
                    .strip_suffix(".csv")?
                    .parse()
                    .ok()?;
                Some((op, e.metadata().ok()?.modified().ok()?))
            })
            .max_by_key(|(op, _): &(u32, _)| *op)?;
        if self.trace == Some(newest) {
            return None;
        }
        let text =
            std::fs::read_to_string(self.dir.join(format!("trace_{}.csv", newest.0))).ok()?;
        let rows: Vec<[f64; 3]> = text
            .lines()
            .skip(1)
            .filter_map(|l| {
                let mut it = l.split(',').map(|v| v.parse::<f64>().unwrap_or(f64::NAN));
                Some([it.next()?, it.next()?, it.next()?])
            })
            .collect();
        self.trace = Some(newest);
        Some(Update::trace(newest.0, true, rows.len(), |i| {
            (rows[i][0], rows[i][1], rows[i][2])
        }))
    }
}

/// The updates of the rows the CSVs of `dir` hold in their first `lengths` bytes (of
/// [`crate::checkpoint::CSV_FILES`]: a resumed run's rows from before the resume), and of its
/// newest kept trace.
pub(super) fn earlier(dir: &Path, lengths: &[u64; 5]) -> Vec<Update> {
    let mut files = Files::new(dir);
    for tail in &mut files.tails {
        let at = crate::checkpoint::CSV_FILES
            .iter()
            .position(|f| *f == tail.name);
        tail.limit = at.map(|i| lengths[i]);
    }
    let mut out = Vec::new();
    for tail in &mut files.tails {
        let Some((header, rows)) = tail.read(dir) else {
            continue;
        };
        out.extend(
            rows.iter()
                .filter_map(|r| row_update(tail.name, &header, r)),
        );
    }
    out.extend(files.newest_trace());
    out
}

/// One CSV read as it grows.
struct Tail {
    name: &'static str,
    offset: u64,
    header: Option<StringRecord>,
    /// Read no further than this many bytes.
    limit: Option<u64>,
}

impl Tail {
    fn new(name: &'static str) -> Self {
        Tail {
            name,
            offset: 0,
            header: None,
            limit: None,
        }
    }

    /// The header and the complete rows added since the last call (none while the file is
    /// missing); `None` when the file shrank.
    fn read(&mut self, dir: &Path) -> Option<(StringRecord, Vec<StringRecord>)> {
        let mut rows = Vec::new();
        let Ok(mut f) = std::fs::File::open(dir.join(self.name)) else {
            return Some((self.header.clone().unwrap_or_default(), rows));
        };
        let len = f.metadata().map(|m| m.len()).unwrap_or(0);
        if len < self.offset {
            return None;
        }
        let mut bytes = Vec::new();
        let left = self
            .limit
            .map_or(u64::MAX, |l| l.saturating_sub(self.offset));
        let read = f.seek(SeekFrom::Start(self.offset)).is_ok()
            && (&mut f).take(left).read_to_end(&mut bytes).is_ok();
        if !read {
            return Some((self.header.clone().unwrap_or_default(), rows));
        }
        let whole = bytes.iter().rposition(|b| *b == b'\n').map_or(0, |i| i + 1);
        self.offset += whole as u64;
        let mut reader = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(&bytes[..whole]);
        for rec in reader.records().flatten() {
            match self.header {
                None => self.header = Some(rec),
                Some(_) => rows.push(rec),
            }
        }
        Some((self.header.clone().unwrap_or_default(), rows))
    }
}

/// The update of a row of the file `name`.
fn row_update(name: &str, header: &StringRecord, row: &StringRecord) -> Option<Update> {
    let col = |key: &str| {
        header
            .iter()
            .position(|h| h == key)
            .and_then(|i| row.get(i))
    };
    let int = |key: &str| col(key)?.parse::<u32>().ok();
    let num = |key: &str| col(key)?.parse::<f64>().ok();
    Some(match name {
        "operations.csv" => Update::Operation {
            op: int("op")?,
            cycle: int("cycle")?,
            electrical: col("kind")? != "mechanical",
            total_ms: num("total_bounce_ms"),
            subsequent_ms: num("subsequent_bounce_ms"),
        },
        "cycles.csv" => Update::Cycle {
            cycle: int("cycle")?,
            tp_m_ms: num("tp_m_ms"),
            tp_e_ms: num("tp_e_ms"),
        },
        "resistance.csv" => Update::Resistance {
            op: int("op")?,
            mohm: num("resistance_mohm"),
            lower: col("bound") == Some("lower"),
            fail: col("verdict") == Some(crate::summary::VERDICT_FAIL),
        },
        "faults.csv" => Update::Fault {
            op: int("op")?,
            cycle: int("cycle")?,
            time_s: num("time_s").unwrap_or(0.0),
            fault: col("fault")?.to_string(),
            stopped: col("stopped_campaign") == Some("true"),
            retry: col("retry").unwrap_or("").to_string(),
        },
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_growing_csv_is_read_in_whole_lines_and_a_shrunk_one_is_noticed() {
        let dir = std::env::temp_dir().join(format!("live-tail-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("faults.csv");
        std::fs::write(
            &path,
            "op,cycle,time_s,fault,stopped_campaign,retry\n3,1,0.5,x,",
        )
        .unwrap();
        let mut tail = Tail::new("faults.csv");
        let (_, rows) = tail.read(&dir).unwrap();
        assert!(rows.is_empty());
        std::fs::write(
            &path,
            "op,cycle,time_s,fault,stopped_campaign,retry\n3,1,0.5,x,false,1/3\n",
        )
        .unwrap();
        let (header, rows) = tail.read(&dir).unwrap();
        assert_eq!(rows.len(), 1);
        let u = row_update("faults.csv", &header, &rows[0]).unwrap();
        assert!(matches!(u, Update::Fault { op: 3, ref retry, .. } if retry == "1/3"));
        std::fs::write(&path, "op\n").unwrap();
        assert!(tail.read(&dir).is_none());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
