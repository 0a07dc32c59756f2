//! Tests of the DL1080 driver against a scripted GP-IB controller: the level parser, the command
//! sequences and their error handling.

#[test]
fn levels_parse() {
    use super::parse_levels;
    assert_eq!(parse_levels(b"128,131\n"), Some([128, 131]));
    assert_eq!(parse_levels(b"0,255"), Some([0, 255]));
    for bad in [
        &b"256,1"[..],
        b"1",
        b"1,2,3",
        b",1",
        b"12a,1",
        b"",
        b"1234,1",
    ] {
        assert_eq!(parse_levels(bad), None, "{:?}", core::str::from_utf8(bad));
    }
}

extern crate std;
use super::*;
use crate::capture::{ChannelSettings, Slope};
use gpib::{Completion, ErrorKind, Operation, ReadDone};
use std::vec::Vec;

/// A controller that answers every read from a script of (bytes, claimed length, EOI) and every
/// serial poll from a script of status bytes; writes always succeed.
struct Script {
    reads: Vec<(Vec<u8>, usize, bool)>,
    polls: Vec<u8>,
}

impl gpib::ErrorType for Script {
    type Error = ErrorKind;
}

impl Controller for Script {
    fn poll_op(
        &mut self,
        _now: Instant,
        op: &mut Operation<'_>,
    ) -> nb::Result<Completion, ErrorKind> {
        match op {
            Operation::Read { buf, .. } => {
                if self.reads.is_empty() {
                    return Err(nb::Error::Other(ErrorKind::Timeout));
                }
                let (bytes, claimed, eoi) = self.reads.remove(0);
                let n = bytes.len().min(buf.len());
                buf[..n].copy_from_slice(&bytes[..n]);
                let end = if eoi { ReadEnd::Eoi } else { ReadEnd::Full };
                Ok(Completion::Read(ReadDone { len: claimed, end }))
            }
            Operation::SerialPoll { .. } => match self.polls.pop() {
                Some(s) => Ok(Completion::Status(s)),
                None => Err(nb::Error::Other(ErrorKind::Timeout)),
            },
            _ => Ok(Completion::Done),
        }
    }
}

fn settings() -> Settings {
    Settings {
        channels: [ChannelSettings {
            range_v: 20.0,
            offset_v: 0.0,
        }; 2],
        sample_period: Duration::from_micros(1),
        trigger_source: Channel::One,
        trigger_slope: Slope::Rising,
        trigger_level_v: 1.0,
        pretrigger_samples: 10,
    }
}

fn run<T>(
    mut f: impl FnMut() -> nb::Result<T, Dl1080Error<ErrorKind>>,
) -> Result<T, Dl1080Error<ErrorKind>> {
    for _ in 0..100_000 {
        match f() {
            Ok(v) => return Ok(v),
            Err(nb::Error::Other(e)) => return Err(e),
            Err(nb::Error::WouldBlock) => {}
        }
    }
    panic!("never finished");
}

#[test]
fn bad_answers_are_protocol_errors() {
    let a = Address::new(16).unwrap();
    let now = Instant::ZERO;
    let mut buf = [0u8; SAMPLES];
    // A block header with the wrong count.
    let script = Script {
        reads: std::vec![(b"#41234".to_vec(), 6, false)],
        polls: Vec::new(),
    };
    let mut rec = Dl1080::new(script, a);
    assert_eq!(
        run(|| rec.read_channel(now, Channel::One, &mut buf)),
        Err(Dl1080Error::Protocol)
    );
    // The error code of a device error is read out.
    let script = Script {
        reads: std::vec![(b"4\n".to_vec(), 2, true)],
        polls: std::vec![status::ERROR],
    };
    let mut rec = Dl1080::new(script, a);
    assert_eq!(
        run(|| rec.load_settings(now, &settings())),
        Err(Dl1080Error::Device(DeviceError::SettingOutOfRange))
    );
    // A recorder that is neither armed nor complete after AR.
    let script = Script {
        reads: Vec::new(),
        polls: std::vec![0],
    };
    let mut rec = Dl1080::new(script, a);
    assert_eq!(run(|| rec.arm(now)), Err(Dl1080Error::NotArmed));
    // Text with a four-digit code.
    let script = Script {
        reads: std::vec![(b"1234,".to_vec(), 5, false)],
        polls: Vec::new(),
    };
    let config = Config {
        readout: Readout::Text { every: 1 },
        ..Config::default()
    };
    let mut rec = Dl1080::with_config(script, a, config);
    assert_eq!(
        run(|| rec.read_channel(now, Channel::Two, &mut buf)),
        Err(Dl1080Error::Protocol)
    );
}

proptest::proptest! {
    #[test]
    fn arbitrary_answers_never_panic(
        reads in proptest::collection::vec(
            (proptest::collection::vec(proptest::prelude::any::<u8>(), 0..80), 0usize..200, proptest::prelude::any::<bool>()),
            0..12,
        ),
        polls in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..4),
        text in proptest::prelude::any::<bool>(),
    ) {
        let a = Address::new(16).unwrap();
        let now = Instant::ZERO;
        let readout = if text { Readout::Text { every: 4 } } else { Readout::Block };
        let config = Config { readout, ..Config::default() };
        let mut rec = Dl1080::with_config(Script { reads: reads.clone(), polls: polls.clone() }, a, config);
        let mut buf = [0u8; SAMPLES];
        let _ = run(|| rec.read_channel(now, Channel::One, &mut buf));
        let _ = run(|| rec.read_settings(now));
        let _ = run(|| rec.capture_complete(now));
        let mut rec = Dl1080::with_config(Script { reads, polls }, a, config);
        let _ = run(|| rec.load_settings(now, &settings()));
        let _ = run(|| rec.arm(now));
    }
}
