//! Tests of the trace analysis on synthetic traces built here.

extern crate std;

use super::*;
use crate::recorder::{Channel, ChannelSettings, Settings, Slope, SAMPLES};
use crate::time::Duration;
use proptest::prelude::*;

const US: u64 = 1_000;

fn settings(range1_v: f32, range2_v: f32, period: Duration) -> Settings {
    Settings {
        channels: [
            ChannelSettings {
                range_v: range1_v,
                offset_v: 0.0,
            },
            ChannelSettings {
                range_v: range2_v,
                offset_v: 0.0,
            },
        ],
        sample_period: period,
        trigger_source: Channel::One,
        trigger_slope: Slope::Falling,
        trigger_level_v: 0.0,
        pretrigger_samples: 0,
    }
}

/// The code nearest to `input_v` volts at the recorder input.
fn code(s: &Settings, ch: Channel, input_v: f64) -> u8 {
    let c = &s.channels[ch.index()];
    let x = 128.0 + (input_v - c.offset_v as f64) * 128.0 / c.range_v as f64;
    x.round().clamp(0.0, 255.0) as u8
}

/// One piece of a synthetic make: from `t_ns` on, contact volts and amps given by the functions
/// of absolute time (ns).
#[derive(Clone, Copy)]
struct Piece {
    t_ns: u64,
    v: fn(u64) -> f64,
    i: fn(u64) -> f64,
}

/// A trace whose sample k shows the piece active at k * period (truth: state changes exactly at the
/// piece boundaries).
struct Trace {
    s: Settings,
    ch1: [u8; SAMPLES],
    ch2: [u8; SAMPLES],
}

impl Trace {
    fn build(s: Settings, cfg: &AnalysisConfig, pieces: &[Piece]) -> Trace {
        let mut ch1 = [128u8; SAMPLES];
        let mut ch2 = [128u8; SAMPLES];
        let p = s.sample_period.as_nanos();
        for k in 0..SAMPLES {
            let t = k as u64 * p;
            let piece = pieces
                .iter()
                .rev()
                .find(|pc| pc.t_ns <= t)
                .unwrap_or(&pieces[0]);
            ch1[k] = code(&s, Channel::One, (piece.v)(t) * cfg.circuit.divider as f64);
            ch2[k] = code(
                &s,
                Channel::Two,
                (piece.i)(t) * cfg.circuit.shunt_ohm as f64,
            );
        }
        Trace { s, ch1, ch2 }
    }
    fn analyse(&self, cfg: &AnalysisConfig) -> MakeAnalysis {
        analyse_make(&self.s, &self.ch1, &self.ch2, cfg).unwrap()
    }
}

fn zero(_: u64) -> f64 {
    0.0
}
fn two_volts(_: u64) -> f64 {
    2.0
}

/// Signal circuit make: open (2 V) until `edges[0]`, then alternately closed/open at each edge,
/// closed after the last.
fn signal_make(edges_us: &[u64]) -> Trace {
    let cfg = AnalysisConfig::signal();
    let mut pieces = std::vec![Piece {
        t_ns: 0,
        v: two_volts,
        i: zero
    }];
    for (n, &e) in edges_us.iter().enumerate() {
        let v = if n % 2 == 0 { zero } else { two_volts };
        pieces.push(Piece {
            t_ns: e * US,
            v,
            i: zero,
        });
    }
    Trace::build(settings(0.5, 0.5, Duration::from_micros(2)), &cfg, &pieces)
}

fn us(x: u64) -> Duration {
    Duration::from_micros(x)
}

#[test]
fn signal_make_three_bounces_exact_intervals() {
    // t1 = 200 us; I1 0.8 ms, B1 1.7 ms, I2 0.4 ms, B2 0.5 ms, I3 0.2 ms, B3 0.1 ms, then closed.
    let t = signal_make(&[200, 1000, 2700, 3100, 3600, 3800, 3900]);
    let a = t.analyse(&AnalysisConfig::signal());
    assert_eq!(a.status, OpStatus::Ok);
    assert_eq!(a.bounces, 3);
    assert_eq!(a.first_impact_index, Some(100));
    assert_eq!(a.final_close_index, Some(1950));
    assert_eq!(
        a.intervals.as_slice(),
        &[us(800), us(1700), us(400), us(500), us(200), us(100)]
    );
    assert_eq!(a.total_bounce, us(2300));
    assert_eq!(a.subsequent_bounce, us(600));
    assert_eq!(a.duration, us(3700));
    assert_eq!(a.impact(2), Some(us(400)));
    assert_eq!(a.bounce(3), Some(us(100)));
    assert_eq!(a.bounce(4), None);
    assert_eq!(a.arc_energy_j, 0.0);
    assert_eq!(a.vmin_v, None);
}

#[test]
fn make_without_bounce() {
    let a = signal_make(&[500]).analyse(&AnalysisConfig::signal());
    assert_eq!(a.status, OpStatus::Ok);
    assert_eq!(a.bounces, 0);
    assert!(a.intervals.is_empty());
    assert_eq!(a.duration, Duration::ZERO);
    assert_eq!(a.first_bounce(), Duration::ZERO);
}

#[test]
fn edges_between_samples_round_up_to_the_next_sample() {
    // impact at 201 us, reopening at 1001 us, closing at 1999 us: with 2 us samples the first
    // samples that show the states are 202, 1002, 2000 us.
    let cfg = AnalysisConfig::signal();
    let pieces = [
        Piece {
            t_ns: 0,
            v: two_volts,
            i: zero,
        },
        Piece {
            t_ns: 201 * US,
            v: zero,
            i: zero,
        },
        Piece {
            t_ns: 1001 * US,
            v: two_volts,
            i: zero,
        },
        Piece {
            t_ns: 1999 * US,
            v: zero,
            i: zero,
        },
    ];
    let t = Trace::build(settings(0.5, 0.5, us(2)), &cfg, &pieces);
    let a = t.analyse(&cfg);
    assert_eq!(a.first_impact_index, Some(101));
    assert_eq!(a.intervals.as_slice(), &[us(800), us(998)]);
}

