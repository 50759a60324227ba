//! The Python examples against the Rust tools, on the same FMU binaries:
//!
//! * `examples/venus_mission_fmpy.py` (the coupled Venus mission scripted with FMPy's
//!   low-level API) against the Rust master (`aem::master`): metrics and the common CSV columns
//!   agree to 1e-12 relative, on a shortened mission (stop time 3600 s) and on the full one
//!   (summary metrics);
//! * `examples/swarm_dask.py` (Monte Carlo on a Dask `LocalCluster`) against
//!   `aem montecarlo`: for the same seed the members' parameter values agree to 1e-15
//!   relative, their metrics to 1e-12, and stats.json to 1e-9; also through `--scheduler` on
//!   a cluster of a scheduler and two workers on separate network hosts (network namespaces;
//!   root and iproute2: an ignored test, run by run-tests.sh as a step of its own).
//!
//! Python is `$AEM_PYTHON`, else `<repo>/.venv/bin/python` (`scripts/setup.sh --python`), and
//! needs FMPy (and dask.distributed for the swarm). The FMUs are those of
//! [`aem::system::fmu_dir`] (`cargo xtask fmu`). Without Python or FMUs a test is skipped with
//! a message, unless `AEM_REQUIRE_FMPY=1`, which makes it fail instead
//! ([`aem_fmu_testkit::python_with`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use aem::master::prepare;
use aem::system::{fmu_dir, SystemFile};

