//! Figures measured on the rig alone, through hal_sim's calibration harness (the rig's truth),
//! because a campaign file cannot express their conditions or the station does not measure the
//! quantity: re-seating the contacts, the state of the contact layer, a 40 s load on-time. Each
//! function drives fresh rigs seeded from the report seed and gives its figures' values in order.

use super::conditions::{Conditions, Runs};
use crate::sweep::grid::point_seed;
use hal_sim::calibration::{Harness, OpKind};
use hal_sim::{ContactKind, RigConfig, SupplyConfig};
use station_time::Duration;

/// The a.c. endurance rig (200 V 16 A 50 Hz, h 0.5 mm, F 1.4 N), cooling 1.237 s between makes
/// (not a whole number of mains periods: the impact phase wanders as the firmware's random delay
/// makes it).
fn ac_rig(kind: ContactKind, seed: u64) -> Harness {
    let cfg = RigConfig {
        contacts: kind,
        stop_mm: 0.5,
        force_n: 1.4,
        supply: SupplyConfig::ac(200.0, 16.0, 50.0),
        ..RigConfig::default()
    };
    let mut h = Harness::new(cfg, seed);
    h.cooldown = Duration::from_millis(1_237);
    h
}

/// Re-seating at 2 N after 200 a.c. makes (fig 5.25): the resistance's rise at the first and at
/// the second re-seat, ratios.
fn reseating(seed: u64) -> Vec<f64> {
    let mut h = ac_rig(ContactKind::Rivet, point_seed(seed, 0));
    for _ in 0..200 {
        h.op(OpKind::Electrical);
    }
    h.rig.set_force_n(2.0);
    let r0 = h.measure_resistance();
    h.rig.reseat();
    let r1 = h.measure_resistance();
    h.rig.reseat();
    let r2 = h.measure_resistance();
    vec![r1 / r0, r2 / r1]
}

/// Makes until copper shows, at most `limit`: the make it showed at.
fn makes_to_copper(h: &mut Harness, limit: u32) -> Option<u32> {
    (1..=limit).find(|_| {
        h.op(OpKind::Electrical);
        h.rig.surface().copper_exposed > 0.0
    })
}

/// Wear at 200 V 16 A a.c. (figs 5.23, 5.24, 4.29h): whether the rivets' layer and the pivot
/// pair's inlay are worn to copper within 10,000 makes (1 or 0); the make at which the inlay
/// shows copper (0 if not within 30,000); the resistance 3,000 makes later over the resistance of
/// the new pair.
fn wear(seed: u64) -> Vec<f64> {
    let mut rivet = ac_rig(ContactKind::Rivet, point_seed(seed, 0));
    let rivet_through = makes_to_copper(&mut rivet, 10_000).is_some();
    let mut h = ac_rig(ContactKind::Pivot, point_seed(seed, 1));
    let r0 = h.measure_resistance();
    let through = makes_to_copper(&mut h, 30_000);
    for _ in 0..3_000 {
        h.op(OpKind::Electrical);
    }
    let rise = h.measure_resistance() / r0;
    let by_10k = through.is_some_and(|n| n <= 10_000);
    vec![
        f64::from(u8::from(rivet_through)),
        f64::from(u8::from(by_10k)),
        f64::from(through.unwrap_or(0)),
        rise,
    ]
}

/// A 40 s load on-time against 130 ms (5.3.2): the next mechanical make's first bounce after the
/// long on-time over that after the short one, minus one (d.c. 12 A rivets, h 0.75 mm, after 40
/// mechanical makes).
fn load_on_time(seed: u64) -> Vec<f64> {
    let next_b1 = |on: Duration| {
        let mut h = Harness::new(RigConfig::default(), point_seed(seed, 0));
        for _ in 0..40 {
            h.op(OpKind::Mechanical);
        }
        h.cooldown = Duration::from_secs(2);
        h.load_on = on;
        h.op(OpKind::Electrical);
        h.op(OpKind::Mechanical).true_first_bounce_ms
    };
    let short = next_b1(Duration::from_millis(130));
    let long = next_b1(Duration::from_secs(40));
    vec![long / short - 1.0]
}

/// Re-seating (rig only: a campaign cannot re-seat the contacts).
pub static RESEATING: Conditions = Conditions {
    name: "reseating",
    runs: Runs::Rig(reseating),
};

/// Wear to copper (rig only: the station does not see the contact layer).
pub static WEAR: Conditions = Conditions {
    name: "wear",
    runs: Runs::Rig(wear),
};

/// Load on-time (rig only: a campaign's load on-time is at most 2 s).
pub static LOAD_ON_TIME: Conditions = Conditions {
    name: "load-on-time",
    runs: Runs::Rig(load_on_time),
};
