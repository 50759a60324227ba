//! The `aem` binary: scenario runs and the messages for malformed scenarios.

use std::path::PathBuf;
use std::process::Command;

fn aem() -> Command {
    Command::new(env!("CARGO_BIN_EXE_aem"))
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aem-cli-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs `aem simulate` on an example scenario into `tmp(name)`; returns (stdout, the metrics
/// JSON, the last trajectory row).
fn simulate_example(example: &str, name: &str) -> (String, serde_json::Value, Vec<f64>) {
    let out = tmp(name);
    let json = out.join("m.json");
    let o = aem()
        .args(["simulate", repo().join(example).to_str().unwrap(), "--out"])
        .arg(&out)
        .arg("--json")
        .arg(&json)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(lines
        .next()
        .unwrap()
        .starts_with("time_s,altitude_m,velocity_m_s"));
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    (String::from_utf8_lossy(&o.stdout).into_owned(), m, last)
}

#[test]
fn simulate_writes_trajectory_and_metrics() {
    let (stdout, m, last) = simulate_example("examples/chipsat_venus.toml", "ok");
    assert!(stdout.contains("useful time in band"), "{stdout}");
    let useful = m["metrics"]["useful_time_s"].as_f64().unwrap();
    assert!((useful / 3600.0 - 1.61).abs() / 1.61 < 0.05, "{useful}");
    assert!(last[1].abs() < 1e-6, "ends at the ground, h = {}", last[1]);
    assert!((last[0] / 3600.0 - 69.0).abs() / 69.0 < 0.03);
}

fn run_bad(name: &str, text: &str) -> String {
    let dir = tmp(name);
    let path = dir.join("bad.toml");
    std::fs::write(&path, text).unwrap();
    let o = aem()
        .args(["simulate", path.to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(!o.status.success(), "{name}: accepted");
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn venus_with(replace: &str, with: &str) -> String {
    let text = std::fs::read_to_string(repo().join("examples/chipsat_venus.toml")).unwrap();
    assert!(text.contains(replace), "{replace}");
    text.replace(replace, with)
}

#[test]
fn malformed_scenarios_name_the_key() {
    let e = run_bad(
        "typo",
        &venus_with("thickness_m = 25e-6", "thicknes_m = 25e-6"),
    );
    assert!(e.contains("thicknes_m"), "{e}");
    let e = run_bad(
        "negative",
        &venus_with("thickness_m = 25e-6", "thickness_m = -25e-6"),
    );
    assert!(
        e.contains("vehicle.thickness_m") && e.contains("> 0"),
        "{e}"
    );
    let e = run_bad(
        "type",
        &venus_with("velocity_m_s = 7237.0", "velocity_m_s = \"fast\""),
    );
    assert!(e.contains("velocity_m_s"), "{e}");
    let e = run_bad("planet", &venus_with("name = \"venus\"", "name = \"mars\""));
    assert!(e.contains("planet.name") && e.contains("mars"), "{e}");
    let e = run_bad("missing", &venus_with("altitude_m = 150e3\n", ""));
    assert!(e.contains("altitude_m"), "{e}");
    let e = run_bad(
        "band",
        &venus_with("band_high_m = 51e3", "band_high_m = 40e3"),
    );
    assert!(e.contains("mission.band_high_m"), "{e}");
}

#[test]
fn malformed_atmosphere_file_names_file_line_and_column() {
    let dir = tmp("atm");
    let csv = dir.join("profile.csv");
    std::fs::write(
        &csv,
        "# my profile\naltitude_km,temperature_K,pressure_Pa,density_kg_m3,mean_free_path_m\n0,700,9e6,60,1e-9\n10,650,5e6,-1,2e-9\n",
    )
    .unwrap();
    let text = venus_with(
        "atmosphere = \"vira_day\"",
        &format!("atmosphere = \"{}\"", csv.display()),
    );
    let e = run_bad("atmfile", &text);
    assert!(
        e.contains("profile.csv:4") && e.contains("density_kg_m3"),
        "{e}"
    );
}

#[test]
fn a_closed_stdout_ends_the_command_without_a_panic() {
    use std::process::Stdio;
    let out = tmp("pipe");
    let mut child = aem()
        .args([
            "simulate",
            repo().join("examples/ard_earth.toml").to_str().unwrap(),
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before anything is printed
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(o.status.code(), Some(141), "{stderr}");
    // The results were written before the output: nothing is lost.
    assert!(out.join("trajectory.csv").is_file());
}

/// examples/chipsat_mars.toml with the atmosphere path made absolute (so that the text runs from
/// a temporary folder) and `replace` replaced by `with`.
fn mars_with(replace: &str, with: &str) -> String {
    let text = std::fs::read_to_string(repo().join("examples/chipsat_mars.toml")).unwrap();
    let text = text.replace(
        "\"../model/data/mars_exponential.csv\"",
        &format!(
            "\"{}\"",
            repo().join("model/data/mars_exponential.csv").display()
        ),
    );
    assert!(text.contains(replace), "{replace}");
    text.replace(replace, with)
}

/// Mars: the terminal speed v_t(h) = sqrt(2 m g(h) / (rho(h) C_D A)) of the 25 um chip with
/// the table's rho = 0.020 exp(-h / H), H = 11.1 km, and g = g0 (R0 / (R0 + h))^2.
fn mars_terminal_speed(h: f64, g0: f64, r0: f64) -> f64 {
    let m_per_area = 2330.0 * 25e-6;
    let rho = 0.020 * (-h / 11.1e3).exp();
    let g = g0 * (r0 / (r0 + h)).powi(2);
    (2.0 * m_per_area * g / (rho * 1.28)).sqrt()
}

/// The time to fall from `h1` to the ground at the terminal speed: 1/v_t = (1 + h/R0)
/// exp(-h/L) / v_t(0), L = 2H, so t = (L (1 - e^-a) + L^2 (1 - e^-a (1 + a)) / R0) / v_t(0),
/// a = h1 / L.
fn mars_terminal_fall_time(h1: f64, g0: f64, r0: f64) -> f64 {
    let l = 2.0 * 11.1e3;
    let a = h1 / l;
    let e = (-a).exp();
    (l * (1.0 - e) + l * l * (1.0 - e * (1.0 + a)) / r0) / mars_terminal_speed(0.0, g0, r0)
}

#[test]
fn a_mars_scenario_falls_with_mars_gravity() {
    let (_, m, last) = simulate_example("examples/chipsat_mars.toml", "mars");
    let m = &m["metrics"];
    let (g0, r0) = (3.71, 3389.5e3);
    // at 1 km the chip falls at Mars's terminal speed (4.30 m/s), not Venus's (6.65 m/s)
    let at_1km = &m["altitude_crossings"][1];
    assert_eq!(at_1km["altitude_m"].as_f64(), Some(1e3));
    let v1 = at_1km["speed_m_s"].as_f64().unwrap();
    let vt = mars_terminal_speed(1e3, g0, r0);
    assert!(((v1 - vt) / vt).abs() < 1e-3, "{v1} vs {vt}");
    let vt_venus_g = mars_terminal_speed(1e3, 8.87, 6051.8e3);
    assert!(vt_venus_g / v1 > 1.5, "{v1} vs {vt_venus_g}");
    // 40 km -> ground at the terminal speed
    let integral = mars_terminal_fall_time(40e3, g0, r0);
    let t_ground = m["time_to_ground_s"].as_f64().unwrap();
    let t40 = m["altitude_crossings"][0]["time_s"].as_f64().unwrap();
    assert!(
        ((t_ground - t40 - integral) / integral).abs() < 2e-3,
        "{} vs {integral}",
        t_ground - t40
    );
    // about 1.6 h in all, Kn = 0.1 where the table's mean free path is 1 mm (58.3 km)
    assert!(
        t_ground > 1.4 * 3600.0 && t_ground < 1.8 * 3600.0,
        "{t_ground}"
    );
    let kn01 = m["kn01_altitude_m"].as_f64().unwrap();
    assert!((kn01 - 58.3e3).abs() < 200.0, "{kn01}");
    // the trajectory ends on the ground at the surface terminal speed (4.11 m/s)
    assert!(last[1].abs() < 1e-6, "h = {}", last[1]);
    let vt0 = mars_terminal_speed(0.0, g0, r0);
    assert!(((last[2] - vt0) / vt0).abs() < 1e-3, "{} vs {vt0}", last[2]);
}

#[test]
fn a_custom_planet_needs_its_constants_and_a_table() {
    for (key, line) in [
        ("planet.radius_m", "radius_m = 3389.5e3"),
        ("planet.g0_m_s2", "g0_m_s2 = 3.71"),
        ("planet.atmosphere", "atmosphere = \""),
    ] {
        let text = mars_with(line, &format!("# {line}"));
        let e = run_bad(&format!("mars-{key}"), &text);
        assert!(
            e.contains(&format!("missing key '{key}'")) && e.contains("\"mars\""),
            "{key}: {e}"
        );
        // only that one is named
        for other in ["planet.radius_m", "planet.g0_m_s2", "planet.atmosphere"] {
            assert!(other == key || !e.contains(&format!("'{other}'")), "{e}");
        }
    }
    // non-physical constants are named by the model's validation
    let e = run_bad("mars-g0", &mars_with("g0_m_s2 = 3.71", "g0_m_s2 = -3.71"));
    assert!(
        e.contains("planet.g0_m_s2") && e.contains("in (0, 1000] m/s2, got -3.71"),
        "{e}"
    );
    // any name with constants and a table is a planet
    let dir = tmp("titan");
    let path = dir.join("titan.toml");
    std::fs::write(
        &path,
        mars_with("name = \"mars\"", "name = \"titan\"")
            .replace("radius_m = 3389.5e3", "radius_m = 2574.7e3")
            .replace("g0_m_s2 = 3.71", "g0_m_s2 = 1.352")
            // Mars's 3470 m/s is above Titan's escape speed (2.57 km/s at 150 km): the
            // circular speed at 150 km, sqrt(g0 R0^2 / (R0 + h)) = 1.81 km/s, lets it land
            .replace("velocity_m_s = 3470.0", "velocity_m_s = 1800.0"),
    )
    .unwrap();
    let o = aem()
        .args(["simulate", path.to_str().unwrap(), "--out"])
        .arg(dir.join("out"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("\noutcome                 impact at t = "),
        "{stdout}"
    );
}
