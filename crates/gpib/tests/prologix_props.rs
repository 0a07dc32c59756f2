//! Property tests of the Prologix line layer and command parser (`gpib::prologix`).
use gpib::prologix::command::{parse, AddressList, Command, ReadUntil};
use gpib::prologix::line::{escape, escaped_len, Line, LineSplitter};
use proptest::prelude::*;

#[derive(Debug, PartialEq)]
enum Owned {
    Command(Vec<u8>),
    Data(Vec<u8>),
    TooLong,
}

fn split<const N: usize>(input: &[u8]) -> Vec<Owned> {
    let mut s = LineSplitter::<N>::new();
    let mut out = Vec::new();
    for b in input {
        if let Some(l) = s.push(*b) {
            out.push(match l {
                Line::Command(c) => Owned::Command(c.to_vec()),
                Line::Data(d) => Owned::Data(d.to_vec()),
                Line::TooLong => Owned::TooLong,
            });
        }
    }
    out
}

fn command() -> impl Strategy<Value = Command> {
    let addr = proptest::option::of((0u8..=30, proptest::option::of(96u8..=126)));
    let flag = proptest::option::of(any::<bool>());
    prop_oneof![
        addr.clone().prop_map(Command::Addr),
        proptest::option::of(0u8..=3).prop_map(Command::Auto),
        Just(Command::Clr),
        Just(Command::Dcl),
        flag.clone().prop_map(Command::Eoi),
        proptest::option::of(0u8..=3).prop_map(Command::Eos),
        flag.clone().prop_map(Command::EotEnable),
        proptest::option::of(any::<u8>()).prop_map(Command::EotChar),
        Just(Command::Ifc),
        Just(Command::Llo),
        Just(Command::Loc),
        flag.clone().prop_map(Command::Lon),
        proptest::option::of(0u8..=1).prop_map(Command::Mode),
        prop_oneof![
            Just(ReadUntil::Timeout),
            Just(ReadUntil::Eoi),
            any::<u8>().prop_map(ReadUntil::Char)
        ]
        .prop_map(Command::Read),
        proptest::option::of(1u16..=3000).prop_map(Command::ReadTmoMs),
        flag.clone().prop_map(Command::Ren),
        Just(Command::Rst),
        flag.prop_map(Command::Savecfg),
        addr.prop_map(Command::Spoll),
        Just(Command::Srq),
        proptest::option::of(any::<u8>()).prop_map(Command::Status),
        proptest::collection::vec(0u8..=30, 0..=15).prop_map(|v| {
            let mut l = AddressList::EMPTY;
            for p in v {
                assert!(l.push(p));
            }
            Command::Trg(l)
        }),
        Just(Command::Unl),
        Just(Command::Unt),
        Just(Command::Ver),
        Just(Command::Help),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn escaped_data_comes_back_as_one_data_line(data in proptest::collection::vec(any::<u8>(), 1..200)) {
        let mut wire: Vec<u8> = escape(&data).collect();
        prop_assert_eq!(wire.len(), escaped_len(&data));
        wire.push(b'\n');
        prop_assert_eq!(split::<256>(&wire), vec![Owned::Data(data)]);
    }

    #[test]
    fn lines_of_a_stream_come_back_in_order(
        lines in proptest::collection::vec(proptest::collection::vec(any::<u8>(), 1..40), 1..10),
        crlf in any::<bool>(),
    ) {
        let mut wire = Vec::new();
        for l in &lines {
            wire.extend(escape(l));
            wire.extend_from_slice(if crlf { b"\r\n" } else { b"\n" });
        }
        let want: Vec<Owned> = lines.into_iter().map(Owned::Data).collect();
        prop_assert_eq!(split::<64>(&wire), want);
    }

    #[test]
    fn arbitrary_bytes_never_panic_and_lines_fit(input in proptest::collection::vec(any::<u8>(), 0..600)) {
        for l in split::<32>(&input) {
            match l {
                Owned::Command(c) => prop_assert!(c.len() <= 30),
                Owned::Data(d) => prop_assert!(!d.is_empty() && d.len() <= 32),
                Owned::TooLong => {}
            }
        }
    }

    #[test]
    fn an_overlong_line_costs_only_itself(len in 33usize..2000, fill in any::<u8>()) {
        let fill = if matches!(fill, b'\r' | b'\n' | 27 | b'+') { b'x' } else { fill };
        let mut wire = vec![fill; len];
        wire.extend_from_slice(b"\n++ver\n*IDN?\n");
        prop_assert_eq!(
            split::<32>(&wire),
            vec![Owned::TooLong, Owned::Command(b"ver".to_vec()), Owned::Data(b"*IDN?".to_vec())]
        );
    }

    #[test]
    fn commands_round_trip_through_their_text(c in command()) {
        let text = c.to_string();
        prop_assert!(text.starts_with("++"));
        prop_assert_eq!(parse(&text.as_bytes()[2..]), Ok(c));
        // and through the splitter, in upper case
        let mut wire = text.to_ascii_uppercase().into_bytes();
        wire.extend_from_slice(b"\r\n");
        let lines = split::<64>(&wire);
        prop_assert_eq!(lines.len(), 1);
        if let Owned::Command(body) = &lines[0] {
            prop_assert_eq!(parse(body), Ok(c));
        } else {
            prop_assert!(false, "not a command: {:?}", lines[0]);
        }
    }

    #[test]
    fn parse_never_panics(input in proptest::collection::vec(any::<u8>(), 0..100)) {
        let _ = parse(&input);
    }

    #[test]
    fn parse_of_text_never_panics(input in "[a-z_ 0-9]{0,40}") {
        let _ = parse(input.as_bytes());
    }
}
