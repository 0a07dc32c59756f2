//! A campaign in real time on real hardware (or the gateway): the firmware on the wall clock, its
//! pins the rig I/O unit's port and its recorder the DL1080, both through one Prologix adapter.
//!
//! Gives the same [`SimEvent`]s as the simulation (without the rig's truth, which a real rig does
//! not have, and with no trace in them), so `station run` writes the same result files. A watcher
//! may have a recorded make's trace read back from the capture the firmware analysed
//! ([`HardwareRun::watch_traces`]).
//!
//! # Contract
//! - The loop sleeps until the firmware's `poll_at` (at most 20 ms at a time) and polls it; records
//!   are handed out in the order the firmware wrote them; after [`SimEvent::Finished`], `None`.
//! - When the run ends or fails, the port is driven to 0.

use super::rig_port::{FixedForce, RigPort, SharedAdapter, WallClock};
use super::{HardwareError, Target};
use gpib::Address;
use hal_sim::rig_io::{OUT_CHANGEOVER, OUT_LOAD, OUT_PROBE, OUT_SOLENOID};
use station_core::board::Io;
use station_core::campaign::Firmware;
use station_core::campaign::Wake;
use station_core::dl1080::Dl1080;
use station_core::record::FrameDecoder;
use station_core::safety::Outputs;
use station_core::spec::CampaignSpec;
use station_sim::runner::{FinishStatus, LiveTrace, Progress, SimEvent, RECORDER_ADDRESS};
use station_sim::sink::SimSink;
use station_time::Instant;
use std::collections::VecDeque;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

type HwIo = Io<
    super::rig_port::PortPin,
    super::rig_port::PortPin,
    super::rig_port::PortPin,
    super::rig_port::PortPin,
    super::rig_port::ContactInput,
    Dl1080<SharedAdapter>,
    FixedForce,
    SimSink,
>;

/// A running real-time campaign.
pub struct HardwareRun {
    clock: WallClock,
    port: RigPort,
    io: HwIo,
    fw: Box<dyn Firmware<HwIo>>,
    sink: SimSink,
    decoder: FrameDecoder,
    staged: VecDeque<SimEvent>,
    finished: Option<FinishStatus>,
    done: bool,
    stop_mm: f64,
    trace_wanted: Option<Arc<AtomicBool>>,
    live_trace: Option<LiveTrace>,
}

impl std::fmt::Debug for HardwareRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HardwareRun")
            .field("now", &self.clock.now())
            .field("finished", &self.finished)
            .finish_non_exhaustive()
    }
}

impl HardwareRun {
    /// Connects to `target` and sets the firmware of `spec` up on it.
    pub fn connect(spec: &CampaignSpec, target: &Target) -> Result<HardwareRun, HardwareError> {
        let first = super::stream::single_stop(spec).map_err(HardwareError::Setup)?;
        let link = target.open().map_err(HardwareError::Connect)?;
        let clock = WallClock::start();
        let adapter = SharedAdapter::new(link, target.config);
        let rig_io = Address::new(target.rig_io).ok_or(HardwareError::Address)?;
        let port = RigPort::new(adapter.clone(), clock, rig_io)
            .map_err(|e| HardwareError::Bus(e.to_string()))?;
        let recorder = Address::new(RECORDER_ADDRESS).ok_or(HardwareError::Address)?;
        let outputs = Outputs::new(
            port.pin(OUT_SOLENOID),
            port.pin(OUT_LOAD),
            port.pin(OUT_CHANGEOVER),
            port.pin(OUT_PROBE),
        )
        .map_err(|_| HardwareError::Bus("cannot drive the outputs safe".into()))?;
        let sink = SimSink::new();
        let io = Io {
            outputs,
            contact: port.contact(),
            recorder: Dl1080::new(adapter, recorder),
            force: FixedForce(spec.force_n as f32),
            sink: sink.clone(),
        };
        let (fw, _) =
            station_sim::firmware::build(spec).map_err(|e| HardwareError::Setup(e.to_string()))?;
        Ok(HardwareRun {
            clock,
            port,
            io,
            fw,
            sink,
            decoder: FrameDecoder::new(),
            staged: VecDeque::new(),
            finished: None,
            done: false,
            stop_mm: first,
            trace_wanted: None,
            live_trace: None,
        })
    }