const FMUS: [&str; 3] = ["ChipSatEntry", "ChipSatThermal", "ChipSatPower"];

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Python that can import `modules`, with the FMUs packaged; or None (skipped) / a panic
/// (`AEM_REQUIRE_FMPY=1`), see [`aem_fmu_testkit::python_with`].
fn setup(modules: &[&str]) -> Option<PathBuf> {
    let py = aem_fmu_testkit::python_with(modules)?;
    let missing: Vec<String> = FMUS
        .iter()
        .map(|id| fmu_dir().join(format!("{id}.fmu")))
        .filter(|p| !p.is_file())
        .map(|p| p.display().to_string())
        .collect();
    if !missing.is_empty() {
        aem_fmu_testkit::skip(&format!(
            "missing FMUs {} (cargo xtask fmu)",
            missing.join(", ")
        ));
        return None;
    }
    Some(py)
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("python_examples-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// examples/venus_mission.toml with another stop time, written into `dir`.
fn mission_system(dir: &Path, stop_time: Option<f64>) -> PathBuf {
    example_system(dir, "venus_mission.toml", stop_time)
}

/// examples/NAME with another stop time, written into `dir`.
fn example_system(dir: &Path, name: &str, stop_time: Option<f64>) -> PathBuf {
    let src = workspace().join("examples").join(name);
    let mut table: toml::Table = toml::from_str(&std::fs::read_to_string(&src).unwrap()).unwrap();
    if let Some(stop) = stop_time {
        table["experiment"]
            .as_table_mut()
            .unwrap()
            .insert("stop_time".into(), toml::Value::Float(stop));
    }
    let p = dir.join(name);
    std::fs::write(&p, toml::to_string(&table).unwrap()).unwrap();
    p
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    a == b || (a - b).abs() <= rel * a.abs().max(b.abs()) || (a.is_nan() && b.is_nan())
}

fn parse_num(s: &str) -> f64 {
    s.parse::<f64>()
        .unwrap_or_else(|_| panic!("'{s}' is not a number"))
}

/// Header and rows of a simple CSV (no quoted commas, except in a last column).
fn read_csv(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("a header")
        .split(',')
        .map(String::from)
        .collect();
    let n = header.len();
    let rows = lines
        .filter(|l| !l.is_empty())
        .map(|l| l.splitn(n, ',').map(String::from).collect::<Vec<_>>())
        .collect();
    (header, rows)
}

/// Runs the Rust master on a system file: (metrics, final time, steps, terminated_by, CSV).
fn rust_mission(system: &Path) -> (aem::master::RunOutcome, String) {
    let sys = SystemFile::load(system).unwrap();
    let prepared = prepare(sys, system.parent().unwrap()).unwrap();
    let mut csv: Vec<u8> = Vec::new();
    let out = prepared.run(Some(&mut csv), |_| {});
    assert!(out.error.is_none(), "Rust master: {:?}", out.error);
    (out, String::from_utf8(csv).unwrap())
}

/// Runs examples/venus_mission_fmpy.py; returns (summary.json, results.csv).
fn python_mission(
    py: &Path,
    system: &Path,
    out: &Path,
    stop_time: Option<f64>,
) -> (serde_json::Value, String) {
    let mut cmd = Command::new(py);
    cmd.arg(workspace().join("examples/venus_mission_fmpy.py"))
        .arg("--system")
        .arg(system)
        .arg("--out")
        .arg(out)
        .env("AEM_FMU_DIR", fmu_dir());
    if let Some(t) = stop_time {
        cmd.args(["--stop-time", &t.to_string()]);
    }
    let o = cmd.output().unwrap();
    assert!(
        o.status.success(),
        "venus_mission_fmpy.py failed:\n{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    (
        summary,
        std::fs::read_to_string(out.join("results.csv")).unwrap(),
    )
}

fn compare_summary(rust: &aem::master::RunOutcome, py: &serde_json::Value) {
    let pm = py["metrics"].as_object().expect("metrics");
    assert_eq!(
        pm.keys().collect::<Vec<_>>(),
        rust.metrics.keys().collect::<Vec<_>>(),
        "metric names"
    );
    for (name, r) in &rust.metrics {
        let p = pm[name].as_f64();
        match (r, p) {
            (None, None) => {}
            (Some(a), Some(b)) => assert!(close(*a, b, 1e-12), "metric {name}: Rust {a}, FMPy {b}"),
            _ => panic!("metric {name}: Rust {r:?}, FMPy {p:?}"),
        }
    }
    assert_eq!(
        py["communication_steps"].as_u64(),
        Some(rust.steps),
        "communication steps"
    );
    assert!(
        close(py["final_time_s"].as_f64().unwrap(), rust.final_time, 1e-12),
        "final time"
    );
    match &rust.terminated_by {
        None => assert!(
            py["terminated_by"].is_null(),
            "terminated_by: {}",
            py["terminated_by"]
        ),
        Some(end) => {
            assert_eq!(py["terminated_by"]["fmu"].as_str(), Some(end.fmu.as_str()));
            assert!(close(
                py["terminated_by"]["time_s"].as_f64().unwrap(),
                end.time_s,
                1e-12
            ));
        }
    }
    assert!(py["error"].is_null(), "FMPy run error: {}", py["error"]);
}

/// Every column of the Python CSV is a column of the Rust CSV, with the same rows.
fn compare_csv(rust: &str, py: &str) -> usize {
    let (rh, rrows) = read_csv(rust);
    let (ph, prows) = read_csv(py);
    assert_eq!(ph[0], "time");
    assert!(ph.len() >= 20, "only {} columns in the FMPy CSV", ph.len());
    assert_eq!(rrows.len(), prows.len(), "row counts (Rust vs FMPy)");
    let index: BTreeMap<&str, usize> = rh
        .iter()
        .enumerate()
        .map(|(i, n)| (n.as_str(), i))
        .collect();
    let mut compared = 0;
    for (j, name) in ph.iter().enumerate() {
        let &i = index
            .get(name.as_str())
            .unwrap_or_else(|| panic!("FMPy column '{name}' is not in the Rust CSV"));
        for (k, (r, p)) in rrows.iter().zip(&prows).enumerate() {
            let (a, b) = (parse_num(&r[i]), parse_num(&p[j]));
            assert!(
                close(a, b, 1e-12),
                "{name}, row {k} (t = {}): Rust {a}, FMPy {b}",
                r[0]
            );
            compared += 1;
        }
    }
    compared
}

#[test]
fn fmpy_mission_matches_the_rust_master_shortened() {
    let Some(py) = setup(&["fmpy"]) else {
        return;
    };
    let dir = scratch("mission-short");
    let system = mission_system(&dir, Some(3600.0));
    let (rust, rust_csv) = rust_mission(&system);
    // The Python script gets the original system file and --stop-time (the override path).
    let (summary, py_csv) = python_mission(
        &py,
        &workspace().join("examples/venus_mission.toml"),
        &dir.join("fmpy"),
        Some(3600.0),
    );
    assert_eq!(rust.steps, 3600);
    compare_summary(&rust, &summary);
    let n = compare_csv(&rust_csv, &py_csv);
    eprintln!(
        "shortened mission: {} metrics and {n} CSV values agree",
        rust.metrics.len()
    );
}

/// The mission in Model Exchange (examples/venus_mission_me.toml): FMPy's CVODE over the
/// three ME FMUs, call for call as the Rust master's (src/master/me.rs), gives its numbers.
#[test]
fn fmpy_mission_in_model_exchange_matches_the_rust_master() {
    let Some(py) = setup(&["fmpy"]) else {
        return;
    };
    let dir = scratch("mission-me");
    let system = workspace().join("examples/venus_mission_me.toml");
    // The whole descent, to the entry FMU's terminateSimulation at impact.
    let (rust, rust_csv) = rust_mission(&system);
    assert_eq!(rust.outcome, aem::master::Outcome::Impact);
    let (summary, py_csv) = python_mission(&py, &system, &dir.join("fmpy"), None);
    compare_summary(&rust, &summary);
    let n = compare_csv(&rust_csv, &py_csv);
    eprintln!(
        "mission in Model Exchange: {} metrics and {n} CSV values agree",
        rust.metrics.len()
    );
}

#[test]
fn fmpy_mission_matches_the_rust_master_full() {
    let Some(py) = setup(&["fmpy"]) else {
        return;
    };
    let dir = scratch("mission-full");
    let system = workspace().join("examples/venus_mission.toml");
    let t0 = Instant::now();
    let (rust, rust_csv) = rust_mission(&system);
    let t_rust = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let (summary, py_csv) = python_mission(&py, &system, &dir.join("fmpy"), None);
    let t_py = t0.elapsed().as_secs_f64();
    assert_eq!(
        rust.terminated_by.as_ref().map(|end| end.fmu.as_str()),
        Some("entry"),
        "the full mission ends at ground impact"
    );
    compare_summary(&rust, &summary);
    let n = compare_csv(&rust_csv, &py_csv);
    eprintln!(
        "full mission ({} steps): Rust master {t_rust:.1} s, FMPy {t_py:.1} s; {n} CSV values agree",
        rust.steps
    );
}

/// OMSimulator's initialization order (tests/python/omsimulator_order.py, FMPy's low-level
/// API): Entry's outputs read in Initialization Mode and set on Thermal's inputs, Thermal's
/// chip temperature on Power's, before anyone exits; then 1 s steps over 0-1500 s. The
/// initial values are real (the OMSimulator failure: they were 0), the same bits as
/// after exit, and the peaks of heat_flux and surface_temperature equal `aem cosim`'s on the
/// same system.
#[test]
fn omsimulator_initialization_order_gives_the_rust_masters_peaks() {
    let Some(py) = setup(&["fmpy"]) else {
        return;
    };
    let dir = scratch("omsimulator");
    let src = workspace().join("examples/venus_mission.toml");
    let mut table: toml::Table = toml::from_str(&std::fs::read_to_string(&src).unwrap()).unwrap();
    let exp = table["experiment"].as_table_mut().unwrap();
    exp.insert("stop_time".into(), toml::Value::Float(1500.0));
    // OMSimulator holds the inputs over a step (zero-order hold).
    exp.insert("input_interpolation".into(), toml::Value::Boolean(false));
    let mut metrics = toml::Table::new();
    metrics.insert("peak_heat_flux".into(), "max:thermal.heat_flux".into());
    metrics.insert(
        "peak_surface_temperature".into(),
        "max:thermal.surface_temperature".into(),
    );
    table.insert("metrics".into(), toml::Value::Table(metrics));
    let system = dir.join("entry_thermal_power.toml");
    std::fs::write(&system, toml::to_string(&table).unwrap()).unwrap();
    let (rust, _) = rust_mission(&system);

    let json = dir.join("omsimulator.json");
    let o = Command::new(&py)
        .arg(workspace().join("tests/python/omsimulator_order.py"))
        .arg(fmu_dir())
        .arg(&json)
        .arg("1500")
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "omsimulator_order.py: {}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let init = &r["entry_in_initialization_mode"];
    assert_eq!(init, &r["entry_after_exit"], "Initialization Mode vs exit");
    assert_eq!(init["altitude"].as_f64(), Some(150e3));
    assert_eq!(init["velocity"].as_f64(), Some(7237.0));
    let t_in = r["thermal_inputs_at_exit"]["temperature"].as_f64().unwrap();
    assert!(
        (t_in / 246.5 - 1.0).abs() < 5e-3,
        "thermal temperature input {t_in}"
    );
    for (key, metric) in [
        ("peak_heat_flux", "peak_heat_flux"),
        ("peak_surface_temperature", "peak_surface_temperature"),
    ] {
        let py_v = r[key].as_f64().unwrap();
        let rust_v = rust.metrics[metric].unwrap();
        assert!(
            close(py_v, rust_v, 1e-12),
            "{key}: OMSimulator order {py_v}, aem cosim {rust_v}"
        );
    }
    // The README's entry pulse: 9.58 kW/m2 (1/2 rho v^3 at 122.8 km) and a 572 K chip.
    let q = r["peak_heat_flux"].as_f64().unwrap();
    assert!((q / 9578.6 - 1.0).abs() < 1e-3, "peak heat flux {q}");
    let ts = r["peak_surface_temperature"].as_f64().unwrap();
    assert!(
        (ts / 572.0 - 1.0).abs() < 5e-3,
        "peak surface temperature {ts}"
    );
}

fn stat_close(name: &str, a: &serde_json::Value, b: &serde_json::Value) {
    match (a.as_f64(), b.as_f64()) {
        (None, None) => assert!(a.is_null() && b.is_null(), "{name}: {a} vs {b}"),
        (Some(x), Some(y)) => assert!(close(x, y, 1e-9), "{name}: aem {x}, dask {y}"),
        _ => panic!("{name}: aem {a}, dask {b}"),
    }
}

/// `aem montecarlo` of the shortened mission (4 members, seed 7) into `dir`.
fn aem_montecarlo(system: &Path, dir: &Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_aem"))
        .arg("montecarlo")
        .arg("--system")
        .arg(system)
        .args(["--members", "4", "--seed", "7", "--jobs", "2", "--out"])
        .arg(dir)
        .env("AEM_FMU_DIR", fmu_dir())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "aem montecarlo failed:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The outputs of `aem montecarlo` (d1) and of `swarm_dask.py` (d2) for the same 4 members.
fn compare_campaigns(d1: &Path, d2: &Path) {
    let png = std::fs::read(d2.join("histogram_useful_time_s.png"))
        .expect("swarm_dask.py writes the histogram");
    assert_eq!(&png[1..4], b"PNG");

    // Members: same columns, same parameter values, same metrics.
    let (h1, r1) = read_csv(&std::fs::read_to_string(d1.join("members.csv")).unwrap());
    let (h2, r2) = read_csv(&std::fs::read_to_string(d2.join("members.csv")).unwrap());
    assert_eq!(h1, h2, "members.csv header");
    assert_eq!(
        &h1[..2],
        &["density_scale", "v0"],
        "the default distributions"
    );
    assert_eq!(r1.len(), 4);
    assert_eq!(r2.len(), 4);
    for (k, (a, b)) in r1.iter().zip(&r2).enumerate() {
        for (c, name) in h1.iter().enumerate() {
            if name == "error" {
                assert!(
                    a[c].is_empty() && b[c].is_empty(),
                    "member {k} failed: aem '{}', dask '{}'",
                    a[c],
                    b[c]
                );
                continue;
            }
            let rel = if c < 2 { 1e-15 } else { 1e-12 };
            match (a[c].is_empty(), b[c].is_empty()) {
                (true, true) => {}
                (false, false) => {
                    let (x, y) = (parse_num(&a[c]), parse_num(&b[c]));
                    assert!(close(x, y, rel), "member {k}, {name}: aem {x}, dask {y}");
                }
                _ => panic!("member {k}, {name}: aem '{}', dask '{}'", a[c], b[c]),
            }
        }
    }

    // Statistics.
    let s1: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d1.join("stats.json")).unwrap()).unwrap();
    let s2: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d2.join("stats.json")).unwrap()).unwrap();
    let keys = |v: &serde_json::Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(keys(&s1), keys(&s2), "stats.json fields");
    for f in ["members", "seed", "mode", "failed_runs"] {
        assert_eq!(s1[f], s2[f], "{f}");
    }
    assert_eq!(s1["members"], 4);
    assert_eq!(s1["failed_runs"], 0);
    for f in [
        "fraction_under_thermal_limits",
        "fraction_with_power_at_47km",
    ] {
        stat_close(f, &s1[f], &s2[f]);
    }
    assert_eq!(keys(&s1["metrics"]), keys(&s2["metrics"]), "metric names");
    for (m, a) in s1["metrics"].as_object().unwrap() {
        let b = &s2["metrics"][m];
        if a.is_null() || b.is_null() {
            assert!(a.is_null() && b.is_null(), "metric {m}: aem {a}, dask {b}");
            continue;
        }
        assert_eq!(keys(a), keys(b), "metric {m}: fields");
        assert_eq!(a["count"], b["count"], "metric {m}: count");
        for f in ["mean", "std", "p5", "p50", "p95", "min", "max"] {
            stat_close(&format!("{m}.{f}"), &a[f], &b[f]);
        }
    }
}

