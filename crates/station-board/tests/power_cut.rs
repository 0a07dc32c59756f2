//! The campaign position in the board's flash survives a power cut at any step of the run: the
//! board starts again from the old or the new position (never an error), and the resumed
//! campaign runs to its end.

use hal_sim::flash::SimFlash;
use hal_sim::ContactKind;
use station_board::position::{Begin, NvPosition};
use station_board::sim::{run_campaign, QuietHost, SimFrames};
use station_core::campaign::Wake;
use station_core::config::Exp2Config;
use station_core::spec::{CampaignSpec, Experiment, Stops, Supply};
use station_sim::runner::SimSpec;
use station_time::Duration;

/// 2 KiB sectors (a word of 4 bytes), so that a short campaign wraps the log's two sectors.
type Flash = SimFlash<4, 2048>;

fn spec() -> SimSpec {
    let campaign = CampaignSpec {
        experiment: Experiment::Exp2(Exp2Config {
            cycles: 40,
            record_every: 20,
            resistance_every: 20,
            load_on: Duration::from_millis(130),
            cooldown: Duration::from_secs(90),
            max_random_delay: Duration::from_millis(20),
        }),
        stops: Stops::one(0.75),
        force_n: 2.7,
        supply: Supply::ac(200.0, 16.0, 50.0),
        seed: 3,
        limits: Default::default(),
    };
    SimSpec::new("power-cut", campaign, ContactKind::Rivet)
}

fn run(nv: &mut NvPosition<Flash>) -> station_board::sim::SimRun {
    let mut host = QuietHost::default();
    run_campaign(&spec(), SimFrames::default(), Some(nv), &mut host).unwrap()
}

#[test]
fn a_cut_at_any_step_leaves_a_position_the_board_resumes_and_finishes_from() {
    let region = 0..4096;
    // The whole run without a cut: how many flash steps its saves take.
    let mut nv = NvPosition::new(Flash::new(2), region.clone(), 1);
    let whole = run(&mut nv);
    assert_eq!(whole.end.result, Ok(Wake::Finished));
    let steps = nv.flash_mut().steps();
    assert!(whole.end.beat.saves >= 40, "{}", whole.end.beat.saves);
    assert!(nv.flash_mut().erase_counts().iter().all(|&n| n >= 1));
    let mut last_resumed = 0;
    for cut in (1..steps).step_by(53) {
        let mut nv = NvPosition::new(Flash::new(2), region.clone(), 1);
        nv.flash_mut().cut_power_after(cut, 0x55);
        let cut_run = run(&mut nv);
        // Without power the flash refuses every save after the cut; the campaign itself goes on.
        assert!(cut_run.end.beat.save_errors > 0, "cut at {cut}");
        nv.flash_mut().power_up();
        let id = {
            let probe = station_core::machine::exp2_setup(&spec().campaign)
                .unwrap()
                .unwrap();
            station_core::exp2::Exp2::new(probe, station_time::Instant::ZERO)
                .unwrap()
                .campaign_id()
        };
        let (_, begin) = nv
            .begin(id)
            .unwrap_or_else(|e| panic!("cut at {cut}: {e:?}"));
        let done = match begin {
            Begin::Fresh => 0,
            Begin::Resume(pos) => pos.ops_done,
        };
        assert!(done >= last_resumed, "cut at {cut}: went back");
        last_resumed = done;
        // Power up again: the board resumes there and finishes the campaign.
        let resumed = run(&mut nv);
        assert_eq!(resumed.resumed, (done > 0).then_some(done), "cut at {cut}");
        assert_eq!(resumed.end.result, Ok(Wake::Finished), "cut at {cut}");
        assert_eq!(resumed.end.beat.save_errors, 0);
    }
    assert!(last_resumed > 30, "{last_resumed}");
}
