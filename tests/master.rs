//! The co-simulation master on the AemDahlquist test FMU (x' = -k x + u, exact per step):
//! coupling against the exact discrete solution of the Jacobi scheme, termination, FMU errors
//! with their log, and broken system files.

use std::path::PathBuf;

use aem::master::{prepare, run_file, Outcome, Overrides};
use aem::system::ParamValue;
use aem::system::{fmu_dir, SystemFile};

fn require_fmu(id: &str) -> PathBuf {
    let p = fmu_dir().join(format!("{id}.fmu"));
    assert!(
        p.is_file(),
        "{} is missing: run `cargo xtask fmu` first (run-tests.sh does)",
        p.display()
    );
    p
}

fn write_system(name: &str, text: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aem-master-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join("system.toml");
    std::fs::write(&p, text).unwrap();
    p
}

const TWO: &str = r#"
[experiment]
start_time = 0.0
stop_time = 2.0
step_size = 0.1

[fmus.a]
fmu = "AemDahlquist"
[fmus.a.parameters]
k = 1.5
x0 = 1.0

[fmus.b]
fmu = "AemDahlquist"
[fmus.b.parameters]
k = 0.5
x0 = 0.0

[[connections]]
from = "a.x"
to = "b.u"

[metrics]
a_final = "final:a.x"
b_max = "max:b.x"
"#;

#[test]
fn coupled_dahlquist_matches_the_exact_jacobi_recurrence() {
    require_fmu("AemDahlquist");
    let path = write_system("two", TWO);
    let mut csv = Vec::new();
    let out = run_file(&path, Some(&mut csv), |_| {}).unwrap();
    assert!(out.error.is_none(), "{:?}", out.error);
    assert_eq!(out.steps, 20);
    // Nothing ended the run: the stop time did.
    assert_eq!(out.outcome, Outcome::TimeLimit);
    assert_eq!(
        out.reason().unwrap(),
        "outcome time_limit: the stop time 2 s was reached before any FMU ended the run (no impact); raise experiment.stop_time"
    );
    // a_{n+1} = a_n e^{-ka h}; b_{n+1} = b_n e^{-kb h} + a_n (1 - e^{-kb h}) / kb.
    let (ka, kb, h) = (1.5f64, 0.5f64, 0.1f64);
    let (mut a, mut b, mut bmax) = (1.0f64, 0.0f64, 0.0f64);
    let mut rows = vec![(0.0, a, b)];
    for n in 0..20 {
        let (ea, eb) = ((-ka * h).exp(), (-kb * h).exp());
        let a_new = a * ea;
        b = b * eb + a * (1.0 - eb) / kb;
        a = a_new;
        bmax = bmax.max(b);
        rows.push(((n + 1) as f64 * h, a, b));
    }
    assert!((out.metrics["a_final"].unwrap() - a).abs() < 1e-13);
    assert!((out.metrics["b_max"].unwrap() - bmax).abs() < 1e-13);
    let text = String::from_utf8(csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no column {name}"))
    };
    let (ct, cax, cbx, cbu) = (col("time"), col("a.x"), col("b.x"), col("b.u"));
    assert!(
        header.contains(&"a.k") && header.contains(&"b.steps") && header.contains(&"a.frozen"),
        "every variable: {header:?}"
    );
    let data: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(data.len(), 21);
    for (row, (t, a, b)) in data.iter().zip(&rows) {
        assert!((row[ct] - t).abs() < 1e-12);
        assert!((row[cax] - a).abs() < 1e-13, "a at {t}");
        assert!((row[cbx] - b).abs() < 1e-13, "b at {t}");
    }
    // The input shows the value it was given for the step that ended at this row's time.
    assert!((data[1][cbu] - 1.0).abs() < 1e-15);
}