/// `dask_workers.json`: worker address -> the members it ran.
fn members_by_worker(dir: &Path) -> BTreeMap<String, Vec<usize>> {
    let v: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("dask_workers.json"))
            .expect("swarm_dask.py writes dask_workers.json"),
    )
    .unwrap();
    serde_json::from_value(v["members_by_worker"].clone()).unwrap()
}

/// `swarm_dask.py` on a LocalCluster of 2 workers: the 4 members of seed 7 into `out`;
/// returns its stdout.
fn swarm_local(py: &Path, system: &Path, out: &Path) -> String {
    let o = Command::new(py)
        .arg(workspace().join("examples/swarm_dask.py"))
        .arg("--system")
        .arg(system)
        .args(["--members", "4", "--workers", "2", "--seed", "7", "--out"])
        .arg(out)
        .env("AEM_FMU_DIR", fmu_dir())
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "swarm_dask.py failed:\n{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn dask_swarm_matches_aem_montecarlo() {
    let Some(py) = setup(&["fmpy", "dask.distributed"]) else {
        return;
    };
    let dir = scratch("swarm");
    let system = mission_system(&dir, Some(3600.0));
    let (d1, d2) = (dir.join("aem"), dir.join("dask"));
    aem_montecarlo(&system, &d1);
    let t0 = Instant::now();
    swarm_local(&py, &system, &d2);
    let t_dask = t0.elapsed().as_secs_f64();
    compare_campaigns(&d1, &d2);
    let placement = members_by_worker(&d2);
    let ran: usize = placement.values().map(Vec::len).sum();
    assert_eq!(ran, 4, "every member has a worker: {placement:?}");
    assert!(
        placement.keys().all(|w| w.starts_with("tcp://127.0.0.1:")),
        "LocalCluster workers are local: {placement:?}"
    );
    eprintln!(
        "Dask swarm (4 members, 2 workers, 3600 s): {t_dask:.1} s, identical to aem montecarlo"
    );
}

