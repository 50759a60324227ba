//! The main job, `aem mission`: headline metrics in summary.json, the CSV and the plots; the
//! thermal energy balance over the whole coupled entry; the paper's numbers through the FMUs.

use std::process::Command;

use aem::system::fmu_dir;

#[test]
fn mission_writes_summary_csv_and_plots() {
    for id in ["ChipSatEntry", "ChipSatThermal", "ChipSatPower"] {
        assert!(
            fmu_dir().join(format!("{id}.fmu")).is_file(),
            "run `cargo xtask fmu` first (run-tests.sh does)"
        );
    }
    let out = std::env::temp_dir().join(format!("aem-mission-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    // Progress is on (no --quiet); stderr is a pipe, so it comes as plain lines.
    let o = Command::new(env!("CARGO_BIN_EXE_aem"))
        .args(["mission", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stdout}\n{stderr}");
    assert!(!stderr.contains('\r'), "no carriage returns: {stderr:?}");
    let progress: Vec<&str> = stderr
        .lines()
        .filter(|l| l.starts_with("mission: "))
        .collect();
    let (done, counts) = progress.split_last().expect("progress lines");
    assert!(done.starts_with("mission: done in "), "{stderr}");
    for l in counts {
        assert!(
            l.contains("/300000 s simulated (") && l.contains(" s simulated/s"),
            "a plain count line: {l}"
        );
    }
    // The headline: the outcome first, every value starting in the same column.
    let table: Vec<&str> = stdout
        .lines()
        .skip_while(|l| !l.starts_with("outcome "))
        .take(9)
        .collect();
    assert_eq!(
        table[0].split_whitespace().collect::<Vec<_>>(),
        ["outcome", "impact"]
    );
    let col = |l: &str| {
        let end = l.find("  ").unwrap_or_else(|| panic!("padded: {l}"));
        end + l[end..].len() - l[end..].trim_start().len()
    };
    let c0 = col(table[0]);
    assert_eq!(c0, "peak chip temperature, entry pulse".len() + 2);
    for l in &table {
        assert_eq!(col(l), c0, "aligned: {l}\n{stdout}");
    }
    for label in [
        "time to surface",
        "useful time at 47-51 km",
        "peak acceleration load",
        "peak heat flux",
        "peak chip temperature",
        "brown-out time",
        "data returned before brown-out",
    ] {
        assert!(
            stdout.contains(label),
            "headline '{label}' printed:\n{stdout}"
        );
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let get = |k: &str| {
        s[k].as_f64()
            .unwrap_or_else(|| panic!("summary.json has {k}: {s}"))
    };
    // Entry numbers: the paper's, through the FMU inside the coupled system.
    assert!((get("time_to_ground_s") / 3600.0 - 69.0).abs() / 69.0 < 0.03);
    assert!((get("useful_time_s") / 3600.0 - 1.61).abs() / 1.61 < 0.05);
    assert!((get("peak_acceleration_load") - 11.3).abs() / 11.3 < 0.07);
    // Thermal: the free-molecular pulse peaks near 1 W/cm²; a bare 25 µm chip at ε = 0.8
    // peaks at roughly 550–600 K in the pulse and ends at the 735 K surface temperature.
    let q = get("peak_heat_flux_W_m2");
    assert!(q > 0.7e4 && q < 1.3e4, "{q}");
    let t_entry = get("peak_entry_chip_temperature_K");
    assert!(t_entry > 550.0 && t_entry < 600.0, "{t_entry}");
    assert!((get("peak_chip_temperature_K") - 735.3).abs() < 1.0);
    // Power: 0.16 mJ usable between 2.7 V and 1.8 V, drained by the 5 µW sleeping MCU (plus
    // 1e-7 S leakage) in about half a minute.
    let tb = get("brownout_time_s");
    assert!(tb > 25.0 && tb < 35.0, "{tb}");
    assert_eq!(get("bits_transmitted"), 0.0);
    assert!(s["bits_transmitted"].is_number() && s["error"].is_null());
    assert_eq!(s["outcome"], "impact");
    assert_eq!(s["terminated_by"]["fmu"], "entry");
    assert_eq!(s["terminated_by"]["time_s"], s["time_to_ground_s"]);
    // Plain notation with units: 4 significant digits, no exponent.
    let t_entry_text = format!(
        "{} K",
        aem::master::plain(get("peak_entry_chip_temperature_K"), 4)
    );
    assert!(
        stdout.contains(&format!(
            "peak chip temperature, entry pulse  {t_entry_text}\n"
        )),
        "{stdout}"
    );
    for png in [
        "altitude_vs_time.png",
        "speed_mach_vs_altitude.png",
        "cd_knudsen_vs_altitude.png",
        "acceleration_vs_altitude.png",
        "heat_flux_temperatures_vs_time.png",
        "voltage_energy_vs_time.png",
    ] {
        let bytes = std::fs::read(out.join(png)).unwrap_or_else(|_| panic!("{png} written"));
        assert_eq!(&bytes[1..4], b"PNG");
        let path = out.join(png).display().to_string();
        assert!(stdout.contains(&path), "{path} printed: {stdout}");
    }
    // The CSV holds every variable; the thermal energy balance closes over the whole entry.
    for f in ["summary.json", "mission.csv"] {
        let path = out.join(f).display().to_string();
        assert!(stdout.contains(&path), "{path} printed: {stdout}");
    }
    let cols = aem::mission::read_columns(
        &out.join("mission.csv"),
        &[
            "time",
            "thermal.absorbed_energy",
            "thermal.radiated_energy",
            "thermal.convected_energy",
            "thermal.stored_energy",
            "thermal.energy_balance_residual",
        ],
    )
    .unwrap();
    let n = cols[0].len();
    assert!(n > 5000);
    let (absorbed, radiated, convected, stored) = (
        cols[1][n - 1],
        cols[2][n - 1],
        cols[3][n - 1],
        cols[4][n - 1],
    );
    // absorbed − radiated − convected (lost to the gas; negative when the hot gas heats the
    // chip) = stored (the enthalpy change since the start, from the closed-form c_p integral,
    // independent of the integrator), to the integration tolerance.
    assert_eq!(cols[4][0], 0.0);
    let scale = absorbed.abs().max(radiated.abs()).max(convected.abs());
    let imbalance = absorbed - radiated - convected - stored;
    assert!(imbalance.abs() < 1e-6 * scale, "absorbed {absorbed} radiated {radiated} convected {convected} stored {stored}: {imbalance}");
    assert!(
        (cols[5][n - 1] - imbalance).abs() < 1e-9 * scale,
        "the FMU's own residual agrees"
    );
    assert!(
        convected < 0.0,
        "the hot lower atmosphere heats the chip over the descent: {convected}"
    );
}
