//! Golden bytes, round trips and hostile input for the record framing.

extern crate std;

use super::*;
use crate::analysis::SideMeans;
use proptest::prelude::*;
use std::vec::Vec;

fn enc(r: &Record) -> Vec<u8> {
    let mut buf = [0u8; MAX_RECORD_FRAME];
    encode(r, &mut buf).unwrap().to_vec()
}

fn dec(frame: &[u8]) -> Result<Record, RecordFrameError> {
    let mut v = frame.to_vec();
    decode(&mut v)
}

/// A plain COBS encoder, independent of postcard's, with the terminating zero.
fn cobs(data: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut block: Vec<u8> = Vec::new();
    for &b in data {
        if b == 0 {
            out.push(block.len() as u8 + 1);
            out.append(&mut block);
        } else {
            block.push(b);
            if block.len() == 254 {
                out.push(255);
                out.append(&mut block);
            }
        }
    }
    out.push(block.len() as u8 + 1);
    out.append(&mut block);
    out.push(0);
    out
}

fn golden_fault() -> Record {
    Record::Fault(FaultRecord {
        op: 7,
        cycle: 3,
        time: Instant::from_millis(1_500),
        fault: FaultCode::Weld,
    })
}

fn golden_operation() -> Record {
    let us = Duration::from_micros;
    Record::Operation(OperationRecord {
        op: 1234,
        cycle: 617,
        kind: OpKind::Electrical,
        supply: SupplyKind::Dc,
        time: Instant::from_millis(2_000),
        sample_period: Duration::from_micros(2),
        force_n: 1.4,
        status: OpStatus::Ok,
        bounces: 2,
        intervals: [
            us(812),
            us(4_326),
            us(826),
            us(1_288),
            Duration::ZERO,
            Duration::ZERO,
        ],
        total_bounce: us(5_614),
        subsequent_bounce: us(1_288),
        duration: us(7_252),
        arc_energy_j: 0.5,
        vmin_v: Some(14.0625),
        current_a: 30.0,
        violations: crate::limits::Violations(0),
    })
}

#[test]
fn golden_fault_bytes() {
    // version 4, variant 3 (Fault), op 7, cycle 3, time 1.5e9 ns (varint), fault code 5 (weld)
    let payload = [0x04, 0x03, 0x07, 0x03, 0x80, 0xde, 0xa0, 0xcb, 0x05, 0x05];
    let frame = [
        0x0b, 0x04, 0x03, 0x07, 0x03, 0x80, 0xde, 0xa0, 0xcb, 0x05, 0x05, 0x00,
    ];
    assert_eq!(cobs(&payload), frame);
    assert_eq!(enc(&golden_fault()), frame);
    assert_eq!(dec(&frame), Ok(golden_fault()));
}

#[test]
fn golden_operation_bytes() {
    let frame = [
        0x02, 0x04, 0x12, 0xd2, 0x09, 0xe9, 0x04, 0x01, 0x01, 0x80, 0xa8, 0xd6, 0xb9, 0x07, 0xd0,
        0x0f, 0x33, 0x33, 0xb3, 0x3f, 0x0f, 0x02, 0xe0, 0xc7, 0x31, 0xf0, 0x84, 0x88, 0x02, 0x90,
        0xb5, 0x32, 0xc0, 0xce, 0x4e, 0x01, 0x0c, 0xb0, 0xd3, 0xd6, 0x02, 0xc0, 0xce, 0x4e, 0xa0,
        0xd0, 0xba, 0x03, 0x01, 0x01, 0x03, 0x3f, 0x01, 0x01, 0x03, 0x61, 0x41, 0x01, 0x03, 0xf0,
        0x41, 0x01, 0x00,
    ];
    assert_eq!(enc(&golden_operation()), frame);
    assert_eq!(dec(&frame), Ok(golden_operation()));
    // without the terminating zero as well
    assert_eq!(dec(&frame[..frame.len() - 1]), Ok(golden_operation()));
}