    /// Reads back the trace of the next recorded make after `wanted` is set, and clears it
    /// ([`HardwareRun::take_live_trace`]): the firmware's own copy of the capture it analysed,
    /// so no more is asked of the recorder.
    pub fn watch_traces(&mut self, wanted: Arc<AtomicBool>) {
        self.trace_wanted = Some(wanted);
    }

    /// The latest trace read back for the watcher since the last call.
    pub fn take_live_trace(&mut self) -> Option<LiveTrace> {
        self.live_trace.take()
    }

    /// Reads operation `op`'s trace for the watcher when it wants one.
    fn offer_live_trace(&mut self, op: u32) {
        let Some(wanted) = self
            .trace_wanted
            .as_ref()
            .filter(|w| w.load(Ordering::Relaxed))
        else {
            return;
        };
        wanted.store(false, Ordering::Relaxed);
        let Some(settings) = self.io.recorder.settings() else {
            return;
        };
        let trace = station_sim::runner::trace_of(settings, self.fw.stores());
        self.live_trace = Some(LiveTrace { op, trace });
    }

    /// Wall time since the start.
    pub fn now(&self) -> Instant {
        self.clock.now()
    }

    /// Operations done and planned.
    pub fn progress(&self) -> Progress {
        let s = self.fw.status();
        let (ops_done, ops_total) = (s.ops_done, s.ops_total);
        Progress {
            ops_done,
            ops_total,
        }
    }

    /// Presses the operator stop now (the firmware makes every output safe at its next poll).
    pub fn stop(&mut self) {
        self.fw.stop();
    }

    /// Runs until there is an event to report.
    pub fn next_event(&mut self) -> Option<SimEvent> {
        loop {
            if let Some(ev) = self.staged.pop_front() {
                return Some(ev);
            }
            if self.done {
                return None;
            }
            // A stop signal ([`crate::stop`]) is the operator stop at once: a real rig waits for
            // no operation boundary.
            if crate::stop::requested() && self.finished.is_none() {
                self.fw.stop();
            }
            if let Some(status) = self.finished {
                self.port.safe();
                self.done = true;
                return Some(SimEvent::Finished(status));
            }
            self.step();
        }
    }

    fn step(&mut self) {
        let Some(at) = self.fw.status().poll_at else {
            self.finished.get_or_insert(FinishStatus::Completed);
            return;
        };
        self.clock
            .sleep_until(at, std::time::Duration::from_millis(20));
        let now = self.clock.now();
        if now < at {
            return;
        }
        let r = self.fw.poll(now, &mut self.io);
        self.collect();
        match r {
            Ok(Wake::Finished) => self.finished = Some(FinishStatus::Completed),
            Err(f) => self.finished = Some(FinishStatus::Stopped(f)),
            Ok(Wake::At(_)) => {}
        }
    }

    fn collect(&mut self) {
        let bytes = self.sink.take_bytes();
        if bytes.is_empty() {
            return;
        }
        let mut rest = &bytes[..];
        while let Some(r) = self.decoder.next_record(&mut rest) {
            let Some(ev) = r
                .ok()
                .and_then(|r| super::stream::event_of(r, self.stop_mm))
            else {
                continue;
            };
            if let SimEvent::Operation { record, .. } = &ev {
                self.offer_live_trace(record.op);
            }
            self.staged.push_back(ev);
        }
    }
}

impl Drop for HardwareRun {
    fn drop(&mut self) {
        self.port.safe();
    }
}