/// The swarm of the mission in Model Exchange (examples/venus_mission_me.toml): the FMPy
/// runner integrates the coupled system with FMPy's CVODE as the Rust master does, call for
/// call, so the members agree with `aem montecarlo` as closely as in Co-Simulation.
#[test]
fn dask_swarm_in_model_exchange_matches_aem_montecarlo() {
    let Some(py) = setup(&["fmpy", "dask.distributed"]) else {
        return;
    };
    let dir = scratch("swarm-me");
    let system = example_system(&dir, "venus_mission_me.toml", Some(3600.0));
    let (d1, d2) = (dir.join("aem"), dir.join("dask"));
    aem_montecarlo(&system, &d1);
    let stdout = swarm_local(&py, &system, &d2);
    compare_campaigns(&d1, &d2);
    let stats: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d2.join("stats.json")).unwrap()).unwrap();
    assert_eq!(stats["mode"], "model-exchange");
    assert!(
        stdout.starts_with("4 members, seed 7, 0 failed (model-exchange, "),
        "{stdout}"
    );
}

// ------------------------------------------------------------------ a cluster of hosts

/// Network "hosts" for a Dask cluster: network namespaces, each with its own interface and
/// address on a private bridge, `NET.1` being this (the client's) namespace and host k
/// `NET.(k + 2)`. Nothing reaches another host through loopback. Processes started on a host
/// are killed, and the namespaces and the bridge removed, on drop (also when a test panics).
struct NetLab {
    tag: String,
    net: String,
    hosts: usize,
    children: Vec<std::process::Child>,
}

