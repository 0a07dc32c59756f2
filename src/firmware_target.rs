//! `station run FILE --firmware TARGET`: the firmware on a board instead of in process, its
//! peripherals served from the simulation over the remote HAL link (`station_link`,
//! `station_sim::remote`, docs/link.md), in virtual time, so the results are the native run's.
//!
//! Targets: `native` (the default: in process), `qemu` (QEMU's `mps2-an386` with the image of
//! `ports/qemu-an386`; `qemu:IMAGE` names another image), `tcp:HOST:PORT` (a board or an emulator
//! whose serial port listens there), `serial:/dev/ttyACM0` (a real board on a USB serial port).
//!
//! ```
//! use contact_station::firmware_target::{FirmwareTarget, FirmwareTargetError};
//! assert_eq!("native".parse::<FirmwareTarget>().unwrap(), FirmwareTarget::Native);
//! assert!(matches!("qemu".parse::<FirmwareTarget>().unwrap(), FirmwareTarget::Qemu(None)));
//! assert_eq!(
//!     "tcp:nowhere".parse::<FirmwareTarget>(),
//!     Err(FirmwareTargetError::Address("nowhere".into()))
//! );
//! ```
//!
//! # Contract
//! - A missing `qemu-system-arm` or image is an error that says how to get it; a board that does
//!   not connect or answer within [`LINK_TIMEOUT`] is an error, never a hang.
//! - QEMU is ended when the run ends (it exits by itself once the host halts the firmware).

use std::fmt;
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::str::FromStr;
use std::time::{Duration, Instant};

use station_sim::remote::Transport;

/// How long the host waits for a board's frame (and for QEMU to connect).
pub const LINK_TIMEOUT: Duration = Duration::from_secs(30);

/// The image `--firmware qemu` runs, relative to the working directory (or `$STATION_QEMU_IMAGE`).
pub const DEFAULT_IMAGE: &str = "ports/qemu-an386/target/thumbv7em-none-eabihf/release/qemu-an386";

/// Where the firmware runs.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FirmwareTarget {
    /// In process (the default).
    Native,
    /// Under QEMU, with this image or the default one.
    Qemu(Option<PathBuf>),
    /// A board whose serial link listens at HOST:PORT.
    Tcp(String),
    /// A board on this serial device.
    Serial(PathBuf),
    /// A board at this target (`tcp:` or `serial:`) that drives the rig with its own
    /// peripherals: only the start, the records and the operator's stop cross the link
    /// (`--board-peripherals`, [`crate::board_run`]).
    BoardPeripherals(Box<FirmwareTarget>),
}

impl FirmwareTarget {
    /// This target with the board's own peripherals (`--board-peripherals`): only a real
    /// board's link (`tcp:` or `serial:`) has them.
    pub fn with_board_peripherals(self) -> Result<FirmwareTarget, String> {
        match self {
            FirmwareTarget::Tcp(_) | FirmwareTarget::Serial(_) => {
                Ok(FirmwareTarget::BoardPeripherals(Box::new(self)))
            }
            FirmwareTarget::BoardPeripherals(_) => Ok(self),
            _ => Err("--board-peripherals needs a board's link: --firmware serial:DEVICE or tcp:HOST:PORT".into()),
        }
    }
}

/// A `--firmware` value that is none of the forms, by the form it fails.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum FirmwareTargetError {
    /// `qemu:` without an image.
    NoImage,
    /// `tcp:ADDRESS` whose address is not HOST:PORT (a host and a port number).
    Address(String),
    /// `serial:` without a device.
    NoDevice,
    /// A value of no known form.
    Unknown(String),
}

impl fmt::Display for FirmwareTargetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let given = match self {
            FirmwareTargetError::NoImage => "qemu:".to_string(),
            FirmwareTargetError::Address(a) => format!("tcp:{a}"),
            FirmwareTargetError::NoDevice => "serial:".to_string(),
            FirmwareTargetError::Unknown(s) => s.clone(),
        };
        write!(
            f,
            "`{given}` is not a firmware target: use native, qemu, qemu:IMAGE, tcp:HOST:PORT or serial:DEVICE"
        )
    }
}