#[test]
fn settled_closure_ends_the_make() {
    // closed for 6 ms > settle (5 ms) from 1.2 ms on, then the contact opens again (not part of it)
    let t = signal_make(&[200, 1000, 1200, 7200]);
    let a = t.analyse(&AnalysisConfig::signal());
    assert_eq!(a.status, OpStatus::Ok);
    assert_eq!(a.bounces, 1);
    assert_eq!(a.intervals.as_slice(), &[us(800), us(200)]);
    assert_eq!(a.final_close_index, Some(600));
    // with a longer settle the reopening is a bounce that lasts to the end of the record
    let cfg = AnalysisConfig {
        settle: Duration::from_millis(10),
        ..AnalysisConfig::signal()
    };
    let b = t.analyse(&cfg);
    assert_eq!(b.status, OpStatus::StillBouncing);
    assert_eq!(b.bounces, 2);
    assert_eq!(
        b.intervals.as_slice(),
        &[us(800), us(200), us(6000), us(8192 - 7200)]
    );
    assert_eq!(b.duration, us(8192 - 200));
}

#[test]
fn status_checks() {
    let cfg = AnalysisConfig::signal();
    // never closes
    let a = signal_make(&[]).analyse(&cfg);
    assert_eq!(
        a.status,
        OpStatus::ZeroTrace,
        "a flat 2 V trace does not move"
    );
    let t = Trace::build(
        settings(0.5, 0.5, us(2)),
        &cfg,
        &[
            Piece {
                t_ns: 0,
                v: two_volts,
                i: zero,
            },
            Piece {
                t_ns: 10 * US,
                v: |_| 1.8,
                i: zero,
            },
        ],
    );
    assert_eq!(t.analyse(&cfg).status, OpStatus::NoImpact);
    // all zero
    let t = Trace::build(
        settings(0.5, 0.5, us(2)),
        &cfg,
        &[Piece {
            t_ns: 0,
            v: |t| (t % 3) as f64 * 0.05,
            i: zero,
        }],
    );
    assert_eq!(t.analyse(&cfg).status, OpStatus::ZeroTrace);
    // still open at the end
    let a = signal_make(&[200, 1000, 2000, 3000]).analyse(&cfg);
    assert_eq!(a.status, OpStatus::StillBouncing);
    assert_eq!(a.bounces, 2);
    assert_eq!(a.total_bounce, us(1000 + 8192 - 3000));
    // closed from the first sample on
    let a = signal_make(&[0, 100, 300]).analyse(&cfg);
    assert_eq!(a.status, OpStatus::Ok);
    assert_eq!(a.first_impact_index, Some(0));
    assert_eq!(a.intervals.as_slice(), &[us(100), us(200)]);
}

#[test]
fn interval_capacity_truncates_but_totals_count_all() {
    let edges: std::vec::Vec<u64> = (0..41).map(|k| 100 + 50 * k).collect(); // 20 bounces of 50 us
    let t = signal_make(&edges);
    let a = analyse_make_n::<4>(&t.s, &t.ch1, &t.ch2, &AnalysisConfig::signal()).unwrap();
    assert_eq!(a.status, OpStatus::Ok);
    assert_eq!(a.bounces, 20);
    assert!(a.intervals_truncated);
    assert_eq!(a.intervals.len(), 4);
    assert_eq!(a.total_bounce, us(1000));
    assert_eq!(a.subsequent_bounce, us(950));
    assert_eq!(a.duration, us(2000));
}

// d.c. load: 120 V open circuit clipped by the zeners to 160 V... here kept at 120 V; arc 14 V at
// 10 A (after a 16 V spike), closed 12 A.
fn dc_open(_: u64) -> f64 {
    120.0
}
fn dc_closed_i(_: u64) -> f64 {
    12.0
}
fn arc_v(t: u64) -> f64 {
    // first 20 us of each arc rise to 16 V, then the 14 V plateau
    if t % 1_000_000 < 20_000 {
        16.0
    } else {
        14.0
    }
}
fn arc_i(_: u64) -> f64 {
    10.0
}

/// Contact volts or amps as a function of time.
type Wave = fn(u64) -> f64;

fn dc_trace(end_open: Option<(Wave, Wave)>) -> Trace {
    let cfg = AnalysisConfig::dc();
    let mut pieces = std::vec![
        Piece {
            t_ns: 0,
            v: dc_open,
            i: zero
        },
        Piece {
            t_ns: 1_000 * US,
            v: zero,
            i: dc_closed_i
        }, // impact at 1 ms
        Piece {
            t_ns: 2_000 * US,
            v: arc_v,
            i: arc_i
        }, // B1 2 ms .. 3 ms
        Piece {
            t_ns: 3_000 * US,
            v: zero,
            i: dc_closed_i
        },
        Piece {
            t_ns: 3_400 * US,
            v: arc_v,
            i: arc_i
        }, // B2 3.4 .. 3.9 ms
        Piece {
            t_ns: 3_900 * US,
            v: zero,
            i: dc_closed_i
        },
    ];
    if let Some((v, i)) = end_open {
        pieces.push(Piece {
            t_ns: 6_000 * US,
            v,
            i,
        });
    }
    // +-20 V on channel 1 (160 V contact), +-2 V on channel 2 (20 A)
    Trace::build(settings(20.0, 2.0, us(2)), &cfg, &pieces)
}