fn ip(args: &[&str]) -> Result<(), String> {
    let o = Command::new("ip")
        .args(args)
        .output()
        .map_err(|e| format!("ip {}: {e} (package iproute2)", args.join(" ")))?;
    if o.status.success() {
        Ok(())
    } else {
        Err(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&o.stderr).trim()
        ))
    }
}

impl NetLab {
    fn new(hosts: usize) -> Result<NetLab, String> {
        let pid = std::process::id();
        let mut lab = NetLab {
            tag: format!("{}", pid % 10_000),
            net: format!("10.213.{}", pid % 250 + 1),
            hosts: 0,
            children: Vec::new(),
        };
        let bridge = lab.bridge();
        ip(&["link", "add", &bridge, "type", "bridge"])?;
        lab.hosts = usize::MAX; // the bridge exists: drop removes it
        ip(&["addr", "add", &format!("{}.1/24", lab.net), "dev", &bridge])?;
        ip(&["link", "set", &bridge, "up"])?;
        lab.hosts = 0;
        for k in 0..hosts {
            let (ns, veth) = (lab.ns(k), format!("aemv{}h{k}", lab.tag));
            ip(&["netns", "add", &ns])?;
            lab.hosts = k + 1;
            ip(&[
                "link", "add", &veth, "type", "veth", "peer", "name", "eth0", "netns", &ns,
            ])?;
            ip(&["link", "set", &veth, "master", &bridge, "up"])?;
            let addr = format!("{}/24", lab.addr(k));
            for cmd in [
                vec!["addr", "add", addr.as_str(), "dev", "eth0"],
                vec!["link", "set", "eth0", "up"],
                vec!["link", "set", "lo", "up"],
            ] {
                let mut a = vec!["netns", "exec", ns.as_str(), "ip"];
                a.extend(cmd);
                ip(&a)?;
            }
        }
        Ok(lab)
    }

