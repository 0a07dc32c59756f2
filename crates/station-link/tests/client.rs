//! The board's client against a host that answers badly: bad CRC, wrong version, garbage,
//! responses to other requests, silence. A clear `LinkError` every time, no panic, no hang.

use station_link::board::{Client, LinkError, NoProbe, RESENDS, STALE};
use station_link::frame::{encode, FrameError, MAX_FRAME};
use station_link::msg::{NakReason, Request, Response};

/// A transport that replays canned bytes (and takes whatever is written).
struct Canned {
    input: Vec<u8>,
    at: usize,
}

impl embedded_io::ErrorType for Canned {
    type Error = embedded_io::ErrorKind;
}
impl embedded_io::Read for Canned {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Self::Error> {
        if self.at >= self.input.len() {
            return Err(embedded_io::ErrorKind::TimedOut); // a transport with a timeout
        }
        let n = buf.len().min(self.input.len() - self.at);
        buf[..n].copy_from_slice(&self.input[self.at..self.at + n]);
        self.at += n;
        Ok(n)
    }
}
impl embedded_io::Write for Canned {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Self::Error> {
        Ok(buf.len())
    }
    fn flush(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}

fn resp(r: &Response<'_>, seq: u16) -> Vec<u8> {
    let mut buf = [0u8; MAX_FRAME];
    encode(r, seq, &mut buf).unwrap().to_vec()
}

fn call(input: Vec<u8>) -> (Result<Response<'static>, LinkError>, ()) {
    let mut c = Client::new(Canned { input, at: 0 }, NoProbe);
    let r = c.call(&Request::ReadContact).map(|r| match r {
        Response::Level(l) => Response::Level(l),
        _ => Response::Ack,
    });
    (r, ())
}

#[test]
fn a_good_answer_is_taken() {
    let (r, _) = call(resp(&Response::Level(Ok(true)), 1));
    assert_eq!(r, Ok(Response::Level(Ok(true))));
}

#[test]
fn bad_crc_is_resent_then_an_error() {
    let mut bad = resp(&Response::Level(Ok(true)), 1);
    bad[2] ^= 0x40; // a content byte: the CRC no longer matches (or COBS breaks)
    let mut input = Vec::new();
    for _ in 0..=RESENDS {
        input.extend_from_slice(&bad);
    }
    let (r, _) = call(input);
    assert!(
        matches!(
            r,
            Err(LinkError::Frame(
                FrameError::Crc { .. } | FrameError::Cobs | FrameError::Truncated { .. }
            ))
        ),
        "{r:?}"
    );
}

#[test]
fn a_bad_answer_then_a_good_one_succeeds() {
    let mut input = vec![0x55, 0x66, 0x77, 0x00]; // garbage frame
    input.extend(resp(&Response::Level(Ok(false)), 1));
    let (r, _) = call(input);
    assert_eq!(r, Ok(Response::Level(Ok(false))));
}

#[test]
fn naks_are_resent_then_an_error() {
    let mut input = Vec::new();
    for _ in 0..=RESENDS {
        input.extend(resp(&Response::Nak(NakReason::Version), 1));
    }
    let (r, _) = call(input);
    assert_eq!(r, Err(LinkError::Nak(NakReason::Version)));
}

#[test]
fn stale_answers_are_skipped_within_a_bound() {
    let mut input = Vec::new();
    for seq in 100..100 + STALE as u16 {
        input.extend(resp(&Response::Ack, seq));
    }
    input.extend(resp(&Response::Level(Ok(true)), 1));
    assert_eq!(call(input).0, Ok(Response::Level(Ok(true))));
    let mut input = Vec::new();
    for seq in 100..102 + STALE as u16 {
        input.extend(resp(&Response::Ack, seq));
    }
    assert_eq!(call(input).0, Err(LinkError::Stale));
}

#[test]
fn silence_and_overlong_runs_are_errors() {
    assert_eq!(call(Vec::new()).0, Err(LinkError::Io));
    let mut input = vec![7u8; 3 * MAX_FRAME];
    input.push(0);
    assert_eq!(call(input).0, Err(LinkError::Io)); // overlong, resent, then nothing more
}
