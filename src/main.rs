//! `station`: runs simulated test campaigns of the contact test station and checks campaign files.
//!
//! Exit codes: see [`contact_station::exit`] (0 completed, 1 I/O or internal error, 2 bad command line
//! or campaign file, 3 campaign stopped by a fault, 4 output directory in use). Output to a closed
//! terminal or pipe never panics ([`contact_station::console`]).
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};
use contact_station::campaign::{CampaignFile, DEFAULT_CAMPAIGN};
use contact_station::exit::{self, Exit};
use contact_station::rocker::RockerCommand;
use contact_station::run::{print_summary, run, Cadence, RunOptions};
use contact_station::{console, errln, outln};
use std::path::PathBuf;
use std::process::ExitCode;

/// Simulated test campaigns of the automatic contact test station (after J.W. McBride, 1986).
///
/// With no command, runs the built-in default campaign (Experiment 1, cycle mode 2, rivets, 12 A d.c.).
#[derive(Parser)]
#[command(version, about, long_about)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

const AFTER_HELP: &str = "\
A run writes into its output directory, as it goes: operations.csv (the firmware's measurement of
every recorded make), truth.csv (the simulator's ground truth for the same rows), cycles.csv
(Experiment 1 cycle means and K, K1, K'), resistance.csv (Experiment 2), faults.csv, trace_<op>.csv,
SVG plots, and summary.json last. Campaign file format: docs/campaigns.md.

One run at a time per output directory (a second is refused, exit 4). A directory holding an earlier
run's results is refused (exit 2) unless --replace is given, which removes those results first: only
the files its marker (.station-results) lists, unchanged; a file of yours where the run would write
one is never overwritten (exit 2). A missing or empty directory is fine. SIGINT and SIGTERM stop a
run as the operator (results written, exit 3, resumable with --resume).";

#[derive(Subcommand)]
enum Command {
    /// Run a campaign and write its results (the built-in default campaign when no file is given).
    Run {
        /// The campaign file (TOML; see docs/campaigns.md).
        campaign: Option<PathBuf>,
        /// Output directory [default: out/NAME, where NAME is the campaign name].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Override the campaign's random seed (0 to 2^63-1, as in the file).
        #[arg(long, value_name = "N", value_parser = seed_range())]
        seed: Option<u64>,
        /// Print one line per recorded operation.
        #[arg(long)]
        table: bool,
        /// No progress bar and no summary on the terminal.
        #[arg(long, short)]
        quiet: bool,
        /// Remove an earlier run's results from the output directory first (only the files a run
        /// writes; other files stay). Without it such a directory is refused.
        #[arg(long)]
        replace: bool,
        /// Run in real time on hardware through a Prologix-compatible adapter instead of the
        /// simulation: prologix://HOST:PORT (GPIB-ETHERNET, or `station gateway`) or
        /// prologix-serial:///dev/ttyUSB0 (GPIB-USB, AR488). The DL1080 at GPIB::5, the rig I/O
        /// unit at GPIB::9 (docs/gateway.md).
        #[arg(long, value_name = "URL")]
        hardware: Option<contact_station::hardware::Target>,
        /// Continue the interrupted run in DIR from its last checkpoint: the CSVs are cut back to
        /// the checkpoint and the run ends with the files an uninterrupted run writes, byte for
        /// byte (summary.json but its wall-clock fields). Without a campaign file the directory's
        /// own campaign runs; with one (and --seed) it must be the same. A run killed before its
        /// first checkpoint starts again from scratch. See docs/resume.md.
        #[arg(long, value_name = "DIR", conflicts_with_all = ["out", "replace", "hardware"])]
        resume: Option<PathBuf>,
        /// Write a checkpoint every N operations (and at least every --checkpoint-secs), at an
        /// operation boundary; 0: no checkpoints (such a run cannot be resumed).
        #[arg(long, value_name = "N", default_value_t = 100_000)]
        checkpoint_every: u64,
        /// Write a checkpoint at least every S seconds of wall time (at the next operation boundary).
        #[arg(long, value_name = "S", default_value_t = 5.0)]
        checkpoint_secs: f64,
        /// Where the firmware runs: native (in process, the default), qemu (QEMU's mps2-an386
        /// Cortex-M4F with the image of ports/qemu-an386; qemu:IMAGE for another), tcp:HOST:PORT
        /// or serial:DEVICE (a real board, e.g. serial:/dev/ttyACM0). The board's peripherals
        /// are served from the simulation in virtual time: the results are the native run's
        /// (docs/porting.md, docs/link.md).
        #[arg(
            long,
            value_name = "TARGET",
            default_value = "native",
            conflicts_with = "hardware"
        )]
        firmware: contact_station::firmware_target::FirmwareTarget,
        /// With --firmware serial:DEVICE or tcp:HOST:PORT: the board drives the real rig with
        /// its own pins, load cell, GP-IB and clock (ports/nucleo-f446re); only the campaign's
        /// start, the records and the operator stop cross the link. Writes the same result files,
        /// without the rig's truth (docs/boards/nucleo-f446re.md).
        #[arg(long)]
        board_peripherals: bool,
        /// Serve a live view of the run to the browser on ADDR [default: 127.0.0.1:0, loopback on
        /// a free port]; prints `live view: URL` (with the run's token) on stderr. The page's
        /// Stop button is the operator stop, as SIGINT. Give FILE before it, or write
        /// --serve=ADDR. See docs/live.md.
        #[arg(
            long,
            value_name = "ADDR",
            num_args = 0..=1,
            default_missing_value = contact_station::live::DEFAULT_ADDR
        )]
        serve: Option<std::net::SocketAddr>,
        /// Let --serve listen on an address that is not loopback (the view is then open to the
        /// network: whoever has its URL can stop the run).
        #[arg(long, requires = "serve")]
        serve_public: bool,
    },
    /// Serve the live view of a run's directory: a finished run, or one another process is
    /// still writing (docs/live.md). Prints `live view: URL` on stderr; runs until stopped
    /// (SIGINT, exit 0).
    Serve(ServeArgs),
    /// Run a sweep: a grid of campaigns from one file, in parallel, with the thesis' analysis.
    ///
    /// A sweep file is a campaign file with a sweep table (TOML `[sweep]`) of lists (contacts, stop_mm, force_n,
    /// current_a, mode); each combination is a campaign of its own, seeded from the base seed and
    /// its grid position, so the results are the same for any number of threads. Writes each
    /// campaign into OUT/INDEX-SETTINGS/ and, for the sweep, sweep.csv, sweep-summary.json
    /// (per current the fitted T'e = max(0, T'm - c) with its bootstrap error, the eq. 2.26
    /// energy check), subsequent_bounce.svg and bounce_vs_stop.svg (docs/campaigns.md, "Sweeps").
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    Sweep {
        #[command(subcommand)]
        merge: Option<SweepCommand>,
        /// The sweep file (TOML).
        #[arg(required = true)]
        file: Option<PathBuf>,
        /// Output directory [default: out/NAME, where NAME is the base campaign's name].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Worker threads [default: one per core].
        #[arg(long, short, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=256))]
        jobs: Option<u16>,
        /// No progress bar and no summary on the terminal.
        #[arg(long, short)]
        quiet: bool,
        /// Remove an earlier sweep's results from the output directory first.
        #[arg(long)]
        replace: bool,
        /// Run only the K-th of N interleaved parts of the grid (points i with i % N = K - 1)
        /// into --out: the campaigns' directories and the part's manifest sweep-part.json, for
        /// `station sweep merge` (a Slurm array job, a Kubernetes Indexed Job: docs/campaigns.md).
        #[arg(long, value_name = "K/N", requires = "out")]
        shard: Option<contact_station::sweep::Shard>,
    },
    /// Validate a campaign file and say exactly what is wrong (exit code 2 when it is).
    Check {
        /// The campaign file.
        campaign: PathBuf,
    },
    /// Serve a Prologix GPIB-ETHERNET compatible gateway in front of the simulated bench.
    ///
    /// The bench is the calibrated rig with the DL1080 (GPIB::5) and the rig I/O unit (GPIB::9) on a
    /// simulated GP-IB bus, running with the wall clock. PyVISA opens it as
    /// PRLGX-TCPIP::127.0.0.1::1234::INTFC, then GPIB::5::INSTR and GPIB::9::INSTR. The rig's
    /// contacts, stop, force, supply and seed come from the campaign file (the built-in default
    /// campaign without one). Prints `listening on ADDR:PORT` when ready; runs until killed.
    /// Commands, the rig I/O unit and the limits: docs/gateway.md.
    Gateway(GatewayArgs),
    /// Every thesis figure of docs/model.md's table over independent seeds, with its result.
    #[command(
        name = "model-report",
        long_about = contact_station::model_report::command::LONG_ABOUT
    )]
    ModelReport(contact_station::model_report::command::ModelReportArgs),
    /// The rocker-switch dynamics model (thesis chapter 4): run switch files, optimise a design.
    Rocker {
        #[command(subcommand)]
        cmd: RockerCommand,
    },
}

