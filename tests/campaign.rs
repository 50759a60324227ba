//! `aem sweep` and `aem montecarlo`: Table 8 by default, the CSV layout, reproducibility from
//! the seed, independence from the number of workers, and the statistics; then what they tell
//! their users: failed runs (exit status, the list on stderr, summary.json, the `error`
//! column), values against the FMUs' declared ranges (the clamp of an end point within 1e-9,
//! the error beyond), 12-digit grid values, the thermal criterion, an unknown --metric, plain
//! progress lines when stderr is a pipe, the files written, and --help; and both in Model
//! Exchange against the same runs in Co-Simulation (the last section).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use aem::system::fmu_dir;

fn aem() -> Command {
    Command::new(env!("CARGO_BIN_EXE_aem"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aem-campaign-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn require_fmus() {
    for id in ["ChipSatEntry", "ChipSatThermal", "ChipSatPower"] {
        assert!(
            fmu_dir().join(format!("{id}.fmu")).is_file(),
            "run `cargo xtask fmu` first (run-tests.sh does)"
        );
    }
}

/// (header, rows) of a CSV (an error text is quoted, and may hold commas).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

#[test]
fn default_sweep_reproduces_table_8() {
    require_fmus();
    let out = tmp("table8");
    let o = aem().args(["sweep", "--out"]).arg(&out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = read_csv(&out.join("sweep.csv"));
    assert_eq!(header[0], "thickness");
    assert!(
        header.contains(&"useful_time_s".to_string())
            && header.contains(&"time_to_ground_s".to_string())
            && header.contains(&"peak_acceleration_load".to_string())
    );
    let iu = header.iter().position(|h| h == "useful_time_s").unwrap();
    assert_eq!(rows.len(), 7);
    for (row, (t, paper)) in rows.iter().zip(aem::campaign::TABLE8) {
        assert_eq!(row[0].parse::<f64>().unwrap(), t);
        let h = row[iu].parse::<f64>().unwrap() / 3600.0;
        assert!((h - paper).abs() / paper < 0.07, "{t}: {h} h vs {paper} h");
    }
    assert!(out.join("sweep_useful_time_s.png").is_file());
}

#[test]
fn grid_sweep_has_one_row_per_combination() {
    require_fmus();
    let out = tmp("grid");
    let o = aem()
        .args([
            "sweep",
            "--param",
            "thickness=25e-6,1e-4",
            "--param",
            "angle_of_attack=lin:0.8:1.5707963267948966:3",
            "--metric",
            "peak_acceleration_load",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) = read_csv(&out.join("sweep.csv"));
    assert_eq!(
        &header[..2],
        &["thickness".to_string(), "angle_of_attack".to_string()]
    );
    assert_eq!(rows.len(), 6);
    assert!(
        rows.iter().all(|r| r.last().unwrap().is_empty()),
        "no run failed"
    );
    // The free-molecular drag grows with the angle of attack: the peak load (in the rarefied
    // upper atmosphere) grows from 0.8 rad to face on. In the band the flow is continuum,
    // where C_D = 1.28 for any angle: the useful time does not depend on it.
    let col = |name: &str| -> Vec<f64> {
        let i = header.iter().position(|h| h == name).unwrap();
        rows.iter().map(|r| r[i].parse().unwrap()).collect()
    };
    let g = col("peak_acceleration_load");
    assert!(
        g[0] < g[1] && g[1] < g[2] && g[3] < g[4] && g[4] < g[5],
        "{g:?}"
    );
    assert!(g[2] / g[0] > 1.2 && g[5] / g[3] > 1.2, "{g:?}");
    let u = col("useful_time_s");
    for k in [0, 3] {
        for j in 1..3 {
            assert!((u[k + j] - u[k]).abs() < 1e-6 * u[k], "{u:?}");
        }
    }
    // Four times thicker: half the useful time (the thickness^-1/2 law).
    assert!((u[3] / u[0] - 0.5).abs() < 0.01, "{u:?}");
    // An unknown parameter is refused before anything runs, naming it.
    let o = aem()
        .args(["sweep", "--param", "thicknes=1e-5", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("thicknes"));
}

/// A one-hour version of the coupled mission (entry pulse, heat pulse, brown-out).
fn short_mission(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(aem::mission::default_system()).unwrap();
    let text = text.replace("stop_time = 300000.0", "stop_time = 3600.0");
    assert!(text.contains("stop_time = 3600.0"));
    let p = dir.join("mission_1h.toml");
    std::fs::write(&p, text).unwrap();
    // The system names its FMUs by identifier, so it can live anywhere.
    p
}

#[test]
fn montecarlo_is_reproducible_and_independent_of_the_workers() {
    require_fmus();
    let dir = tmp("mc");
    let system = short_mission(&dir);
    let run_with = |name: &str, seed: &str, jobs: &str, limit: &str| {
        let out = dir.join(name);
        let o = aem()
            .args(["montecarlo", "--system"])
            .arg(&system)
            .args([
                "--members",
                "6",
                "--seed",
                seed,
                "--jobs",
                jobs,
                "--metric",
                "peak_entry_chip_temperature_K",
                "--temperature-limit",
                limit,
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (out, String::from_utf8_lossy(&o.stdout).into_owned())
    };
    let run = |name: &str, seed: &str, jobs: &str| run_with(name, seed, jobs, "398.15").0;
    let a = run("a", "7", "1");
    let b = run("b", "7", "2");
    let c = run("c", "8", "2");
    let members = |d: &Path| std::fs::read_to_string(d.join("members.csv")).unwrap();
    assert_eq!(
        members(&a),
        members(&b),
        "same seed, 1 or 2 workers: identical members"
    );
    assert_ne!(members(&a), members(&c), "another seed draws other members");
    let (header, rows) = read_csv(&a.join("members.csv"));
    assert_eq!(
        &header[..2],
        &["density_scale".to_string(), "v0".to_string()]
    );
    assert_eq!(rows.len(), 6);
    // Recompute the statistics from members.csv.
    let stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("stats.json")).unwrap()).unwrap();
    let ip = header
        .iter()
        .position(|h| h == "peak_entry_chip_temperature_K")
        .unwrap();
    let mut v: Vec<f64> = rows.iter().map(|r| r[ip].parse().unwrap()).collect();
    let mean = v.iter().sum::<f64>() / 6.0;
    let sd = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 5.0).sqrt();
    v.sort_by(|x, y| x.partial_cmp(y).unwrap());
    let m = &stats["metrics"]["peak_entry_chip_temperature_K"];
    assert!((m["mean"].as_f64().unwrap() - mean).abs() < 1e-9 * mean);
    assert!((m["std"].as_f64().unwrap() - sd).abs() < 1e-9 * mean);
    assert!((m["p50"].as_f64().unwrap() - 0.5 * (v[2] + v[3])).abs() < 1e-9 * mean);
    assert!((m["p5"].as_f64().unwrap() - (v[0] + 0.25 * (v[1] - v[0]))).abs() < 1e-9 * mean);
    assert!(sd > 0.0, "the draws move the result");
    // A bare 25 µm chip exceeds 398 K in the pulse (about 572 K); within the hour no member
    // reaches 47 km, so none has power left there.
    assert_eq!(
        stats["thermal_criterion"],
        "peak_entry_chip_temperature_K <= 398.15 K"
    );
    assert!(v[0] > 560.0 && v[5] < 585.0, "{v:?}");
    assert_eq!(stats["fraction_under_thermal_limits"].as_f64(), Some(0.0));
    assert_eq!(stats["failed_runs"], 0);
    assert_eq!(stats["failed"], serde_json::json!([]));
    assert_eq!(stats["fraction_with_power_at_47km"].as_f64(), Some(0.0));
    assert!(
        a.join("stats.csv").is_file()
            && a.join("histogram_peak_entry_chip_temperature_K.png")
                .is_file()
    );
    // With a limit between the members' entry-pulse peaks, the fraction is the count of
    // members.csv at most the limit: here 3 of 6 (4 with the limit exactly on the 4th).
    let limit = 0.5 * (v[2] + v[3]);
    let (d, stdout) = run_with("limit", "7", "2", &limit.to_string());
    assert_eq!(members(&d), members(&a));
    let at_limit: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("stats.json")).unwrap()).unwrap();
    let under = v.iter().filter(|t| **t <= limit).count();
    assert_eq!(under, 3);
    assert_eq!(
        at_limit["fraction_under_thermal_limits"].as_f64(),
        Some(under as f64 / 6.0)
    );
    let criterion = format!("peak_entry_chip_temperature_K <= {limit} K");
    assert_eq!(at_limit["thermal_criterion"], criterion.as_str());
    assert!(
        stdout.contains(&format!(
            "under the thermal limit ({criterion}): 3 of 6 members, fraction 0.500\n"
        )),
        "{stdout}"
    );
    let (d4, _) = run_with("limit4", "7", "2", &v[3].to_string());
    let at4: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d4.join("stats.json")).unwrap()).unwrap();
    assert_eq!(
        at4["fraction_under_thermal_limits"].as_f64(),
        Some(4.0 / 6.0)
    );
    // The statistics table: plain notation, the unit from the key, 4 significant digits.
    let row = stdout
        .lines()
        .find(|l| l.starts_with("peak_entry_chip_temperature_K "))
        .unwrap();
    let cells: Vec<&str> = row.split_whitespace().collect();
    assert_eq!(&cells[1..3], ["K", "6"], "{row}");
    assert_eq!(
        cells[3],
        format!("{:.1}", m["mean"].as_f64().unwrap()),
        "{row}"
    );
    assert!(
        !stdout.contains("e1 ") && !stdout.contains("e2 "),
        "{stdout}"
    );
    for f in [
        "members.csv",
        "stats.csv",
        "stats.json",
        "histogram_peak_entry_chip_temperature_K.png",
    ] {
        assert!(
            stdout.contains(&format!("wrote {}\n", d.join(f).display())),
            "{stdout}"
        );
    }
    // The drawn parameters follow the documented generator.
    let first: Vec<f64> = rows[0][..2].iter().map(|x| x.parse().unwrap()).collect();
    let dists = [
        aem::campaign::Distribution::parse("lognormal:0:0.1").unwrap(),
        aem::campaign::Distribution::parse("normal:7237:20").unwrap(),
    ];
    assert_eq!(aem::campaign::draw_members(&dists, 1, 7)[0], first);
}

// What the commands tell their users: failed runs (exit status, the list on stderr,
// summary.json, the `error` column), values against the FMUs' declared ranges, 12-digit grid
// values, an unknown --metric, plain progress lines on a pipe, the files written, --help.

fn sweep(out: &Path, args: &[&str]) -> Output {
    aem()
        .arg("sweep")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn column<'a>(header: &[String], rows: &'a [Vec<String>], name: &str) -> Vec<&'a str> {
    let i = header.iter().position(|h| h == name).unwrap();
    rows.iter().map(|r| r[i].as_str()).collect()
}

