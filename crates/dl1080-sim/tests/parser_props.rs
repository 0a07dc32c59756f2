//! Property tests: the DL1080 command parser, the settings-line loader and the device never panic
//! on arbitrary bytes, and the firmware's profile encoder agrees with the recorder's panel.
//!
//! Each cargo-fuzz target in `fuzz/fuzz_targets/` has a stable, bounded equivalent here that runs the
//! target's own body (`fuzz/bodies.rs`, shared with the fuzz binaries) on the same kind of input in
//! every `cargo test` (the fuzz targets themselves need nightly and `cargo fuzz`):
//!
//! | fuzz target | body here | properties |
//! |---|---|---|
//! | `command_parse.rs` | `fuzz_bodies::command_parse` | `fuzz_command_parse` (plus `parse_never_panics`, `settings_lines_apply_whole_or_not_at_all`) |
//! | `device_messages.rs` | `fuzz_bodies::device_messages` | `fuzz_device_messages` (plus `the_device_survives_any_messages`) |
//! | `profile_decode.rs` | `fuzz_bodies::profile_decode` | `fuzz_profile_decode`, `fuzz_profile_decode_of_mutated_profiles` |
//!

use dl1080_sim::command::parse;
use dl1080_sim::panel::Panel;
use dl1080_sim::sources::Constant;
use dl1080_sim::SimDl1080;
use gpib::sim::{complete, BusTiming, SimBus};
use gpib::{Address, Controller, Terminator};
use proptest::prelude::*;
use station_core::capture::{Channel, ChannelSettings, Settings, Slope};
use station_core::dl1080::profile::{self, encode, Options, RANGES_V};
use station_time::{Duration, Instant};

#[path = "../fuzz/bodies.rs"]
mod fuzz_bodies;

/// Bytes biased towards the command alphabet, so the parser's deeper paths are reached.
fn message() -> impl Strategy<Value = Vec<u8>> {
    let alphabet = prop::sample::select(b"ARDTISF0123456789 ,;?*EQNLT\n\r#+-".to_vec());
    prop::collection::vec(prop_oneof![any::<u8>(), alphabet], 0..120)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn parse_never_panics(bytes in message()) {
        let _ = parse(&bytes);
    }

    #[test]
    fn settings_lines_apply_whole_or_not_at_all(tag in b'0'..=b'9', rest in message()) {
        let mut line = vec![tag, b' '];
        line.extend_from_slice(&rest);
        let mut p = Panel::default();
        let before = p;
        match p.apply_line(&line) {
            Err(_) => prop_assert_eq!(p, before),
            Ok(()) => {
                let mut q = Panel::default();
                for l in p.lines() {
                    q.apply_line(l.as_bytes()).unwrap();
                }
                prop_assert_eq!(q, p);
            }
        }
    }

    #[test]
    fn the_device_survives_any_messages(msgs in prop::collection::vec((message(), any::<bool>()), 1..12)) {
        let a = Address::new(16).unwrap();
        let mut bus = SimBus::new(BusTiming::default());
        bus.attach(Box::new(SimDl1080::new(a, Constant([1.0, 2.0])))).unwrap();
        let mut now = Instant::ZERO;
        let mut buf = vec![0u8; 20_000];
        for (m, eoi) in &msgs {
            complete(&mut bus, &mut now, 10, |b, t| b.write(t, a, m, *eoi)).unwrap().unwrap();
            // Read whatever it has to say (nothing is fine: a timeout).
            let _ = complete(&mut bus, &mut now, 10, |b, t| b.read(t, a, &mut buf, Terminator::Eoi));
            let _ = bus.next_event();
            bus.advance(now + Duration::from_millis(20));
        }
        // Whatever happened, a clear and a query still work.
        complete(&mut bus, &mut now, 10, |b, t| b.device_clear(t, Some(a))).unwrap().unwrap();
        complete(&mut bus, &mut now, 10, |b, t| b.write(t, a, b"*CLS;*IDN?", true)).unwrap().unwrap();
        let d = complete(&mut bus, &mut now, 10, |b, t| b.read(t, a, &mut buf, Terminator::Eoi))
            .unwrap()
            .unwrap();
        prop_assert!(buf[..d.len].starts_with(b"DATA LABORATORIES,DL1080"));
    }

    #[test]
    fn firmware_profile_and_recorder_panel_agree(
        ra in 0usize..11, rb in 0usize..11, za in 0u8..=255, zb in 0u8..=255,
        mantissa in prop::sample::select(vec![1u64, 2, 5]), decade in 1u32..9,
        src_b in any::<bool>(), rising in any::<bool>(), level in 0u8..=255, pre in 0u16..4096,
    ) {
        let ns = mantissa * 10u64.pow(decade);
        prop_assume!((50..=1_000_000_000).contains(&ns));
        let ch = |r: usize, z: u8| ChannelSettings {
            range_v: RANGES_V[r],
            offset_v: (z as f32 - 128.0) * RANGES_V[r] / 128.0,
        };
        let channels = [ch(ra, za), ch(rb, zb)];
        let trig = if src_b { 1 } else { 0 };
        let s = Settings {
            channels,
            sample_period: Duration::from_nanos(ns),
            trigger_source: if src_b { Channel::Two } else { Channel::One },
            trigger_slope: if rising { Slope::Rising } else { Slope::Falling },
            trigger_level_v: channels[trig].offset_v + (level as f32 - 128.0) * channels[trig].range_v / 128.0,
            pretrigger_samples: pre,
        };
        let lines = profile::encode(&s, &Options::default()).unwrap();
        let mut p = Panel::default();
        for l in &lines {
            p.apply_line(l).unwrap();
        }
        prop_assert_eq!(p.range, [ra as u8, rb as u8]);
        prop_assert_eq!(p.zero, [za, zb]);
        prop_assert_eq!(p.level, level);
        prop_assert_eq!(p.pretrigger, pre);
        prop_assert_eq!(p.period_duration().as_nanos(), ns);
        // The recorder's own lines are byte for byte what the firmware sent.
        for (mine, theirs) in lines.iter().zip(p.lines().iter()) {
            prop_assert_eq!(&mine[..], theirs.as_bytes());
        }
        let back = profile::decode(p.lines().iter().map(|l| l.as_bytes())).unwrap();
        prop_assert_eq!(back, s);
    }
}

