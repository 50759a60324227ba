//! `aem cosim` and `aem mission` as a user sees them: the outcome in summary.json and the exit
//! code (`--allow-incomplete`), parameters refused before the run with the exact message,
//! errors that begin with the system file's path and show no Rust Debug text, aligned tables.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aem-cli-master-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn require_fmus() {
    for id in ["ChipSatEntry", "ChipSatThermal", "ChipSatPower"] {
        assert!(
            aem::system::fmu_dir().join(format!("{id}.fmu")).is_file(),
            "run `cargo xtask fmu` first (run-tests.sh does)"
        );
    }
}

/// An example system file with `from` replaced by `to`, written into `dir`.
fn example_with(example: &str, from: &str, to: &str, dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("examples").join(example)).unwrap();
    assert!(text.contains(from), "{example} has {from}");
    let p = dir.join("system.toml");
    std::fs::write(&p, text.replace(from, to)).unwrap();
    p
}

/// `aem ARGS...`: (exit code, stdout, stderr).
fn aem(args: &[&dyn AsRef<std::ffi::OsStr>]) -> (i32, String, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_aem"));
    for a in args {
        c.arg(a);
    }
    let Output {
        status,
        stdout,
        stderr,
    } = c.output().unwrap();
    (
        status.code().expect("exited"),
        String::from_utf8_lossy(&stdout).into_owned(),
        String::from_utf8_lossy(&stderr).into_owned(),
    )
}

fn summary(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
}

/// The column where the value of each `label  value` line starts, for lines from `first`
/// until the first line without two spaces.
fn value_columns(text: &str, first: &str) -> Vec<usize> {
    text.lines()
        .skip_while(|l| !l.starts_with(first))
        .take_while(|l| l.contains("  "))
        .map(|l| {
            let label_end = l.find("  ").unwrap();
            label_end + l[label_end..].len() - l[label_end..].trim_start().len()
        })
        .collect()
}

/// The last line of stderr is the time-limit error of `system` with its stop time in s.
fn assert_time_limit_error(stderr: &str, system: &Path, stop_s: &str) {
    assert_eq!(
        stderr.lines().last().unwrap(),
        format!(
            "error: {}: outcome time_limit: the stop time {stop_s} s was reached before any FMU ended the run (no impact); raise experiment.stop_time",
            system.display()
        )
    );
}

#[test]
fn cosim_of_an_impact_writes_the_outcome_and_exits_0() {
    require_fmus();
    let out = tmp("impact");
    let system = repo().join("examples/entry_venus.toml");
    let (code, stdout, stderr) = aem(&[&"cosim", &system, &"--out", &out]);
    assert_eq!(code, 0, "{stdout}\n{stderr}");
    let s = summary(&out);
    assert_eq!(s["outcome"], "impact");
    assert_eq!(s["terminated_by"]["fmu"], "entry");
    assert_eq!(s["terminated_by"]["impact"], true);
    assert_eq!(
        s["terminated_by"]["time_s"],
        s["metrics"]["time_to_ground_s"]
    );
    // The table: the outcome first, every value in one column, numbers with their units.
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines[0], "outcome                       impact", "{stdout}");
    let cols = value_columns(&stdout, "outcome");
    assert_eq!(cols, vec![30; 5], "{stdout}");
    let t = s["metrics"]["time_to_ground_s"].as_f64().unwrap();
    assert!(
        stdout.contains(&format!(
            "time_to_ground_s              {} s\n",
            aem::master::plain(t, 6)
        )),
        "{stdout}"
    );
    assert!(
        stdout.contains("peak_acceleration_altitude_m  119416 m\n"),
        "{stdout}"
    );
    for f in ["results.csv", "summary.json"] {
        assert!(
            stdout.contains(&out.join(f).display().to_string()),
            "{f} printed: {stdout}"
        );
    }
}

#[test]
fn cosim_of_a_time_limit_exits_3_unless_allow_incomplete() {
    require_fmus();
    let out = tmp("time-limit");
    let system = example_with(
        "entry_venus.toml",
        "stop_time = 1000000.0",
        "stop_time = 36000.0",
        &out,
    );
    let (code, stdout, stderr) = aem(&[&"cosim", &system, &"--out", &out]);
    assert_eq!(code, 3, "{stdout}\n{stderr}");
    assert_time_limit_error(&stderr, &system, "36000");
    // Every file was written first.
    assert_eq!(summary(&out)["outcome"], "time_limit");
    assert!(summary(&out)["terminated_by"].is_null());
    assert!(out.join("results.csv").is_file());
    assert!(stdout.starts_with("outcome                       time_limit\n"));
    assert!(
        stdout.contains("time_to_ground_s              n/a\n"),
        "{stdout}"
    );

    let (code, _, stderr) = aem(&[&"cosim", &system, &"--out", &out, &"--allow-incomplete"]);
    assert_eq!(code, 0, "{stderr}");
    assert!(
        stderr.lines().last().unwrap().starts_with(&format!(
            "warning: {}: outcome time_limit: the stop time 36000 s",
            system.display()
        )) && stderr.ends_with("(--allow-incomplete: exit 0)\n"),
        "{stderr}"
    );
}