#[test]
fn dc_arc_energy_vmin_and_current() {
    let cfg = AnalysisConfig::dc();
    let t = dc_trace(None);
    let a = t.analyse(&cfg);
    assert_eq!(a.status, OpStatus::Ok);
    assert_eq!(a.bounces, 2);
    assert_eq!(
        a.intervals.as_slice(),
        &[us(1000), us(1000), us(400), us(500)]
    );
    assert_eq!(a.arc_duration, us(1500));
    // independent sum over the arc samples, from the codes
    let s = &t.s;
    let mut e = 0.0f64;
    for k in (1000..1500).chain(1700..1950) {
        let v = s.volts(Channel::One, t.ch1[k]) as f64 / 0.125;
        let i = s.volts(Channel::Two, t.ch2[k]) as f64 / 0.1;
        e += v * i * 2e-6;
    }
    assert!(
        (a.arc_energy_j as f64 - e).abs() < 1e-6 * e,
        "{} vs {e}",
        a.arc_energy_j
    );
    // and near the physics: ~14 V * 10 A * 1.5 ms = 0.21 J within the quantisation
    assert!(
        (a.arc_energy_j - 0.21).abs() < 0.21 * 0.05,
        "{}",
        a.arc_energy_j
    );
    // plateau 14 V, one recorder step is 1.25 contact volts
    let vmin = a.vmin_v.unwrap();
    assert!((vmin - 14.0).abs() <= 0.63, "{vmin}");
    assert!((a.current_a - 12.0).abs() < 0.08, "{}", a.current_a);
}

#[test]
fn dc_end_of_record() {
    let cfg = AnalysisConfig {
        settle: Duration::from_millis(10),
        ..AnalysisConfig::dc()
    };
    let a = dc_trace(Some((arc_v, arc_i))).analyse(&cfg);
    assert_eq!(a.status, OpStatus::ArcBeyondRecord);
    assert_eq!(a.bounces, 3);
    let b = dc_trace(Some((dc_open, zero))).analyse(&cfg);
    assert_eq!(b.status, OpStatus::StillBouncing);
    assert_eq!(a.total_bounce, b.total_bounce);
    assert_eq!(a.total_bounce, us(1500 + 8192 - 6000));
}

// a.c.: 240 V r.m.s. 50 Hz supply, phase chosen so a voltage zero falls inside the pre-impact
// window and one inside a bounce.
const W: f64 = 2.0 * core::f64::consts::PI * 50.0;
fn ac_supply(t: u64) -> f64 {
    // zero crossing at t = 500 us and 10.5 ms
    339.4 * (W * (t as f64 * 1e-9 - 500e-6)).sin()
}
fn ac_closed_i(t: u64) -> f64 {
    ac_supply(t) / 15.0 // 16 A r.m.s.
}
fn ac_closed_v(t: u64) -> f64 {
    ac_closed_i(t) * 0.3e-3
}
fn ac_arc_v(t: u64) -> f64 {
    15.0 * ac_supply(t).signum()
}

#[test]
fn ac_voltage_zero_of_the_open_contact_is_not_an_impact() {
    let cfg = AnalysisConfig::ac();
    // open, no current, through the voltage zero at 0.5 ms; impact at 1.5 ms
    let pieces = [
        Piece {
            t_ns: 0,
            v: ac_supply,
            i: zero,
        },
        Piece {
            t_ns: 1_500 * US,
            v: ac_closed_v,
            i: ac_closed_i,
        },
    ];
    let t = Trace::build(settings(20.0, 5.0, us(2)), &cfg, &pieces);
    let a = t.analyse(&cfg);
    assert_eq!(a.status, OpStatus::Ok);
    assert_eq!(a.first_impact_index, Some(750));
    // the d.c. rule (no cross-reference) takes the zero for an impact
    let dc = t.analyse(&AnalysisConfig {
        supply: SupplyKind::Dc,
        ..cfg
    });
    assert!(dc.first_impact_index < Some(750));
    // r.m.s. of the closed current over 1.5-8.2 ms of the sine, compare with a direct sum
    let mut sq = 0.0f64;
    for k in 750..SAMPLES {
        let i = t.s.volts(Channel::Two, t.ch2[k]) as f64 / 0.1;
        sq += i * i;
    }
    let rms = (sq / (SAMPLES - 750) as f64).sqrt();
    assert!(
        (a.current_a as f64 - rms).abs() < 1e-3 * rms,
        "{} vs {rms}",
        a.current_a
    );
}

#[test]
fn ac_arc_out_at_current_zero_during_a_bounce() {
    let cfg = AnalysisConfig::ac();
    // zero crossing at 10.5 ms is outside; shift: use a supply zero at 0.5 ms + 10 ms... instead
    // put the bounce across the 0.5 ms zero: impact 0.1 ms, bounce 0.3 .. 0.9 ms with an arc
    // until the current zero at 0.5 ms, then the supply voltage across the open contact.
    let pieces = [
        Piece {
            t_ns: 0,
            v: ac_supply,
            i: zero,
        },
        Piece {
            t_ns: 100 * US,
            v: ac_closed_v,
            i: ac_closed_i,
        },
        Piece {
            t_ns: 300 * US,
            v: ac_arc_v,
            i: ac_closed_i,
        },
        Piece {
            t_ns: 500 * US,
            v: ac_supply,
            i: zero,
        },
        Piece {
            t_ns: 900 * US,
            v: ac_closed_v,
            i: ac_closed_i,
        },
    ];
    let t = Trace::build(settings(20.0, 5.0, us(2)), &cfg, &pieces);
    let a = t.analyse(&cfg);
    assert_eq!(a.status, OpStatus::Ok);
    assert_eq!(a.bounces, 1);
    assert_eq!(a.first_impact_index, Some(50));
    assert_eq!(a.intervals.as_slice(), &[us(200), us(600)]);
    // the arc lasts until the current falls below the arc threshold before the zero
    let arc: usize = (150..250)
        .filter(|&k| (t.s.volts(Channel::Two, t.ch2[k]) / 0.1).abs() > cfg.min_arc_current_a)
        .count();
    assert!(arc > 20 && arc < 100, "{arc}");
    assert_eq!(a.arc_duration, us(2 * arc as u64));
    assert!(a.arc_energy_j > 0.0);
    assert!(a.vmin_v.unwrap() > 10.0, "{:?}", a.vmin_v);
}

