//! Tests of what the campaign parser refuses and how it says so, and bounded random-input
//! tests: arbitrary bytes, TOML-like text and mutated shipped campaigns never panic and always give
//! a [`CampaignError`] naming the file and, where the TOML has one, a position.

use super::*;
use crate::campaign::text_of;
use proptest::prelude::*;

fn err(text: &str) -> CampaignError {
    CampaignFile::parse(text, "c.toml").unwrap_err()
}

#[test]
fn type_errors_name_position_key_expected_type_and_range() {
    let cases = [
        (
            "experiment = \"exp1\"\n[sequence]\ncycles = 2.5\n",
            "c.toml:3:10: key `sequence.cycles`: expected an integer (allowed 1 to 1000000), found float 2.5",
        ),
        (
            "experiment = \"exp1\"\nrig = 3\n",
            "c.toml:2:7: key `rig`: expected a table [rig] (keys stop_mm, force_n), found integer 3",
        ),
        (
            "experiment = \"exp1\"\n[rig]\nstop_mm = \"a\"\n",
            "c.toml:3:11: key `rig.stop_mm`: expected a number or a list of 1 to 100 numbers (allowed 0.1 to 5 mm), found string \"a\"",
        ),
        (
            "experiment = \"exp1\"\n[rig]\nstop_mm = [0.5, true]\n",
            "c.toml:3:17: key `rig.stop_mm`: expected a number (allowed 0.1 to 5 mm), found boolean true",
        ),
        (
            "experiment = 5\n",
            "c.toml:1:14: key `experiment`: expected a string (one of \"exp1\", \"exp2\"), found integer 5",
        ),
        (
            "experiment = \"exp1\"\nseed = 1.5\n",
            "c.toml:2:8: key `seed`: expected an integer (allowed 0 to 9223372036854775807), found float 1.5",
        ),
        (
            "experiment = \"exp1\"\nseed = 99999999999999999999\n",
            "c.toml:2:8: key `seed`: number too large",
        ),
        (
            "experiment = \"exp1\"\nseed = 9223372036854775808\n",
            "c.toml:2:8: key `seed`: number too large (TOML integers are -2^63 to 2^63-1)",
        ),
        (
            "experiment = \"exp1\"\n[sequence]\ncycles = 0x1_0000_0000_0000_0000\n",
            "c.toml:3:10: key `sequence.cycles`: number too large",
        ),
        (
            "experiment = \"exp1\"\n[supply]\ncurrent_a = \"12\"\n",
            "c.toml:3:13: key `supply.current_a`: expected a number (allowed 0.1 to 40 A), found string \"12\"",
        ),
        (
            "experiment = \"exp1\"\n[output]\ntrace_ops = 3\n",
            "c.toml:3:13: key `output.trace_ops`: expected a list of integers (allowed 1 to 200, the campaign's operations), found integer 3",
        ),
        (
            "experiment = \"exp1\"\nfault = 3\n",
            "c.toml:2:9: key `fault`: expected an array of tables [[fault]] (keys kind, at_op, count, position), found integer 3",
        ),
        (
            "experiment = \"exp1\"\n[[fault]]\nkind = 3\nat_op = 1\n",
            "c.toml:3:8: key `fault[0].kind`: expected a string (weld, solenoid_failure",
        ),
        (
            "experiment = \"exp1\"\n[sequence]\ncycles = 1979-05-27\n",
            "c.toml:3:10: key `sequence.cycles`: expected an integer (allowed 1 to 1000000), found date-time",
        ),
    ];
    for (text, expect) in cases {
        let e = err(text);
        assert!(e.to_string().starts_with(expect), "{e}\nexpected {expect}");
        assert!(e.key.is_some(), "{e}");
    }
}