/// `station sweep merge`.
#[derive(Subcommand)]
enum SweepCommand {
    /// Join the parts of a sharded sweep (`station sweep FILE --shard K/N`) into the files of a
    /// single run of it, byte for byte (sweep-summary.json's wall_time_s is the longest part's).
    ///
    /// A directory that is no finished part, a part of another sweep, a duplicated part and a
    /// missing one are refused, naming them (exit 2).
    Merge {
        /// The parts' output directories, all N of them, in any order.
        #[arg(required = true, value_name = "DIR")]
        parts: Vec<PathBuf>,
        /// Output directory of the merged sweep.
        #[arg(long, value_name = "DIR", required = true)]
        out: PathBuf,
        /// No summary on the terminal.
        #[arg(long, short)]
        quiet: bool,
        /// Remove an earlier sweep's results from the output directory first.
        #[arg(long)]
        replace: bool,
    },
}

/// The range of `--seed`, the campaign file's `seed` (0 to 2^63-1), for every command that takes it.
fn seed_range() -> clap::builder::RangedU64ValueParser<u64> {
    clap::value_parser!(u64).range(0..=i64::MAX as u64)
}

/// `station serve` options.
#[derive(clap::Args)]
struct ServeArgs {
    /// The run's output directory.
    dir: PathBuf,
    /// TCP port (0: any free port).
    #[arg(long, default_value_t = 0)]
    port: u16,
    /// Address to listen on (one that is not loopback needs --public).
    #[arg(long, default_value = "127.0.0.1")]
    bind: std::net::IpAddr,
    /// Allow --bind to open the view to the network.
    #[arg(long)]
    public: bool,
}

