//! Identity of a controller operation, to tell "the same operation again" from a new one: what a
//! [`crate::Controller`] (or a wrapper around one) compares to know whether a call continues the
//! pending operation.

use crate::{Address, Operation, Terminator};

/// The identity of one [`Operation`]: its variant, its addresses and its buffers (by address and
/// length). Two calls with equal keys are the same operation polled again.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OpKey(Key);

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Key {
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
    /// The key of `op`.
    pub fn of(op: &Operation<'_>) -> OpKey {
        OpKey(match op {
            Operation::InterfaceClear => Key::Ifc,
            Operation::RemoteEnable(on) => Key::Ren(*on),
            Operation::Write { to, data, eoi } => Key::Write {
                to: *to,
                ptr: data.as_ptr() as usize,
                len: data.len(),
                eoi: *eoi,
            },
            Operation::Read { from, buf, until } => Key::Read {
                from: *from,
                ptr: buf.as_ptr() as usize,
                len: buf.len(),
                until: *until,
            },
            Operation::SerialPoll { of } => Key::Poll(*of),
            Operation::DeviceClear(a) => Key::Clear(*a),
            Operation::Trigger(list) => Key::Trigger {
                ptr: list.as_ptr() as usize,
                len: list.len(),
            },
            Operation::SrqState => Key::Srq,
        })
    }
}
