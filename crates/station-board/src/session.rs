//! One campaign of a board with its own peripherals, from boot to end: `Hello` until a host
//! answers with the campaign, the machine built (or resumed from the flash), `Ready`, the main
//! loop ([`crate::station::Station`]) and `Ended`.
//!
//! # Contract
//! - Every output is off before `Ready` (the I/O bundle drove them so when it was made) and
//!   when this returns.
//! - No host: `Hello` is sent again after each read timeout, for ever (a watchdog-fed wait).

use crate::clock::Clock;
use crate::contact::ContactEdges;
use crate::link::{hello, BoardLink, LinkError, Up};
use crate::position::NvPosition;
use crate::station::{self, End, Host, Sleep, Station};
use core::cell::RefCell;
use embedded_io::{Read, Write};
use embedded_storage::nor_flash::NorFlash;
use station_core::board::Board;
use station_core::machine::Machine;
use station_time::Duration;

/// The board's parts a session runs on.
pub struct Parts<'a, C, S, H, F> {
    /// The clock.
    pub clock: &'a C,
    /// The contact input's edges.
    pub edges: &'a ContactEdges,
    /// The sleep.
    pub sleep: S,
    /// The host as the loop reports to it (the link, with any local stops).
    pub host: H,
    /// The position region, if the board keeps one.
    pub nv: Option<&'a mut NvPosition<F>>,
}

/// Runs one campaign: `board` names the board in `Hello`; the machine goes into `slot`.
/// `Ok(None)`: the board refused the campaign (and said why).
pub fn run<T, B, C, S, H, F>(
    link: &RefCell<BoardLink<T>>,
    board: &str,
    slot: &mut Option<Machine>,
    io: &mut B,
    parts: Parts<'_, C, S, H, F>,
) -> Result<Option<End>, LinkError>
where
    T: Read + Write,
    B: Board,
    C: Clock,
    S: Sleep,
    H: Host,
    F: NorFlash,
{
    let start = loop {
        let r = hello(&mut link.borrow_mut(), board);
        match r {
            Ok(s) => break s,
            Err(_) => link.borrow_mut().reconnect(),
        }
    };
    let mut nv = parts.nv;
    let (store, resumed) = match station::build(slot, &start.spec, nv.as_deref_mut()) {
        Ok(x) => x,
        Err(field) => {
            link.borrow_mut().notify(&Up::SetupFailed { field })?;
            return Ok(None);
        }
    };
    let Some(machine) = slot.as_mut() else {
        return Err(LinkError::Unexpected);
    };
    let fw = station::firmware(machine);
    let nv = match (nv, store) {
        (Some(nv), Some(store)) => Some((nv, store)),
        _ => None,
    };
    let beat_every = Duration::from_secs(1);
    let mut st = Station::new(
        parts.clock,
        parts.edges,
        parts.sleep,
        parts.host,
        nv,
        beat_every,
    );
    let beat = st.beat_of(fw, None, 0);
    link.borrow_mut().notify(&Up::Ready { resumed, beat })?;
    let end = st.run(fw, io);
    link.borrow_mut().notify(&Up::Ended(end.beat))?;
    Ok(Some(end))
}