#[test]
fn golden_small_records() {
    let end = Record::CampaignEnd(CampaignEndRecord {
        ops: 300,
        cycles: 150,
        faults: 0,
        time: Instant::from_nanos(5),
        reason: EndReason::Completed,
    });
    // version 4, variant 4, 300 = ac 02, 150 = 96 01, 0, 5, reason 0
    assert_eq!(cobs(&[4, 4, 0xac, 0x02, 0x96, 0x01, 0, 5, 0]), enc(&end));
    let r = Record::Resistance(ResistanceRecord {
        op: 50,
        cycle: 50,
        time: Instant::ZERO,
        volt_drop_mv: 4.0,
        current_a: 16.0,
        resistance_mohm: 0.25,
        range_mv: 20.0,
        status: ResistanceStatus::Ok,
        violations: crate::limits::Violations(0),
    });
    assert_eq!(
        cobs(&[
            // version 4, variant 2, op, cycle, time, then f32s: 4 mV, 16 A, 0.25 mOhm, range
            // 20 mV; status 0 (ok), no violations
            4, 2, 50, 50, 0, 0x00, 0x00, 0x80, 0x40, 0x00, 0x00, 0x80, 0x41, 0x00, 0x00, 0x80, 0x3e,
            0x00, 0x00, 0xa0, 0x41, 0, 0
        ]),
        enc(&r)
    );
    let c = Record::Cycle(CycleRecord {
        cycle: 1,
        time: Instant::from_nanos(1),
        mechanical: Some(SideMeans {
            count: 1,
            total_bounce: Duration::from_nanos(3),
            first_bounce: Duration::from_nanos(2),
            subsequent_bounce: Duration::from_nanos(1),
        }),
        electrical: None,
        skipped: 0,
        k_ns: None,
        k1_ns: Some(-1),
        k_sub_ns: Some(1),
    });
    // i64 is zigzag: -1 -> 1, 1 -> 2
    assert_eq!(
        cobs(&[4, 1, 1, 1, 1, 1, 3, 2, 1, 0, 0, 0, 1, 1, 1, 2]),
        enc(&c)
    );
}

#[test]
fn version_mismatch_is_rejected() {
    let mut buf = [0u8; MAX_RECORD_FRAME];
    let f = postcard::to_slice_cobs(&(1u8, &golden_fault()), &mut buf)
        .unwrap()
        .to_vec();
    assert_eq!(
        dec(&f),
        Err(RecordFrameError::VersionMismatch {
            found: 1,
            expected: FRAME_VERSION
        })
    );
    let e = RecordFrameError::VersionMismatch {
        found: 2,
        expected: 1,
    };
    assert_eq!(
        std::format!("{e}"),
        "record frame version 2, this build reads version 1"
    );
}

#[test]
fn bad_frames() {
    assert_eq!(dec(&[]), Err(RecordFrameError::Empty));
    assert_eq!(dec(&[0]), Err(RecordFrameError::Empty));
    assert_eq!(dec(&[1, 0]), Err(RecordFrameError::Empty)); // COBS of nothing
    assert_eq!(dec(&[5, 1, 2, 0]), Err(RecordFrameError::Cobs)); // group past the end
    assert_eq!(dec(&[1, 0, 1]), Err(RecordFrameError::Cobs)); // zero inside
    assert_eq!(dec(&cobs(&[4, 9])), Err(RecordFrameError::Malformed)); // no record variant 9
    assert_eq!(dec(&cobs(&[4, 3, 7])), Err(RecordFrameError::Malformed)); // cut short
    let mut long = Vec::from(&cobs(&[4, 3, 7, 3, 5, 5])[..]);
    assert_eq!(
        dec(&long),
        Ok(Record::Fault(FaultRecord {
            op: 7,
            cycle: 3,
            time: Instant::from_nanos(5),
            fault: FaultCode::Weld
        }))
    );
    long = cobs(&[4, 3, 7, 3, 5, 5, 0xff]);
    assert_eq!(dec(&long), Err(RecordFrameError::TrailingBytes));
    // an unknown supply code is malformed, an unknown status or fault code is Unknown
    let mut op = cobs(&[4, 3, 7, 3, 5, 99]);
    assert_eq!(
        dec(&op).unwrap(),
        Record::Fault(FaultRecord {
            op: 7,
            cycle: 3,
            time: Instant::from_nanos(5),
            fault: FaultCode::Unknown(99)
        })
    );
    let mut payload = Vec::new();
    payload.push(FRAME_VERSION);
    let mut tmp = [0u8; MAX_RECORD_FRAME];
    payload.extend_from_slice(postcard::to_slice(&golden_operation(), &mut tmp).unwrap());
    // payload[0] version, [1] variant, [2..4] op 1234, [4..6] cycle 617, [6] kind, [7] supply
    payload[7] = 3;
    op = cobs(&payload);
    assert_eq!(dec(&op), Err(RecordFrameError::Malformed));
    payload[7] = 1;
    payload[8 + 5 + 2 + 4] = 42; // status after time (5 bytes), sample period (2) and force (4)
    match dec(&cobs(&payload)) {
        Ok(Record::Operation(o)) => assert_eq!(o.status, OpStatus::Unknown(42)),
        other => panic!("{other:?}"),
    }
}

