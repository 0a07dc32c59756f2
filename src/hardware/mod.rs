//! `station run FILE --hardware prologix://HOST:PORT`: the firmware in real time against whatever
//! answers at a Prologix-compatible adapter: `station gateway` here, a real rig with a real adapter
//! (GPIB-ETHERNET, or GPIB-USB / AR488 on a serial port) in a lab.
//!
//! - [`Target`]: the adapter, parsed from `prologix://HOST:PORT` or `prologix-serial:///dev/ttyUSB0`.
//! - [`rig_port`]: the rig I/O unit's port as the firmware's pins, the adapter shared with the DL1080 driver.
//! - [`runner`]: the real-time loop, giving the simulation's events.
//! - [`stream`]: the one stop height and the records as events, which a board of its own gives too.
//!
//! ```
//! use contact_station::hardware::{Link, Target};
//! let t: Target = "prologix://127.0.0.1:1234".parse().unwrap();
//! assert_eq!(t.link, Link::Tcp("127.0.0.1:1234".into()));
//! assert!("prologix://nohost".parse::<Target>().is_err());
//! ```

pub mod rig_port;
pub mod runner;
pub mod stream;

use gpib::prologix::controller::Config;
use gpib::prologix::link::ThreadLink;
use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

/// How the adapter is reached.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Link {
    /// TCP, `host:port`.
    Tcp(String),
    /// A serial device file.
    Serial(PathBuf),
}

/// The adapter and what is behind it.
#[derive(Clone, Debug, PartialEq)]
pub struct Target {
    /// The link.
    pub link: Link,
    /// The rig I/O unit's address (the DL1080 is at 5).
    pub rig_io: u8,
    /// Controller timing.
    pub config: Config,
}

impl Target {
    /// Opens the link.
    pub fn open(&self) -> std::io::Result<ThreadLink> {
        match &self.link {
            Link::Tcp(addr) => ThreadLink::tcp(addr.as_str()),
            Link::Serial(path) => ThreadLink::serial(path),
        }
    }
}

/// A `--hardware` value that is not understood, or names a file that is no serial device.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum TargetError {
    /// Not of the form of a target.
    Syntax(String),
    /// `prologix-serial://PATH` where PATH exists and is not a terminal or character device.
    NotSerial(PathBuf),
}

impl fmt::Display for TargetError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TargetError::Syntax(s) => write!(
                f,
                "{s}: expected prologix://HOST:PORT or prologix-serial:///dev/DEVICE"
            ),
            TargetError::NotSerial(p) => write!(
                f,
                "{} is not a terminal or serial device (prologix-serial:// needs one, e.g. /dev/ttyUSB0); nothing was written to it",
                p.display()
            ),
        }
    }
}

/// Refuses a path that exists and is not a character device (a regular file, a directory, a
/// FIFO); the link checks that the device is a terminal when it opens it.
fn check_serial(path: &std::path::Path) -> Result<(), TargetError> {
    let Ok(meta) = std::fs::metadata(path) else {
        return Ok(()); // missing: opening it names the error
    };
    #[cfg(unix)]
    let serial = std::os::unix::fs::FileTypeExt::is_char_device(&meta.file_type());
    #[cfg(not(unix))]
    let serial = !meta.is_file() && !meta.is_dir();
    if serial {
        Ok(())
    } else {
        Err(TargetError::NotSerial(path.to_path_buf()))
    }
}

impl std::error::Error for TargetError {}

impl FromStr for Target {
    type Err = TargetError;
    fn from_str(s: &str) -> Result<Self, TargetError> {
        let bad = || TargetError::Syntax(s.to_string());
        let link = if let Some(rest) = s.strip_prefix("prologix://") {
            let (host, port) = rest.rsplit_once(':').ok_or_else(bad)?;
            if host.is_empty() || port.parse::<u16>().is_err() {
                return Err(bad());
            }
            Link::Tcp(rest.to_string())
        } else if let Some(path) = s.strip_prefix("prologix-serial://") {
            if !path.starts_with('/') {
                return Err(bad());
            }
            check_serial(path.as_ref())?;
            Link::Serial(PathBuf::from(path))
        } else {
            return Err(bad());
        };
        Ok(Target {
            link,
            rig_io: hal_sim::rig_io::DEFAULT_ADDRESS,
            config: Config::default(),
        })
    }
}

/// Why a hardware run could not start.
#[derive(Debug)]
pub enum HardwareError {
    /// The link could not be opened.
    Connect(std::io::Error),
    /// An address out of range.
    Address,
    /// The rig I/O unit or the recorder did not answer.
    Bus(String),
    /// The firmware refused the campaign.
    Setup(String),
}

impl fmt::Display for HardwareError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            HardwareError::Connect(e) => write!(f, "cannot reach the adapter: {e}"),
            HardwareError::Address => f.write_str("GP-IB address out of range"),
            HardwareError::Bus(e) => write!(f, "the rig I/O unit does not answer: {e}"),
            HardwareError::Setup(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for HardwareError {}
