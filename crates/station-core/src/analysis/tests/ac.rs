//! a.c. unit tests: the supply's voltage zero across an open gap, arcs going out at a current zero,
//! closures and partings inside a voltage zero.

use super::*;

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