#[test]
fn ac_closed_contact_through_a_current_zero_stays_closed() {
    let cfg = AnalysisConfig::ac();
    let pieces = [
        Piece {
            t_ns: 0,
            v: ac_supply,
            i: zero,
        },
        Piece {
            t_ns: 300 * US,
            v: ac_closed_v,
            i: ac_closed_i,
        }, // closed across the 0.5 ms zero
    ];
    let t = Trace::build(settings(20.0, 5.0, us(2)), &cfg, &pieces);
    let a = t.analyse(&cfg);
    assert_eq!(a.status, OpStatus::Ok);
    assert_eq!(a.bounces, 0);
    assert_eq!(a.first_impact_index, Some(150));
}

#[test]
fn hysteresis_holds_against_noise_at_the_slice_level() {
    // a slow ramp 2 V -> 0 over 200 us with +-0.1 V noise: one edge with hysteresis 0.3 V, several
    // without
    fn ramp(t: u64) -> f64 {
        let t_us = t as f64 / 1e3;
        let base = (2.0 - (t_us - 400.0) / 100.0).clamp(0.0, 2.0);
        let noise = if (t / 2_000) % 2 == 0 { 0.1 } else { -0.1 };
        base + noise
    }
    let cfg = AnalysisConfig::signal();
    let t = Trace::build(
        settings(0.5, 0.5, us(2)),
        &cfg,
        &[Piece {
            t_ns: 0,
            v: ramp,
            i: zero,
        }],
    );
    let a = t.analyse(&cfg);
    assert_eq!(a.status, OpStatus::Ok);
    assert_eq!(a.bounces, 0);
    let no_hyst = t.analyse(&AnalysisConfig {
        hysteresis_v: 0.0,
        ..cfg
    });
    assert!(no_hyst.bounces > 0, "the test must be able to fail");
}

#[test]
fn invalid_configs_are_errors() {
    let t = signal_make(&[200]);
    let bad = [
        AnalysisConfig {
            slice_v: 0.0,
            ..AnalysisConfig::signal()
        },
        AnalysisConfig {
            slice_v: f32::NAN,
            ..AnalysisConfig::signal()
        },
        AnalysisConfig {
            hysteresis_v: 1.0,
            ..AnalysisConfig::signal()
        },
        AnalysisConfig {
            hysteresis_v: -0.1,
            ..AnalysisConfig::signal()
        },
        AnalysisConfig {
            min_arc_current_a: f32::INFINITY,
            ..AnalysisConfig::signal()
        },
        AnalysisConfig {
            circuit: Circuit {
                divider: 0.0,
                ..Circuit::RIG
            },
            ..AnalysisConfig::signal()
        },
        AnalysisConfig {
            circuit: Circuit {
                shunt_ohm: -0.1,
                ..Circuit::RIG
            },
            ..AnalysisConfig::signal()
        },
    ];
    for cfg in bad {
        assert!(analyse_make(&t.s, &t.ch1, &t.ch2, &cfg).is_err(), "{cfg:?}");
    }
    let mut s = t.s;
    s.sample_period = Duration::ZERO;
    let e = analyse_make(&s, &t.ch1, &t.ch2, &AnalysisConfig::signal()).unwrap_err();
    assert_eq!(e.field, "settings.sample_period");
    let mut s = t.s;
    s.channels[1].range_v = f32::NAN;
    assert!(analyse_make(&s, &t.ch1, &t.ch2, &AnalysisConfig::signal()).is_err());
}

fn resistance_settings() -> Settings {
    settings(0.01, 2.0, us(20))
}

#[test]
fn volt_drop_of_a_resistance_record() {
    let s = resistance_settings();
    let cfg = AnalysisConfig::dc();
    // first half: pulse rising (ignored); second half alternating codes: mean 64.5 steps
    let mut ch1 = [128u8; SAMPLES];
    let mut ch2 = [128u8; SAMPLES];
    for k in SAMPLES / 2..SAMPLES {
        ch1[k] = 192 + (k % 2) as u8;
        ch2[k] = 232;
    }
    let r = volt_drop(&s, &ch1, &ch2, &cfg).unwrap();
    assert!(
        (r.volt_drop_v - 64.5 * 0.01 / 128.0).abs() < 1e-8,
        "{}",
        r.volt_drop_v
    );
    assert!((r.current_a - 16.25).abs() < 1e-4);
    assert!((r.resistance_ohm - r.volt_drop_v / r.current_a).abs() < 1e-9);
    // probe gain 10: a tenth of the drop
    let g = AnalysisConfig {
        circuit: Circuit {
            probe_gain: 10.0,
            ..Circuit::RIG
        },
        ..cfg
    };
    assert!(
        (volt_drop(&s, &ch1, &ch2, &g).unwrap().volt_drop_v - r.volt_drop_v / 10.0).abs() < 1e-9
    );
    // no current
    let none = [128u8; SAMPLES];
    assert!(matches!(
        volt_drop(&s, &ch1, &none, &cfg),
        Err(VoltDropError::NoCurrent { .. })
    ));
    // off scale
    let mut clipped = ch2;
    clipped[SAMPLES - 1] = 255;
    assert_eq!(
        volt_drop(&s, &ch1, &clipped, &cfg),
        Err(VoltDropError::Clipped {
            channel: Channel::Two
        })
    );
    // clipping in the first half does not matter
    let mut early = ch2;
    early[0] = 255;
    assert!(volt_drop(&s, &ch1, &early, &cfg).is_ok());
}