/// `station gateway` options.
#[derive(clap::Args)]
struct GatewayArgs {
    /// Campaign file whose rig settings and seed the bench uses.
    campaign: Option<PathBuf>,
    /// TCP port (0: any free port, printed when ready).
    #[arg(long, default_value_t = contact_station::gateway::DEFAULT_PORT)]
    port: u16,
    /// Address to listen on (another than 127.0.0.1 exposes the bench to the network).
    #[arg(long, default_value = "127.0.0.1")]
    bind: std::net::IpAddr,
    /// Override the campaign's seed (0 to 2^63-1, as in the file).
    #[arg(long, value_name = "N", value_parser = seed_range())]
    seed: Option<u64>,
    /// GP-IB address of the DL1080 (1-30).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u8).range(1..=30))]
    recorder_address: u8,
    /// GP-IB address of the rig I/O unit (1-30).
    #[arg(long, default_value_t = 9, value_parser = clap::value_parser!(u8).range(1..=30))]
    rig_io_address: u8,
    /// Connections served at once (1-64).
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u16).range(1..=64))]
    max_clients: u16,
    /// Close a connection silent for this many seconds (1-86400).
    #[arg(long, default_value_t = 300, value_parser = clap::value_parser!(u64).range(1..=86400))]
    idle_timeout: u64,
    /// Log connections to standard error.
    #[arg(long, short)]
    verbose: bool,
}

