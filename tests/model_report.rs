//! Acceptance: every figure of docs/model.md's table over 8 independent seeds, measured as
//! `station model-report` measures it (the firmware's records of campaigns run in process, or the
//! rig's truth where the table says so): the mean within the thesis tolerance and the standard
//! deviation over the seeds within the figure's spread bound (`figures`: the bounds and their
//! reasons). `--nocapture` prints each group's table. The subsequent-bounce relation's campaigns
//! are too heavy for a debug build; `cargo test --release --test model_report` runs it too.

use contact_station::model_report::command::select;
use contact_station::model_report::figures::Figure;
use contact_station::model_report::{default_seeds, measure, output, Spread, Tolerance};

/// Measures the figures of `groups` over seeds 1 to 8; the failures, each with its row.
fn check(groups: &[&str]) {
    let names: Vec<String> = groups.iter().map(|g| g.to_string()).collect();
    let figures = select(Some(&names)).expect("the groups exist");
    let report = measure(&figures, &default_seeds(8), None).expect("the figures are measured");
    println!("{}", output::text(&report));
    let failed: Vec<String> = report
        .rows
        .iter()
        .filter(|r| !r.pass())
        .map(|r| {
            format!(
                "{}: {} {} (tolerance {}, sd bound {:.4}): {}",
                r.figure.name,
                output::model(r),
                r.figure.unit,
                r.figure.tolerance.describe(),
                r.spread_bound,
                output::verdict(r)
            )
        })
        .collect();
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
fn table_5_1_over_8_seeds() {
    check(&["table51"]);
}

#[test]
fn table_5_3_over_8_seeds() {
    check(&["table53"]);
}

/// About 26,000 makes per seed: minutes in a debug build, so it runs in release
/// (`cargo test --release --test model_report`, a step of .ci/run).
#[test]
#[cfg_attr(debug_assertions, ignore = "heavy in debug: run with --release")]
fn subsequent_bounce_relation_over_8_seeds() {
    check(&["relation"]);
}

#[test]
fn k1_over_8_seeds() {
    check(&["k1"]);
}

#[test]
fn pivot_mechanical_run_over_8_seeds() {
    check(&["pivot", "fig510"]);
}

#[test]
fn energy_check_over_8_seeds() {
    check(&["energy"]);
}

#[test]
fn ac_endurance_and_resistance_over_8_seeds() {
    check(&["ac", "resistance"]);
}

#[test]
fn wear_and_rig_mechanisms_over_8_seeds() {
    check(&["wear", "rig"]);
}

/// The check can fail: the same measurement against a wrong thesis value, and against a spread
/// bound no seed set meets, is a failure.
#[test]
fn a_wrong_tolerance_or_spread_bound_fails() {
    let names = vec!["table53.t_m".to_string()];
    let real: &'static Figure = select(Some(&names)).unwrap()[0];
    let wrong_value: &'static Figure = Box::leak(Box::new(Figure {
        thesis: real.thesis * 1.5,
        ..real.clone()
    }));
    let wrong_spread: &'static Figure = Box::leak(Box::new(Figure {
        spread: Spread::Absolute(0.0),
        ..real.clone()
    }));
    let report = measure(&[real, wrong_value, wrong_spread], &default_seeds(8), None).unwrap();
    let [ok, value, spread] = &report.rows[..] else {
        panic!("three rows")
    };
    assert!(ok.pass(), "{}", output::model(ok));
    assert!(
        !value.mean_ok && value.spread_ok,
        "{}",
        output::model(value)
    );
    assert!(value.stats == ok.stats, "the same campaigns");
    assert!(value.figure.tolerance == Tolerance::Relative(0.2));
    assert!(spread.mean_ok && !spread.spread_ok);
    let json: serde_json::Value = serde_json::from_str(&output::json(&report).unwrap()).unwrap();
    assert_eq!(json["figures"][1]["pass"], false);
    assert_eq!(
        json["figures"][0]["values"].as_array().map(Vec::len),
        Some(8)
    );
    let csv = output::csv(&report).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
    assert!(output::text(&report).contains("1 of 3 figures pass over 8 seeds"));
}