#[test]
fn long_values_are_shortened_in_messages() {
    let huge = "a".repeat(1 << 20);
    for text in [
        format!("experiment = \"exp1\"\nname = \"{huge}\"\n"),
        format!("experiment = \"{huge}\"\n"),
        format!("experiment = \"exp1\"\nrig = \"{huge}\"\n"),
        format!("experiment = \"exp1\"\n{huge} = 1\n"),
        format!("experiment = \"exp1\"\n[[fault]]\nkind = \"{huge}\"\nat_op = 1\n"),
    ] {
        let e = err(&text).to_string();
        assert!(e.len() < 400, "{} chars: {}", e.len(), &e[..400]);
        assert!(e.contains('…'), "{e}");
    }
}

#[test]
fn names_are_one_path_component() {
    for bad in ["..", ".", " .. ", "a/b", "a\\\\b", ""] {
        let e = err(&format!("experiment = \"exp1\"\nname = \"{bad}\"\n"));
        assert_eq!(e.key.as_deref(), Some("name"), "{bad}: {e}");
        assert!(e.message.contains("not . or .."), "{e}");
    }
    for good in ["a.b", "...x", "exp1 run-2_b"] {
        let c = CampaignFile::parse(&format!("experiment = \"exp1\"\nname = \"{good}\"\n"), "c")
            .unwrap();
        assert_eq!(c.name, good);
    }
}

#[test]
fn what_cannot_run_as_written_is_refused_with_the_reason() {
    let e = err("experiment = \"exp1\"\n[rig]\nstop_mm = [0.5, 1, 2]\n[sequence]\ncycles = 2\n");
    assert_eq!(e.key.as_deref(), Some("rig.stop_mm"));
    assert_eq!(e.position, Some((3, 11)));
    assert!(
        e.message.contains("3 stop settings") && e.message.contains("never run"),
        "{e}"
    );
    // As many values as cycles: each value runs one cycle.
    let c = CampaignFile::parse(
        "experiment = \"exp1\"\n[rig]\nstop_mm = [0.5, 1]\n[sequence]\ncycles = 2\n",
        "c",
    )
    .unwrap();
    assert_eq!(c.stop_mm().len(), 2);
    for key in ["record_every", "resistance_every"] {
        let e = err(&format!(
            "experiment = \"exp2\"\n[sequence]\ncycles = 10\n{key} = 11\n"
        ));
        assert_eq!(e.key.as_deref(), Some(&*format!("sequence.{key}")));
        assert!(
            e.message
                .contains("value 11 is out of range (allowed 1 to 10")
                && e.message.contains("never"),
            "{e}"
        );
    }
    // Left out, they follow a short campaign (documented: 50, or `cycles` when fewer).
    let c = CampaignFile::parse("experiment = \"exp2\"\n[sequence]\ncycles = 10\n", "c").unwrap();
    assert_eq!(
        c.plan,
        ExperimentPlan::Exp2(Exp2Plan {
            record_every: 10,
            resistance_every: 10
        })
    );
}

/// The shipped campaigns, the seeds of the mutation test.
const SHIPPED: [&str; 6] = [
    include_str!("../../campaigns/default.toml"),
    include_str!("../../campaigns/ci-short.toml"),
    include_str!("../../campaigns/exp1-mode1-pivot-12a.toml"),
    include_str!("../../campaigns/exp1-mode2-rivet-stop-sweep.toml"),
    include_str!("../../campaigns/exp2-rivet-endurance.toml"),
    include_str!("../../campaigns/exp2-pivot-endurance.toml"),
];

/// Snippets a mutation inserts: TOML syntax, edge values, other types.
const TOKENS: [&str; 24] = [
    "=",
    "[",
    "]",
    "[[fault]]",
    "\"",
    "'",
    "\n",
    "#",
    ",",
    "{}",
    "[]",
    "1e999",
    "-1",
    "0",
    "99999999999999999999",
    "9223372036854775807",
    "2.5",
    "nan",
    "true",
    "1979-05-27T07:32:00Z",
    "\"x\"",
    "é",
    "\u{0}",
    "name = \"..\"",
];

