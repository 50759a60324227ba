//! instantiate/serialize/free cycles of each packaged FMU under valgrind: no byte definitely
//! or indirectly lost, no invalid access. Skips (with a message) when valgrind is missing.

mod common;

use std::process::Command;

fn valgrind_available() -> bool {
    Command::new("valgrind")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

fn leak_check(name: &str, keep_states: bool) {
    if !valgrind_available() {
        eprintln!("valgrind is not installed: leak check of {name} SKIPPED");
        return;
    }
    let fmu = common::packaged(name);
    let mut cmd = Command::new("valgrind");
    cmd.args([
        "--leak-check=full",
        "--errors-for-leak-kinds=definite,indirect",
        "--error-exitcode=99",
        "--quiet",
    ]);
    cmd.arg(env!("CARGO_BIN_EXE_aem-fuzz"))
        .args(["--leak-cycle", "5", "--fmu"])
        .arg(&fmu);
    if keep_states {
        cmd.arg("--keep-states");
    }
    let out = cmd.output().expect("run valgrind");
    assert!(
        out.status.success(),
        "{name} (states {}): valgrind exit {}:\n{}",
        if keep_states {
            "left to fmi2FreeInstance"
        } else {
            "freed"
        },
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn thermal_no_leak() {
    leak_check("ChipSatThermal", false);
}

#[test]
fn power_no_leak() {
    leak_check("ChipSatPower", false);
}

#[test]
fn entry_no_leak() {
    leak_check("ChipSatEntry", false);
}

#[test]
fn dahlquist_no_leak() {
    leak_check("AemDahlquist", false);
}

#[test]
fn states_left_to_free_instance_do_not_leak() {
    for name in [
        "ChipSatThermal",
        "ChipSatPower",
        "ChipSatEntry",
        "AemDahlquist",
    ] {
        leak_check(name, true);
    }
}