#[test]
fn termination_inside_a_step_ends_the_run() {
    require_fmu("AemDahlquist");
    let text = TWO
        .replace("x0 = 1.0", "x0 = 1.0\nx_min = 0.5")
        .replace("[metrics]", "[metrics]\nend = \"terminated:a\"");
    let out = run_file(&write_system("term", &text), None, |_| {}).unwrap();
    assert!(out.error.is_none(), "{:?}", out.error);
    // x = e^{-1.5 t} < 0.5 first at the end of the step ending at t = 0.5.
    let end = out.terminated_by.clone().unwrap();
    assert_eq!(end.fmu, "a");
    let t = end.time_s;
    assert!((t - 0.5).abs() < 1e-12, "{t}");
    assert_eq!(out.steps, 5);
    assert_eq!(out.metrics["end"], Some(t));
    // An FMU ended the run and has no Boolean `escaped` (nor `impact`): the outcome is impact,
    // with the FMU's last log line.
    assert_eq!(out.outcome, Outcome::Impact);
    assert_eq!((end.impact, end.escaped), (None, None));
    assert_eq!(
        end.message.as_deref(),
        Some("fmi2DoStep: the model terminated the simulation at t=0.5")
    );
    assert_eq!(out.reason(), None);
}

#[test]
fn fmu_error_is_reported_with_its_log_and_rows_are_kept() {
    require_fmu("AemDahlquist");
    let text = TWO.replace("x0 = 0.0", "x0 = 0.0\nfault = 2");
    let mut csv = Vec::new();
    let out = run_file(&write_system("fault", &text), Some(&mut csv), |_| {}).unwrap();
    assert_eq!(out.outcome, Outcome::Error);
    let e = out.error.expect("the fault ends the run");
    assert!(e.call.starts_with("b: fmi2DoStep(t = 0"), "{e}");
    assert!(
        e.log.iter().any(|l| l.contains("fault injection: error")),
        "{e}"
    );
    let text = String::from_utf8(csv).unwrap();
    assert_eq!(
        text.lines().count(),
        2,
        "header and the initial row are kept"
    );
}

fn refused(name: &str, text: &str) -> String {
    let path = write_system(name, text);
    let sys = match SystemFile::load(&path) {
        Err(e) => return e.to_string(),
        Ok(s) => s,
    };
    match prepare(sys, path.parent().unwrap()) {
        Err(e) => e.to_string(),
        Ok(_) => panic!("{name}: accepted"),
    }
}

