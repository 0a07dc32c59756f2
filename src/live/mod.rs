//! The live view: a page in the browser that shows a campaign as it runs (`station run FILE
//! --serve [ADDR]`) or a run's directory, finished or still being written (`station serve DIR`).
//!
//! ```no_run
//! use contact_station::live::{Access, Live};
//! # let campaign = contact_station::campaign::CampaignFile::parse(
//! #     contact_station::campaign::DEFAULT_CAMPAIGN, "default").unwrap();
//! let access = Access::check("127.0.0.1:0".parse().unwrap(), false).unwrap();
//! let (live, mut feed) = Live::for_run(access, &campaign, "out/demo".as_ref()).unwrap();
//! eprintln!("live view: {}", live.url());
//! let opts = contact_station::run::RunOptions {
//!     out: "out/demo".into(), progress: false, table: false, replace: false, hardware: None,
//!     checkpoints: None, firmware: contact_station::firmware_target::FirmwareTarget::Native,
//! };
//! let summary = contact_station::run::run_observed(&campaign, &opts, Some(&mut feed));
//! live.finish();
//! ```
//!
//! How it is built (docs/live.md):
//! - The run loop hands each event to a [`LiveFeed`] ([`crate::run::Observer`]), which turns it
//!   into a small [`Update`] and offers it to a bounded channel with `try_send`: when the channel
//!   is full the update is dropped and counted, so the run never waits for the view. Progress is
//!   offered at most every 100 ms. At most every [`TRACE_EVERY`] the view asks the run for the
//!   next recorded make's trace, which the run reads back for the view alone (its files are those
//!   of a run nobody watches).
//! - One pump thread (`hub`) drains the channel every 20 ms, never waiting on it, into the view's
//!   state ([`state::LiveState`]) and, while a page is open, renders it as one JSON snapshot at
//!   most every 250 ms (and every second while the run goes, for the clocks); every client is sent
//!   that same rendered text.
//! - The HTTP server (`http`) takes at most [`MAX_CLIENTS`] connections at once, one thread each,
//!   with read and write timeouts, so a slow or vanished client only ever holds its own thread.
//!   Routes: `/` (the page, its script and style embedded in the binary), `/events` (server-sent
//!   events: a `snapshot` event whenever the state changes), `/state` (the snapshot once),
//!   `/files/NAME` (the run's own result files, by name from a fixed list), `POST /stop`.
//! - `station serve DIR` feeds the same state from the directory's files (`dir`), tailing them
//!   while another process writes them, until `summary.json` says the run has ended; the run's
//!   status file ([`crate::run::status`]) gives its clocks.
//!
//! # Contract
//! - [`Access::check`] refuses an address that is not loopback unless `public` is set.
//! - Every request needs the token (`?token=` or the `X-Station-Token` header); without it the
//!   answer is 401, with a wrong one 403, before anything else is looked at.
//! - `POST /stop` presses the same stop as SIGINT ([`crate::stop::request`]): the run ends as an
//!   operator stop at its next operation boundary, results written, exit 3.
//! - Only the page and the result files a run of the campaign writes ([`crate::run::files_of`],
//!   the checkpoint aside) are served; any other path is 404.

mod cli;
mod dir;
mod feed;
mod http;
mod hub;
mod page;
pub mod state;

pub use cli::{serve_dir_command, start_for_run};
pub use dir::{serve_dir, POLL_EVERY};
pub use feed::{LiveFeed, Update, CHANNEL_CAPACITY, PROGRESS_EVERY, TRACE_POINTS};
pub use hub::{Hub, CLOCK_EVERY, DRAIN_EVERY, RENDER_EVERY, TRACE_EVERY};

use crate::campaign::CampaignFile;
use std::fmt;
use std::net::SocketAddr;
use std::path::Path;
use std::sync::Arc;

/// Connections served at once; one more is answered 503 and closed.
pub const MAX_CLIENTS: usize = 16;

/// The default address of `--serve` given without one: loopback, a free port.
pub const DEFAULT_ADDR: &str = "127.0.0.1:0";

/// The header that may carry the token instead of the query.
pub const TOKEN_HEADER: &str = "X-Station-Token";

/// Where the live view listens, checked ([`Access::check`]).
#[derive(Clone, Copy, Debug)]
pub struct Access {
    addr: SocketAddr,
    public: bool,
}

/// Why the live view cannot start.
#[derive(Debug)]
pub enum LiveError {
    /// The address is not loopback and serving beyond this machine was not asked for.
    NotLoopback(SocketAddr),
    /// The operating system's random source failed.
    Token(getrandom::Error),
    /// Binding the address failed.
    Bind(SocketAddr, std::io::Error),
    /// The directory to serve has no run in it (`station serve`).
    NoRun(String),
}

