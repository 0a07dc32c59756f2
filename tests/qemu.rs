//! Processor-in-the-loop: the firmware on QEMU's mps2-an386 (ports/qemu-an386) against the
//! simulated rig over the remote HAL link gives byte-identical result files to the native run.
//!
//! Needs `qemu-system-arm` and the image (`cd ports/qemu-an386 && cargo build --release`); without
//! them each test says so and passes (`.ci/run` installs both and runs these).

use std::path::{Path, PathBuf};
use std::process::Command;

const COMPARED: [&str; 6] = [
    "trace_6.csv",
    "operations.csv",
    "truth.csv",
    "cycles.csv",
    "resistance.csv",
    "faults.csv",
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn ready() -> bool {
    let image = std::env::var_os("STATION_QEMU_IMAGE")
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join(contact_station::firmware_target::DEFAULT_IMAGE));
    if !contact_station::firmware_target::qemu_available() {
        eprintln!("SKIPPED: qemu-system-arm is not installed (apt-get install qemu-system-arm)");
        return false;
    }
    if !image.is_file() {
        eprintln!(
            "SKIPPED: no firmware image at {} (cd ports/qemu-an386 && cargo build --release)",
            image.display()
        );
        return false;
    }
    true
}

fn run(campaign: &str, out: &Path, firmware: &str, code: i32) {
    let st = Command::new(env!("CARGO_BIN_EXE_station"))
        .current_dir(root())
        .args(["run", campaign, "--quiet", "--firmware", firmware, "--out"])
        .arg(out)
        .status()
        .unwrap();
    assert_eq!(st.code(), Some(code), "{campaign} --firmware {firmware}");
}

fn same_as_native(campaign: &str) {
    same_file_as_native(campaign, &format!("campaigns/{campaign}.toml"), 0);
}

/// Runs `file` natively and under QEMU (each exiting `code`) and compares the result files.
fn same_file_as_native(name: &str, file: &str, code: i32) {
    if !ready() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("qemu-test-{}-{name}", std::process::id()));
    let (native, qemu) = (dir.join("native"), dir.join("qemu"));
    let _ = std::fs::remove_dir_all(&dir);
    run(file, &native, "native", code);
    run(file, &qemu, "qemu", code);
    let verdict = |d: &Path| -> serde_json::Value {
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("summary.json")).unwrap())
                .unwrap();
        s["verdict"].clone()
    };
    assert_eq!(
        verdict(&native),
        verdict(&qemu),
        "{name}: the verdicts differ"
    );
    let campaign = name;
    for f in COMPARED {
        if f.starts_with("trace_") && !native.join(f).exists() {
            continue;
        }
        let a = std::fs::read(native.join(f)).unwrap();
        let b = std::fs::read(qemu.join(f)).unwrap();
        assert!(a == b, "{campaign}: {f} differs between native and QEMU");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn exp1_under_qemu_is_byte_identical() {
    same_as_native("ci-short");
}

#[test]
fn exp2_under_qemu_is_byte_identical() {
    same_as_native("ci-short-exp2");
}

/// The limits are judged on the board: flags and the end of life come out as in the native run.
#[test]
fn limits_judged_under_qemu_give_the_native_verdict() {
    let text = std::fs::read_to_string(root().join("campaigns/ci-short-exp2.toml")).unwrap()
        + "\n[limits]\narc_energy_j = { max = 0.2 }\n\
           resistance_mohm = { max = 0.1, action = \"stop\", consecutive = 2 }\n";
    let dir = std::env::temp_dir().join(format!("qemu-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("limits.toml");
    std::fs::write(&file, text).unwrap();
    same_file_as_native("limits", file.to_str().unwrap(), 5);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_missing_image_says_how_to_build_it() {
    let out = std::env::temp_dir().join(format!("qemu-test-{}-missing", std::process::id()));
    let o = Command::new(env!("CARGO_BIN_EXE_station"))
        .current_dir(root())
        .args(["run", "campaigns/ci-short.toml", "--quiet"])
        .args(["--firmware", "qemu:/nonexistent/image.elf", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert_ne!(o.status.code(), Some(0));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("missing") && err.contains("cargo build --release")
            || err.contains("qemu-system-arm is not installed"),
        "{err}"
    );
}
