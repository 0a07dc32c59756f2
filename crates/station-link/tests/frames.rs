//! The link's frames: every message round-trips; malformed frames (bad CRC, truncated, garbage,
//! another version, overlong) give their own error, never a panic.

use proptest::prelude::*;
use station_link::frame::{
    decode, encode, Accumulator, Fed, FrameError, MAX_FRAME, PROTOCOL_VERSION,
};
use station_link::msg::{GpibOp, GpibResult, Nb, OutLine, Request, Response, Until, CHUNK};
use station_time::Instant;

fn frame_of(req: &Request<'_>, seq: u16) -> Vec<u8> {
    let mut buf = [0u8; MAX_FRAME];
    let f = encode(req, seq, &mut buf).unwrap();
    f[..f.len() - 1].to_vec() // without the terminating zero
}

fn request() -> impl Strategy<Value = (u8, u64, Vec<u8>, bool, u32)> {
    (
        0u8..8,
        any::<u64>(),
        proptest::collection::vec(any::<u8>(), 0..=CHUNK),
        any::<bool>(),
        any::<u32>(),
    )
}

fn build<'a>(kind: u8, t: u64, data: &'a [u8], b: bool, n: u32) -> Request<'a> {
    let now = Instant::from_nanos(t);
    match kind {
        0 => Request::SetPin {
            line: OutLine::Probe,
            high: b,
        },
        1 => Request::ReadContact,
        2 => Request::Gpib {
            now,
            op: GpibOp::Write {
                buf: n,
                to: 5,
                data,
                eoi: b,
            },
        },
        3 => Request::Gpib {
            now,
            op: GpibOp::Read {
                buf: n,
                from: 5,
                max: n,
                until: Until::EoiOrByte(10),
            },
        },
        4 => Request::ReadMore { offset: n },
        5 => Request::ReadForce { now },
        6 => Request::WriteRecord { frame: data },
        _ => Request::Gpib {
            now,
            op: GpibOp::Trigger {
                buf: n,
                to: &data[..data.len().min(15)],
            },
        },
    }
}

