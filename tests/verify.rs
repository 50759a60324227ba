//! `aem verify` on the packaged FMUs: the benchmark cases pass; a perturbed case fails with the
//! exact text (case, variable, abscissa, got/reference with units, error > tolerance); a missing
//! column names its side; a broken options.toml fails only its case; a single FMU selects its
//! own cases; the JUnit XML (read back with quick-xml) has times, tables, failures and errors.

use std::collections::BTreeMap;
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
        "venus_mission_me",
    ] {
        assert!(stdout.contains(case), "case {case} ran:\n{stdout}");
    }
    assert!(stdout.contains(" 0 failed"), "{stdout}");
    assert!(
        stdout.ends_with(&format!("JUnit: {}\n", junit.display())),
        "{stdout}"
    );
    let (top, suites) = read_junit(&junit);
    assert_eq!([&top["failures"], &top["errors"]], ["0", "0"]);
    assert_eq!(suites.len(), 8);
    let testcases: Vec<&TestCase> = suites.iter().flat_map(|s| &s.cases).collect();
    assert_eq!(
        testcases.len(),
        stdout.lines().filter(|l| l.ends_with("pass")).count()
    );
    assert!(testcases.iter().all(|c| c.problems.is_empty()));
    assert!(stdout.contains(&format!("\n{} passed, 0 failed\n", testcases.len())));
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
    let o = verify_set(&bench, &["--junit", junit.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    let failed: Vec<&str> = stdout.lines().filter(|l| l.ends_with("FAIL")).collect();
    assert!(
        failed
            .iter()
            .any(|l| l.contains("chipsat_venus") && l.contains("velocity")),
        "{stdout}"
    );
    let (_, suites) = read_junit(&junit);
    let velocity = suites[0]
        .cases
        .iter()
        .find(|c| c.attrs["name"] == "velocity")
        .unwrap();
    let (tag, message, _) = &velocity.problems[0];
    assert_eq!(tag, "failure");
    assert!(
        message.starts_with("chipsat_venus: velocity at altitude ")
            && message.contains(" km: got ")
            && stdout.contains(&format!("\n    {message}\n")),
        "{message}\n{stdout}"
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

/// The Model Exchange case's system file is the example's, byte for byte.
#[test]
fn the_model_exchange_case_runs_a_copy_of_the_example_mission() {
    let case = repo().join("tests/benchmarks/venus_mission_me");
    assert!(
        std::fs::read(repo().join("examples/venus_mission_me.toml")).unwrap()
            == std::fs::read(case.join("venus_mission_me.toml")).unwrap(),
        "copy examples/venus_mission_me.toml to {} (and regenerate the case's reference with \
         `aem verify --generate`)",
        case.display()
    );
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
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    let said = format!(
        "    coupled: {}: key `system`: system = \"../../examples/venus_mission.toml\" is \
         outside the benchmark folder",
        bench.join("coupled/options.toml").display()
    );
    assert!(stdout.contains(&said), "{said}\n{stdout}");
}

/// The cases with an exact solution carry the script that computes their reference without the
/// FMUs (`reference_script`), and the checked-in `reference.csv` is what it computes: the same
/// columns and time grid, every value to 1e-12 relative (a libm's last bits may differ).
#[test]
fn the_analytic_references_are_what_their_scripts_compute() {
    let cases = aem::verify::load_cases(&repo().join("tests/benchmarks"))
        .unwrap()
        .into_iter()
        .collect::<Result<Vec<_>, _>>()
        .unwrap();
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

/// A JUnit testsuite as read back: its attributes, testcases and `<system-out>`.
#[derive(Debug, Default)]
struct Suite {
    attrs: BTreeMap<String, String>,
    cases: Vec<TestCase>,
    system_out: String,
}

#[derive(Debug, Default)]
struct TestCase {
    attrs: BTreeMap<String, String>,
    /// (`failure` or `error`, its message, its text).
    problems: Vec<(String, String, String)>,
}

/// The testsuites element's attributes and its testsuites, parsed with quick-xml.
fn read_junit(path: &Path) -> (BTreeMap<String, String>, Vec<Suite>) {
    use quick_xml::events::{BytesStart, Event};
    let xml = std::fs::read_to_string(path).unwrap();
    let mut r = quick_xml::Reader::from_str(&xml);
    let attrs = |e: &BytesStart| -> BTreeMap<String, String> {
        e.attributes()
            .map(|a| {
                let a = a.unwrap();
                let key = String::from_utf8(a.key.as_ref().to_vec()).unwrap();
                (key, a.unescape_value().unwrap().into_owned())
            })
            .collect()
    };
    let (mut top, mut suites) = (BTreeMap::new(), Vec::<Suite>::new());
    // Inside <system-out>, inside <failure> or <error>.
    let (mut in_out, mut in_problem) = (false, false);
    loop {
        let (e, empty) = match r.read_event().unwrap() {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) => {
                match e.name().as_ref() {
                    b"system-out" => in_out = false,
                    b"failure" | b"error" => in_problem = false,
                    _ => {}
                }
                continue;
            }
            Event::Text(t) => {
                let t = t.unescape().unwrap();
                let suite = suites.last_mut();
                if in_out {
                    suite.unwrap().system_out += &t;
                } else if in_problem {
                    let case = suite.unwrap().cases.last_mut().unwrap();
                    case.problems.last_mut().unwrap().2 += &t;
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        match e.name().as_ref() {
            b"testsuites" => top = attrs(&e),
            b"testsuite" => suites.push(Suite {
                attrs: attrs(&e),
                ..Default::default()
            }),
            b"testcase" => {
                let suite = suites.last_mut().expect("a testcase inside a testsuite");
                suite.cases.push(TestCase {
                    attrs: attrs(&e),
                    problems: vec![],
                })
            }
            tag @ (b"failure" | b"error") => {
                let tag = String::from_utf8(tag.to_vec()).unwrap();
                let message = attrs(&e).remove("message").expect("a message");
                let case = suites.last_mut().unwrap().cases.last_mut().unwrap();
                case.problems.push((tag, message, String::new()));
                in_problem = !empty;
            }
            b"system-out" => in_out = !empty,
            _ => {}
        }
    }
    (top, suites)
}

/// A `time` attribute: present and a non-negative number of seconds.
fn assert_time(attrs: &BTreeMap<String, String>) {
    let t: f64 = attrs
        .get("time")
        .unwrap_or_else(|| panic!("no time in {attrs:?}"))
        .parse()
        .unwrap();
    assert!(t >= 0.0, "{attrs:?}");
}

/// Copies `case` and multiplies its reference's `column` by `factor`.
fn scale_column(case: &str, to: &Path, column: &str, factor: f64) {
    let dir = copy_case(case, to);
    let path = dir.join("reference.csv");
    let t = aem::verify::Table::read(&path).unwrap();
    let mut t2 = t.clone();
    let k = t.names.iter().position(|n| n == column).unwrap();
    t2.cols[k] = t.cols[k].iter().map(|y| y * factor).collect();
    std::fs::write(&path, t2.to_csv()).unwrap();
}

/// The table row of `case` and `variable`, split into its cells.
fn row<'a>(stdout: &'a str, case: &str, variable: &str) -> Vec<&'a str> {
    let cells = stdout
        .lines()
        .map(|l| {
            l.split("  ")
                .map(str::trim)
                .filter(|c| !c.is_empty())
                .collect::<Vec<_>>()
        })
        .find(|c| c.len() > 2 && c[0] == case && c[1] == variable);
    cells.unwrap_or_else(|| panic!("no row {case} {variable}:\n{stdout}"))
}

/// ARD's altitude reference 1 % high: the worst point is the start (the largest altitude, the
/// initial value, which the FMU gives exactly), and the failure says all of it.
const ARD_FAILURE: &str = "ard_earth: altitude at time 0 s: got 120000 m, reference 121200 m, \
                           error 1200 > tolerance 2.2";

#[test]
fn a_scaled_reference_column_gives_the_exact_failure_text() {
    require_fmus();
    let bench = tmp("scaled");
    scale_column("ard_earth", &bench, "altitude", 1.01);
    let junit = bench.join("junit.xml");
    let o = verify_set(&bench, &["--junit", junit.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains(&format!("\n    {ARD_FAILURE}\n")),
        "{ARD_FAILURE}\n{stdout}"
    );
    assert_eq!(
        row(&stdout, "ard_earth", "altitude"),
        [
            "ard_earth",
            "altitude",
            "m",
            "1200",
            "1200",
            "2.21",
            "time 0 s",
            "FAIL"
        ]
    );
    assert_eq!(row(&stdout, "ard_earth", "velocity")[7], "pass");
    assert!(stdout.contains("2 passed, 1 failed\n"), "{stdout}");
    let (top, suites) = read_junit(&junit);
    assert_eq!(
        (top["tests"].as_str(), top["failures"].as_str()),
        ("3", "1")
    );
    let failures: Vec<(&str, &str)> = suites[0]
        .cases
        .iter()
        .flat_map(|c| &c.problems)
        .map(|(tag, message, _)| (tag.as_str(), message.as_str()))
        .collect();
    assert_eq!(failures, [("failure", ARD_FAILURE)]);
}

#[test]
fn a_missing_column_names_the_side_that_lacks_it_and_shows_no_error() {
    require_fmus();
    let bench = tmp("missing");
    let case = copy_case("chipsat_venus", &bench);
    // The reference without mach; drag_coefficient renamed, on both sides, to a variable the
    // FMU does not have.
    let reference = aem::verify::Table::read(&case.join("reference.csv")).unwrap();
    let mut t = reference.clone();
    let k = t.names.iter().position(|n| n == "mach").unwrap();
    t.names.remove(k);
    t.cols.remove(k);
    for n in &mut t.names {
        if n == "drag_coefficient" {
            *n = "drag_coef".into();
        }
    }
    std::fs::write(case.join("reference.csv"), t.to_csv()).unwrap();
    let opts = std::fs::read_to_string(case.join("options.toml")).unwrap();
    assert!(opts.contains("variable = \"drag_coefficient\""));
    std::fs::write(
        case.join("options.toml"),
        opts.replace(
            "variable = \"drag_coefficient\"",
            "variable = \"drag_coef\"",
        ),
    )
    .unwrap();
    let o = verify_set(&bench, &[]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    for (variable, said) in [
        ("mach", "chipsat_venus: the reference lacks column `mach`"),
        (
            "drag_coef",
            "chipsat_venus: the FMU result lacks column `drag_coef`",
        ),
    ] {
        assert!(
            stdout.contains(&format!("\n    {said}\n")),
            "{said}\n{stdout}"
        );
        assert_eq!(
            row(&stdout, "chipsat_venus", variable)[3..],
            ["missing", "missing", "missing", "-", "FAIL"],
            "{stdout}"
        );
    }
    assert_eq!(row(&stdout, "chipsat_venus", "velocity")[7], "pass");
    assert!(stdout.contains("2 passed, 2 failed\n"), "{stdout}");
}

/// A set with a good case, three broken options.toml, a case the FMU cannot run and a
/// failing case: each broken case fails alone, naming its file and key; the others run; the
/// JUnit file has every case with its time, its table and its failures and errors.
#[test]
fn a_bad_options_toml_fails_only_its_case_and_junit_is_written() {
    require_fmus();
    let bench = tmp("bad-options");
    copy_case("power_analytic", &bench);
    scale_column("ard_earth", &bench, "altitude", 1.01);
    let good = std::fs::read_to_string(bench.join("power_analytic/options.toml")).unwrap();
    let write_case = |name: &str, from: &str, to: &str| {
        assert!(good.contains(from), "{from}");
        let dir = bench.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        let reference = bench.join("power_analytic/reference.csv");
        std::fs::copy(reference, dir.join("reference.csv")).unwrap();
        std::fs::write(dir.join("options.toml"), good.replacen(from, to, 1)).unwrap();
        dir.join("options.toml").display().to_string()
    };
    let line_of = |what: &str| good.lines().position(|l| l.starts_with(what)).unwrap() + 1;
    let wrong_type = write_case("bad_type", "stop_time = 0.2\n", "stop_time = \"0.2 s\"\n");
    let unknown_key = write_case(
        "bad_key",
        "[[compare]]\n",
        "[[compare]]\ntolerence = 1e-3\n",
    );
    let wrong_parameter = write_case("bad_parameter", "esr = 0.0\n", "esr = \"none\"\n");
    let out_of_range = write_case("bad_range", "esr = 0.0\n", "esr = -1.0\n");
    // Within every declared range, but below min_voltage (1.8 V): the FMU refuses it.
    write_case(
        "fmu_error",
        "esr = 0.0\n",
        "esr = 0.0\ninitial_voltage = 1.0\n",
    );
    let said = [
        format!(
            "bad_key: {unknown_key}: line {}, key `compare.tolerence`: unknown field \
             `tolerence`, expected one of `variable`, `rtol`, `atol`",
            line_of("[[compare]]") + 1
        ),
        format!(
            "bad_parameter: {wrong_parameter}: key `parameters.esr`: 'esr' is a Real variable, \
             got \"none\""
        ),
        format!(
            "bad_type: {wrong_type}: line {}, key `stop_time`: invalid type: string \"0.2 s\", \
             expected f64",
            line_of("stop_time")
        ),
        "fmu_error: the simulation failed: fmu: fmi2ExitInitializationMode: returned fmi2Error"
            .into(),
        format!(
            "bad_range: {out_of_range}: key `parameters.esr`: esr = -1 Ohm is below the minimum \
             0 Ohm"
        ),
    ];
    let junit = bench.join("junit.xml");
    let o = verify_set(&bench, &["--junit", junit.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    for (case, stage, s) in [
        ("bad_key", "options.toml", &said[0]),
        ("bad_parameter", "options.toml", &said[1]),
        ("bad_type", "options.toml", &said[2]),
        ("fmu_error", "simulation", &said[3]),
        ("bad_range", "options.toml", &said[4]),
    ] {
        assert_eq!(
            row(&stdout, case, stage)[2..],
            ["-", "-", "-", "-", "-", "ERROR"]
        );
        assert!(stdout.contains(&format!("\n    {s}\n")), "{s}\n{stdout}");
    }
    for v in [
        "voltage",
        "stored_energy",
        "brownout_time",
        "bits_transmitted",
    ] {
        assert_eq!(row(&stdout, "power_analytic", v)[7], "pass", "{stdout}");
    }
    assert!(
        stdout.contains(&format!("\n    {ARD_FAILURE}\n")),
        "{stdout}"
    );
    assert!(
        stdout.contains("\n6 passed, 1 failed, 5 cases could not run\n"),
        "{stdout}"
    );
    assert!(
        stdout.ends_with(&format!("JUnit: {}\n", junit.display())),
        "{stdout}"
    );

    let (top, suites) = read_junit(&junit);
    assert_time(&top);
    let counts = |a: &BTreeMap<String, String>| {
        ["tests", "failures", "errors"].map(|k| a[k].parse::<usize>().unwrap())
    };
    assert_eq!(counts(&top), [12, 1, 5]);
    let names: Vec<&str> = suites.iter().map(|s| s.attrs["name"].as_str()).collect();
    assert_eq!(
        names,
        [
            "ard_earth",
            "bad_key",
            "bad_parameter",
            "bad_range",
            "bad_type",
            "fmu_error",
            "power_analytic"
        ]
    );
    for s in &suites {
        assert_time(&s.attrs);
        let name = &s.attrs["name"];
        assert!(
            s.system_out.starts_with("case ") && s.system_out.contains(&format!("\n{name} ")),
            "{name}: {}",
            s.system_out
        );
        for c in &s.cases {
            assert_time(&c.attrs);
            assert_eq!(&c.attrs["classname"], name);
        }
    }
    // (testcase, failure or error, message) of a testsuite.
    let problems = |suite: &Suite| -> Vec<(String, String, String)> {
        let mut out = Vec::new();
        for c in &suite.cases {
            for (tag, message, _) in &c.problems {
                out.push((c.attrs["name"].clone(), tag.clone(), message.clone()));
            }
        }
        out
    };
    let one = |testcase: &str, tag: &str, message: &str| {
        vec![(testcase.to_string(), tag.to_string(), message.to_string())]
    };
    // One failure per failing variable, with the text of the report.
    assert_eq!(
        problems(&suites[0]),
        one("altitude", "failure", ARD_FAILURE)
    );
    assert_eq!(counts(&suites[0].attrs), [3, 1, 0]);
    // The suites bad_key, bad_parameter, bad_range, bad_type: said[0], [1], [4], [2].
    for (k, s) in [&said[0], &said[1], &said[4], &said[2]]
        .into_iter()
        .enumerate()
    {
        assert_eq!(problems(&suites[k + 1]), one("options.toml", "error", s));
        assert_eq!(counts(&suites[k + 1].attrs), [1, 0, 1]);
    }
    assert_eq!(problems(&suites[5]), one("simulation", "error", &said[3]));
    // The whole message, with the FMU's log, is the error's text.
    let text = &suites[5].cases[0].problems[0].2;
    assert!(
        text.starts_with(&said[3]) && text.contains("parameter 'initial_voltage' must be"),
        "{text}"
    );
    assert!(problems(&suites[6]).is_empty());
    assert_eq!(counts(&suites[6].attrs), [4, 0, 0]);
}

/// A run that stops before its cases (no FMU in the folder) still leaves a JUnit file, with
/// the error.
#[test]
fn junit_is_written_when_the_run_stops_early() {
    let dir = tmp("no-fmus");
    let junit = dir.join("junit.xml");
    let o = aem()
        .arg("verify")
        .arg(&dir)
        .arg("--junit")
        .arg(&junit)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    let said = format!(
        "{}: no .fmu files (given on the command line)",
        dir.display()
    );
    assert!(stderr.contains(&said), "{stderr}");
    let (top, suites) = read_junit(&junit);
    assert_eq!(top["errors"], "1");
    let (tag, message, _) = &suites[0].cases[0].problems[0];
    assert_eq!((tag.as_str(), message), ("error", &said));
}

/// The README's minimal `options.toml` for a user's own cases: `--generate` makes its
/// reference (and says where), and the case then passes.
#[test]
fn the_readme_minimal_case_generates_and_passes() {
    require_fmus();
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let after = readme
        .split_once("A minimal `options.toml`")
        .expect("the README's minimal options.toml")
        .1;
    let toml = after
        .split_once("```toml\n")
        .and_then(|(_, rest)| rest.split_once("```"))
        .unwrap()
        .0;
    let bench = tmp("readme");
    let case = bench.join("my_entry");
    std::fs::create_dir_all(&case).unwrap();
    std::fs::write(case.join("options.toml"), toml).unwrap();
    let stdout = assert_success(&verify_set(&bench, &["--generate"]));
    assert_eq!(
        stdout,
        format!(
            "generated {}\ngenerated {}\n",
            case.join("reference.csv").display(),
            case.join("reference.md").display()
        )
    );
    let stdout = assert_success(&verify_set(&bench, &[]));
    assert_eq!(row(&stdout, "my_entry", "altitude")[2], "m");
    assert!(stdout.ends_with("\n1 passed, 0 failed\n"), "{stdout}");
}