#[test]
fn cycle_stats_of_table_5_3() {
    // thesis table 5.3: one mode-2 cycle, 5 + 5 operations (ms)
    let tm = [2.424, 2.32, 2.64, 2.696, 2.672];
    let bm = [1.704, 1.632, 1.832, 1.872, 1.872];
    let te = [2.112, 2.32, 2.264, 2.29, 2.24];
    let be = [1.648, 1.768, 1.688, 1.68, 1.68];
    let op = |t: f64, b1: f64| {
        let mut a: MakeAnalysis = MakeAnalysis::empty(OpStatus::Ok);
        let ns = |ms: f64| Duration::from_nanos((ms * 1e6).round() as u64);
        a.intervals.push(ns(0.8)).unwrap();
        a.intervals.push(ns(b1)).unwrap();
        a.bounces = 2;
        a.total_bounce = ns(t);
        a.subsequent_bounce = ns(t) - ns(b1);
        a
    };
    let mut c = CycleStats::new();
    for k in 0..5 {
        assert!(c.push_mechanical(&op(tm[k], bm[k])));
        assert!(c.push_electrical(&op(te[k], be[k])));
    }
    assert!(!c.push_electrical(&MakeAnalysis::<4>::empty(OpStatus::StillBouncing)));
    let m = c.means();
    let ms = |d: Duration| d.as_nanos() as f64 / 1e6;
    let (mm, me) = (m.mechanical.unwrap(), m.electrical.unwrap());
    assert_eq!((mm.count, me.count, m.skipped), (5, 5, 1));
    assert!((ms(mm.total_bounce) - 2.5504).abs() < 1e-6);
    assert!((ms(mm.first_bounce) - 1.7824).abs() < 1e-6);
    assert!((ms(mm.subsequent_bounce) - 0.768).abs() < 1e-6);
    assert!((ms(me.total_bounce) - 2.2452).abs() < 1e-6);
    assert!((ms(me.first_bounce) - 1.6928).abs() < 1e-6);
    assert!((ms(me.subsequent_bounce) - 0.5524).abs() < 1e-6);
    assert_eq!(m.k_ns(), Some(2_245_200 - 2_550_400));
    assert_eq!(m.k1_ns(), Some(1_692_800 - 1_782_400));
    assert_eq!(m.k_sub_ns(), Some(552_400 - 768_000));
    c.reset();
    assert_eq!(c.means().k_ns(), None);
    assert_eq!(c.means().mechanical, None);
}

#[test]
fn eq_2_26_inverse_rejects_impossible_energy() {
    let t = us(1000);
    // at most V_s^2 / 4 / ... : E/(I T) above V_s/4 has no root
    assert_eq!(min_arc_voltage_estimate(1.0, 10.0, 120.0, t), None);
    assert_eq!(min_arc_voltage_estimate(0.1, 0.0, 120.0, t), None);
    assert_eq!(min_arc_voltage_estimate(0.0, 10.0, 120.0, t), Some(0.0));
    assert!(dc_arc_energy_estimate(15.0, 12.0, 0.0, t).is_nan());
}

// ---- property tests ----

/// A random make: first impact, alternating closed/open interval lengths in ns.
fn arb_make() -> impl Strategy<Value = (u64, std::vec::Vec<u64>)> {
    (
        0u64..1_000_000,
        prop::collection::vec(5_000u64..600_000, 0..16),
    )
}

fn arb_settings() -> impl Strategy<Value = Settings> {
    let f = prop_oneof![
        4 => -50.0f32..50.0,
        1 => Just(0.0f32),
        1 => Just(f32::NAN),
        1 => Just(f32::INFINITY),
        1 => any::<f32>(),
    ];
    (f.clone(), f.clone(), f.clone(), f, any::<u64>(), 0u16..5000).prop_map(
        |(r1, o1, r2, o2, p, pre)| Settings {
            channels: [
                ChannelSettings {
                    range_v: r1,
                    offset_v: o1,
                },
                ChannelSettings {
                    range_v: r2,
                    offset_v: o2,
                },
            ],
            sample_period: Duration::from_nanos(p % 10_000_000_000),
            trigger_source: Channel::One,
            trigger_slope: Slope::Rising,
            trigger_level_v: 0.0,
            pretrigger_samples: pre,
        },
    )
}

fn arb_config() -> impl Strategy<Value = AnalysisConfig> {
    (
        prop_oneof![
            Just(SupplyKind::Signal),
            Just(SupplyKind::Dc),
            Just(SupplyKind::Ac)
        ],
        -1.0f32..20.0,
        -0.5f32..5.0,
        -1.0f32..5.0,
        any::<u32>(),
        any::<u32>(),
        0.0f32..2.0,
    )
        .prop_map(
            |(supply, slice, hyst, imin, settle, win, div)| AnalysisConfig {
                circuit: Circuit {
                    divider: div,
                    ..Circuit::RIG
                },
                supply,
                slice_v: slice,
                hysteresis_v: hyst,
                min_arc_current_a: imin,
                settle: Duration::from_nanos(settle as u64 * 10),
                ac_zero_window: Duration::from_nanos(win as u64),
                arc_edge_skip: Duration::from_nanos(win as u64 / 3),
            },
        )
}

/// Piecewise-constant random codes (exercises the state machine more than white noise).
fn arb_store() -> impl Strategy<Value = std::vec::Vec<u8>> {
    prop_oneof![
        prop::collection::vec(any::<u8>(), SAMPLES),
        prop::collection::vec((any::<u8>(), 1usize..300), 1..60).prop_map(|runs| {
            let mut v: std::vec::Vec<u8> = runs
                .iter()
                .flat_map(|&(c, n)| core::iter::repeat_n(c, n))
                .collect();
            v.resize(SAMPLES, runs.last().map_or(128, |r| r.0));
            v
        }),
    ]
}

fn to_store(v: &[u8]) -> [u8; SAMPLES] {
    let mut s = [0u8; SAMPLES];
    s.copy_from_slice(&v[..SAMPLES]);
    s
}