proptest! {
    #[test]
    fn requests_round_trip((kind, t, data, b, n) in request(), seq in any::<u16>()) {
        let req = build(kind, t, &data, b, n);
        let mut f = frame_of(&req, seq);
        prop_assert!(f.iter().all(|&x| x != 0));
        let (s, back): (u16, Request<'_>) = decode(&mut f).unwrap();
        prop_assert_eq!(s, seq);
        prop_assert_eq!(back, req);
    }

    #[test]
    fn responses_round_trip(data in proptest::collection::vec(any::<u8>(), 0..=CHUNK), len in any::<u32>(), seq in any::<u16>()) {
        for resp in [
            Response::Data(&data),
            Response::Gpib { result: GpibResult::Read { len, end: station_link::msg::End::Eoi, first: &data }, ready_at: Some(Instant::from_nanos(len as u64)) },
            Response::Force(Nb::Ok(len as f32)),
            Response::Record(Nb::Err(2)),
        ] {
            let mut buf = [0u8; MAX_FRAME];
            let mut f = encode(&resp, seq, &mut buf).unwrap().to_vec();
            f.pop();
            let (s, back): (u16, Response<'_>) = decode(&mut f).unwrap();
            prop_assert_eq!(s, seq);
            prop_assert_eq!(back, resp);
        }
    }

    /// Any bytes at all: an error or a message, never a panic.
    #[test]
    fn garbage_never_panics(mut bytes in proptest::collection::vec(any::<u8>(), 0..2 * MAX_FRAME)) {
        let _ = decode::<Request<'_>>(&mut bytes.clone());
        let _ = decode::<Response<'_>>(&mut bytes);
    }

    /// Every single-bit flip of a valid frame is caught (COBS, CRC or version), never accepted.
    #[test]
    fn bit_flips_are_caught((kind, t, data, b, n) in request(), bit in any::<prop::sample::Index>()) {
        let req = build(kind, t, &data, b, n);
        let mut f = frame_of(&req, 1);
        let i = bit.index(f.len() * 8);
        f[i / 8] ^= 1 << (i % 8);
        prop_assert!(decode::<Request<'_>>(&mut f).is_err());
    }

    /// Every truncation of a valid frame is an error.
    #[test]
    fn truncations_are_errors((kind, t, data, b, n) in request(), cut in any::<prop::sample::Index>()) {
        let req = build(kind, t, &data, b, n);
        let f = frame_of(&req, 1);
        let mut short = f[..cut.index(f.len())].to_vec();
        prop_assert!(decode::<Request<'_>>(&mut short).is_err());
    }
}

#[test]
fn each_malformation_has_its_error() {
    let good = frame_of(&Request::ReadContact, 9);
    // Bad CRC: a body byte changed, the frame re-encoded with the old CRC.
    let mut raw = good.clone();
    let n = cobs::decode_in_place(&mut raw).unwrap();
    raw.truncate(n);
    raw[3] ^= 0x01;
    let mut bad = vec![0u8; MAX_FRAME];
    let m = cobs::encode(&raw, &mut bad);
    bad.truncate(m);
    assert!(matches!(
        decode::<Request<'_>>(&mut bad),
        Err(FrameError::Crc { .. })
    ));
    // Another version with a valid CRC.
    let crc = crc::Crc::<u32>::new(&crc::CRC_32_ISCSI);
    let mut raw2 = raw.clone();
    raw2[3] ^= 0x01;
    raw2[0] = PROTOCOL_VERSION + 1;
    let body = raw2.len() - 4;
    let c = crc.checksum(&raw2[..body]);
    raw2[body..].copy_from_slice(&c.to_le_bytes());
    let mut v = vec![0u8; MAX_FRAME];
    let m = cobs::encode(&raw2, &mut v);
    v.truncate(m);
    assert_eq!(
        decode::<Request<'_>>(&mut v).unwrap_err(),
        FrameError::Version {
            got: PROTOCOL_VERSION + 1
        }
    );
    // Truncated below the overhead.
    let mut t = vec![0x03, 0x01, 0x02];
    assert!(matches!(
        decode::<Request<'_>>(&mut t),
        Err(FrameError::Truncated { .. })
    ));
    // A body that is no message (valid CRC and version, unknown variant).
    let mut raw3 = vec![PROTOCOL_VERSION, 1, 0, 0xEE];
    let c = crc.checksum(&raw3);
    raw3.extend_from_slice(&c.to_le_bytes());
    let mut b = vec![0u8; MAX_FRAME];
    let m = cobs::encode(&raw3, &mut b);
    b.truncate(m);
    assert_eq!(decode::<Request<'_>>(&mut b).unwrap_err(), FrameError::Body);
    // Not COBS: a code byte pointing past the end.
    let mut c2 = vec![0x20, 1, 2];
    assert_eq!(
        decode::<Request<'_>>(&mut c2).unwrap_err(),
        FrameError::Cobs
    );
    // Too long.
    let mut long = vec![1u8; MAX_FRAME + 1];
    assert_eq!(
        decode::<Request<'_>>(&mut long).unwrap_err(),
        FrameError::TooLong
    );
}

#[test]
fn accumulator_bounds_and_resyncs() {
    let mut acc = Accumulator::new();
    for _ in 0..MAX_FRAME + 10 {
        assert_eq!(acc.feed(7), Fed::More);
    }
    assert_eq!(acc.feed(0), Fed::Overflow);
    let good = frame_of(&Request::ReadContact, 3);
    let mut got = None;
    for &b in good.iter().chain(&[0]) {
        if let Fed::Frame(n) = acc.feed(b) {
            got = Some(n);
        }
    }
    let n = got.unwrap();
    let (seq, req): (u16, Request<'_>) = decode(acc.frame(n)).unwrap();
    assert_eq!((seq, req), (3, Request::ReadContact));
    assert_eq!(acc.feed(0), Fed::More); // empty frames are skipped
}