impl std::error::Error for FirmwareTargetError {}

impl FromStr for FirmwareTarget {
    type Err = FirmwareTargetError;
    fn from_str(s: &str) -> Result<Self, FirmwareTargetError> {
        if s == "native" {
            Ok(FirmwareTarget::Native)
        } else if s == "qemu" {
            Ok(FirmwareTarget::Qemu(None))
        } else if let Some(p) = s.strip_prefix("qemu:") {
            if p.is_empty() {
                return Err(FirmwareTargetError::NoImage);
            }
            Ok(FirmwareTarget::Qemu(Some(PathBuf::from(p))))
        } else if let Some(a) = s.strip_prefix("tcp:") {
            match a.rsplit_once(':') {
                Some((host, port)) if !host.is_empty() && port.parse::<u16>().is_ok() => {
                    Ok(FirmwareTarget::Tcp(a.to_string()))
                }
                _ => Err(FirmwareTargetError::Address(a.to_string())),
            }
        } else if let Some(p) = s.strip_prefix("serial:") {
            if p.is_empty() {
                return Err(FirmwareTargetError::NoDevice);
            }
            Ok(FirmwareTarget::Serial(PathBuf::from(p)))
        } else {
            Err(FirmwareTargetError::Unknown(s.to_string()))
        }
    }
}

/// A running QEMU: ended (waited for a moment, then killed) when dropped.
#[derive(Debug)]
pub struct Qemu {
    child: Child,
}

