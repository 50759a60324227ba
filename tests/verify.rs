//! `aem verify` on the packaged FMUs: the benchmark cases pass, a perturbed case fails naming
//! the variable, a single FMU selects its own cases, and JUnit XML is written.

use std::path::{Path, PathBuf};
use std::process::Command;

use aem::system::fmu_dir;

fn aem() -> Command {
    Command::new(env!("CARGO_BIN_EXE_aem"))
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn require_fmus() {
    for id in ["ChipSatEntry", "ChipSatThermal", "ChipSatPower"] {
        let p = fmu_dir().join(format!("{id}.fmu"));
        assert!(
            p.is_file(),
            "{} is missing: run `cargo xtask fmu` first (run-tests.sh does)",
            p.display()
        );
    }
}

fn assert_success(o: &std::process::Output) -> String {
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    stdout
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aem-verify-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn copy_case(case: &str, to: &Path) -> PathBuf {
    let src = repo().join("tests/benchmarks").join(case);
    let dst = to.join(case);
    std::fs::create_dir_all(&dst).unwrap();
    for f in ["options.toml", "reference.csv"] {
        std::fs::copy(src.join(f), dst.join(f)).unwrap();
    }
    dst
}

#[test]
fn every_benchmark_case_passes_and_junit_is_written() {
    require_fmus();
    let junit = tmp("junit").join("verify.xml");
    let o = aem()
        .args(["verify"])
        .arg(fmu_dir())
        .arg("--junit")
        .arg(&junit)
        .output()
        .unwrap();
    let stdout = assert_success(&o);
    for case in [
        "ard_earth",
        "chipsat_earth",
        "chipsat_venus",
        "table8_thickness",
        "thermal_analytic",
        "power_analytic",
        "venus_mission",
    ] {
        assert!(stdout.contains(case), "case {case} ran:\n{stdout}");
    }
    assert!(stdout.contains(" 0 failed"), "{stdout}");
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(xml.contains("failures=\"0\""));
    assert_eq!(
        xml.matches("<testcase ").count(),
        stdout.lines().filter(|l| l.ends_with("pass")).count()
    );
}

#[test]
fn a_perturbed_parameter_fails_and_names_the_variable() {
    require_fmus();
    let bench = tmp("perturbed");
    let case = copy_case("chipsat_venus", &bench);
    let opts = std::fs::read_to_string(case.join("options.toml")).unwrap();
    assert!(opts.contains("thickness = 25e-6"));
    std::fs::write(
        case.join("options.toml"),
        opts.replace("thickness = 25e-6", "thickness = 26e-6"),
    )
    .unwrap();
    let junit = bench.join("junit.xml");
    let o = aem()
        .args(["verify"])
        .arg(fmu_dir())
        .arg("--benchmarks")
        .arg(&bench)
        .arg("--junit")
        .arg(&junit)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    let failed: Vec<&str> = stdout.lines().filter(|l| l.ends_with("FAIL")).collect();
    assert!(
        failed
            .iter()
            .any(|l| l.contains("chipsat_venus") && l.contains("velocity")),
        "{stdout}"
    );
    let xml = std::fs::read_to_string(&junit).unwrap();
    assert!(
        xml.contains("<testcase classname=\"chipsat_venus\" name=\"velocity\">")
            && xml.contains("<failure message="),
        "{xml}"
    );
}

#[test]
fn a_single_fmu_runs_only_its_own_cases() {
    require_fmus();
    let o = aem()
        .arg("verify")
        .arg(fmu_dir().join("ChipSatPower.fmu"))
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{stdout}");
    assert!(
        stdout.contains("power_analytic")
            && !stdout.contains("chipsat_venus")
            && !stdout.contains("venus_mission"),
        "{stdout}"
    );
}

/// A relative FMU path is relative to the working directory (it used to be joined to each
/// case's folder, so every case failed with "FMU file ... does not exist").
#[test]
fn a_relative_fmu_path_is_taken_from_the_working_directory() {
    require_fmus();
    let dir = fmu_dir();
    let (parent, name) = (dir.parent().unwrap(), dir.file_name().unwrap());
    let o = aem()
        .arg("verify")
        .arg(Path::new(name).join("ChipSatPower.fmu"))
        .current_dir(parent)
        .env_remove("AEM_FMU_DIR")
        .output()
        .unwrap();
    let stdout = assert_success(&o);
    assert!(
        stdout.contains("power_analytic") && stdout.contains(" 0 failed"),
        "{stdout}"
    );
}

/// `aem verify <the FMU folder> --benchmarks bench [extra]`.
fn verify_set(bench: &Path, extra: &[&str]) -> std::process::Output {
    aem()
        .arg("verify")
        .arg(fmu_dir())
        .arg("--benchmarks")
        .arg(bench)
        .args(extra)
        .output()
        .unwrap()
}

#[test]
fn a_missing_reference_fails_the_case() {
    require_fmus();
    let bench = tmp("noref");
    let case = copy_case("power_analytic", &bench);
    std::fs::remove_file(case.join("reference.csv")).unwrap();
    let o = verify_set(&bench, &[]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    assert!(stdout.contains("reference.csv"), "{stdout}");
}

/// The coupled case carries its own copy of the mission's system file, so that the benchmark
/// set is self-contained; the copy is the example's, byte for byte.
#[test]
fn the_coupled_case_runs_a_copy_of_the_example_mission() {
    let case = repo().join("tests/benchmarks/venus_mission");
    let opts: toml::Value =
        toml::from_str(&std::fs::read_to_string(case.join("options.toml")).unwrap()).unwrap();
    assert_eq!(opts["system"].as_str(), Some("venus_mission.toml"));
    assert!(
        std::fs::read(repo().join("examples/venus_mission.toml")).unwrap()
            == std::fs::read(case.join("venus_mission.toml")).unwrap(),
        "copy examples/venus_mission.toml to {} (and regenerate the case's reference with \
         `aem verify --generate` if the mission changed)",
        case.display()
    );
}

#[test]
fn a_case_whose_system_leaves_the_benchmark_set_is_refused() {
    require_fmus();
    let bench = tmp("outside");
    std::fs::create_dir_all(bench.join("coupled")).unwrap();
    std::fs::write(
        bench.join("coupled/options.toml"),
        "system = \"../../examples/venus_mission.toml\"\nstop_time = 1.0\nstep_size = 1.0\n\
         [[compare]]\nvariable = \"entry.altitude\"\nrtol = 1e-5\natol = 1.0\n",
    )
    .unwrap();
    let o = verify_set(&bench, &[]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains(
            "system = \"../../examples/venus_mission.toml\" is outside the benchmark folder"
        ),
        "{stderr}"
    );
}

/// The cases with an exact solution carry the script that computes their reference without the
/// FMUs (`reference_script`), and the checked-in `reference.csv` is what it computes: the same
/// columns and time grid, every value to 1e-12 relative (a libm's last bits may differ).
#[test]
fn the_analytic_references_are_what_their_scripts_compute() {
    let cases = aem::verify::load_cases(&repo().join("tests/benchmarks")).unwrap();
    let scripted: Vec<&aem::verify::Case> = cases
        .iter()
        .filter(|c| c.options.reference_script.is_some())
        .collect();
    let names: Vec<&str> = scripted.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["power_analytic", "thermal_analytic"]);
    let Some(py) = aem_fmu_testkit::python_with(&[]) else {
        return;
    };
    let dir = tmp("scripts");
    for case in scripted {
        let script = case
            .dir
            .join(case.options.reference_script.as_ref().unwrap());
        let out = dir.join(format!("{}.csv", case.name));
        let o = Command::new(&py)
            .arg(&script)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert_success(&o);
        let table = |p: &Path| {
            let text = std::fs::read_to_string(p).unwrap();
            aem::verify::Table::parse(&text, &p.display().to_string()).unwrap()
        };
        let (computed, checked_in) = (table(&out), table(&case.dir.join("reference.csv")));
        assert_eq!(computed.names, checked_in.names, "{}", case.name);
        assert_eq!(computed.cols[0], checked_in.cols[0], "{}: time", case.name);
        for (k, name) in computed.names.iter().enumerate().skip(1) {
            for (i, (a, b)) in computed.cols[k].iter().zip(&checked_in.cols[k]).enumerate() {
                assert!(
                    (a - b).abs() <= 1e-12 * a.abs().max(b.abs()),
                    "{}: {name} at row {i}: the script computes {a}, reference.csv has {b} \
                     (run `python3 {}`)",
                    case.name,
                    script.display()
                );
            }
            assert_eq!(computed.cols[k].len(), checked_in.cols[k].len());
        }
    }
}

/// `aem verify --generate` regenerates the other cases from the FMUs but keeps the exact
/// references.
#[test]
fn generate_keeps_a_scripted_reference() {
    require_fmus();
    let bench = tmp("generate");
    let case = copy_case("power_analytic", &bench);
    let before = std::fs::read(case.join("reference.csv")).unwrap();
    let stdout = assert_success(&verify_set(&bench, &["--generate"]));
    assert!(
        stdout.contains("kept") && stdout.contains("reference.py"),
        "{stdout}"
    );
    assert_eq!(std::fs::read(case.join("reference.csv")).unwrap(), before);
    assert!(!case.join("reference.md").exists());
}
