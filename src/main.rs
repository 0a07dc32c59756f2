//! `station`: runs simulated test campaigns of the contact test station and checks campaign files.
//!
//! Exit codes: 0 success (a campaign stopped by a fault still wrote its results: see `status` in
//! summary.json), 1 results could not be written, 2 bad command line or campaign file.
use clap::{Parser, Subcommand};
use contact_station::campaign::{Campaign, DEFAULT_CAMPAIGN};
use contact_station::rocker::RockerCommand;
use contact_station::run::{print_summary, run, RunOptions};
use std::path::PathBuf;
use std::process::ExitCode;

/// Simulated test campaigns of the automatic contact test station (after J.W. McBride, 1986).
///
/// With no command, runs the built-in default campaign (Experiment 1, cycle mode 2, rivets, 12 A d.c.).
#[derive(Parser)]
#[command(version, about, long_about, after_help = AFTER_HELP)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

const AFTER_HELP: &str = "\
A run writes into its output directory, as it goes: operations.csv (the firmware's measurement of
every recorded make), truth.csv (the simulator's ground truth for the same rows), cycles.csv
(Experiment 1 cycle means and K, K1, K'), resistance.csv (Experiment 2), faults.csv, trace_<op>.csv,
SVG plots, and summary.json last. Campaign file format: docs/campaigns.md.

Exit codes: 0 the run ended and its results are written (a campaign stopped by a fault included:
see `status` in summary.json); 1 the results could not be written; 2 bad command line or campaign file.";

#[derive(Subcommand)]
enum Command {
    /// Run a campaign and write its results (the built-in default campaign when no file is given).
    Run {
        /// The campaign file (TOML; see docs/campaigns.md).
        campaign: Option<PathBuf>,
        /// Output directory [default: out/NAME, where NAME is the campaign name].
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Override the campaign's random seed.
        #[arg(long, value_name = "N")]
        seed: Option<u64>,
        /// Print one line per recorded operation.
        #[arg(long)]
        table: bool,
        /// No progress bar and no summary on the terminal.
        #[arg(long, short)]
        quiet: bool,
    },
    /// Validate a campaign file and say exactly what is wrong (exit code 2 when it is).
    Check {
        /// The campaign file.
        campaign: PathBuf,
    },
    /// The rocker-switch dynamics model (thesis chapter 4): run switch files, optimise a design.
    Rocker {
        #[command(subcommand)]
        cmd: RockerCommand,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let command = cli.command.unwrap_or(Command::Run {
        campaign: None,
        out: None,
        seed: None,
        table: false,
        quiet: false,
    });
    match command {
        Command::Rocker { cmd } => ExitCode::from(contact_station::rocker::execute(cmd)),
        Command::Check { campaign } => match Campaign::load(&campaign) {
            Ok(c) => {
                println!(
                    "{}: ok ({}, {} operations)",
                    campaign.display(),
                    c.name,
                    c.total_operations()
                );
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("error: {e}");
                ExitCode::from(2)
            }
        },
        Command::Run {
            campaign,
            out,
            seed,
            table,
            quiet,
        } => {
            let loaded = match &campaign {
                Some(path) => Campaign::load(path),
                None => Campaign::parse(DEFAULT_CAMPAIGN, "<built-in default campaign>"),
            };
            let mut c = match loaded {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            if let Some(s) = seed {
                c.seed = s;
            }
            let out = out.unwrap_or_else(|| PathBuf::from("out").join(&c.name));
            if !quiet {
                eprintln!(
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
            };
            match run(&c, &opts) {
                Ok(summary) => {
                    if !quiet {
                        let _ = print_summary(&summary, &out, &mut std::io::stdout());
                    }
                    ExitCode::SUCCESS
                }
                Err(e) => {
                    eprintln!("error: {e}");
                    ExitCode::from(1)
                }
            }
        }
    }
}