impl Drop for Qemu {
    fn drop(&mut self) {
        let until = Instant::now() + Duration::from_secs(2);
        while Instant::now() < until {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Is `qemu-system-arm` on the PATH?
pub fn qemu_available() -> bool {
    Command::new("qemu-system-arm")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// The image `--firmware qemu` runs.
pub fn default_image() -> PathBuf {
    std::env::var_os("STATION_QEMU_IMAGE")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(DEFAULT_IMAGE))
}

fn image_hint() -> &'static str {
    "build it with `cd ports/qemu-an386 && cargo build --release` (needs `rustup target add \
     thumbv7em-none-eabihf`), or name one with --firmware qemu:IMAGE"
}

/// Starts QEMU on `image` with its UART0 connected to a fresh loopback port, and returns the
/// connection.
pub fn start_qemu(image: &Path) -> Result<(Box<dyn Transport>, Qemu), String> {
    if !image.is_file() {
        return Err(format!(
            "the firmware image {} is missing: {}",
            image.display(),
            image_hint()
        ));
    }
    let listener = TcpListener::bind("127.0.0.1:0").map_err(|e| format!("listening: {e}"))?;
    let port = listener
        .local_addr()
        .map_err(|e| format!("listening: {e}"))?
        .port();
    let child = Command::new("qemu-system-arm")
        .args(["-M", "mps2-an386", "-display", "none", "-monitor", "none"])
        .args(["-semihosting-config", "enable=on,target=native"])
        .args([
            "-icount",
            &std::env::var("STATION_QEMU_ICOUNT").unwrap_or_else(|_| "shift=0".into()),
        ])
        .args(["-serial", &format!("tcp:127.0.0.1:{port},nodelay=on")])
        .arg("-kernel")
        .arg(image)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| {
            if e.kind() == std::io::ErrorKind::NotFound {
                "qemu-system-arm is not installed: on Debian or Ubuntu `apt-get install \
                 qemu-system-arm` (QEMU 6.0 or newer, for the mps2-an386 machine)"
                    .to_string()
            } else {
                format!("starting qemu-system-arm: {e}")
            }
        })?;
    let mut qemu = Qemu { child };
    listener
        .set_nonblocking(true)
        .map_err(|e| format!("listening: {e}"))?;
    let until = Instant::now() + LINK_TIMEOUT;
    let stream = loop {
        match listener.accept() {
            Ok((s, _)) => break s,
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {
                if let Ok(Some(status)) = qemu.child.try_wait() {
                    let mut err = String::new();
                    if let Some(mut e) = qemu.child.stderr.take() {
                        let _ = std::io::Read::read_to_string(&mut e, &mut err);
                    }
                    return Err(format!(
                        "qemu-system-arm exited ({status}) before it connected: {}",
                        err.trim()
                    ));
                }
                if Instant::now() > until {
                    return Err("qemu-system-arm did not connect its serial port".into());
                }
                std::thread::sleep(Duration::from_millis(5));
            }
            Err(e) => return Err(format!("accepting QEMU's serial port: {e}")),
        }
    };
    Ok((tcp(stream)?, qemu))
}

fn tcp(stream: TcpStream) -> Result<Box<dyn Transport>, String> {
    stream
        .set_nonblocking(false)
        .and_then(|_| stream.set_read_timeout(Some(LINK_TIMEOUT)))
        .and_then(|_| stream.set_nodelay(true))
        .map_err(|e| format!("setting up the link: {e}"))?;
    Ok(Box::new(stream))
}

/// A connection to a board, and the QEMU that runs it (when one was started).
pub type Connection = (Box<dyn Transport>, Option<Qemu>);

/// Connects to the board of `target` (`None` for `native`); QEMU, when started, comes with it.
pub fn connect(target: &FirmwareTarget) -> Result<Option<Connection>, String> {
    match target {
        FirmwareTarget::Native => Ok(None),
        FirmwareTarget::Qemu(image) => {
            let image = image.clone().unwrap_or_else(default_image);
            let (t, q) = start_qemu(&image)?;
            Ok(Some((t, Some(q))))
        }
        FirmwareTarget::Tcp(addr) => {
            let s = TcpStream::connect(addr).map_err(|e| format!("connecting to {addr}: {e}"))?;
            Ok(Some((tcp(s)?, None)))
        }
        FirmwareTarget::BoardPeripherals(inner) => connect(inner),
        FirmwareTarget::Serial(dev) => {
            let port = serialport::new(dev.to_string_lossy(), 115_200)
                .timeout(LINK_TIMEOUT)
                .open()
                .map_err(|e| format!("opening {}: {e}", dev.display()))?;
            Ok(Some((Box::new(port), None)))
        }
    }
}

/// The board's own measurements in a few lines (instructions under QEMU's `-icount shift=0`,
/// where one instruction takes one nanosecond of virtual time).
pub fn describe_stats(s: &station_link::msg::BoardStats) -> String {
    let per = |ticks: u64, n: u64| {
        if n == 0 || s.tick_hz == 0 {
            0.0
        } else {
            ticks as f64 / n as f64 * 1e9 / s.tick_hz as f64
        }
    };
    let ns = |ticks: u64| per(ticks, 1);
    format!(
        "board: {} polls, mean {:.0} ns of compute each (link round trips excluded); \
         {} analysis polls (one make, 2 x 4096 samples) mean {:.0} ns, max {:.0} ns; \
         {} idle polls mean {:.0} ns; record frame encode {:.0} ns; {} record frames; \
         {} requests, {} sent again; peak stack {} B running, {} B building the machine; static RAM {} B",
        s.polls,
        per(s.poll_ticks, s.polls),
        s.analysis_polls,
        per(s.analysis_ticks, s.analysis_polls as u64),
        ns(s.analysis_max_ticks as u64),
        s.idle_polls,
        per(s.idle_ticks, s.idle_polls),
        ns(s.record_encode_ticks as u64),
        s.records,
        s.requests,
        s.resent,
        s.stack_peak,
        s.build_stack_peak,
        s.static_ram
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_refused_target_is_named_as_given() {
        for given in [
            "qemu:",
            "tcp:nowhere",
            "tcp::80",
            "tcp:host:port",
            "serial:",
            "usb",
        ] {
            let e = given.parse::<FirmwareTarget>().unwrap_err();
            assert_eq!(
                e.to_string(),
                format!(
                    "`{given}` is not a firmware target: use native, qemu, qemu:IMAGE, \
                     tcp:HOST:PORT or serial:DEVICE"
                )
            );
        }
    }
}
