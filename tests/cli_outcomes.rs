//! `aem simulate`: the outcome of a run (impact, escaped, time_limit, error) in its output,
//! metrics.json and exit code; the extrapolation warning; scenario messages in the user's
//! units, at the key's line; the aligned metrics table.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aem-outcomes-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// `aem simulate FILE --out DIR extra...` on `text` written to `tmp(name)/scenario.toml`;
/// returns (the output, the scenario's path, the output folder).
fn simulate_text(name: &str, text: &str, extra: &[&str]) -> (Output, PathBuf, PathBuf) {
    let dir = tmp(name);
    let path = dir.join("scenario.toml");
    std::fs::write(&path, text).unwrap();
    let out = dir.join("out");
    let o = Command::new(env!("CARGO_BIN_EXE_aem"))
        .arg("simulate")
        .arg(&path)
        .arg("--out")
        .arg(&out)
        .args(extra)
        .output()
        .unwrap();
    (o, path, out)
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn metrics_json(out: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap()
}

/// The issue's chip: 100 µm × 1 cm silicon over the Earth from 200 km at 11 km/s, climbing
/// at 5° (the flight-path angle is positive below the horizontal).
const ESCAPING: &str = r#"[planet]
name = "earth"

[vehicle]
shape = "flat_plate"
side_length_m = 0.01
thickness_m = 100e-6
material_density_kg_m3 = 2330.0

[initial]
altitude_m = 200e3
velocity_m_s = 11e3
flight_path_angle_deg = -5.0
"#;

const ESCAPE_REASON: &str = "escaped: climbing above the atmosphere towards an apoapsis of 3225000 km, beyond the escape ceiling of 637100 km (100 planet radii) at t = 341.721 s, h = 1000 km, v = 10380.7 m/s";

#[test]
fn an_escape_is_said_written_and_exits_non_zero_after_every_file() {
    let (o, _, out) = simulate_text("escape", ESCAPING, &[]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        "aem simulate: the run did not reach the ground (outcome escaped); --allow-incomplete to exit 0\n"
    );
    let text = stdout(&o);
    let first = text.lines().next().unwrap();
    assert_eq!(first, format!("outcome                 {ESCAPE_REASON}"));
    assert!(
        text.contains("\ntime to ground          not reached\n"),
        "{text}"
    );
    assert!(
        text.contains("\nuseful time in band     0 s: the band was never reached\n"),
        "{text}"
    );
    // every file written, and named
    let m = metrics_json(&out);
    assert_eq!(m["outcome"], "escaped");
    assert_eq!(m["metrics"]["outcome"], "escaped");
    assert_eq!(
        m["metrics"]["escape"]["altitude_m"]
            .as_f64()
            .map(f64::round),
        Some(1e6)
    );
    assert_eq!(m["metrics"]["time_to_ground_s"], serde_json::Value::Null);
    assert_eq!(m["metrics"]["band_entry_time_s"], serde_json::Value::Null);
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let last_h: f64 = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (last_h - 1e6).abs() < 1e-3,
        "stopped at the table's top, not 4.2e9 m: {last_h}"
    );
    for f in ["trajectory.csv", "metrics.json"] {
        let shown = out.join(f).display().to_string();
        assert!(text.contains(&shown), "{f} not named: {text}");
    }
}