/// A valid 8-line profile, as the firmware sends it, joined with newlines.
fn valid_profile(ra: usize, rb: usize, pre: u16) -> Vec<u8> {
    let ch = |r: usize| ChannelSettings {
        range_v: RANGES_V[r],
        offset_v: 0.0,
    };
    let s = Settings {
        channels: [ch(ra), ch(rb)],
        sample_period: Duration::from_nanos(2_000),
        trigger_source: Channel::One,
        trigger_slope: Slope::Rising,
        trigger_level_v: 0.0,
        pretrigger_samples: pre,
    };
    let lines = encode(&s, &Options::default()).unwrap();
    let lines: Vec<&[u8]> = lines.iter().map(|l| &l[..]).collect();
    lines.join(&b'\n')
}

/// Bytes that look like the recorder's traffic (the command alphabet plus the 0xFF message split).
fn traffic() -> impl Strategy<Value = Vec<u8>> {
    let alphabet = prop::sample::select(b"ARDTISF0123456789 ,;?*EQNLT\n\r#+-\xFF".to_vec());
    prop::collection::vec(prop_oneof![any::<u8>(), alphabet], 0..400)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn fuzz_command_parse(data in traffic()) {
        fuzz_bodies::command_parse(&data);
    }

    #[test]
    fn fuzz_profile_decode(data in traffic()) {
        fuzz_bodies::profile_decode(&data);
    }

    #[test]
    fn fuzz_profile_decode_of_mutated_profiles(
        ra in 0usize..11, rb in 0usize..11, pre in 0u16..4096,
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 0..4),
    ) {
        let mut data = valid_profile(ra, rb, pre);
        for (i, b) in edits {
            let i = i.index(data.len());
            data[i] = b;
        }
        fuzz_bodies::profile_decode(&data);
    }
}

proptest! {
    // Each case runs the whole bus and recorder: fewer cases.
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn fuzz_device_messages(data in traffic()) {
        fuzz_bodies::device_messages(&data);
    }
}