const THICKNESS_ERROR: &str = "entry: fmi2ExitInitializationMode: returned fmi2Error | [ERROR] \
                               entry: fmi2ExitInitializationMode: parameter 'thickness' must be \
                               > 0 m, got 0 m";

#[test]
fn a_failed_run_makes_the_sweep_fail_unless_keep_going_and_is_listed_everywhere() {
    require_fmus();
    let out = tmp("failed");
    // thickness = 0 is within its declared min (0) but the FMU refuses it at initialization.
    let o = sweep(&out, &["--param", "thickness=1e-4,0,2e-4"]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(
        err.contains(&format!(
            "sweep: run 1 (thickness = 0 m) failed: {THICKNESS_ERROR}\n"
        )),
        "{err}"
    );
    assert!(
        err.contains(
            "sweep: 1 of 3 runs failed; exiting with an error (--keep-going to exit with \
             success)"
        ),
        "{err}"
    );
    // Every file is written nevertheless, and printed.
    let stdout = text(&o.stdout);
    for f in ["sweep.csv", "summary.json", "sweep_useful_time_s.png"] {
        assert!(out.join(f).is_file(), "{f}");
        assert!(
            stdout.contains(&format!("wrote {}\n", out.join(f).display())),
            "{stdout}"
        );
    }
    let (header, rows) = read_csv(&out.join("sweep.csv"));
    assert_eq!(rows.len(), 3, "a row per run, the failed one included");
    assert_eq!(
        column(&header, &rows, "error"),
        ["", THICKNESS_ERROR, ""],
        "the error on one line"
    );
    assert_eq!(column(&header, &rows, "useful_time_s")[1], "");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(
        summary,
        serde_json::json!({
            "runs": 3,
            "mode": "co-simulation",
            "failed_runs": 1,
            "failed": [{"index": 1, "values": {"thickness": 0.0}, "error": THICKNESS_ERROR}],
        })
    );

    let o = sweep(&out, &["--param", "thickness=1e-4,0,2e-4", "--keep-going"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(
        err.contains("sweep: run 1 (thickness = 0 m) failed: ")
            && err.contains("sweep: 1 of 3 runs failed (--keep-going: exiting with success)"),
        "{err}"
    );
}

#[test]
fn grid_end_points_are_clamped_to_a_declared_bound_within_1e_9_and_refused_beyond() {
    require_fmus();
    let out = tmp("clamp");
    // π/2 = 1.57079632679489661923…: 1.5707963268 is 3e-12 relative above it.
    let o = sweep(&out, &["--param", "angle_of_attack=lin:0.8:1.5707963268:4"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert_eq!(
        err.lines()
            .filter(|l| l.contains("angle_of_attack"))
            .collect::<Vec<_>>(),
        [
            "sweep: angle_of_attack = 1.5707963268 rad is within 1e-9 (relative) of its declared \
          max: using 1.5707963267948966 rad (90 deg)"
        ]
    );
    let (header, rows) = read_csv(&out.join("sweep.csv"));
    assert_eq!(
        column(&header, &rows, "angle_of_attack"),
        [
            "0.8",
            "1.05693210893",
            "1.31386421786",
            "1.5707963267948966"
        ]
    );
    assert!(column(&header, &rows, "error").iter().all(|e| e.is_empty()));

    // The README's old example: 1.5708 is 2.3e-6 above; refused before anything runs.
    let out = tmp("beyond");
    let o = sweep(
        &out,
        &[
            "--param",
            "thickness=25e-6",
            "--param",
            "angle_of_attack=lin:0.8:1.5708:4",
        ],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains(
            "error: --param angle_of_attack=lin:0.8:1.5708:4: angle_of_attack = 1.5708 rad is \
             above its max 1.57079632679 rad (90 deg)\n"
        ),
        "{}",
        text(&o.stderr)
    );
    assert!(!out.join("sweep.csv").exists(), "nothing ran");
    // A listed value below a declared min: the same kind of error.
    let o = sweep(&out, &["--param", "thickness=1e-4,-1e-5"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        text(&o.stderr).contains("thickness = -0.00001 m is below its min 0 m (0 um)"),
        "{}",
        text(&o.stderr)
    );
}

#[test]
fn grid_values_are_written_with_12_significant_digits() {
    require_fmus();
    let out = tmp("digits");
    let o = sweep(
        &out,
        &["--param", "thickness=log:25e-6:2.5e-3:3", "--keep-going"],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let (header, rows) = read_csv(&out.join("sweep.csv"));
    assert_eq!(
        column(&header, &rows, "thickness"),
        ["0.000025", "0.00025", "0.0025"]
    );
    // The values set on the FMU are those: the useful time follows the thickness^-1/2 law of
    // Table 8 (1.61 h and 0.16 h at the ends, paper).
    let u: Vec<f64> = column(&header, &rows, "useful_time_s")
        .iter()
        .map(|x| x.parse().unwrap())
        .collect();
    assert!(((u[0] / u[1]) - 10f64.sqrt()).abs() < 0.05, "{u:?}");
}

#[test]
fn an_unknown_metric_is_refused_listing_the_systems_metrics() {
    require_fmus();
    let out = tmp("metric");
    let o = sweep(&out, &["--metric", "useful_time_h"]);
    assert_eq!(o.status.code(), Some(1));
    let err = text(&o.stderr);
    // The system is named by its path (where the default was found).
    assert!(
        err.contains("error: --metric useful_time_h: ")
            && err.contains(
                "entry_venus.toml has no such metric; its metrics are \
                 peak_acceleration_altitude_m, peak_acceleration_load, time_to_ground_s, \
                 useful_time_s\n"
            ),
        "{err}"
    );
    let o = aem()
        .args([
            "montecarlo",
            "--members",
            "1",
            "--metric",
            "peak_temperature",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1));
    let err = text(&o.stderr);
    assert!(
        err.contains("--metric peak_temperature: ")
            && err.contains("venus_mission.toml has no such metric; its metrics are ")
            && err.contains(" peak_entry_chip_temperature_K, "),
        "{err}"
    );
}

#[test]
fn progress_on_a_pipe_is_plain_lines_without_carriage_returns() {
    require_fmus();
    let out = tmp("progress");
    let o = sweep(&out, &["--param", "thickness=1e-4,2e-4,3e-4"]);
    assert!(o.status.success());
    let err = text(&o.stderr);
    assert!(!err.contains('\r'), "{err:?}");
    let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("sweep: ")).collect();
    assert!(
        lines.last().unwrap().starts_with("sweep: done in "),
        "{err}"
    );
    for l in &lines[..lines.len() - 1] {
        // A line every few seconds: "sweep: 2/3 runs (67 %), 1.50 runs/s, ETA 1 s".
        assert!(l.contains("/3 runs (") && l.contains(" runs/s"), "{l}");
    }
}

/// The metric names of a system file's [metrics] table.
fn metrics_of(example: &str) -> Vec<String> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(example);
    let t: toml::Table = std::fs::read_to_string(p).unwrap().parse().unwrap();
    t["metrics"].as_table().unwrap().keys().cloned().collect()
}

#[test]
fn help_describes_every_option_the_distributions_and_the_default_systems_metrics() {
    let help = |cmd: &str| text(&aem().args([cmd, "--help"]).output().unwrap().stdout);
    let (s, m) = (help("sweep"), help("montecarlo"));
    for name in metrics_of("entry_venus.toml") {
        assert!(s.contains(&name), "sweep --help lacks the metric {name}");
    }
    for name in metrics_of("venus_mission.toml") {
        assert!(
            m.contains(&name),
            "montecarlo --help lacks the metric {name}"
        );
    }
    for form in ["uniform:LOW:HIGH", "normal:MEAN:STD", "lognormal:MU:SIGMA"] {
        assert!(m.contains(form), "montecarlo --help lacks {form}");
    }
    for form in ["lin:START:STOP:COUNT", "log:START:STOP:COUNT"] {
        assert!(s.contains(form), "sweep --help lacks {form}");
    }
    // Every option has a description: its line in the option list has text after the flag.
    for (cmd, h) in [("sweep", &s), ("montecarlo", &m)] {
        let options = h.split("Options:").nth(1).unwrap();
        for l in options.lines().filter(|l| l.trim_start().starts_with("--")) {
            let words = l.split_whitespace().count();
            assert!(
                words > 2,
                "{cmd} --help: an option without a description: {l}"
            );
        }
        assert!(h.contains("--keep-going"), "{cmd}");
    }
}

#[test]
fn a_member_drawn_outside_its_declared_range_fails_unrun_and_is_listed_in_stats_json() {
    require_fmus();
    let dir = tmp("mc-failed");
    let system = short_mission(&dir);
    let out = dir.join("out");
    let mc = |extra: &[&str]| {
        aem()
            .args(["montecarlo", "--system"])
            .arg(&system)
            .args([
                "--members",
                "3",
                "--seed",
                "1",
                "--dist",
                "v0=normal:100:200",
            ])
            .args(extra)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap()
    };
    // The documented generator: which members draw v0 < 0 (its declared min).
    let d = [aem::campaign::Distribution::parse("normal:100:200").unwrap()];
    let drawn = aem::campaign::draw_members(&d, 3, 1);
    let below: Vec<usize> = (0..3).filter(|&i| drawn[i][0] < 0.0).collect();
    assert_eq!(below, [2], "{drawn:?}");
    let v = aem::campaign::short_number(drawn[2][0]);
    let error = format!("v0 = {v} m/s is below its min 0 m/s");
    let o = mc(&[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o.stderr));
    let err = text(&o.stderr);
    assert!(
        err.contains(&format!(
            "montecarlo: member 2 (v0 = {v} m/s) failed: {error}\n"
        )) && err.contains("montecarlo: 1 of 3 members failed; exiting with an error"),
        "{err}"
    );
    let stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("stats.json")).unwrap()).unwrap();
    assert_eq!(stats["failed_runs"], 1);
    assert_eq!(
        stats["failed"],
        serde_json::json!([{"index": 2, "values": {"v0": drawn[2][0]}, "error": error}])
    );
    let (header, rows) = read_csv(&out.join("members.csv"));
    assert_eq!(column(&header, &rows, "error"), ["", "", error.as_str()]);
    assert_eq!(
        column(&header, &rows, "peak_entry_chip_temperature_K")[2],
        ""
    );
    // The statistics are over the 2 members that ran.
    assert_eq!(
        stats["metrics"]["peak_entry_chip_temperature_K"]["count"],
        2
    );
    let o = mc(&["--keep-going"]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("montecarlo: member 2 (v0 = "));
}

/// SplitMix64's first output for member `i` of a campaign with `seed` (Vigna's reference
/// algorithm, written out here independently of the crate's generator).
fn splitmix_first(seed: u64, i: u64) -> u64 {
    let mut z = seed
        .wrapping_add(i.wrapping_mul(0x9E37_79B9_7F4A_7C15))
        .wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[test]
fn montecarlo_disperses_the_turbulence_seed_sigma_and_tau() {
    require_fmus();
    let dir = tmp("mc-turbulence");
    let system =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/entry_venus_turbulence.toml");
    let mc = |name: &str, system: &Path, seed: &str, dists: &[&str]| {
        let out = dir.join(name);
        let mut cmd = aem();
        cmd.args(["montecarlo", "--system"]).arg(system).args([
            "--members",
            "6",
            "--seed",
            seed,
            "--jobs",
            "2",
        ]);
        for d in dists {
            cmd.args(["--dist", d]);
        }
        let o = cmd.arg("--out").arg(&out).output().unwrap();
        (o, out)
    };
    let ok = |(o, out): (Output, PathBuf)| {
        assert!(o.status.success(), "{}", text(&o.stderr));
        read_csv(&out.join("members.csv"))
    };
    // seed=member: each member's seed is the top 31 bits of its stream's first draw.
    let (header, rows) = ok(mc("a", &system, "3", &["seed=member"]));
    let (_, again) = ok(mc("b", &system, "3", &["seed=member"]));
    assert_eq!(
        rows, again,
        "the same campaign seed reproduces every member bit for bit"
    );
    let seeds = column(&header, &rows, "seed");
    for (i, s) in seeds.iter().enumerate() {
        assert_eq!(s.parse::<u64>().unwrap(), splitmix_first(3, i as u64) >> 33);
    }
    let times: Vec<f64> = column(&header, &rows, "useful_time_s")
        .iter()
        .map(|t| t.parse().unwrap())
        .collect();
    for (i, a) in times.iter().enumerate() {
        for b in &times[i + 1..] {
            assert_ne!(
                a, b,
                "members with different seeds have different winds: {times:?}"
            );
        }
    }
    let (_, other) = ok(mc("c", &system, "4", &["seed=member"]));
    assert_ne!(rows, other, "another campaign seed, other members");

    // sigma = 0: every member is the deterministic descent of examples/entry_venus.toml.
    let (h0, r0) = ok(mc(
        "still",
        &system,
        "3",
        &["seed=member", "entry.turbulence_sigma=fixed:0"],
    ));
    let plain = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/entry_venus.toml");
    let (hp, rp) = ok(mc("plain", &plain, "3", &["density_scale=fixed:1"]));
    let deterministic = column(&hp, &rp, "useful_time_s")[0];
    let band: f64 = deterministic.parse().unwrap();
    assert!(
        (band - 5981.6).abs() < 0.1,
        "the paper's case, 5,982 s: {band}"
    );
    for t in column(&h0, &r0, "useful_time_s") {
        assert_eq!(
            t, deterministic,
            "sigma = 0: no turbulence, whatever the seed"
        );
    }

    // sigma and tau drawn as Reals, within their draws' bounds, with a seed each.
    let (h, r) = ok(mc(
        "sigma-tau",
        &system,
        "5",
        &[
            "seed=uniform_int:1:1000",
            "entry.turbulence_sigma=uniform:0.5:2",
            "entry.turbulence_time=uniform:500:2000",
        ],
    ));
    for s in column(&h, &r, "seed") {
        let s: i64 = s.parse().unwrap();
        assert!((1..=1000).contains(&s), "{s}");
    }
    for (name, lo, hi) in [
        ("entry.turbulence_sigma", 0.5, 2.0),
        ("entry.turbulence_time", 500.0, 2000.0),
    ] {
        let v: Vec<f64> = column(&h, &r, name)
            .iter()
            .map(|x| x.parse().unwrap())
            .collect();
        assert!(v.iter().all(|x| (lo..hi).contains(x)), "{name}: {v:?}");
        assert!(v.windows(2).any(|w| w[0] != w[1]), "{name} is drawn");
    }

    // An Integer variable refuses a continuous distribution, naming it and the forms it takes.
    let (o, _) = mc("bad", &system, "3", &["seed=normal:5:1"]);
    assert!(!o.status.success());
    let e = text(&o.stderr);
    assert!(
        e.contains("'seed' is an Integer variable") && e.contains("uniform_int:LOW:HIGH"),
        "{e}"
    );
}

// ------------------------------------------------------------------ the two modes
//
// `aem montecarlo` and `aem sweep` on the coupled mission in Model Exchange
// (`examples/venus_mission_me.toml`) against the same members in Co-Simulation
// (`examples/venus_mission.toml`, 1 s steps): the same members drawn, the same counts and
// failures reported, and every metric of every member within what the co-simulation's
// coupling error allows (the ME run integrates the coupled system without the zero-order hold
// and is the more accurate one).
//
// The tolerances (`TOLERANCES`) come from the CS error at 1 s steps against the ZOH-free
// reference (CS at 0.05 s over the entry pulse, BENCHMARKS.md "The mission in Model
// Exchange"): peak heat flux 5.4e-4 relative, heat load 2.5e-5, peak chip temperature 4.3e-5;
// ME itself is within 1.1e-5 of that reference. A time that the co-simulation can only see at
// a communication point (the brown-out, the first time over the limit) is within two steps,
// 2 s: one for the grid, one for the zero-order hold's delay of the inputs. The flags and
// counts agree exactly.

fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("examples")
        .join(name)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// How far a member's metric may be between the modes.
#[derive(Clone, Copy, Debug)]
enum Tol {
    /// |me - cs| <= x |cs|.
    Rel(f64),
    /// |me - cs| <= x (in the metric's unit).
    Abs(f64),
    /// Equal.
    Exact,
}

/// Every metric of the mission systems, with its tolerance (see the module doc).
const TOLERANCES: [(&str, Tol); 14] = [
    ("bits_transmitted", Tol::Exact),
    ("brownout", Tol::Exact),
    ("brownout_at_47km", Tol::Exact),
    // Times CS sees at a communication point: one 1 s step for the grid, one for the
    // zero-order hold, which delays every input by up to a step.
    ("brownout_time_s", Tol::Abs(2.0)),
    ("first_over_limit_s", Tol::Abs(2.0)),
    // 5.4e-4 for CS at 1 s, with the members' spread of entry speed and density.
    ("heat_load_J_m2", Tol::Rel(1e-4)),
    ("melted", Tol::Exact),
    ("peak_acceleration_load", Tol::Rel(1e-4)),
    ("peak_chip_temperature_K", Tol::Rel(1e-4)),
    ("peak_entry_chip_temperature_K", Tol::Rel(1e-4)),
    ("peak_heat_flux_W_m2", Tol::Rel(1e-3)),
    // The capacitor is empty at 47 km: 0 J in CS, a rounding error of CVODE's (below
    // 1e-18 J) in ME.
    ("stored_energy_at_47km_J", Tol::Abs(1e-12)),
    // The descent's length and the band time: 1e-5 and 7e-6 between the modes (the
    // master's CVODE tolerances, rtol 1e-6, and the CS's ZOH of the chip temperature).
    ("time_to_ground_s", Tol::Rel(1e-4)),
    ("useful_time_s", Tol::Rel(1e-4)),
];

fn within(tol: Tol, cs: f64, me: f64) -> bool {
    match tol {
        Tol::Rel(r) => (me - cs).abs() <= r * cs.abs(),
        Tol::Abs(a) => (me - cs).abs() <= a,
        Tol::Exact => me == cs,
    }
}

/// Compares two campaigns' row files (members.csv or sweep.csv) column by column: the
/// parameter columns (`n_params`) and the error column equal, every metric within its
/// tolerance. Returns the number of values compared.
fn compare_rows(cs: &Path, me: &Path, n_params: usize) -> usize {
    let (hc, rc) = read_csv(cs);
    let (hm, rm) = read_csv(me);
    assert_eq!(hc, hm, "the same columns in both modes");
    assert_eq!(rc.len(), rm.len(), "the same number of runs");
    let mut bad = Vec::new();
    let mut compared = 0;
    for (k, (a, b)) in rc.iter().zip(&rm).enumerate() {
        assert_eq!(a[..n_params], b[..n_params], "run {k}: the same parameters");
        assert_eq!(a.last(), b.last(), "run {k}: the same error column");
        for (c, name) in hc.iter().enumerate().skip(n_params) {
            if name == "error" {
                continue;
            }
            let tol = TOLERANCES
                .iter()
                .find(|(m, _)| m == name)
                .unwrap_or_else(|| panic!("no tolerance for the metric {name}"))
                .1;
            match (a[c].is_empty(), b[c].is_empty()) {
                (true, true) => {}
                (false, false) => {
                    let (x, y): (f64, f64) = (a[c].parse().unwrap(), b[c].parse().unwrap());
                    compared += 1;
                    if !within(tol, x, y) {
                        bad.push(format!("run {k}, {name}: CS {x}, ME {y} ({tol:?})"));
                    }
                }
                _ => bad.push(format!("run {k}, {name}: CS '{}', ME '{}'", a[c], b[c])),
            }
        }
    }
    assert!(bad.is_empty(), "CS and ME disagree:\n{}", bad.join("\n"));
    compared
}

/// The first line printed, `head` and the mode in brackets, for the CS and the ME campaign.
fn first_lines_name_the_modes(out_cs: &str, out_me: &str, head: &str) {
    for (out, mode) in [(out_cs, "co-simulation"), (out_me, "model-exchange")] {
        assert_eq!(
            out.lines().next(),
            Some(format!("{head} ({mode})").as_str()),
            "{out}"
        );
    }
}

fn run_on(args: &[&str], system: &Path, out: &Path) -> String {
    let o = aem()
        .args(args)
        .arg("--system")
        .arg(system)
        .arg("--out")
        .arg(out)
        .env("AEM_FMU_DIR", fmu_dir())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "aem {args:?} --system {}: {}",
        system.display(),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn mission_montecarlo(system: &str, out: &Path, members: &str) -> String {
    run_on(
        &[
            "montecarlo",
            "--members",
            members,
            "--seed",
            "1",
            "--jobs",
            "2",
        ],
        &example(system),
        out,
    )
}

#[test]
fn montecarlo_of_the_mission_in_model_exchange_matches_co_simulation() {
    require_fmus();
    let dir = tmp("modes-mc");
    let (cs, me) = (dir.join("cs"), dir.join("me"));
    let out_cs = mission_montecarlo("venus_mission.toml", &cs, "3");
    let out_me = mission_montecarlo("venus_mission_me.toml", &me, "3");
    // Member 2 (density_scale 0.7788, v0 7238.75 m/s) passes the limit at 371.998 s, where
    // CVODE's root lands with the chip temperature exactly on it: ME must still see it then
    // (CS at 373 s), not at the next event, the peak at 434.6 s.
    let n = compare_rows(&cs.join("members.csv"), &me.join("members.csv"), 2);
    assert!(n >= 3 * 12, "every member's metrics compared: {n}");
    let (sc, sm) = (json(&cs.join("stats.json")), json(&me.join("stats.json")));
    assert_eq!(sc["mode"], "co-simulation");
    assert_eq!(sm["mode"], "model-exchange");
    for f in [
        "members",
        "seed",
        "failed_runs",
        "failed",
        "thermal_criterion",
        "fraction_under_thermal_limits",
        "fraction_with_power_at_47km",
    ] {
        assert_eq!(sc[f], sm[f], "stats.json {f}");
    }
    assert_eq!(sm["members"], 3);
    assert_eq!(sm["failed_runs"], 0);
    // Each mode says so in the table's header line; the ME capacitor energy at 47 km (a
    // rounding error above 0 J) is printed in scientific notation, not as 25 zeros.
    first_lines_name_the_modes(&out_cs, &out_me, "3 members, seed 1, 0 failed");
    let row = out_me
        .lines()
        .find(|l| l.starts_with("stored_energy_at_47km_J "))
        .unwrap();
    assert!(
        row.split_whitespace().skip(1).all(|c| c.len() <= 11),
        "every cell fits its column: {row}"
    );
    assert!(!out_me.contains("0.0000000"), "{out_me}");
}

#[test]
fn sweep_of_the_mission_in_model_exchange_matches_co_simulation() {
    require_fmus();
    let dir = tmp("modes-sweep");
    let (cs, me) = (dir.join("cs"), dir.join("me"));
    // Three chip thicknesses (the thermal FMU's with the entry's): thinner falls slower
    // and heats more slowly.
    let args = [
        "sweep",
        "--param",
        "entry.thickness+thermal.chip_thickness=25e-6,50e-6,100e-6",
        "--metric",
        "peak_entry_chip_temperature_K",
    ];
    let out_cs = run_on(&args, &example("venus_mission.toml"), &cs);
    let out_me = run_on(&args, &example("venus_mission_me.toml"), &me);
    let n = compare_rows(&cs.join("sweep.csv"), &me.join("sweep.csv"), 1);
    assert!(n >= 3 * 12, "every run's metrics compared: {n}");
    let (sc, sm) = (
        json(&cs.join("summary.json")),
        json(&me.join("summary.json")),
    );
    assert_eq!(sc["mode"], "co-simulation");
    assert_eq!(sm["mode"], "model-exchange");
    for f in ["runs", "failed_runs", "failed"] {
        assert_eq!(sc[f], sm[f], "summary.json {f}");
    }
    assert_eq!(sm["runs"], 3);
    first_lines_name_the_modes(&out_cs, &out_me, "3 runs, 0 failed");
    // The sweep moves the result: the thicker chip falls faster, with a shorter band time.
    let (h, rows) = read_csv(&me.join("sweep.csv"));
    let iu = h.iter().position(|c| c == "useful_time_s").unwrap();
    let u: Vec<f64> = rows.iter().map(|r| r[iu].parse().unwrap()).collect();
    assert!(u[0] > u[1] && u[1] > u[2], "{u:?}");
}

/// A failed member is reported the same way in both modes: its row, its error, the count.
#[test]
fn a_member_out_of_range_fails_the_same_way_in_both_modes() {
    require_fmus();
    let dir = tmp("modes-mc-fail");
    let mut errors = Vec::new();
    for (system, mode) in [
        ("venus_mission.toml", "co-simulation"),
        ("venus_mission_me.toml", "model-exchange"),
    ] {
        let out = dir.join(mode);
        // A negative scale is outside density_scale's declared range [1e-30, 1e3]: seed 5
        // draws 0.547, 2.009, -0.069, -0.603, so members 2 and 3 fail unrun and 0 and 1 run
        // (the first 600 s, to keep it quick).
        let text = std::fs::read_to_string(example(system))
            .unwrap()
            .replace("stop_time = 300000.0", "stop_time = 600.0");
        let sys = dir.join(format!("{mode}.toml"));
        std::fs::write(&sys, text).unwrap();
        let o = aem()
            .args([
                "montecarlo",
                "--members",
                "4",
                "--seed",
                "5",
                "--dist",
                "density_scale=uniform:-1:3",
                "--keep-going",
                "--system",
            ])
            .arg(&sys)
            .arg("--out")
            .arg(&out)
            .env("AEM_FMU_DIR", fmu_dir())
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let st = json(&out.join("stats.json"));
        assert_eq!(st["mode"], mode);
        let stderr = String::from_utf8_lossy(&o.stderr).into_owned();
        errors.push((st, stderr));
    }
    let (cs, me) = (&errors[0], &errors[1]);
    assert_eq!(cs.0["failed_runs"], 2, "{}", cs.0);
    let index = |f: &serde_json::Value| f["index"].as_u64().unwrap();
    let failed: Vec<u64> = me.0["failed"]
        .as_array()
        .unwrap()
        .iter()
        .map(index)
        .collect();
    assert_eq!(failed, [2, 3]);
    assert_eq!(cs.0["failed"], me.0["failed"], "the same failed members");
    assert_eq!(cs.0["failed_runs"], me.0["failed_runs"]);
    let lines = |s: &str| -> Vec<String> {
        s.lines()
            .filter(|l| l.starts_with("montecarlo: member ") || l.contains("members failed"))
            .map(String::from)
            .collect()
    };
    assert_eq!(lines(&cs.1), lines(&me.1), "the same report on stderr");
    assert!(!lines(&me.1).is_empty(), "{}", me.1);
}
