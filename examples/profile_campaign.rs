//! The simulation of a campaign alone, as `cargo bench --bench campaign` times it (no result files,
//! no plots, no trace), for profilers:
//!
//! ```text
//! cargo build --release --example profile_campaign
//! valgrind --tool=callgrind target/release/examples/profile_campaign campaigns/default.toml
//! target/release/examples/profile_campaign campaigns/exp2-rivet-endurance.toml 5
//! ```
//!
//! Arguments: a campaign file and how many times to run it (default 1). Prints the recorded
//! operations and the simulation's steps (firmware polls) a run, the wall time per run and the
//! recorded operations per second.

use contact_station::campaign::CampaignFile;
use contact_station::run::spec_of;
use station_sim::runner::{SimEvent, Simulation};
use std::process::ExitCode;

fn main() -> ExitCode {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: profile_campaign CAMPAIGN.toml [RUNS]");
        return ExitCode::from(2);
    };
    let runs: u32 = match args.next().map(|s| s.parse()) {
        None => 1,
        Some(Ok(n)) if n > 0 => n,
        Some(_) => {
            eprintln!("profile_campaign: RUNS must be a whole number of at least 1");
            return ExitCode::from(2);
        }
    };
    let mut campaign = match CampaignFile::load(std::path::Path::new(&path)) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("profile_campaign: {e}");
            return ExitCode::from(2);
        }
    };
    campaign.trace_ops.clear();
    let start = std::time::Instant::now();
    let (mut recorded, mut steps) = (0u64, 0u64);
    for _ in 0..runs {
        let mut sim = match Simulation::new(spec_of(&campaign)) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("profile_campaign: {e}");
                return ExitCode::FAILURE;
            }
        };
        while let Some(ev) = sim.next_event() {
            if let SimEvent::Operation { .. } = ev {
                recorded += 1;
            }
        }
        steps += sim.steps();
    }
    let wall = start.elapsed().as_secs_f64();
    println!(
        "{} recorded operations and {} steps a run, {:.4} s a run, {:.0} recorded operations/s",
        recorded / u64::from(runs),
        steps / u64::from(runs),
        wall / f64::from(runs),
        recorded as f64 / wall
    );
    ExitCode::SUCCESS
}
