//! The first setting in which two campaigns differ, for messages that refuse one for the other (a
//! resume with another campaign file than the directory's run).
//!
//! ```
//! use contact_station::campaign::{first_difference, CampaignFile};
//! let a = CampaignFile::parse("experiment = \"exp1\"\n", "a").unwrap();
//! let b = CampaignFile::parse("experiment = \"exp1\"\n[sequence]\ncooldown_s = 2\n", "b").unwrap();
//! let (a, b) = (serde_json::to_string(&a).unwrap(), serde_json::to_string(&b).unwrap());
//! let d = first_difference(&a, &b).unwrap();
//! assert_eq!(d.to_string(), "`sequence.cooldown_s` differs: 90.0, not 2.0");
//! assert!(first_difference(&a, &a).is_none());
//! ```
//!
//! # Contract
//! - One differing setting is named, the first found walking the two JSON forms key by key, as a
//!   campaign file writes it (`rig.stop_mm`, `fault[0].count`); values are shown cut to a readable
//!   length.
//! - Two texts that are not both campaign JSON differ at `campaign`, the whole.

use serde_json::Value;
use std::fmt;

/// A setting that differs, and its two values.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Difference {
    /// The key as a campaign file writes it.
    pub key: String,
    /// Its value in the first campaign (JSON).
    pub first: String,
    /// Its value in the second.
    pub second: String,
}

impl fmt::Display for Difference {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "`{}` differs: {}, not {}",
            self.key, self.first, self.second
        )
    }
}

/// The file key of a campaign JSON's top-level key.
fn file_key(json_key: &str) -> String {
    match json_key {
        k if super::RigSettings::JSON_KEYS.contains(&k) => format!("rig.{k}"),
        "faults" => "fault".to_string(),
        "trace_ops" => "output.trace_ops".to_string(),
        k => k.to_string(),
    }
}

fn shown(v: Option<&Value>) -> String {
    match v {
        None => "left out".to_string(),
        Some(v) => super::value::short(&v.to_string()),
    }
}

/// The first difference between `a` and `b` under `key`.
fn walk(key: &str, a: Option<&Value>, b: Option<&Value>) -> Option<Difference> {
    let join = |k: &str| {
        if key.is_empty() {
            file_key(k)
        } else {
            format!("{key}.{k}")
        }
    };
    match (a, b) {
        (Some(Value::Object(x)), Some(Value::Object(y))) => {
            let keys = x.keys().chain(y.keys().filter(|k| !x.contains_key(*k)));
            keys.into_iter()
                .find_map(|k| walk(&join(k), x.get(k), y.get(k)))
        }
        (Some(Value::Array(x)), Some(Value::Array(y))) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (p, q))| walk(&format!("{key}[{i}]"), Some(p), Some(q))),
        (a, b) if a == b => None,
        (a, b) => Some(Difference {
            key: key.to_string(),
            first: shown(a),
            second: shown(b),
        }),
    }
}

/// The first setting in which the campaign JSON texts `a` and `b` differ; `None` when they are
/// the same campaign.
pub fn first_difference(a: &str, b: &str) -> Option<Difference> {
    match (
        serde_json::from_str::<Value>(a),
        serde_json::from_str::<Value>(b),
    ) {
        (Ok(x), Ok(y)) => walk("", Some(&x), Some(&y)),
        _ if a == b => None,
        _ => Some(Difference {
            key: "campaign".to_string(),
            first: super::value::short(a),
            second: super::value::short(b),
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::CampaignFile;

    fn json(extra: &str) -> String {
        let c = CampaignFile::parse(&format!("experiment = \"exp1\"\n{extra}"), "c").unwrap();
        serde_json::to_string(&c).unwrap()
    }

    #[test]
    fn the_first_differing_setting_is_named_as_a_file_writes_it() {
        let base = json("");
        for (extra, key, first, second) in [
            ("seed = 3\n", "seed", "1", "3"),
            ("[rig]\nstop_mm = 1\n", "rig.stop_mm[0]", "0.75", "1.0"),
            (
                "[rig]\nstop_mm = [1, 2]\n",
                "rig.stop_mm",
                "[0.75]",
                "[1.0,2.0]",
            ),
            ("[sequence]\ncycles = 3\n", "sequence.cycles", "20", "3"),
        ] {
            let d = first_difference(&base, &json(extra)).unwrap();
            assert_eq!(
                (d.key.as_str(), d.first.as_str(), d.second.as_str()),
                (key, first, second),
                "{extra}"
            );
        }
        let weld = json("[[fault]]\nkind = \"weld\"\nat_op = 3\n");
        let d = first_difference(&base, &weld).unwrap();
        assert_eq!((d.key.as_str(), d.first.as_str()), ("fault", "[]"));
        assert!(d.second.contains("\"weld\""), "{d}");
        let one = json("[[fault]]\nkind = \"bus_errors\"\nat_op = 3\ncount = 1\n");
        let two = json("[[fault]]\nkind = \"bus_errors\"\nat_op = 3\ncount = 2\n");
        assert_eq!(first_difference(&one, &two).unwrap().key, "fault[0].count");
        assert_eq!(first_difference("x", "y").unwrap().key, "campaign");
        assert!(first_difference(&base, &base).is_none());
    }
}
