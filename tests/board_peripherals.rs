//! `station run FILE --firmware tcp:HOST:PORT --board-peripherals` against the board glue on the
//! simulated board (`station_board::sim::serve`, at the other end of a loopback socket): only the
//! start, the records and the stop cross the link, and the result files are the native run's,
//! without the truth.

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

const COMPARED: [&str; 4] = [
    "operations.csv",
    "cycles.csv",
    "resistance.csv",
    "faults.csv",
];

fn station(args: &[&str], out: &Path) -> std::process::ExitStatus {
    Command::new(env!("CARGO_BIN_EXE_station"))
        .current_dir(root())
        .args(args)
        .args(["--quiet", "--out"])
        .arg(out)
        .status()
        .unwrap()
}

/// Runs `campaign` natively and on the simulated board with its own peripherals, and compares.
fn same_as_native(campaign: &str) {
    let file = format!("campaigns/{campaign}.toml");
    let dir = std::env::temp_dir().join(format!("board-test-{}-{campaign}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (native, board) = (dir.join("native"), dir.join("board"));
    assert!(station(&["run", &file], &native).success());
    let parsed = contact_station::campaign::CampaignFile::load(&root().join(&file)).unwrap();
    let spec = contact_station::run::spec_of(&parsed);
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let thread = std::thread::spawn(move || {
        let (sock, _) = listener.accept().unwrap();
        sock.set_nodelay(true).unwrap();
        station_board::sim::serve(&spec, sock)
    });
    let target = format!("tcp:127.0.0.1:{port}");
    let st = station(
        &["run", &file, "--firmware", &target, "--board-peripherals"],
        &board,
    );
    assert!(st.success(), "{campaign}: {st}");
    let served = thread.join().unwrap().unwrap();
    assert!(served.outputs_off);
    let end = served.session.unwrap().unwrap();
    assert!(!end.link_lost);
    for f in COMPARED {
        let a = std::fs::read(native.join(f)).unwrap();
        let b = std::fs::read(board.join(f)).unwrap();
        assert!(a == b, "{campaign}: {f} differs from the native run");
    }
    // A real rig has no truth: the board's run writes none.
    let truth = std::fs::read_to_string(board.join("truth.csv")).unwrap_or_default();
    assert!(truth.lines().count() <= 1, "{campaign}: truth.csv has rows");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn experiment_1_on_the_board_with_its_own_peripherals_writes_the_native_results() {
    same_as_native("ci-short");
}

#[test]
fn experiment_2_on_the_board_with_its_own_peripherals_writes_the_native_results() {
    same_as_native("ci-short-exp2");
}

#[test]
fn board_peripherals_without_a_board_link_is_bad_input() {
    let out = std::env::temp_dir().join(format!("board-test-{}-native", std::process::id()));
    let st = station(
        &["run", "campaigns/ci-short.toml", "--board-peripherals"],
        &out,
    );
    assert_eq!(st.code(), Some(2));
}
