//! [`RemoteBus`]'s GP-IB operations in their wire form: an operation as the host takes it, the
//! completion its answer reports, the rest of a long read.

#[cfg(doc)]
use super::RemoteBus;
use super::{Client, LinkError, Probe};
use crate::msg::{End, GpibOp, GpibResult, Request, Response, Until, CHUNK};
use embedded_io::{Read, Write};

/// The wire form of `op` (a trigger's addresses copied into `list`); `None` for an operation
/// the link cannot carry (a write over [`CHUNK`] bytes, a trigger of more than 15 devices).
#[inline(always)]
pub(super) fn wire_op<'o>(
    op: &'o gpib::Operation<'_>,
    list: &'o mut [u8; 15],
) -> Option<GpibOp<'o>> {
    Some(match op {
        gpib::Operation::InterfaceClear => GpibOp::InterfaceClear,
        gpib::Operation::RemoteEnable(on) => GpibOp::RemoteEnable(*on),
        gpib::Operation::Write { to, data, eoi } => {
            if data.len() > CHUNK {
                return None;
            }
            GpibOp::Write {
                buf: data.as_ptr() as usize as u32,
                to: to.get(),
                data,
                eoi: *eoi,
            }
        }
        gpib::Operation::Read { from, buf, until } => GpibOp::Read {
            buf: buf.as_ptr() as usize as u32,
            from: from.get(),
            max: u32::try_from(buf.len()).ok()?,
            until: match until {
                gpib::Terminator::Eoi => Until::Eoi,
                gpib::Terminator::EoiOrByte(b) => Until::EoiOrByte(*b),
                gpib::Terminator::Count => Until::Count,
            },
        },
        gpib::Operation::SerialPoll { of } => GpibOp::SerialPoll { of: of.get() },
        gpib::Operation::DeviceClear(a) => GpibOp::DeviceClear(a.map(|a| a.get())),
        gpib::Operation::Trigger(to) => {
            if to.len() > list.len() {
                return None;
            }
            for (slot, a) in list.iter_mut().zip(to.iter()) {
                *slot = a.get();
            }
            GpibOp::Trigger {
                buf: to.as_ptr() as usize as u32,
                to: &list[..to.len()],
            }
        }
        gpib::Operation::SrqState => GpibOp::SrqState,
    })
}

/// The completion of `op` that the host's `result` reports; a read's first bytes go into its
/// buffer, its length is the whole read's (the rest follows with [`read_rest`]).
#[inline(always)]
pub(super) fn completion(
    result: GpibResult<'_>,
    op: &mut gpib::Operation<'_>,
) -> nb::Result<gpib::Completion, gpib::ErrorKind> {
    match result {
        GpibResult::Done => Ok(gpib::Completion::Done),
        GpibResult::Status(s) => Ok(gpib::Completion::Status(s)),
        GpibResult::Srq(s) => Ok(gpib::Completion::Srq(s)),
        GpibResult::WouldBlock => Err(nb::Error::WouldBlock),
        GpibResult::Err(k) => Err(nb::Error::Other(k.into())),
        GpibResult::Read { len, end, first } => match op {
            gpib::Operation::Read { buf, .. }
                if len as usize <= buf.len() && first.len() <= len as usize =>
            {
                buf[..first.len()].copy_from_slice(first);
                Ok(gpib::Completion::Read(gpib::ReadDone {
                    len: len as usize,
                    end: match end {
                        End::Eoi => gpib::ReadEnd::Eoi,
                        End::Terminator => gpib::ReadEnd::Terminator,
                        End::Full => gpib::ReadEnd::Full,
                    },
                }))
            }
            _ => Err(nb::Error::Other(gpib::ErrorKind::Other)),
        },
    }
}

/// Fetches the rest of a read of `len` bytes into `buf` after its first [`CHUNK`], piece by
/// piece, since one response frame carries at most that.
#[inline(always)]
pub(super) fn read_rest<T: Read + Write, P: Probe>(
    c: &mut Client<T, P>,
    buf: &mut [u8],
    len: usize,
) -> nb::Result<(), gpib::ErrorKind> {
    let other = nb::Error::Other(gpib::ErrorKind::Other);
    let mut got = len.min(CHUNK);
    while got < len {
        let offset = u32::try_from(got).map_err(|_| other)?;
        match c.call(&Request::ReadMore { offset }) {
            Ok(Response::Data(piece)) if !piece.is_empty() && got + piece.len() <= len => {
                buf[got..got + piece.len()].copy_from_slice(piece);
                got += piece.len();
            }
            Ok(_) => {
                c.failed.get_or_insert(LinkError::Unexpected);
                return Err(other);
            }
            Err(_) => return Err(other),
        }
    }
    Ok(())
}
