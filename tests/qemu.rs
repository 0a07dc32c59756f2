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
        .unwrap_or_else(|| root().join(contact_station::board::DEFAULT_IMAGE));
    if !contact_station::board::qemu_available() {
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

fn run(campaign: &str, out: &Path, firmware: &str) {
    let st = Command::new(env!("CARGO_BIN_EXE_station"))
        .current_dir(root())
        .args(["run", campaign, "--quiet", "--firmware", firmware, "--out"])
        .arg(out)
        .status()
        .unwrap();
    assert_eq!(st.code(), Some(0), "{campaign} --firmware {firmware}");
}

fn same_as_native(campaign: &str) {
    if !ready() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("qemu-test-{}-{campaign}", std::process::id()));
    let (native, qemu) = (dir.join("native"), dir.join("qemu"));
    let _ = std::fs::remove_dir_all(&dir);
    run(&format!("campaigns/{campaign}.toml"), &native, "native");
    run(&format!("campaigns/{campaign}.toml"), &qemu, "qemu");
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