#[test]
fn broken_system_files_are_refused_naming_the_offender() {
    require_fmu("AemDahlquist");
    let e = refused("var", &TWO.replace("to = \"b.u\"", "to = \"b.uu\""));
    assert!(e.contains("'uu'") && e.contains("b.uu"), "{e}");
    let e = refused("inst", &TWO.replace("from = \"a.x\"", "from = \"c.x\""));
    assert!(e.contains("'c'"), "{e}");
    let e = refused(
        "causality",
        &TWO.replace("from = \"a.x\"", "from = \"a.u\""),
    );
    assert!(e.contains("a.u") && e.contains("output"), "{e}");
    let e = refused("to-output", &TWO.replace("to = \"b.u\"", "to = \"b.x\""));
    assert!(e.contains("b.x") && e.contains("input"), "{e}");
    let e = refused(
        "types",
        &TWO.replace("from = \"a.x\"", "from = \"a.steps\""),
    );
    assert!(
        e.contains("incompatible types") && e.contains("Integer") && e.contains("Real"),
        "{e}"
    );
    let e = refused("param", &TWO.replace("k = 1.5", "kk = 1.5"));
    assert!(e.contains("fmus.a.parameters.kk"), "{e}");
    assert_refused(&[
        (
            "param-type",
            "k = 1.5",
            "k = \"fast\"",
            "system file: fmus.a.parameters.k: 'k' is a Real variable, got \"fast\"",
        ),
        (
            "param-bool",
            "x0 = 1.0",
            "frozen = \"yes\"",
            "system file: fmus.a.parameters.frozen: 'frozen' is a Boolean variable, got \"yes\"",
        ),
    ]);
    let e = refused(
        "connected-and-set",
        &TWO.replace("x0 = 0.0", "x0 = 0.0\nu = \"fast\""),
    );
    assert!(e.contains("got \"fast\""), "{e}");
    assert!(!e.contains("Str("), "{e}");
    let e = refused("param-output", &TWO.replace("k = 1.5", "x = 1.5"));
    assert_eq!(
        e,
        "system file: fmus.a.parameters.x: 'x' has causality output, not a parameter or input"
    );
    let e = refused(
        "twice",
        &format!("{TWO}\n[[connections]]\nfrom = \"b.x\"\nto = \"b.u\"\n"),
    );
    assert!(e.contains("already fed"), "{e}");
    let e = refused("metric", &TWO.replace("\"final:a.x\"", "\"mean:a.x\""));
    assert!(e.contains("metric 'a_final'") && e.contains("mean"), "{e}");
    let e = refused("step", &TWO.replace("step_size = 0.1", "step_size = -1"));
    assert!(e.contains("experiment.step_size"), "{e}");
    let e = refused(
        "missing",
        &TWO.replace(
            "fmu = \"AemDahlquist\"\n[fmus.b.parameters]",
            "fmu = \"NoSuchModel\"\n[fmus.b.parameters]",
        ),
    );
    assert!(e.contains("fmus.b") && e.contains("NoSuchModel.fmu"), "{e}");
    let e = refused("key", &TWO.replace("stop_time", "stop_tme"));
    assert!(e.contains("stop_tme"), "{e}");
}

/// Every value a system file sets is checked against the declared [min, max] before
/// anything runs, the range in the declared unit.
#[test]
fn parameters_outside_their_declared_range_are_refused_before_the_run() {
    require_fmu("AemDahlquist");
    assert_refused(&[
        (
            "k-negative",
            "k = 1.5",
            "k = -1",
            "system file: a.k = -1 1/s is outside [0, 1000000] 1/s",
        ),
        (
            "fault",
            "x0 = 0.0",
            "x0 = 0.0\nfault = 7",
            "system file: b.fault = 7 is outside [0, 3]",
        ),
        (
            "x0",
            "x0 = 1.0",
            "x0 = 2e12",
            "system file: a.x0 = 2000000000000 is outside [-1000000000000, 1000000000000]",
        ),
        (
            "i32",
            "x0 = 0.0",
            "x0 = 0.0\nfault = 3000000000",
            "system file: fmus.b.parameters.fault: 3000000000 does not fit a 32-bit Integer",
        ),
        // `_deg` on a variable that is not an angle in rad, or on no variable.
        (
            "deg-not-rad",
            "k = 1.5",
            "k_deg = 1.5",
            "system file: fmus.a.parameters.k_deg: 'k' is declared with unit 1/s, not rad; a _deg key sets an angle in rad from degrees",
        ),
        (
            "deg-unknown",
            "k = 1.5",
            "kk_deg = 1.5",
            "system file: fmus.a.parameters.kk_deg: FMU 'a' has no variable 'kk' (nor 'kk_deg')",
        ),
    ]);
}

/// Each (name, text replaced in TWO, its replacement, the exact error).
fn assert_refused(cases: &[(&str, &str, &str, &str)]) {
    for (name, from, to, expected) in cases {
        assert_eq!(refused(name, &TWO.replace(from, to)), *expected, "{name}");
    }
}

/// An override is checked like a parameter of the system file: out of range, the run ends
/// with an error before any step.
#[test]
fn overrides_outside_their_range_end_the_run_before_any_step() {
    require_fmu("AemDahlquist");
    let path = write_system("override", TWO);
    let sys = SystemFile::load(&path).unwrap();
    let prepared = prepare(sys, path.parent().unwrap()).unwrap();
    let mut o = Overrides::new();
    o.entry("a".into())
        .or_default()
        .insert("k".into(), ParamValue::Real(2e6));
    let out = prepared.run_with(&o, None, |_| {});
    assert_eq!(out.outcome, Outcome::Error);
    assert_eq!(out.steps, 0);
    assert_eq!(
        out.error.unwrap().to_string(),
        "override: a.k = 2000000 1/s is outside [0, 1000000] 1/s"
    );
}

