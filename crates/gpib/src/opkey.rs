//! Identity of a controller operation, to tell "the same operation again" from a new one.

use crate::{Address, Operation, Terminator};

/// The variant, its addresses and its buffers (by address and length) of one [`Operation`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum OpKey {
    Ifc,
    Ren(bool),
    Write {
        to: Address,
        ptr: usize,
        len: usize,
        eoi: bool,
    },
    Read {
        from: Address,
        ptr: usize,
        len: usize,
        until: Terminator,
    },
    Poll(Address),
    Clear(Option<Address>),
    Trigger {
        ptr: usize,
        len: usize,
    },
    Srq,
}

impl OpKey {
    pub(crate) fn of(op: &Operation<'_>) -> OpKey {
        match op {
            Operation::InterfaceClear => OpKey::Ifc,
            Operation::RemoteEnable(on) => OpKey::Ren(*on),
            Operation::Write { to, data, eoi } => OpKey::Write {
                to: *to,
                ptr: data.as_ptr() as usize,
                len: data.len(),
                eoi: *eoi,
            },
            Operation::Read { from, buf, until } => OpKey::Read {
                from: *from,
                ptr: buf.as_ptr() as usize,
                len: buf.len(),
                until: *until,
            },
            Operation::SerialPoll { of } => OpKey::Poll(*of),
            Operation::DeviceClear(a) => OpKey::Clear(*a),
            Operation::Trigger(list) => OpKey::Trigger {
                ptr: list.as_ptr() as usize,
                len: list.len(),
            },
            Operation::SrqState => OpKey::Srq,
        }
    }
}
