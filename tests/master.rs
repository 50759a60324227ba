//! The co-simulation master on the AemDahlquist test FMU (x' = -k x + u, exact per step):
//! coupling against the exact discrete solution of the Jacobi scheme, termination, FMU errors
//! with their log, and broken system files.

use std::path::PathBuf;

use aem::master::{prepare, run_file};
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
    let (who, t) = out.terminated_by.clone().unwrap();
    assert_eq!(who, "a");
    assert!((t - 0.5).abs() < 1e-12, "{t}");
    assert_eq!(out.steps, 5);
    assert_eq!(out.metrics["end"], Some(t));
}

#[test]
fn fmu_error_is_reported_with_its_log_and_rows_are_kept() {
    require_fmu("AemDahlquist");
    let text = TWO.replace("x0 = 0.0", "x0 = 0.0\nfault = 2");
    let mut csv = Vec::new();
    let out = run_file(&write_system("fault", &text), Some(&mut csv), |_| {}).unwrap();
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
    let e = refused("param-type", &TWO.replace("k = 1.5", "k = \"fast\""));
    assert!(
        e.contains("fmus.a.parameters.k") && e.contains("Real"),
        "{e}"
    );
    let e = refused("param-output", &TWO.replace("k = 1.5", "x = 1.5"));
    assert!(
        e.contains("fmus.a.parameters.x") && e.contains("Output"),
        "{e}"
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