    fn bridge(&self) -> String {
        format!("aembr{}", self.tag)
    }

    fn ns(&self, k: usize) -> String {
        format!("aem{}-h{k}", self.tag)
    }

    fn addr(&self, k: usize) -> String {
        format!("{}.{}", self.net, k + 2)
    }

    /// Starts `program args` on host k, in `cwd`, with output to `cwd/log.txt`.
    fn spawn(&mut self, k: usize, program: &Path, args: &[&str], cwd: &Path) {
        std::fs::create_dir_all(cwd).unwrap();
        let log = std::fs::File::create(cwd.join("log.txt")).unwrap();
        use std::os::unix::process::CommandExt;
        let child = Command::new("ip")
            .args(["netns", "exec", &self.ns(k)])
            .process_group(0)
            .arg(program)
            .args(args)
            .current_dir(cwd)
            .env_remove("AEM_FMU_DIR")
            .stdout(log.try_clone().unwrap())
            .stderr(log)
            .spawn()
            .unwrap();
        self.children.push(child);
    }
}

impl Drop for NetLab {
    fn drop(&mut self) {
        // Each child leads its own process group: the Dask nanny's worker process goes too.
        let groups: Vec<String> = self
            .children
            .iter()
            .map(|c| format!("-{}", c.id()))
            .collect();
        let signal_all = |sig: &str| {
            for g in &groups {
                let _ = Command::new("kill").args([sig, "--", g]).output();
            }
        };
        signal_all("-TERM");
        let t0 = Instant::now();
        while t0.elapsed().as_secs_f64() < 10.0
            && self
                .children
                .iter_mut()
                .any(|c| matches!(c.try_wait(), Ok(None)))
        {
            std::thread::sleep(std::time::Duration::from_millis(50));
        }
        signal_all("-KILL");
        for c in &mut self.children {
            let _ = c.wait();
        }
        if self.hosts == usize::MAX {
            self.hosts = 0;
        }
        for k in 0..self.hosts {
            let _ = ip(&["link", "del", &format!("aemv{}h{k}", self.tag)]);
            let _ = ip(&["netns", "del", &self.ns(k)]);
        }
        let _ = ip(&["link", "del", &self.bridge()]);
    }
}