/// Builds a signal-circuit store from a random make, with `noise` extra codes alternating.
fn synth(
    first: u64,
    lens: &[u64],
    period_ns: u64,
    noise: u8,
) -> ([u8; SAMPLES], std::vec::Vec<u64>) {
    let mut edges = std::vec![first];
    for l in lens {
        let last = *edges.last().unwrap();
        edges.push(last + l);
    }
    let mut ch1 = [0u8; SAMPLES];
    for (k, c) in ch1.iter_mut().enumerate() {
        let t = k as u64 * period_ns;
        let n_before = edges.iter().filter(|&&e| e <= t).count();
        let closed = n_before % 2 == 1;
        let base: u8 = if closed { 128 } else { 192 }; // 0 V or 2 V at +-0.5 V input range
        let wiggle = if k % 2 == 0 { noise } else { 0 };
        *c = if closed { base + wiggle } else { base - wiggle };
    }
    (ch1, edges)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn never_panics(ch1 in arb_store(), ch2 in arb_store(), s in arb_settings(), cfg in arb_config()) {
        let (c1, c2) = (to_store(&ch1), to_store(&ch2));
        if let Ok(a) = analyse_make(&s, &c1, &c2, &cfg) {
            prop_assert!(a.subsequent_bounce <= a.total_bounce);
            prop_assert!(a.arc_duration.as_nanos() <= s.sample_period.as_nanos() * SAMPLES as u64);
        }
        let _ = analyse_make_n::<2>(&s, &c1, &c2, &cfg);
        let _ = volt_drop(&s, &c1, &c2, &cfg);
    }

    #[test]
    fn intervals_sum_to_duration(ch1 in arb_store(), ch2 in arb_store(), supply in 0u8..3) {
        let cfg = AnalysisConfig::for_supply(match supply { 0 => SupplyKind::Signal, 1 => SupplyKind::Dc, _ => SupplyKind::Ac });
        let s = settings(2.0, 2.0, us(2));
        let a = analyse_make(&s, &to_store(&ch1), &to_store(&ch2), &cfg).unwrap();
        if !a.intervals_truncated && a.first_impact_index.is_some() {
            let sum = a.intervals.iter().fold(Duration::ZERO, |acc, &d| acc + d);
            prop_assert_eq!(sum, a.duration);
            let open = a.intervals.iter().skip(1).step_by(2).fold(Duration::ZERO, |acc, &d| acc + d);
            prop_assert_eq!(open, a.total_bounce);
            prop_assert_eq!(a.subsequent_bounce, a.total_bounce - a.first_bounce());
            prop_assert!(a.intervals.len() == 2 * a.bounces as usize);
        }
    }

    #[test]
    fn edges_within_one_sample((first, lens) in arb_make(), period_ns in 500u64..4_000) {
        let (ch1, edges) = synth(first, &lens, period_ns, 0);
        let ch2 = [128u8; SAMPLES];
        let s = settings(0.5, 0.5, Duration::from_nanos(period_ns));
        let cfg = AnalysisConfig { settle: Duration::from_secs(1), ..AnalysisConfig::signal() };
        let a = analyse_make(&s, &ch1, &ch2, &cfg).unwrap();
        prop_assume!(ch1.contains(&128) && ch1.iter().any(|&c| c != 128));
        let end = SAMPLES as u64 * period_ns;
        let inside: std::vec::Vec<u64> = edges.iter().copied().filter(|&e| e < end).collect();
        // the last sample must see the state of the last edge for the count to be comparable
        prop_assume!(!inside.is_empty() && inside.windows(2).all(|w| w[1] - w[0] > period_ns));
        prop_assert_eq!(a.first_impact_index.is_some(), true);
        let mut measured = std::vec![a.first_impact_index.unwrap() as u64 * period_ns];
        for d in &a.intervals {
            let last = *measured.last().unwrap();
            measured.push(last + d.as_nanos());
        }
        if inside.len() % 2 == 0 {
            // ends open: the last interval is cut at the end of the record
            measured.pop();
        }
        prop_assert_eq!(measured.len(), inside.len());
        for (m, t) in measured.iter().zip(&inside) {
            prop_assert!(*m >= *t && *m - *t < period_ns, "measured {} true {}", m, t);
        }
        let expect = if inside.len() % 2 == 1 { OpStatus::Ok } else { OpStatus::StillBouncing };
        prop_assert_eq!(a.status, expect);
        prop_assert_eq!(a.bounces as usize, inside.len() / 2);
    }

    #[test]
    fn noise_below_hysteresis_is_rejected((first, lens) in arb_make(), noise in 0u8..9) {
        // at +-0.5 V input range one step is 3.9 mV input = 31 mV contact; slice 1 V sits in the
        // middle, hysteresis 0.3 V is 9.6 steps: noise of up to 8 steps swung the other way
        // around the slice level itself must not add edges.
        // every state lasts at least two samples, so a noisy first sample cannot hide one
        prop_assume!(first >= 4_000);
        let cfg = AnalysisConfig { settle: Duration::from_secs(1), ..AnalysisConfig::signal() };
        let s = settings(0.5, 0.5, us(2));
        let (clean, _) = synth(first, &lens, 2_000, 0);
        // noisy: closed level raised to just under the slice, open level at just over it
        let slice_code = code(&s, Channel::One, 1.0 * 0.125);
        let mut noisy = clean;
        for (k, c) in noisy.iter_mut().enumerate() {
            let w = if k % 2 == 0 { noise } else { 0 };
            *c = if *c == 128 { slice_code - 10 + w } else { slice_code + 1 - w };
        }
        let a = analyse_make(&s, &clean, &[128; SAMPLES], &cfg).unwrap();
        let b = analyse_make(&s, &noisy, &[128; SAMPLES], &cfg).unwrap();
        prop_assert_eq!(a.bounces, b.bounces);
        prop_assert_eq!(a.status, b.status);
        // a transition may show one sample later when its first sample falls in the band
        prop_assert_eq!(a.intervals.len(), b.intervals.len());
        for (x, y) in a.intervals.iter().zip(&b.intervals) {
            prop_assert!(x.as_nanos().abs_diff(y.as_nanos()) <= 2_000, "{} vs {}", x, y);
        }
    }
}