impl fmt::Display for LiveError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LiveError::NotLoopback(a) => write!(
                f,
                "the live view's address {a} is not loopback: it would be open to the network; \
                 add --serve-public to serve it there anyway"
            ),
            LiveError::Token(e) => write!(f, "the live view's token: {e}"),
            LiveError::Bind(a, e) => write!(f, "cannot serve the live view on {a}: {e}"),
            LiveError::NoRun(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for LiveError {}

impl Access {
    /// `addr`, allowed when it is loopback or `public` is set.
    pub fn check(addr: SocketAddr, public: bool) -> Result<Access, LiveError> {
        if !addr.ip().is_loopback() && !public {
            return Err(LiveError::NotLoopback(addr));
        }
        Ok(Access { addr, public })
    }

    /// The warning to print when the view is open beyond this machine.
    pub fn warning(&self) -> Option<String> {
        (!self.addr.ip().is_loopback()).then(|| {
            format!(
                "warning: the live view listens on {}, beyond this machine: whoever has its URL \
                 (with the token) can watch the run and stop it",
                self.addr
            )
        })
    }

    /// Whether serving beyond loopback was asked for.
    pub fn public(&self) -> bool {
        self.public
    }
}

/// A running live view: its server and pump threads.
pub struct Live {
    hub: Arc<Hub>,
    url: String,
}

impl Live {
    /// Starts the view of a run of `campaign` writing into `out`, and the feed its run hands
    /// events to.
    pub fn for_run(
        access: Access,
        campaign: &CampaignFile,
        out: &Path,
    ) -> Result<(Live, LiveFeed), LiveError> {
        let (hub, rx) = Hub::new(campaign, out, true);
        let feed =
            LiveFeed::new(hub.feed_sender(), hub.dropped()).wanting_traces(hub.trace_wanted());
        let live = Live::start(access, hub, rx)?;
        Ok((live, feed))
    }

    fn start(
        access: Access,
        hub: Arc<Hub>,
        rx: Option<std::sync::mpsc::Receiver<Update>>,
    ) -> Result<Live, LiveError> {
        let token = new_token().map_err(LiveError::Token)?;
        let listener = std::net::TcpListener::bind(access.addr)
            .map_err(|e| LiveError::Bind(access.addr, e))?;
        let local = listener
            .local_addr()
            .map_err(|e| LiveError::Bind(access.addr, e))?;
        if let Some(rx) = rx {
            hub.pump(rx);
        }
        http::serve(listener, Arc::clone(&hub), token.clone());
        Ok(Live {
            hub,
            url: format!("http://{}/?token={token}", url_host(local)),
        })
    }

    /// The page's URL, token included.
    pub fn url(&self) -> &str {
        &self.url
    }

    /// The shared state (for `station serve`).
    pub fn hub(&self) -> &Arc<Hub> {
        &self.hub
    }

    /// After the run: lets each client connected get the last snapshot (at most 2 s), then
    /// returns; the server threads end with the process.
    pub fn finish(&self) {
        self.hub.linger(std::time::Duration::from_secs(2));
    }
}

/// `addr` as a URL's host and port (an IPv6 address in brackets; the unspecified address as
/// this machine's loopback, which is where a browser here reaches it).
fn url_host(addr: SocketAddr) -> String {
    match addr {
        SocketAddr::V4(a) if a.ip().is_unspecified() => format!("127.0.0.1:{}", a.port()),
        SocketAddr::V6(a) if a.ip().is_unspecified() => format!("[::1]:{}", a.port()),
        a => a.to_string(),
    }
}

/// A new random token: 16 bytes from the operating system, in hex.
fn new_token() -> Result<String, getrandom::Error> {
    let mut bytes = [0u8; 16];
    getrandom::fill(&mut bytes)?;
    Ok(bytes.iter().map(|b| format!("{b:02x}")).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_loopback_is_served_without_the_public_flag() {
        let lo: SocketAddr = "127.0.0.1:0".parse().unwrap();
        let any: SocketAddr = "0.0.0.0:8080".parse().unwrap();
        assert!(Access::check(lo, false).unwrap().warning().is_none());
        assert!(matches!(
            Access::check(any, false),
            Err(LiveError::NotLoopback(_))
        ));
        assert!(Access::check(any, true).unwrap().warning().is_some());
        assert!(Access::check("[::1]:0".parse().unwrap(), false).is_ok());
    }

    #[test]
    fn tokens_are_long_and_differ() {
        let (a, b) = (new_token().unwrap(), new_token().unwrap());
        assert_eq!(a.len(), 32);
        assert_ne!(a, b);
    }
}