#[derive(Clone, Debug)]
enum Mutation {
    Replace(usize, u8),
    Delete(usize, usize),
    Insert(usize, usize),
    DuplicateLine(usize),
    DropLine(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Mutation::Replace(i, b)),
        (any::<usize>(), 1usize..20).prop_map(|(i, n)| Mutation::Delete(i, n)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(i, t)| Mutation::Insert(i, t)),
        any::<usize>().prop_map(Mutation::DuplicateLine),
        any::<usize>().prop_map(Mutation::DropLine),
    ]
}

fn apply(text: &[u8], m: &Mutation) -> Vec<u8> {
    let mut v = text.to_vec();
    let at = |i: usize| if v.is_empty() { 0 } else { i % (v.len() + 1) };
    match *m {
        Mutation::Replace(i, b) if !v.is_empty() => {
            let i = i % v.len();
            v[i] = b;
        }
        Mutation::Replace(..) => {}
        Mutation::Delete(i, n) => {
            let i = at(i);
            let end = (i + n).min(v.len());
            v.drain(i..end);
        }
        Mutation::Insert(i, t) => {
            let i = at(i);
            v.splice(i..i, TOKENS[t].bytes());
        }
        Mutation::DuplicateLine(i) | Mutation::DropLine(i) => {
            let mut lines: Vec<Vec<u8>> = v.split(|&b| b == b'\n').map(<[u8]>::to_vec).collect();
            let i = i % lines.len();
            if matches!(m, Mutation::DuplicateLine(_)) {
                let l = lines[i].clone();
                lines.insert(i, l);
            } else {
                lines.remove(i);
            }
            v = lines.join(&b'\n');
        }
    }
    v
}

/// The property of every input: no panic (proptest reports one), an error names the file and has a
/// position inside the text (all but "missing field", which is about the whole file), and a
/// campaign that passes is one the simulator accepts.
fn check(bytes: Vec<u8>) -> Result<(), TestCaseError> {
    let lines = bytes.iter().filter(|&&b| b == b'\n').count() + 1;
    match text_of(bytes, "fuzz.toml").and_then(|t| CampaignFile::parse(&t, "fuzz.toml")) {
        Ok(c) => {
            prop_assert!(c.stop_mm().len() as u64 <= c.sequence.cycles as u64);
            prop_assert!(c.total_operations() >= 1);
            prop_assert!(c
                .trace_ops
                .iter()
                .all(|&op| op >= 1 && op as u64 <= c.total_operations()));
            let sim = station_sim::runner::Simulation::new(crate::run::spec_of(&c));
            prop_assert!(
                sim.is_ok(),
                "a valid campaign the simulator refuses: {:?}",
                c
            );
        }
        Err(e) => {
            prop_assert_eq!(&e.file, "fuzz.toml");
            prop_assert!(e.to_string().starts_with("fuzz.toml"));
            if !e.message.starts_with("missing field") {
                let (line, col) = e
                    .position
                    .ok_or_else(|| TestCaseError::fail(format!("no position: {e}")))?;
                prop_assert!(line >= 1 && line <= lines && col >= 1, "{e}");
            }
            prop_assert!(e.to_string().len() < 1000, "{e}");
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..600)) {
        check(bytes)?;
    }

    #[test]
    fn toml_like_text_never_panics(text in "([a-z_]{1,12} = |\\[[a-z]{1,9}\\]\n|\\[\\[fault\\]\\]\n|[0-9.e+-]{1,8}|\"[a-z0-9.]{0,8}\"|\\[|\\]|, |\n|true|=){0,40}") {
        check(format!("experiment = \"exp1\"\n{text}").into_bytes())?;
    }

    #[test]
    fn mutated_shipped_campaigns_never_panic(
        which in 0..SHIPPED.len(),
        mutations in proptest::collection::vec(mutation(), 1..5),
    ) {
        let mut bytes = SHIPPED[which].as_bytes().to_vec();
        for m in &mutations {
            bytes = apply(&bytes, m);
        }
        check(bytes)?;
    }
}