fn main() -> ExitCode {
    let help = format!("{AFTER_HELP}\n\n{}", exit::HELP);
    let matches = Cli::command()
        .after_help(help)
        .mut_subcommand("run", |c| c.after_help(exit::HELP))
        .mut_subcommand("check", |c| c.after_help(exit::HELP))
        .mut_subcommand("sweep", |c| c.after_help(exit::HELP))
        .try_get_matches();
    let cli = match matches.and_then(|m| Cli::from_arg_matches(&m)) {
        Ok(cli) => cli,
        Err(e) => return command_line_end(&e).into(),
    };
    let command = cli.command.unwrap_or(Command::Run {
        campaign: None,
        out: None,
        seed: None,
        table: false,
        quiet: false,
        replace: false,
        hardware: None,
        resume: None,
        checkpoint_every: 100_000,
        checkpoint_secs: 5.0,
        firmware: contact_station::firmware_target::FirmwareTarget::Native,
        board_peripherals: false,
        serve: None,
        serve_public: false,
    });
    let outcome = match std::panic::catch_unwind(|| dispatch(command)) {
        Ok(e) => e,
        Err(_) => {
            errln!("error: internal error (a bug in station; the message above says where)");
            Exit::Io
        }
    };
    let outcome = match console::stdout_failure() {
        Some(e) => {
            errln!("error: writing to standard output: {e}");
            outcome.worst(Exit::Io)
        }
        None => outcome,
    };
    outcome.into()
}

/// How a command line that does not run a command ends: `--help` and `--version` print onto
/// standard output (a full one is exit 1, a closed one is the reader's choice), a bad command
/// line prints its error onto standard error, its control characters escaped (exit 2).
fn command_line_end(e: &clap::Error) -> Exit {
    if e.use_stderr() {
        errln!("{}", e.render().to_string().trim_end());
        return if e.exit_code() == 0 {
            Exit::Completed
        } else {
            Exit::BadInput
        };
    }
    match e.print() {
        Err(err) if err.kind() != std::io::ErrorKind::BrokenPipe => {
            errln!("error: writing to standard output: {err}");
            Exit::Io
        }
        _ => Exit::Completed,
    }
}

fn dispatch(command: Command) -> Exit {
    match command {
        Command::Rocker { cmd } => rocker(cmd),
        Command::ModelReport(args) => {
            contact_station::model_report::command::model_report_command(&args)
        }
        Command::Check { campaign } => check(campaign),
        Command::Sweep {
            merge,
            file,
            out,
            jobs,
            quiet,
            replace,
            shard,
        } => sweep(merge, (file, out, jobs, shard), quiet, replace),
        Command::Gateway(args) => gateway(args),
        Command::Serve(args) => serve_command(args),
        Command::Run {
            campaign,
            out,
            seed,
            table,
            quiet,
            replace,
            hardware,
            resume,
            checkpoint_every,
            checkpoint_secs,
            firmware,
            board_peripherals,
            serve,
            serve_public,
        } => {
            let given = cadence(checkpoint_every, checkpoint_secs)
                .and_then(|c| Ok((c, firmware_of(firmware, board_peripherals)?)));
            let (checkpoints, firmware) = match given {
                Ok(c) => c,
                Err(e) => {
                    errln!("error: {e}");
                    return Exit::BadInput;
                }
            };
            let how = How {
                table,
                quiet,
                replace,
                hardware,
                checkpoints,
                firmware,
                serve: serve.map(|a| (a, serve_public)),
            };
            // SIGINT and SIGTERM stop the run as the operator stop does (results written, exit 3).
            if let Err(e) = contact_station::stop::install() {
                errln!("warning: stop signals end the run at once: {e}");
            }
            match resume {
                Some(dir) => resume_command(campaign, dir, seed, how),
                None => run_command(campaign, out, seed, how),
            }
        }
    }
}

/// `station sweep FILE` (its whole grid or, with `--shard`, one part) or `station sweep merge`.
fn sweep(
    merge: Option<SweepCommand>,
    (file, out, jobs, shard): (
        Option<PathBuf>,
        Option<PathBuf>,
        Option<u16>,
        Option<contact_station::sweep::Shard>,
    ),
    quiet: bool,
    replace: bool,
) -> Exit {
    use contact_station::sweep::command::{merge_command, sweep_command, SweepArgs};
    match merge {
        Some(SweepCommand::Merge {
            parts,
            out,
            quiet,
            replace,
        }) => merge_command(&parts, out, quiet, replace),
        None => sweep_command(SweepArgs {
            file: file.unwrap_or_default(),
            out,
            jobs: jobs.map(usize::from),
            quiet,
            replace,
            shard,
        }),
    }
}

/// `station rocker`, its status mapped to the CLI's exit codes.
fn rocker(cmd: RockerCommand) -> Exit {
    match contact_station::rocker::execute(cmd) {
        0 => Exit::Completed,
        2 => Exit::BadInput,
        4 => Exit::Busy,
        _ => Exit::Io,
    }
}

