//! `aem sweep` and `aem montecarlo`: Table 8 by default, the CSV layout, reproducibility from
//! the seed, independence from the number of workers, and the statistics.

use std::path::{Path, PathBuf};
use std::process::Command;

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

fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    (
        header,
        lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect(),
    )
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
    let run = |name: &str, seed: &str, jobs: &str| {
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
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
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
    // A bare 25 µm chip exceeds 398 K in the pulse; within the hour no member reaches 47 km,
    // so none has power left there.
    assert_eq!(stats["fraction_under_thermal_limits"].as_f64(), Some(0.0));
    assert_eq!(stats["fraction_with_power_at_47km"].as_f64(), Some(0.0));
    assert!(
        a.join("stats.csv").is_file()
            && a.join("histogram_peak_entry_chip_temperature_K.png")
                .is_file()
    );
    // The drawn parameters follow the documented generator.
    let first: Vec<f64> = rows[0][..2].iter().map(|x| x.parse().unwrap()).collect();
    let dists = [
        aem::campaign::Distribution::parse("lognormal:0:0.1").unwrap(),
        aem::campaign::Distribution::parse("normal:7237:20").unwrap(),
    ];
    assert_eq!(aem::campaign::draw_members(&dists, 1, 7)[0], first);
}