/// A Dask cluster over three hosts (a scheduler and two single-threaded workers, each in its
/// own network namespace, reached only over the bridge), used through `--scheduler` from a
/// fourth: the members run on the remote workers, which have neither the FMU folder nor the
/// repository as working directory, and the results equal `aem montecarlo`'s. Too few workers
/// within `--timeout` is refused with the counts.
///
/// Needs root (network namespaces) and iproute2, so `cargo test --workspace` leaves it out;
/// run-tests.sh runs it as a step of its own (`cargo test --release --test python_examples --
/// --ignored --exact dask_swarm_on_a_cluster_of_network_hosts`), where it fails if the hosts
/// cannot be made.
#[test]
#[ignore = "needs root and network namespaces: run-tests.sh runs it as its own step"]
fn dask_swarm_on_a_cluster_of_network_hosts() {
    let Some(py) = setup(&["fmpy", "dask.distributed"]) else {
        return;
    };
    let mut lab = NetLab::new(3).unwrap_or_else(|e| {
        panic!(
            "network namespaces for the cluster hosts: {e} (needs root and iproute2; \
             scripts/setup.sh installs iproute2)"
        )
    });
    let dir = scratch("cluster");
    let system = mission_system(&dir, Some(3600.0));
    let (d1, d2) = (dir.join("aem"), dir.join("dask"));
    let scheduler = format!("tcp://{}:8786", lab.addr(0));
    let host0 = lab.addr(0);
    lab.spawn(
        0,
        &py,
        &[
            "-m",
            "distributed.cli.dask_scheduler",
            "--host",
            &host0,
            "--port",
            "8786",
            "--no-dashboard",
        ],
        &dir.join("host0"),
    );
    for k in 1..3 {
        let (host, local) = (lab.addr(k), dir.join(format!("host{k}")));
        let local_s = local.join("dask").display().to_string();
        lab.spawn(
            k,
            &py,
            &[
                "-m",
                "distributed.cli.dask_worker",
                &scheduler,
                "--host",
                &host,
                "--nworkers",
                "1",
                "--nthreads",
                "1",
                "--no-dashboard",
                "--local-directory",
                &local_s,
            ],
            &local,
        );
    }
    let swarm = |workers: &str, timeout: &str, out: &Path| {
        Command::new(&py)
            .arg(workspace().join("examples/swarm_dask.py"))
            .arg("--system")
            .arg(&system)
            .args([
                "--scheduler",
                &scheduler,
                "--workers",
                workers,
                "--timeout",
                timeout,
            ])
            .args(["--members", "4", "--seed", "7", "--out"])
            .arg(out)
            .env("AEM_FMU_DIR", fmu_dir())
            .output()
            .unwrap()
    };

    // More workers than the cluster has: refused after the timeout, naming both counts.
    let o = swarm("3", "5", &dir.join("refused"));
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "too few workers:\n{err}");
    assert!(
        err.contains(&format!("--scheduler {scheduler}"))
            && err.contains("workers after 5 s, --workers asks for 3"),
        "{err}"
    );
    assert!(!dir.join("refused/members.csv").exists());

    aem_montecarlo(&system, &d1);
    let o = swarm("2", "120", &d2);
    assert!(
        o.status.success(),
        "swarm_dask.py --scheduler failed:\n{}\n{}\nscheduler log:\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
        std::fs::read_to_string(dir.join("host0/log.txt")).unwrap_or_default()
    );
    compare_campaigns(&d1, &d2);
    let placement = members_by_worker(&d2);
    // Every member ran on a worker of a remote host (which host takes how many is the
    // scheduler's choice: with members this short one worker may take them all).
    let remote = [lab.addr(1), lab.addr(2)];
    for w in placement.keys() {
        let host = w
            .strip_prefix("tcp://")
            .and_then(|r| r.rsplit_once(':'))
            .map(|(h, _)| h.to_string())
            .unwrap_or_else(|| panic!("worker address {w}"));
        assert!(
            remote.contains(&host),
            "member ran on {w}, not on a remote host: {placement:?}"
        );
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d2.join("dask_workers.json")).unwrap())
            .unwrap();
    assert_eq!(
        summary["workers"], 2,
        "both remote workers were in the cluster"
    );
    assert_eq!(
        placement.values().map(Vec::len).sum::<usize>(),
        4,
        "{placement:?}"
    );
    // Each worker process registered at the scheduler over the bridge.
    for k in 1..3 {
        let log = std::fs::read_to_string(dir.join(format!("host{k}/log.txt"))).unwrap();
        assert!(
            log.contains(&scheduler),
            "host{k} registered at the scheduler:\n{log}"
        );
    }
}