#[test]
fn encode_needs_room() {
    let mut small = [0u8; 8];
    assert_eq!(
        encode(&golden_operation(), &mut small),
        Err(RecordFrameError::BufferTooSmall)
    );
}

#[test]
fn largest_records_fit_max_frame() {
    let m = Duration::MAX;
    let side = Some(SideMeans {
        count: u16::MAX,
        total_bounce: m,
        first_bounce: m,
        subsequent_bounce: m,
    });
    let records = [
        Record::Operation(OperationRecord {
            op: u32::MAX,
            cycle: u32::MAX,
            kind: OpKind::Unknown(255),
            supply: SupplyKind::Ac,
            time: Instant::MAX,
            sample_period: Duration::MAX,
            force_n: f32::MAX,
            status: OpStatus::Unknown(255),
            bounces: u16::MAX,
            intervals: [m; RECORD_INTERVALS],
            total_bounce: m,
            subsequent_bounce: m,
            duration: m,
            arc_energy_j: f32::MAX,
            vmin_v: Some(f32::MAX),
            current_a: f32::MAX,
            violations: crate::limits::Violations(u8::MAX),
        }),
        Record::Verdict(VerdictRecord {
            verdict: crate::limits::Verdict::Incomplete,
            limit: Some(crate::limits::LimitKind::FailedMakes),
            fault: Some(FaultCode::Unknown(255)),
            ops: u32::MAX,
            first_violation: Some(crate::limits::Violation {
                op: u32::MAX,
                cycle: u32::MAX,
                limit: crate::limits::LimitKind::FailedMakes,
            }),
            end_of_life: Some(crate::limits::Violation {
                op: u32::MAX,
                cycle: u32::MAX,
                limit: crate::limits::LimitKind::FailedMakes,
            }),
            records_violating: u32::MAX,
        }),
        Record::Cycle(CycleRecord {
            cycle: u32::MAX,
            time: Instant::MAX,
            mechanical: side,
            electrical: side,
            skipped: u16::MAX,
            k_ns: Some(i64::MIN),
            k1_ns: Some(i64::MIN),
            k_sub_ns: Some(i64::MIN),
        }),
    ];
    for r in &records {
        let f = enc(r);
        assert!(f.len() <= 148, "{} bytes", f.len());
        assert_eq!(dec(&f).as_ref(), Ok(r));
    }
}

#[test]
fn from_analysis_keeps_three_pairs() {
    let mut a: crate::analysis::MakeAnalysis = crate::analysis::MakeAnalysis::empty(OpStatus::Ok);
    for k in 1..=10u64 {
        a.intervals.push(Duration::from_micros(k)).unwrap();
    }
    a.bounces = 5;
    let r = OperationRecord::from_analysis(
        OpHeader {
            op: 1,
            cycle: 1,
            kind: OpKind::Mechanical,
            supply: SupplyKind::Signal,
            time: Instant::ZERO,
            sample_period: Duration::from_micros(2),
            force_n: 2.7,
        },
        &a,
    );
    assert_eq!(r.intervals.map(|d| d.as_micros()), [1, 2, 3, 4, 5, 6]);
    let v = crate::analysis::VoltDrop {
        volt_drop_v: 0.005,
        current_a: 16.4,
        resistance_ohm: 0.0003,
    };
    let rr = ResistanceRecord::from_volt_drop(50, 50, Instant::ZERO, &v, 0.02);
    assert!((rr.volt_drop_mv - 5.0).abs() < 1e-5 && (rr.resistance_mohm - 0.3).abs() < 1e-6);
}