#[test]
fn vmin_leaves_out_the_edges_of_each_bounce() {
    // arc of 200 us: 6 V for the first 4 us and the last 4 us (rise and collapse), 14 V between;
    // a pre-strike arc at 5 V before the impact
    fn edgy_arc(t: u64) -> f64 {
        let local = t % 1_000_000;
        if local < 4_000 || (196_000..200_000).contains(&local) {
            6.0
        } else {
            14.0
        }
    }
    let cfg = AnalysisConfig::dc();
    let pieces = [
        Piece {
            t_ns: 0,
            v: dc_open,
            i: zero,
        },
        Piece {
            t_ns: 990 * US,
            v: |_| 5.5,
            i: arc_i,
        }, // pre-strike
        Piece {
            t_ns: 1_000 * US,
            v: zero,
            i: dc_closed_i,
        },
        Piece {
            t_ns: 2_000 * US,
            v: edgy_arc,
            i: arc_i,
        },
        Piece {
            t_ns: 2_200 * US,
            v: zero,
            i: dc_closed_i,
        },
        Piece {
            t_ns: 3_000 * US,
            v: edgy_arc,
            i: arc_i,
        },
        Piece {
            t_ns: 3_200 * US,
            v: zero,
            i: dc_closed_i,
        },
    ];
    let t = Trace::build(settings(20.0, 2.0, us(2)), &cfg, &pieces);
    let a = t.analyse(&cfg);
    assert_eq!(a.bounces, 2);
    let vmin = a.vmin_v.unwrap();
    assert!((vmin - 14.0).abs() < 0.63, "{vmin}");
    // the pre-strike arc counts for the energy, not for V_min
    assert_eq!(a.arc_duration, us(10 + 200 + 200));
    // a 1-sample skip sees the collapse
    let raw = t.analyse(&AnalysisConfig {
        arc_edge_skip: us(2),
        ..cfg
    });
    assert!(raw.vmin_v.unwrap() < 7.0, "{:?}", raw.vmin_v);
}

#[test]
fn ac_impact_inside_a_voltage_zero_is_placed_after_the_last_gap_voltage() {
    // the supply passes zero at 500 us; the contact closes 20 us before or after it
    let cfg = AnalysisConfig::ac();
    for close_us in [480u64, 520, 530] {
        let pieces = [
            Piece {
                t_ns: 0,
                v: ac_supply,
                i: zero,
            },
            Piece {
                t_ns: close_us * US,
                v: ac_closed_v,
                i: ac_closed_i,
            },
        ];
        let t = Trace::build(settings(20.0, 5.0, us(2)), &cfg, &pieces);
        let a = t.analyse(&cfg);
        assert_eq!(a.status, OpStatus::Ok);
        let got = a.first_impact_index.unwrap() as u64 * 2;
        // within the 7 us where the open gap's voltage is below half a recorder step
        assert!(
            got.abs_diff(close_us) <= 8,
            "closed at {close_us} us, found {got} us"
        );
    }
}

#[test]
fn ac_parting_without_arc_near_a_voltage_zero_is_placed_at_the_first_gap_voltage() {
    // closed from 100 us; parts without an arc (current below the arc minimum) at 490 or 510 us,
    // around the supply zero at 500 us, the gap then holds the supply; closes again at 1.2 ms
    let cfg = AnalysisConfig::ac();
    for part_us in [470u64, 490, 510] {
        let pieces = [
            Piece {
                t_ns: 0,
                v: ac_supply,
                i: zero,
            },
            Piece {
                t_ns: 100 * US,
                v: ac_closed_v,
                i: ac_closed_i,
            },
            Piece {
                t_ns: part_us * US,
                v: ac_supply,
                i: zero,
            },
            Piece {
                t_ns: 1_200 * US,
                v: ac_closed_v,
                i: ac_closed_i,
            },
        ];
        let t = Trace::build(settings(20.0, 5.0, us(2)), &cfg, &pieces);
        let a = t.analyse(&cfg);
        assert_eq!(a.status, OpStatus::Ok);
        assert_eq!(a.bounces, 1, "parted at {part_us}");
        let i1 = a.impact(1).unwrap().as_micros();
        assert!(
            i1.abs_diff(part_us - 100) <= 8,
            "parted at {part_us} us, I1 {i1} us"
        );
        assert!(a.bounce(1).unwrap().as_micros().abs_diff(1_200 - part_us) <= 8);
    }
}

/// A random a.c. make after the rig's arc model (thesis 2.3, 3.5.4): 240 V r.m.s. behind 15 ohm,
/// minimum arc voltage 14 V, minimum arc current 0.4 A, random phase. Returns the stores and the
/// true edges (ns): first impact, then alternately parting and closing.
fn ac_make(
    phase_ns: u64,
    first_ns: u64,
    lens_ns: &[u64],
) -> (Settings, [u8; SAMPLES], [u8; SAMPLES], std::vec::Vec<u64>) {
    const VP: f64 = 339.4;
    const R: f64 = 15.0;
    const VM: f64 = 14.0;
    const IM: f64 = 0.4;
    let vs = |t: u64| VP * (W * (t as f64 - phase_ns as f64) * 1e-9).sin();
    let mut edges = std::vec![first_ns];
    for l in lens_ns {
        let last = *edges.last().unwrap();
        edges.push(last + l);
    }
    let s = settings(20.0, 5.0, us(2));
    let (mut ch1, mut ch2) = ([0u8; SAMPLES], [0u8; SAMPLES]);
    // arc state per open interval: burning from the parting until the current falls below IM
    let mut arc_out_at = u64::MAX;
    let mut current_open = usize::MAX;
    for k in 0..SAMPLES {
        let t = k as u64 * 2_000;
        let n = edges.iter().filter(|&&e| e <= t).count();
        let (v, i) = if n % 2 == 1 {
            let i = vs(t) / R;
            (i * 0.3e-3, i)
        } else if n == 0 {
            (vs(t), 0.0)
        } else {
            if current_open != n {
                current_open = n;
                // does an arc strike at the parting, and when does it go out?
                let tp = edges[n - 1];
                let v0 = vs(tp);
                arc_out_at = if (v0.abs() - VM) / R >= IM {
                    let mut te = tp;
                    while te < tp + 20_000_000 && (vs(te).abs() - VM) / R >= IM {
                        te += 200;
                    }
                    te
                } else {
                    tp
                };
            }
            if t < arc_out_at {
                let sg = vs(t).signum();
                (VM * sg, (vs(t) - VM * sg) / R)
            } else {
                (vs(t), 0.0)
            }
        };
        ch1[k] = code(&s, Channel::One, (v * 0.125).clamp(-20.0, 20.0));
        ch2[k] = code(&s, Channel::Two, i * 0.1);
    }
    (s, ch1, ch2, edges)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn ac_makes_at_random_phase_match_the_truth(
        phase in 0u64..20_000_000,
        first in 200_000u64..1_500_000,
        pairs in prop::collection::vec((150_000u64..1_200_000, 150_000u64..1_500_000), 0..3),
    ) {
        let lens: std::vec::Vec<u64> = pairs.iter().flat_map(|&(c, o)| [c, o]).collect();
        let (s, ch1, ch2, edges) = ac_make(phase, first, &lens);
        prop_assume!(*edges.last().unwrap() < 7_000_000); // final closure inside the record
        let a = analyse_make(&s, &ch1, &ch2, &AnalysisConfig::ac()).unwrap();
        prop_assert_eq!(a.status, OpStatus::Ok);
        prop_assert_eq!(a.bounces as usize, pairs.len());
        let mut measured = std::vec![a.first_impact_index.unwrap() as u64 * 2_000];
        for d in &a.intervals {
            let last = *measured.last().unwrap();
            measured.push(last + d.as_nanos());
        }
        for (m, t) in measured.iter().zip(&edges) {
            // one sample, plus the span around a supply zero where the gap voltage is below one
            // recorder step
            prop_assert!(m.abs_diff(*t) <= 16_000, "measured {} true {} (edges {:?})", m, t, edges);
        }
    }
}

