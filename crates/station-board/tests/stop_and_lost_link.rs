//! The operator's stop from the host, and a host that vanishes, both end the board's campaign
//! with every output off (the simulated board at the other end of a socket pair).

use station_board::host::{BoardHost, FromBoard};
use station_board::link::LinkError;
use station_board::sim::serve;
use station_core::campaign::Wake;
use station_core::config::Exp1Config;
use station_core::fault::Fault;
use station_core::spec::{CampaignSpec, Experiment, Stops, Supply};
use station_link::msg::Start;
use station_sim::runner::SimSpec;
use station_time::Duration;
use std::os::unix::net::UnixStream;

fn spec() -> SimSpec {
    let campaign = CampaignSpec {
        experiment: Experiment::Exp1(Exp1Config {
            cycles: 2,
            mechanical_per_cycle: 5,
            electrical_per_cycle: 5,
            additional_ops: 0,
            load_on: Duration::from_millis(130),
            cooldown: Duration::from_secs(90),
        }),
        stops: Stops::one(0.75),
        force_n: 2.7,
        supply: Supply::dc(120.0, 12.0),
        seed: 5,
        limits: Default::default(),
    };
    SimSpec::new("stop", campaign, hal_sim::ContactKind::Rivet)
}

fn start() -> Start {
    Start {
        spec: spec().campaign.with_capacity().unwrap(),
        measure: false,
    }
}

#[test]
fn the_hosts_stop_ends_the_campaign_with_the_outputs_off() {
    let (board_end, host_end) = UnixStream::pair().unwrap();
    let board = std::thread::spawn(move || serve(&spec(), board_end));
    let mut host = BoardHost::connect(host_end, &start()).unwrap();
    assert_eq!(host.board, "simulated board");
    let mut records = 0;
    let ended = loop {
        match host.receive().unwrap() {
            FromBoard::Record(_) => {
                records += 1;
                if records == 3 {
                    host.stop();
                }
            }
            FromBoard::Beat(_) => {}
            FromBoard::Ended(b) => break b,
        }
    };
    let served = board.join().unwrap().unwrap();
    assert!(served.outputs_off);
    let end = served.session.unwrap().unwrap();
    assert_eq!(end.result, Err(Fault::OperatorStop));
    assert_eq!(
        ended.report.fault.map(Fault::from),
        Some(Fault::OperatorStop)
    );
    // The stop came with the third record's answer; the campaign ended well before its 20.
    assert!(ended.report.ops_done < 10, "{}", ended.report.ops_done);
}

#[test]
fn a_vanished_host_stops_the_campaign_with_the_outputs_off() {
    let (board_end, host_end) = UnixStream::pair().unwrap();
    let board = std::thread::spawn(move || serve(&spec(), board_end));
    let mut host = BoardHost::connect(host_end, &start()).unwrap();
    let mut records = 0;
    while records < 2 {
        if let FromBoard::Record(_) = host.receive().unwrap() {
            records += 1;
        }
    }
    drop(host);
    let served = board.join().unwrap().unwrap();
    assert!(served.outputs_off);
    // The next record found no host: the sink failed, the firmware stopped, and the end could
    // not be reported.
    assert_eq!(served.session.unwrap_err(), LinkError::Io);
}

#[test]
fn a_finished_campaign_over_the_link_reports_its_end() {
    let (board_end, host_end) = UnixStream::pair().unwrap();
    let board = std::thread::spawn(move || serve(&spec(), board_end));
    let mut host = BoardHost::connect(host_end, &start()).unwrap();
    let ended = loop {
        if let FromBoard::Ended(b) = host.receive().unwrap() {
            break b;
        }
    };
    let served = board.join().unwrap().unwrap();
    assert!(served.outputs_off);
    assert_eq!(served.session.unwrap().unwrap().result, Ok(Wake::Finished));
    assert_eq!(ended.report.ops_done, 20);
    assert_eq!(host.resumed, None);
}
