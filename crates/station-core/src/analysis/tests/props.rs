//! Property tests of the trace analysis: random stores, random makes, the a.c. arc model, and
//! equality with the table-driven reference.

extern crate std;

use super::*;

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
                chain: MeasurementChain {
                    divider: div,
                    ..MeasurementChain::RIG
                },
                supply,
                slice_v: slice,
                hysteresis_v: hyst,
                min_arc_current_a: imin,
                // the noise floor: somewhere between nothing and the arc threshold
                energy_current_a: imin.abs() * (settle % 7) as f32 / 7.0,
                settle: Duration::from_nanos(settle as u64 * 10),
                ac_zero_window: Duration::from_nanos(win as u64),
                // any band and blind window, including ones wider than the slice or the window
                no_voltage_v: hyst.abs() * (settle % 5) as f32 / 2.0,
                ac_blind: Duration::from_nanos(win as u64 / 2 + (settle % 3) as u64 * 1000),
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

/// A make whose last closure falls after the record's last sample (less than a period before the
/// record's end) is still bouncing in the record: the case that made `edges_within_one_sample`
/// count an edge the record cannot hold.
#[test]
fn an_edge_after_the_last_sample_is_not_in_the_record() {
    let (first, lens, period_ns) = (901_124, [288_974, 579_257, 91_797, 546_709], 588);
    let (ch1, edges) = synth(first, &lens, period_ns, 0);
    let s = settings(0.5, 0.5, Duration::from_nanos(period_ns));
    let cfg = AnalysisConfig {
        settle: Duration::from_secs(1),
        ..AnalysisConfig::signal()
    };
    let a = analyse_make(&s, &ch1, &[128u8; SAMPLES], &cfg).unwrap();
    let last_sample = (SAMPLES as u64 - 1) * period_ns;
    assert!(edges[4] > last_sample && edges[4] < SAMPLES as u64 * period_ns);
    assert_eq!(a.status, OpStatus::StillBouncing);
    assert_eq!(a.bounces, 2);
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

    /// The host's analysis runs compiled for AVX2 where the CPU has it (`simd_dispatch`); it gives
    /// what the baseline build gives, to the bit.
    #[cfg(feature = "std")]
    #[test]
    fn the_dispatched_analysis_is_the_baselines(ch1 in arb_store(), ch2 in arb_store(), s in arb_settings(), cfg in arb_config()) {
        let (c1, c2) = (to_store(&ch1), to_store(&ch2));
        let wide = analyse_make(&s, &c1, &c2, &cfg);
        let base = simd_dispatch::baseline_only(|| analyse_make(&s, &c1, &c2, &cfg));
        prop_assert_eq!(std::format!("{wide:?}"), std::format!("{base:?}"));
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
        // An edge is seen by the first sample at or after it: only edges up to the last sample's
        // time are in the record (an edge in the last period after it is not).
        let last_sample = (SAMPLES as u64 - 1) * period_ns;
        let inside: std::vec::Vec<u64> = edges.iter().copied().filter(|&e| e <= last_sample).collect();
        // the last sample must see the state of the last edge for the count to be comparable
        prop_assume!(!inside.is_empty() && inside.windows(2).all(|w| w[1] - w[0] > period_ns));
        prop_assert_eq!(a.first_impact_index.is_some(), true);
        let mut measured = std::vec![a.first_impact_index.unwrap() as u64 * period_ns];
        for d in &a.intervals {
            let last = *measured.last().unwrap();
            measured.push(last + d.as_nanos());
        }
        if inside.len().is_multiple_of(2) {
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
        let cfg = AnalysisConfig { chain: MeasurementChain::RIG, ..cfg };
        let a = analyse_make(&s, &c1, &c2, &cfg).unwrap();
        let b = super::reference::analyse_make_reference::<{ DEFAULT_INTERVALS }>(&s, &c1, &c2, &cfg).unwrap();
        prop_assert_eq!(a, b);
    }
}