fn sane_settings() -> impl Strategy<Value = Settings> {
    (
        prop_oneof![0.05f32..40.0, -40.0f32..-0.05],
        -5.0f32..5.0,
        prop_oneof![0.05f32..40.0, -40.0f32..-0.05],
        -5.0f32..5.0,
        prop_oneof![Just(50u64), Just(2_000u64), 1u64..100_000],
    )
        .prop_map(|(r1, o1, r2, o2, p)| Settings {
            channels: [
                ChannelSettings {
                    range_v: r1,
                    offset_v: o1,
                },
                ChannelSettings {
                    range_v: r2,
                    offset_v: o2,
                },
            ],
            sample_period: Duration::from_nanos(p),
            trigger_source: Channel::One,
            trigger_slope: Slope::Rising,
            trigger_level_v: 0.0,
            pretrigger_samples: 0,
        })
}

fn valid_config() -> impl Strategy<Value = AnalysisConfig> {
    (
        prop_oneof![
            Just(SupplyKind::Signal),
            Just(SupplyKind::Dc),
            Just(SupplyKind::Ac)
        ],
        0.05f32..20.0,
        0.0f32..0.95,
        0.0f32..5.0,
        1u64..20_000_000,
        1u64..500_000,
        1u64..50_000,
    )
        .prop_map(
            |(supply, slice, h, imin, settle, win, skip)| AnalysisConfig {
                supply,
                slice_v: slice,
                hysteresis_v: slice * h,
                min_arc_current_a: imin,
                settle: Duration::from_nanos(settle),
                ac_zero_window: Duration::from_nanos(win),
                arc_edge_skip: Duration::from_nanos(skip),
                ..AnalysisConfig::for_supply(supply)
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// The vectorised analysis gives exactly what the first, table-driven one gave.
    #[test]
    fn same_as_the_table_driven_reference(
        ch1 in arb_store(), ch2 in arb_store(), s in sane_settings(), cfg in valid_config(),
    ) {
        let (c1, c2) = (to_store(&ch1), to_store(&ch2));
        let a = analyse_make_n::<8>(&s, &c1, &c2, &cfg).unwrap();
        let b = super::reference::analyse_make_reference::<8>(&s, &c1, &c2, &cfg).unwrap();
        prop_assert_eq!(a, b);
    }

    #[test]
    fn same_as_the_reference_on_a_c_makes(
        phase in 0u64..20_000_000,
        first in 0u64..3_000_000,
        pairs in prop::collection::vec((20_000u64..1_200_000, 20_000u64..1_500_000), 0..4),
        cfg in valid_config(),
    ) {
        let lens: std::vec::Vec<u64> = pairs.iter().flat_map(|&(c, o)| [c, o]).collect();
        let (s, c1, c2, _) = ac_make(phase, first, &lens);
        let cfg = AnalysisConfig { circuit: Circuit::RIG, ..cfg };
        let a = analyse_make(&s, &c1, &c2, &cfg).unwrap();
        let b = super::reference::analyse_make_reference::<{ DEFAULT_INTERVALS }>(&s, &c1, &c2, &cfg).unwrap();
        prop_assert_eq!(a, b);
    }
}

#[test]
fn resolution_check() {
    let s = settings(20.0, 5.0, us(2));
    assert!(AnalysisConfig::dc().check_resolution(&s).is_ok());
    assert!(AnalysisConfig::ac().check_resolution(&s).is_ok());
    // closed below 0.1 V with 1.25 contact volts per step: only the code at the offset can read
    // closed, and with an offset of 0.72 contact volts (0.09 V at the input) none does
    let tight = AnalysisConfig {
        hysteresis_v: 0.9,
        ..AnalysisConfig::signal()
    };
    assert!(tight.check_resolution(&s).is_ok());
    let mut off = s;
    off.channels[0].offset_v = 0.09;
    assert!(tight.check_resolution(&off).is_err());
    let mut small = s;
    small.channels[0].range_v = 0.1; // +-0.8 contact volts full scale
    assert!(AnalysisConfig::signal().check_resolution(&small).is_err());
    assert!(AnalysisConfig::signal()
        .check_resolution(&settings(0.5, 0.5, us(2)))
        .is_ok());
}
