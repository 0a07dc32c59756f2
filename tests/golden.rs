//! Golden outputs of the shipped campaigns: every file a run writes (CSV, SVG, summary.json without
//! its wall-clock fields), hashed, for every campaign in `campaigns/`. A refactor must leave them
//! byte-identical; a change that means to alter results (a new random stream, a model fix) re-blesses
//! them in the same commit and says so:
//!
//! ```text
//! GOLDEN_BLESS=1 cargo test --test golden
//! ```

mod common;

use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

const GOLDEN: &str = "tests/golden/shipped.sha256";

/// summary.json without the keys that measure the host's speed, not the run. The lines are
/// dropped from the text as written (a parse and re-print would depend on serde_json's features,
/// which `cargo test --workspace` unifies differently: `float_roundtrip` changes the last digits).
fn stable_summary(text: &str) -> String {
    assert!(
        serde_json::from_str::<serde_json::Value>(text).is_ok(),
        "summary.json parses"
    );
    text.lines()
        .filter(|l| {
            let key = l.trim_start();
            !(key.starts_with("\"wall_time_s\":") || key.starts_with("\"speedup\":"))
        })
        .map(|l| format!("{l}\n"))
        .collect()
}

fn hash_outputs(name: &str, dir: &Path, into: &mut BTreeMap<String, String>) {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    for path in files {
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        if file.starts_with('.') {
            continue; // checkpoints and locks: not results
        }
        let bytes = std::fs::read(&path).unwrap();
        let bytes = if file == "summary.json" {
            stable_summary(&String::from_utf8(bytes).unwrap()).into_bytes()
        } else {
            bytes
        };
        let digest = Sha256::digest(&bytes);
        let mut hex = String::new();
        for b in digest {
            write!(hex, "{b:02x}").unwrap();
        }
        into.insert(format!("{name}/{file}"), hex);
    }
}

#[test]
fn shipped_campaigns_give_their_golden_outputs() {
    let root = common::root();
    let mut campaigns: Vec<_> = std::fs::read_dir(root.join("campaigns"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    campaigns.sort();
    assert!(
        campaigns.len() >= 8,
        "shipped campaigns found: {campaigns:?}"
    );
    let scratch = common::scratch("golden", "all");
    let mut got = BTreeMap::new();
    for file in &campaigns {
        let name = file.file_stem().unwrap().to_string_lossy().into_owned();
        let out = scratch.join(&name);
        let o = common::output(&[
            "run",
            &file.display().to_string(),
            "--out",
            &out.display().to_string(),
        ]);
        // An end-of-life campaign ends with a failed verdict (exit 5) by design.
        let expected = if name.contains("end-of-life") { 5 } else { 0 };
        assert_eq!(
            o.status.code(),
            Some(expected),
            "{name}: {}",
            common::stderr(&o)
        );
        hash_outputs(&name, &out, &mut got);
    }
    let text: String = got.iter().map(|(k, v)| format!("{v}  {k}\n")).collect();
    let golden = root.join(GOLDEN);
    if std::env::var_os("GOLDEN_BLESS").is_some() {
        std::fs::write(&golden, &text).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&golden)
        .expect("tests/golden/shipped.sha256 (GOLDEN_BLESS=1 writes it)");
    let want: BTreeMap<&str, &str> = want
        .lines()
        .filter_map(|l| l.split_once("  ").map(|(h, k)| (k, h)))
        .collect();
    let mut diffs = Vec::new();
    for (k, h) in &got {
        match want.get(k.as_str()) {
            Some(w) if w == h => {}
            Some(_) => diffs.push(format!("changed: {k}")),
            None => diffs.push(format!("new: {k}")),
        }
    }
    for k in want.keys() {
        if !got.contains_key(*k) {
            diffs.push(format!("missing: {k}"));
        }
    }
    assert!(
        diffs.is_empty(),
        "outputs differ from {GOLDEN} (outputs kept in {}):\n{}",
        scratch.display(),
        diffs.join("\n")
    );
    let _ = std::fs::remove_dir_all(&scratch);
}