#[test]
fn wire_codes_round_trip() {
    for c in 0..=255u8 {
        assert_eq!(OpStatus::from_code(c).code(), c);
        assert_eq!(FaultCode::from_code(c).code(), c);
        assert_eq!(OpKind::from_code(c).code(), c);
        assert_eq!(EndReason::from_code(c).code(), c);
        if let Some(s) = SupplyKind::from_code(c) {
            assert_eq!(s.code(), c);
        }
    }
    assert_eq!(FaultCode::from_code(0), FaultCode::Unknown(0));
    assert_eq!(FaultCode::from_code(2), FaultCode::Unknown(2)); // retired
    assert_eq!(OpStatus::from_code(4), OpStatus::ArcBeyondRecord);
}

#[cfg(feature = "std")]
#[test]
fn frame_decoder_splits_and_recovers() {
    let mut stream = Vec::new();
    stream.extend_from_slice(&[0x07, 0x55, 0x00]); // garbage frame
    stream.extend(enc(&golden_fault()));
    stream.extend_from_slice(&[0, 0]); // empty frames are skipped
    stream.extend(core::iter::repeat_n(0x11u8, 500)); // too long
    stream.push(0);
    stream.extend(enc(&golden_operation()));
    let mut d = FrameDecoder::new();
    let out = d.decode_all(&stream);
    assert_eq!(out.len(), 4, "{out:?}");
    assert!(out[0].is_err());
    assert_eq!(out[1], Ok(golden_fault()));
    assert_eq!(out[2], Err(RecordFrameError::TooLong));
    assert_eq!(out[3], Ok(golden_operation()));
    assert_eq!(d.pending(), 0);
}

#[test]
fn frame_decoder_limit_is_max_frame() {
    let mut d = FrameDecoder::new();
    // MAX_RECORD_FRAME bytes before the zero are a frame (not valid COBS here), one more is too long
    let mut at_limit = std::vec![0x01u8; MAX_RECORD_FRAME];
    at_limit.push(0);
    let mut bytes = &at_limit[..];
    assert!(!matches!(
        d.next_record(&mut bytes),
        Some(Err(RecordFrameError::TooLong)) | None
    ));
    let mut over = std::vec![0x01u8; MAX_RECORD_FRAME + 1];
    over.push(0);
    over.extend(enc(&golden_fault()));
    let mut bytes = &over[..];
    assert_eq!(
        d.next_record(&mut bytes),
        Some(Err(RecordFrameError::TooLong))
    );
    assert_eq!(d.next_record(&mut bytes), Some(Ok(golden_fault())));
    assert!(bytes.is_empty() && d.pending() == 0);
}

// ---- property tests ----

fn finite() -> impl Strategy<Value = f32> {
    prop_oneof![
        -1.0e6f32..1.0e6,
        Just(0.0f32),
        Just(f32::MAX),
        Just(f32::MIN_POSITIVE)
    ]
}

fn dur() -> impl Strategy<Value = Duration> {
    prop_oneof![
        any::<u64>().prop_map(Duration::from_nanos),
        (0u64..10_000_000).prop_map(Duration::from_nanos)
    ]
}

fn inst() -> impl Strategy<Value = Instant> {
    any::<u64>().prop_map(Instant::from_nanos)
}