#[test]
fn cosim_errors_begin_with_the_system_file_and_show_no_debug_text() {
    require_fmus();
    let dir = tmp("errors");
    let cases = [
        (
            "thickness = 25e-6",
            "thickness = \"thin\"",
            "fmus.entry.parameters.thickness: 'thickness' is a Real variable, got \"thin\"",
        ),
        (
            "thickness = 25e-6",
            "thicknes = 25e-6",
            "fmus.entry.parameters.thicknes: FMU 'entry' has no variable 'thicknes'",
        ),
        (
            "planet = \"venus\"",
            "planet = 3",
            "fmus.entry.parameters.planet: 'planet' is a String variable, got 3",
        ),
        (
            "step_size = 3600.0",
            "step_size = 3600.0\noutput_interval = 1000.0",
            "experiment.output_interval must be a positive multiple of step_size = 3600 s, got 1000 s",
        ),
    ];
    for (from, to, expected) in cases {
        let system = example_with("entry_venus.toml", from, to, &dir);
        let (code, stdout, stderr) = aem(&[&"cosim", &system, &"--out", &dir.join("out")]);
        assert_eq!(code, 1, "{to}: {stdout}");
        assert_eq!(
            stderr.lines().last().unwrap(),
            format!("error: {}: {expected}", system.display())
        );
        assert!(
            !stderr.contains("Str(") && !stderr.contains("system file:"),
            "{stderr}"
        );
        assert!(stdout.is_empty(), "nothing ran: {stdout}");
    }
}

#[test]
fn mission_refuses_gamma0_in_degrees_as_radians_before_the_run() {
    require_fmus();
    let dir = tmp("gamma0");
    let system = example_with("venus_mission.toml", "gamma0 = 0.0", "gamma0 = 5", &dir);
    let out = dir.join("out");
    let (code, stdout, stderr) = aem(&[&"mission", &"--system", &system, &"--out", &out]);
    assert_eq!(code, 1);
    assert_eq!(
        stderr.lines().last().unwrap(),
        format!(
            "error: {}: entry.gamma0 = 5 rad is outside [-1.5708, 1.5708] rad ([-90, 90] deg); for degrees write gamma0_deg = 5",
            system.display()
        )
    );
    assert!(!stderr.contains("done"), "{stderr}");
    assert!(stdout.is_empty(), "no table: {stdout}");
    assert!(!out.exists(), "nothing written");
}

#[test]
fn mission_of_a_time_limit_says_so_and_exits_3_unless_allow_incomplete() {
    require_fmus();
    let dir = tmp("mission-time-limit");
    let system = example_with(
        "venus_mission.toml",
        "stop_time = 300000.0",
        "stop_time = 2000.0",
        &dir,
    );
    let out = dir.join("out");
    let (code, stdout, stderr) = aem(&[&"mission", &"--system", &system, &"--out", &out]);
    assert_eq!(code, 3, "{stdout}\n{stderr}");
    assert!(
        stderr.contains("mission: stopped at 2000/2000 s simulated: outcome time_limit\n"),
        "{stderr}"
    );
    assert!(!stderr.contains("done"), "{stderr}");
    assert_time_limit_error(&stderr, &system, "2000");
    assert_eq!(summary(&out)["outcome"], "time_limit");
    assert!(stdout.contains("\noutcome                             time_limit\n"));
    assert!(stdout.contains("\ntime to surface                     n/a\n"));
    assert!(
        stdout.contains("\nuseful time at 47-51 km             0 s (the band was never reached)\n"),
        "{stdout}"
    );
    let (code, _, stderr) = aem(&[
        &"mission",
        &"--quiet",
        &"--system",
        &system,
        &"--out",
        &out,
        &"--allow-incomplete",
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(!stderr.contains("mission: "), "--quiet: {stderr}");
}

#[test]
fn a_mission_that_cannot_start_prints_no_table_and_no_done() {
    require_fmus();
    let dir = tmp("not-started");
    let system = example_with(
        "venus_mission.toml",
        "gamma0 = 0.0",
        "gamma0 = 0.0\natmosphere_file = \"/nonexistent.csv\"",
        &dir,
    );
    let out = dir.join("out");
    let (code, stdout, stderr) = aem(&[&"mission", &"--system", &system, &"--out", &out]);
    assert_eq!(code, 1);
    assert!(
        stderr.contains("mission: stopped at 0/300000 s simulated: outcome error\n"),
        "{stderr}"
    );
    assert!(
        stderr.contains(&format!(
            "error: {}: the mission could not start:\nentry: ",
            system.display()
        )),
        "{stderr}"
    );
    assert!(
        stderr.contains("/nonexistent.csv: No such file"),
        "{stderr}"
    );
    assert!(!stderr.contains("done"), "{stderr}");
    assert!(
        !stdout.contains("n/a") && !stdout.contains("outcome"),
        "{stdout}"
    );
    // What was written is printed, and summary.json says why.
    let s = summary(&out);
    assert_eq!(s["outcome"], "error");
    assert!(stdout.contains(&out.join("summary.json").display().to_string()));
}