/// ChipSatEntry alone on Venus (examples/entry_venus.toml, 69 steps of 1 h), with extra
/// parameters.
fn entry_system(name: &str, extra: &str) -> PathBuf {
    require_fmu("ChipSatEntry");
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/entry_venus.toml"),
    )
    .unwrap()
    .replace("thickness = 25e-6", &format!("thickness = 25e-6\n{extra}"));
    write_system(name, &text)
}

fn entry_refused(name: &str, extra: &str) -> String {
    let path = entry_system(name, extra);
    let e = run_file(&path, None, |_| {}).expect_err("refused");
    let e = e.to_string();
    let prefix = format!("{}: ", path.display());
    assert!(e.starts_with(&prefix), "{e}");
    e[prefix.len()..].to_string()
}

/// Angles: `gamma0 = 5` (rad) is refused with a hint, `gamma0_deg = 5` sets 5·π/180 rad
/// exactly, both keys or a range error in degrees are refused, all before any step.
#[test]
fn angles_in_degrees_and_radians() {
    assert_eq!(
        entry_refused("gamma-rad", "gamma0 = 5"),
        "entry.gamma0 = 5 rad is outside [-1.5708, 1.5708] rad ([-90, 90] deg); for degrees write gamma0_deg = 5"
    );
    assert_eq!(
        entry_refused("gamma-rad-far", "gamma0 = 500"),
        "entry.gamma0 = 500 rad is outside [-1.5708, 1.5708] rad ([-90, 90] deg)"
    );
    assert_eq!(
        entry_refused("gamma-deg-far", "gamma0_deg = 100"),
        "entry.gamma0_deg = 100 deg is outside [-90, 90] deg ([-1.5708, 1.5708] rad)"
    );
    assert_eq!(
        entry_refused("gamma-both", "gamma0 = 0.1\ngamma0_deg = 5"),
        "fmus.entry.parameters: both 'gamma0' and 'gamma0_deg' set 'gamma0'; keep one"
    );
    assert_eq!(
        entry_refused("h0-deg", "h0_deg = 5"),
        "fmus.entry.parameters.h0_deg: 'h0' is declared with unit m, not rad; a _deg key sets an angle in rad from degrees"
    );
    // Just past a bound: enough digits to tell the value from it, the display unit too.
    assert_eq!(
        entry_refused("aoa", "angle_of_attack = 1.5708"),
        "entry.angle_of_attack = 1.5708 rad is outside [0, 1.570796] rad ([0, 90] deg)"
    );
    assert_eq!(
        entry_refused("h0-negative", "h0 = -5"),
        "entry.h0 = -5 m is below the minimum 0 m (0 km)"
    );
    let deg = run_file(&entry_system("deg", "gamma0_deg = 5"), None, |_| {}).unwrap();
    let rad = run_file(
        &entry_system("rad", &format!("gamma0 = {}", 5f64.to_radians())),
        None,
        |_| {},
    )
    .unwrap();
    assert_eq!(deg.outcome, Outcome::Impact, "{:?}", deg.error);
    let (a, b) = (
        deg.metrics["time_to_ground_s"].unwrap(),
        rad.metrics["time_to_ground_s"].unwrap(),
    );
    assert_eq!(a.to_bits(), b.to_bits(), "{a} vs {b}");
    let zero = run_file(&entry_system("zero", ""), None, |_| {}).unwrap();
    assert_ne!(
        zero.metrics["time_to_ground_s"],
        deg.metrics["time_to_ground_s"]
    );
}