#[test]
fn allow_incomplete_exits_zero() {
    let (o, _, out) = simulate_text("allow", ESCAPING, &["--allow-incomplete"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        stderr(&o),
        "note: outcome escaped: accepted (--allow-incomplete)\n"
    );
    assert_eq!(metrics_json(&out)["outcome"], "escaped");
}

fn venus_with(replace: &str, with: &str) -> String {
    let text = std::fs::read_to_string(repo().join("examples/chipsat_venus.toml")).unwrap();
    assert!(text.contains(replace), "{replace}");
    text.replace(replace, with)
}

#[test]
fn the_time_limit_is_an_outcome_and_the_unreached_band_is_said() {
    let (o, _, out) = simulate_text("tmax", &venus_with("t_max_s = 1e6", "t_max_s = 100"), &[]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("\noutcome                 time_limit: the time limit (solver.t_max_s) ended the run at t = 100.0 s, h = 149.6 km, above the ground\n"),
        "{text}"
    );
    assert!(
        text.contains("\nuseful time in band     0 s: the band was never reached\n"),
        "{text}"
    );
    assert_eq!(metrics_json(&out)["outcome"], "time_limit");
    // the json copy says the same
    let json = tmp("tmax").join("copy.json");
    let (o, _, _) = simulate_text(
        "tmax",
        &venus_with("t_max_s = 1e6", "t_max_s = 100"),
        &["--json", json.to_str().unwrap(), "--allow-incomplete"],
    );
    assert!(o.status.success());
    let copy: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(copy["outcome"], "time_limit");
}

#[test]
fn the_metrics_table_is_aligned_with_units_in_plain_notation() {
    let o = Command::new(env!("CARGO_BIN_EXE_aem"))
        .arg("simulate")
        .arg(repo().join("examples/chipsat_venus.toml"))
        .arg("--out")
        .arg(tmp("table"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let table: Vec<&str> = text.lines().skip(1).take(10).collect();
    assert_eq!(
        table,
        [
            "outcome                 impact at t = 248224 s",
            "time to ground          68.95 h (248224 s)",
            "useful time in band     1.662 h (5982 s)",
            "peak acceleration load  10.81 g0 at 119.4 km, t = 409.3 s",
            "Mach 1 altitude         106.0 km",
            "Kn = 10 altitude        115.7 km",
            "Kn = 0.1 altitude       97.90 km",
            "at h = 100 km           t = 519.4 s, v = 100.3 m/s",
            "at v = 1 m/s            t = 12103 s, h = 56.25 km",
            "integrator: 3964 steps, 6432 RHS evaluations, 4034 root-function evaluations",
        ]
    );
}

/// `aem simulate` on a bad scenario: its stderr, after checking that it failed with 1.
fn refused(name: &str, text: &str) -> (String, PathBuf) {
    let (o, path, _) = simulate_text(name, text, &[]);
    assert_eq!(o.status.code(), Some(1), "{name}: {}", stdout(&o));
    (stderr(&o), path)
}

/// `aem simulate` refuses the scenario with exactly "error: PATH`after_path`".
fn refused_with(name: &str, text: &str, after_path: &str) {
    let (e, path) = refused(name, text);
    assert_eq!(e, format!("error: {}{after_path}\n", path.display()));
}

#[test]
fn a_degree_key_is_checked_and_reported_in_degrees_at_its_line() {
    refused_with(
        "deg",
        &venus_with("angle_of_attack_deg = 90.0", "angle_of_attack_deg = 120"),
        ":12:1: key 'vehicle.angle_of_attack_deg' must be in (0, 90] deg, got 120 deg",
    );
    refused_with(
        "fpa",
        &venus_with("flight_path_angle_deg = 0.0", "flight_path_angle_deg = -95"),
        ":23:1: key 'initial.flight_path_angle_deg' must be in [-90, 90] deg, got -95 deg",
    );
}

#[test]
fn range_messages_give_the_unit_of_the_key() {
    refused_with(
        "neg",
        &venus_with("thickness_m = 25e-6", "thickness_m = -25e-6"),
        ":10:1: key 'vehicle.thickness_m' must be > 0 m, got -0.000025 m",
    );
    refused_with(
        "band",
        &venus_with("band_high_m = 51e3", "band_high_m = 40e3"),
        ":27:1: key 'mission.band_high_m' must be > band_low (47000 m), got 40000 m",
    );
}

#[test]
fn a_wrong_type_inside_vehicle_is_reported_at_the_key_with_the_expected_type() {
    refused_with(
        "type",
        &venus_with("thickness_m = 25e-6", "thickness_m = \"thin\""),
        ":10:15: key 'vehicle.thickness_m': invalid type: string \"thin\", expected a number",
    );
}

#[test]
fn unknown_keys_list_the_valid_ones_of_their_table() {
    refused_with(
        "unknown",
        &venus_with(
            "cd_continuum = 1.28",
            "cd_continuum = 1.28\ncd_continum = 1.3",
        ),
        ":18:1: unknown key 'aero.cd_continum'; the keys of [aero] are: cd_continuum, transitional, attitude, continuum_drag, reemission_temperature, wall_temperature_K",
    );
    // a key of the other vehicle shape
    refused_with("shape", &venus_with("eta_n = 1.0", "eta_n = 1.0\ncd = 2.0"), ":14:1: key 'vehicle.cd' is not a key of shape = \"flat_plate\" (its keys: side_length_m, thickness_m, material_density_kg_m3, angle_of_attack_deg, eta_n, eta_t, shield_areal_mass_kg_m2)");
}

#[test]
fn an_unknown_atmosphere_lists_the_built_in_names() {
    let (e, path) = refused(
        "atm",
        &venus_with("atmosphere = \"vira_day\"", "atmosphere = \"vira_dya\""),
    );
    assert_eq!(
        e,
        format!(
            "error: {}:5:1: key 'planet.atmosphere': {}: no such file, and not a built-in atmosphere (\"vira_day\", \"vira_night\", \"ussa1976\")\n",
            path.display(),
            path.parent().unwrap().join("vira_dya").display()
        )
    );
}

#[test]
fn a_system_file_points_to_cosim_and_mission() {
    let system = repo().join("examples/venus_mission.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_aem"))
        .arg("simulate")
        .arg(&system)
        .arg("--out")
        .arg(tmp("system"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let s = system.display();
    assert_eq!(
        stderr(&o),
        format!("error: {s}: this is a system file: use `aem cosim {s}` or `aem mission --system {s}`\n")
    );
}

/// An isothermal exponential table 0–10 km, scale height 8 km, and a scenario on it starting
/// at `h0_km`.
fn low_table_scenario(name: &str, h0_km: f64) -> String {
    let csv = tmp(name).join("low.csv");
    let mut t =
        String::from("altitude_km,temperature_K,pressure_Pa,density_kg_m3,mean_free_path_m\n");
    for h in [0.0f64, 5.0, 10.0] {
        let f = (-h / 8.0).exp();
        t += &format!("{h},288,{},{},{}\n", 101325.0 * f, 1.225 * f, 6.6e-8 / f);
    }
    std::fs::write(&csv, t).unwrap();
    venus_with("atmosphere = \"vira_day\"", "atmosphere = \"low.csv\"")
        .replace("altitude_m = 150e3", &format!("altitude_m = {h0_km}e3"))
        .replace("velocity_m_s = 7237.0", "velocity_m_s = 100.0")
}

#[test]
fn a_start_above_the_table_warns_once_and_fails_past_three_scale_heights() {
    let (o, path, _) = simulate_text("warn", &low_table_scenario("warn", 30.0), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = path.parent().unwrap().join("low.csv");
    assert_eq!(
        stderr(&o),
        format!(
            "warning: {}: the chip starts 20 km above the top of atmosphere table '{}' (10 km): density, pressure and mean free path there are extrapolated exponentially with the top interval's scale height 8 km (2.5 scale heights)\n",
            path.display(),
            table.display()
        )
    );
    let (o, path, out) = simulate_text("limit", &low_table_scenario("limit", 150.0), &[]);
    assert_eq!(o.status.code(), Some(1));
    let table = path.parent().unwrap().join("low.csv");
    let message = format!(
        "{}: the chip starts 140 km above the top of atmosphere table '{}' (10 km): density, pressure and mean free path there are extrapolated exponentially with the top interval's scale height 8 km (17.5 scale heights), more than the limit of 3 scale heights (24 km): extend the table upwards or start lower",
        path.display(),
        table.display()
    );
    assert_eq!(stderr(&o), format!("error: {message}\n"));
    let m = metrics_json(&out);
    assert_eq!(m["outcome"], "error");
    assert_eq!(m["error"], message.as_str());
}

#[test]
fn help_lists_the_built_in_atmospheres_and_planets() {
    let o = Command::new(env!("CARGO_BIN_EXE_aem"))
        .args(["simulate", "--help"])
        .output()
        .unwrap();
    let help = stdout(&o);
    for name in [
        "\"vira_day\"",
        "\"vira_night\"",
        "\"ussa1976\"",
        "\"venus\"",
        "\"earth\"",
        "--allow-incomplete",
    ] {
        assert!(help.contains(name), "{name}: {help}");
    }
}