fn check(campaign: PathBuf) -> Exit {
    match CampaignFile::load(&campaign) {
        Ok(c) => {
            outln!(
                "{}: ok ({}, {} operations)",
                campaign.display(),
                c.name,
                c.total_operations()
            );
            if let Ok(plan) = c.description().plan() {
                let exp2 = c.experiment() == contact_station::campaign::ExperimentKind::Exp2;
                outln!("{}", contact_station::run::describe_plan(&plan, exp2));
            }
            if let Some(limits) = contact_station::campaign::describe_limits(&c.limits) {
                outln!("{limits}");
            }
            Exit::Completed
        }
        Err(e) => {
            errln!("error: {e}");
            Exit::BadInput
        }
    }
}

fn gateway(a: GatewayArgs) -> Exit {
    use contact_station::gateway::{Gateway, GatewayConfig, ServerLimits};
    let loaded = match &a.campaign {
        Some(path) => CampaignFile::load(path),
        None => CampaignFile::parse(DEFAULT_CAMPAIGN, "<built-in default campaign>"),
    };
    let c = match loaded {
        Ok(c) => c,
        Err(e) => {
            errln!("error: {e}");
            return Exit::BadInput;
        }
    };
    let spec = contact_station::run::spec_of(&c);
    let (Some(recorder), Some(rig_io)) = (
        gpib::Address::new(a.recorder_address),
        gpib::Address::new(a.rig_io_address),
    ) else {
        return Exit::BadInput;
    };
    let config = GatewayConfig {
        listen: std::net::SocketAddr::new(a.bind, a.port),
        limits: ServerLimits {
            max_clients: usize::from(a.max_clients),
            idle_timeout: std::time::Duration::from_secs(a.idle_timeout),
            ..ServerLimits::default()
        },
        rig: spec.rig(),
        seed: a.seed.unwrap_or(spec.campaign.seed),
        recorder,
        rig_io,
        verbose: a.verbose,
    };
    match Gateway::start(config) {
        Ok(gw) => {
            outln!("listening on {}", gw.local_addr());
            // The line is how a caller learns the bench is ready: a gateway that cannot print
            // it ends at once (a closed standard output is the reader's choice and serves on).
            if let Some(e) = console::stdout_failure() {
                errln!("error: writing to standard output: {e}");
                return Exit::Io;
            }
            errln!(
                "gateway: DL1080 at GPIB::{}, rig I/O unit at GPIB::{}; rig of {} (seed {})",
                a.recorder_address,
                a.rig_io_address,
                c.name,
                a.seed.unwrap_or(spec.campaign.seed)
            );
            gw.join();
            Exit::Completed
        }
        Err(contact_station::gateway::GatewayError::Io(e)) => {
            errln!("error: cannot serve on {}:{}: {e}", a.bind, a.port);
            Exit::Io
        }
        Err(e) => {
            errln!("error: {e}");
            Exit::BadInput
        }
    }
}

/// How to run, from the command line.
struct How {
    table: bool,
    quiet: bool,
    replace: bool,
    hardware: Option<contact_station::hardware::Target>,
    checkpoints: Option<Cadence>,
    firmware: contact_station::firmware_target::FirmwareTarget,
    /// `--serve ADDR` and `--serve-public`.
    serve: Option<(std::net::SocketAddr, bool)>,
}

/// `--firmware` with `--board-peripherals` when given (only a board's link has them).
fn firmware_of(
    firmware: contact_station::firmware_target::FirmwareTarget,
    board_peripherals: bool,
) -> Result<contact_station::firmware_target::FirmwareTarget, String> {
    if board_peripherals {
        firmware.with_board_peripherals()
    } else {
        Ok(firmware)
    }
}

/// The checkpoint cadence of `--checkpoint-every` and `--checkpoint-secs`.
fn cadence(every_ops: u64, secs: f64) -> Result<Option<Cadence>, String> {
    if !(secs.is_finite() && (0.0..=1e6).contains(&secs)) {
        return Err(format!(
            "--checkpoint-secs {} is out of range (allowed 0 to 1000000)",
            contact_station::show::num(secs)
        ));
    }
    Ok((every_ops > 0).then(|| Cadence {
        every_ops,
        every: std::time::Duration::from_secs_f64(secs),
    }))
}

