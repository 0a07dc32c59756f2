//! `station`: runs simulated test campaigns of the contact test station and checks campaign files.
use clap::{Parser, Subcommand};
use contact_station::campaign::{Campaign, DEFAULT_CAMPAIGN};
use std::path::PathBuf;
use std::process::ExitCode;

/// Simulated test campaigns of the automatic contact test station (McBride, 1986).
#[derive(Parser)]
#[command(version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Run a campaign (the built-in default campaign when no file is given).
    Run {
        /// The campaign file (TOML, see docs/campaigns.md).
        campaign: Option<PathBuf>,
        /// Output directory [default: out/<campaign name>].
        #[arg(long)]
        out: Option<PathBuf>,
        /// Override the campaign's random seed.
        #[arg(long)]
        seed: Option<u64>,
    },
    /// Validate a campaign file and say exactly what is wrong.
    Check {
        /// The campaign file.
        campaign: PathBuf,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command.unwrap_or(Command::Run {
        campaign: None,
        out: None,
        seed: None,
    }) {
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
            out: _,
            seed,
        } => {
            let c = match &campaign {
                Some(path) => Campaign::load(path),
                None => Campaign::parse(DEFAULT_CAMPAIGN, "<built-in default campaign>"),
            };
            let mut c = match c {
                Ok(c) => c,
                Err(e) => {
                    eprintln!("error: {e}");
                    return ExitCode::from(2);
                }
            };
            if let Some(s) = seed {
                c.seed = s;
            }
            eprintln!("campaign {} ({} operations)", c.name, c.total_operations());
            ExitCode::SUCCESS
        }
    }
}