fn arb_record() -> impl Strategy<Value = Record> {
    let status = any::<u8>().prop_map(OpStatus::from_code);
    let kind = any::<u8>().prop_map(OpKind::from_code);
    let supply = (0u8..3).prop_map(|c| SupplyKind::from_code(c).unwrap());
    let op = (
        (
            any::<u32>(),
            any::<u32>(),
            kind,
            supply,
            inst(),
            finite(),
            status,
            any::<u16>(),
        ),
        (
            prop::array::uniform6(dur()),
            dur(),
            dur(),
            dur(),
            finite(),
            prop::option::of(finite()),
            finite(),
        ),
    )
        .prop_map(
            |(
                (op, cycle, kind, supply, time, force_n, status, bounces),
                (iv, t, ts, d, e, vm, i),
            )| {
                Record::Operation(OperationRecord {
                    op,
                    cycle,
                    kind,
                    supply,
                    time,
                    sample_period: t,
                    force_n,
                    status,
                    bounces,
                    intervals: iv,
                    total_bounce: t,
                    subsequent_bounce: ts,
                    duration: d,
                    arc_energy_j: e,
                    vmin_v: vm,
                    current_a: i,
                    violations: crate::limits::Violations(0),
                })
            },
        );
    let side = || {
        prop::option::of(
            (any::<u16>(), dur(), dur(), dur()).prop_map(|(count, t, b, s)| SideMeans {
                count,
                total_bounce: t,
                first_bounce: b,
                subsequent_bounce: s,
            }),
        )
    };
    let cycle = (
        any::<u32>(),
        inst(),
        side(),
        side(),
        any::<u16>(),
        prop::option::of(any::<i64>()),
        prop::option::of(any::<i64>()),
        prop::option::of(any::<i64>()),
    )
        .prop_map(
            |(cycle, time, mechanical, electrical, skipped, k_ns, k1_ns, k_sub_ns)| {
                Record::Cycle(CycleRecord {
                    cycle,
                    time,
                    mechanical,
                    electrical,
                    skipped,
                    k_ns,
                    k1_ns,
                    k_sub_ns,
                })
            },
        );
    let res = (
        any::<u32>(),
        any::<u32>(),
        inst(),
        finite(),
        finite(),
        finite(),
    )
        .prop_map(|(op, cycle, time, u, i, r)| {
            Record::Resistance(ResistanceRecord {
                op,
                cycle,
                time,
                volt_drop_mv: u,
                current_a: i,
                resistance_mohm: r,
                range_mv: 20.0,
                status: ResistanceStatus::Ok,
                violations: crate::limits::Violations(0),
            })
        });
    let fault =
        (any::<u32>(), any::<u32>(), inst(), any::<u8>()).prop_map(|(op, cycle, time, f)| {
            Record::Fault(FaultRecord {
                op,
                cycle,
                time,
                fault: FaultCode::from_code(f),
            })
        });
    let end = (
        any::<u32>(),
        any::<u32>(),
        any::<u32>(),
        inst(),
        any::<u8>(),
    )
        .prop_map(|(ops, cycles, faults, time, r)| {
            Record::CampaignEnd(CampaignEndRecord {
                ops,
                cycles,
                faults,
                time,
                reason: EndReason::from_code(r),
            })
        });
    prop_oneof![op, cycle, res, fault, end]
}

proptest! {
    #[test]
    fn round_trip(r in arb_record()) {
        let f = enc(&r);
        prop_assert!(f.len() <= MAX_RECORD_FRAME);
        prop_assert_eq!(f.last(), Some(&0));
        prop_assert!(f[..f.len() - 1].iter().all(|&b| b != 0));
        prop_assert_eq!(dec(&f), Ok(r));
    }

    #[test]
    fn any_float_reencodes_identically(bits in any::<u32>(), vm in any::<u32>()) {
        let Record::Operation(mut o) = golden_operation() else { unreachable!() };
        o.arc_energy_j = f32::from_bits(bits);
        o.vmin_v = Some(f32::from_bits(vm));
        let f = enc(&Record::Operation(o));
        prop_assert_eq!(enc(&dec(&f).unwrap()), f);
    }

    #[test]
    fn decode_never_panics(mut bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        let _ = decode(&mut bytes);
    }

    #[test]
    fn cobs_garbage_never_panics(payload in prop::collection::vec(any::<u8>(), 0..300)) {
        // valid COBS, random payload: exercises the postcard side
        let _ = dec(&cobs(&payload));
        let mut with_version = Vec::from([FRAME_VERSION]);
        with_version.extend_from_slice(&payload);
        let _ = dec(&cobs(&with_version));
    }

    #[test]
    fn stream_decoder_never_panics_and_resyncs(
        garbage in prop::collection::vec(any::<u8>(), 0..600),
        recs in prop::collection::vec(arb_record(), 1..6),
        cuts in prop::collection::vec(0usize..2000, 0..8),
    ) {
        let mut stream = garbage;
        stream.push(0);
        for r in &recs {
            stream.extend(enc(r));
        }
        let mut cuts = cuts;
        cuts.push(0);
        cuts.push(stream.len());
        cuts.iter_mut().for_each(|c| *c = (*c).min(stream.len()));
        cuts.sort_unstable();
        let mut d = FrameDecoder::new();
        let mut got = Vec::new();
        for w in cuts.windows(2) {
            let mut rest = &stream[w[0]..w[1]];
            while let Some(x) = d.next_record(&mut rest) {
                got.push(x);
            }
        }
        // whatever the garbage gave, the records follow in order at the end
        prop_assert!(got.len() >= recs.len());
        let tail: Vec<Record> = got[got.len() - recs.len()..].iter().cloned().collect::<Result<_, _>>().unwrap();
        prop_assert_eq!(tail, recs);
    }
}