/// The campaign of the command line (the built-in default without a file), `--seed` applied.
fn load_campaign(campaign: Option<&PathBuf>, seed: Option<u64>) -> Result<CampaignFile, Exit> {
    let loaded = match campaign {
        Some(path) => CampaignFile::load(path),
        None => CampaignFile::parse(DEFAULT_CAMPAIGN, "<built-in default campaign>"),
    };
    let mut c = loaded.map_err(|e| {
        errln!("error: {e}");
        Exit::BadInput
    })?;
    if let Some(s) = seed {
        c.seed = s;
    }
    Ok(c)
}

fn resume_command(campaign: Option<PathBuf>, dir: PathBuf, seed: Option<u64>, how: How) -> Exit {
    let given = match campaign {
        None if seed.is_some() => {
            errln!("error: --seed with --resume needs the campaign file");
            return Exit::BadInput;
        }
        None => None,
        Some(p) => match load_campaign(Some(&p), seed) {
            Ok(c) => Some(c),
            Err(e) => return e,
        },
    };
    if !how.quiet {
        errln!("resuming the run in {}", dir.display());
    }
    let opts = RunOptions {
        out: dir.clone(),
        progress: !how.quiet,
        table: how.table,
        replace: false,
        hardware: None,
        checkpoints: how.checkpoints,
        firmware: how.firmware.clone(),
    };
    let live = match how.serve.and_then(|(addr, public)| {
        let c = contact_station::resume::campaign_to_resume(&dir, given.as_ref())?;
        Some(contact_station::live::start_for_run(addr, public, &c, &dir))
    }) {
        Some(Ok(l)) => Some(l),
        Some(Err(e)) => return e,
        None => None,
    };
    let resumed = match live {
        Some((live, mut feed)) => {
            let r =
                contact_station::resume::resume_dir_observed(&dir, given, &opts, Some(&mut feed));
            drop(feed);
            if r.is_ok() {
                live.finish();
            }
            r
        }
        None => contact_station::resume::resume_dir(&dir, given, &opts),
    };
    match resumed {
        Ok((_, summary)) => {
            if !how.quiet {
                let _ = print_summary(&summary, &dir, &mut console::Stdout);
            }
            Exit::from(&summary)
        }
        Err(e) => {
            errln!("error: {e}");
            Exit::from(&e)
        }
    }
}

fn run_command(
    campaign: Option<PathBuf>,
    out: Option<PathBuf>,
    seed: Option<u64>,
    how: How,
) -> Exit {
    let c = match load_campaign(campaign.as_ref(), seed) {
        Ok(c) => c,
        Err(e) => return e,
    };
    let How {
        table,
        quiet,
        replace,
        hardware,
        checkpoints,
        firmware,
        serve,
    } = how;
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(&c.name));
    if !quiet {
        errln!(
            "running {} ({} operations, seed {}) into {}",
            c.name,
            c.total_operations(),
            c.seed,
            out.display()
        );
    }
    let opts = RunOptions {
        out: out.clone(),
        progress: !quiet,
        table,
        replace,
        hardware,
        checkpoints,
        firmware,
    };
    let live = match serve
        .map(|(addr, public)| contact_station::live::start_for_run(addr, public, &c, &out))
    {
        Some(Ok(l)) => Some(l),
        Some(Err(e)) => return e,
        None => None,
    };
    let ran = match live {
        Some((live, mut feed)) => {
            let ran = contact_station::run::run_observed(&c, &opts, Some(&mut feed));
            drop(feed);
            live.finish();
            ran
        }
        None => run(&c, &opts),
    };
    match ran {
        Ok(summary) => {
            if !quiet {
                // Never fails: a closed standard output is handled by `console`.
                let _ = print_summary(&summary, &out, &mut console::Stdout);
            }
            Exit::from(&summary)
        }
        Err(e) => {
            errln!("error: {e}");
            Exit::from(&e)
        }
    }
}

fn serve_command(a: ServeArgs) -> Exit {
    let addr = std::net::SocketAddr::new(a.bind, a.port);
    contact_station::live::serve_dir_command(&a.dir, addr, a.public)
}
