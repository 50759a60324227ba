//! The master's model-exchange mode (`experiment.mode = "model-exchange"`) on the Modelica
//! Reference FMUs (tests/reference-fmus, built by tests/support): Van der Pol against a
//! high-accuracy solution, the bouncing ball's bounce times and flights against the analytic
//! ones, Dahlquist against x0·e^(-k t), time events and terminateSimulation (Stair), a coupled
//! chain without delay, algebraic loops and non-ME FMUs refused; and the ME importer itself
//! against the reference CSV.

#[path = "support/reference_fmus.rs"]
mod reference_fmus;

use std::path::{Path, PathBuf};

use aem::master::{prepare_file, Outcome, RunOutcome};
use reference_fmus::{reference_fmu, reference_fmu_cs_only, source_file};

fn write_system(name: &str, text: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aem-me-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join("system.toml");
    std::fs::write(&p, text).unwrap();
    p
}

/// The path of a Reference FMU as a TOML string.
fn fmu(model: &str) -> String {
    reference_fmu(model).display().to_string()
}

/// Runs a system file, returning the outcome and the CSV (header, rows).
fn run(path: &Path) -> (RunOutcome, Vec<String>, Vec<Vec<f64>>) {
    let prepared = prepare_file(path).unwrap_or_else(|e| panic!("{e}"));
    let mut csv = Vec::new();
    let out = prepared.run(Some(&mut csv), |_| {});
    assert!(out.error.is_none(), "{:?}", out.error);
    let (header, rows) = parse_csv(&csv);
    (out, header, rows)
}

fn parse_csv(bytes: &[u8]) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut r = csv::Reader::from_reader(bytes);
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|f| f.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], name: &str) -> usize {
    header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"))
}

fn vdp_system(tolerance: f64) -> String {
    format!(
        r#"
[experiment]
stop_time = 20.0
step_size = 0.01
tolerance = {tolerance}
mode = "model-exchange"

[fmus.vdp]
path = "{}"
"#,
        fmu("VanDerPol")
    )
}

/// Van der Pol (mu = 1: x0' = x1, x1' = (1 - x0²) x1 - x0, x(0) = (2, 0)) by classical RK4 at
/// h = 1e-4, every 0.01 s to 20 s: its own error is below 1e-11 (halving h changes it by less).
fn vdp_rk4() -> Vec<[f64; 2]> {
    let f = |x: [f64; 2]| [x[1], (1.0 - x[0] * x[0]) * x[1] - x[0]];
    let h = 1e-4;
    let mut x = [2.0, 0.0];
    let mut out = vec![x];
    for _ in 0..2000 {
        for _ in 0..100 {
            let k1 = f(x);
            let k2 = f([x[0] + h / 2.0 * k1[0], x[1] + h / 2.0 * k1[1]]);
            let k3 = f([x[0] + h / 2.0 * k2[0], x[1] + h / 2.0 * k2[1]]);
            let k4 = f([x[0] + h * k3[0], x[1] + h * k3[1]]);
            for i in 0..2 {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        out.push(x);
    }
    out
}

/// The largest error of (x0, x1) of a Van der Pol run against RK4, on the 0.01 s grid.
fn vdp_error(tolerance: f64) -> f64 {
    let (out, header, rows) = run(&write_system(
        &format!("vdp-{tolerance}"),
        &vdp_system(tolerance),
    ));
    assert_eq!(out.outcome, Outcome::TimeLimit);
    assert_eq!(rows.len(), 2001, "a row every 0.01 s from 0 to 20 s");
    let (c0, c1) = (column(&header, "vdp.x0"), column(&header, "vdp.x1"));
    let reference = vdp_rk4();
    let mut worst: f64 = 0.0;
    for (k, (row, x)) in rows.iter().zip(&reference).enumerate() {
        assert!(
            (row[0] - k as f64 * 0.01).abs() < 1e-12,
            "row {k} at t = {}",
            row[0]
        );
        worst = worst
            .max((row[c0] - x[0]).abs())
            .max((row[c1] - x[1]).abs());
    }
    // The rows come from interpolation, not from steps forced onto the grid.
    assert!(
        out.integrator_steps < 2000,
        "{} integrator steps for 2000 grid points",
        out.integrator_steps
    );
    worst
}

/// CVODE's error control: the error on the grid follows the tolerance. With local errors held
/// to rtol (atol = rtol × nominal 1), the global error over three limit-cycle periods grows
/// to a multiple of rtol (the phase error of the neutrally stable cycle accumulates: measured
/// 55 rtol at rtol 1e-6 and 880 rtol at 1e-9, where the error per step is no longer
/// proportional to rtol); the bound is 1000 rtol and 2000 rtol, and the tighter tolerance is
/// more than 30 times more accurate.
#[test]
fn van_der_pol_follows_the_tolerance_against_a_high_accuracy_solution() {
    let coarse = vdp_error(1e-6);
    let fine = vdp_error(1e-9);
    eprintln!("Van der Pol: max error {coarse:.3e} at rtol 1e-6, {fine:.3e} at rtol 1e-9");
    assert!(coarse <= 1e3 * 1e-6, "rtol 1e-6: error {coarse:e}");
    assert!(fine <= 2e3 * 1e-9, "rtol 1e-9: error {fine:e}");
    assert!(fine < coarse / 30.0, "{fine:e} vs {coarse:e}");
}

/// The reference CSV of VanDerPol is the Reference FMU's own Co-Simulation run: forward Euler
/// at its FIXED_SOLVER_STEP of 0.01 s (config.h). Forward Euler driven through the ME
/// importer (fmi2SetTime, fmi2SetContinuousStates, fmi2GetDerivatives, then the outputs by
/// fmi2GetReal) reproduces it to rounding. (That CSV is 0.35 away from the true solution in
/// x0, so it cannot check an accurate integrator; the RK4 test above does.)
#[test]
fn the_me_importer_reproduces_the_reference_csv_by_forward_euler() {
    use aem_fmu::import::me::Model;
    use fmi::fmi2::import::Fmi2Import;
    use fmi::traits::FmiImport;
    let import: Fmi2Import = fmi::import::from_path(reference_fmu("VanDerPol")).unwrap();
    let md = import.model_description();
    let binding = import.binding("VanDerPol").unwrap();
    let mut m = Model::instantiate(
        binding,
        "vdp",
        &md.guid,
        &import.canonical_resource_path_string(),
        false,
    )
    .unwrap();
    m.setup_experiment(None, 0.0, None).unwrap();
    m.enter_initialization_mode().unwrap();
    m.exit_initialization_mode().unwrap();
    let info = m.new_discrete_states().unwrap();
    assert!(!info.new_discrete_states_needed && !info.terminate_simulation);
    assert_eq!(info.next_event_time, None);
    m.enter_continuous_time_mode().unwrap();
    let mut x = [0.0; 2];
    m.get_continuous_states(&mut x).unwrap();
    assert_eq!(x, [2.0, 0.0]);
    let mut nominal = [0.0; 2];
    m.get_nominals_of_continuous_states(&mut nominal).unwrap();
    assert_eq!(nominal, [1.0, 1.0]);
    let text = std::fs::read(source_file("VanDerPol", "VanDerPol_out.csv")).unwrap();
    let (header, rows) = parse_csv(&text);
    assert_eq!(header, ["time", "x0", "x1"]);
    assert_eq!(rows.len(), 2001);
    let mut dx = [0.0; 2];
    for (k, row) in rows.iter().enumerate() {
        let t = k as f64 * 0.01;
        m.set_time(t).unwrap();
        m.set_continuous_states(&x).unwrap();
        let mut y = [0.0; 2];
        m.get_real(&[1, 3], &mut y).unwrap();
        assert!((row[0] - t).abs() < 1e-12);
        for i in 0..2 {
            assert!(
                (y[i] - row[i + 1]).abs() <= 1e-12 * (1.0 + row[i + 1].abs()),
                "t = {t}: x{i} = {} against the reference {}",
                y[i],
                row[i + 1]
            );
        }
        m.get_derivatives(&mut dx).unwrap();
        let done = m.completed_integrator_step(true).unwrap();
        assert!(!done.enter_event_mode && !done.terminate_simulation);
        x = [x[0] + 0.01 * dx[0], x[1] + 0.01 * dx[1]];
    }
    // FMU states: taken, the state moved on, restored.
    m.set_continuous_states(&x).unwrap();
    let saved = m.get_fmu_state().unwrap();
    m.set_continuous_states(&[0.5, 0.25]).unwrap();
    m.set_fmu_state(&saved).unwrap();
    let mut back = [0.0; 2];
    m.get_continuous_states(&mut back).unwrap();
    assert_eq!(back, x);
    m.free_fmu_state(saved).unwrap();
    // The wrong length is the FMU's to refuse (fmi2Error), not a read past the slice.
    assert!(m.get_derivatives(&mut [0.0; 1]).is_err());
}

/// The ball (h0 = 1 m, e = 0.7, g = 9.81 m/s²) first lands at t1 = sqrt(2 h0/g) with
/// v1 = g t1; the k-th flight after it lasts 2 e^k v1/g. It stops bouncing (the FMU's
/// v_min = 0.1 m/s) at the 11th landing, 0.7^11 v1 = 0.0870 m/s < 0.1. Between landings h is
/// the parabola of its flight; after the last one it lies still.
#[test]
fn the_bouncing_ball_lands_at_the_analytic_times() {
    let path = write_system(
        "ball",
        &format!(
            r#"
[experiment]
stop_time = 3.0
step_size = 0.01
tolerance = 1e-9
mode = "model-exchange"

[fmus.ball]
path = "{}"

[metrics]
lowest = "min:ball.h"
"#,
            fmu("BouncingBall")
        ),
    );
    let (out, header, rows) = run(&path);
    let (g, e, h0) = (9.81_f64, 0.7_f64, 1.0_f64);
    let t1 = (2.0 * h0 / g).sqrt();
    let v1 = g * t1;
    // Landing times and the speed up after each (0 after the last).
    let mut landings = vec![t1];
    let mut speed_up = vec![];
    for k in 1..=11 {
        let v = e.powi(k) * v1;
        if v < 0.1 {
            speed_up.push(0.0);
            break;
        }
        speed_up.push(v);
        landings.push(landings.last().unwrap() + 2.0 * v / g);
    }
    assert_eq!(landings.len(), 11);
    eprintln!("event times: {:?}", out.event_times);
    assert_eq!(out.event_times.len(), 11, "{:?}", out.event_times);
    for (k, (got, want)) in out.event_times.iter().zip(&landings).enumerate() {
        assert!(
            (got - want).abs() < 1e-6,
            "landing {}: t = {got} s, analytic {want} s",
            k + 1
        );
    }
    let h_exact = |t: f64| -> f64 {
        if t < t1 {
            return h0 - g / 2.0 * t * t;
        }
        let k = landings.iter().rposition(|&tk| tk <= t).unwrap();
        let s = t - landings[k];
        (speed_up[k] * s - g / 2.0 * s * s).max(0.0) * (speed_up[k] > 0.0) as i32 as f64
    };
    let (ch, cv) = (column(&header, "ball.h"), column(&header, "ball.v"));
    let mut worst: f64 = 0.0;
    for row in &rows {
        worst = worst.max((row[ch] - h_exact(row[0])).abs());
    }
    eprintln!("bouncing ball: largest error of h on the grid {worst:.3e} m");
    assert!(worst < 1e-6, "h off the analytic flights by {worst} m");
    let last = rows.last().unwrap();
    assert_eq!(last[0], 3.0);
    assert_eq!(last[cv], 0.0, "the ball lies still at the end");
    // Through the landings the ball never sinks below the floor by more than the root
    // finder's tolerance.
    assert!(out.metrics["lowest"].unwrap() > -1e-6);
}

/// Dahlquist x' = -k x with k = 2 (a parameter of the system file) against x0·e^(-k t).
#[test]
fn dahlquist_decays_as_the_exponential() {
    let path = write_system(
        "dahlquist",
        &format!(
            r#"
[experiment]
stop_time = 10.0
step_size = 0.1
tolerance = 1e-8
mode = "model-exchange"

[fmus.d]
path = "{}"
[fmus.d.parameters]
k = 2.0
"#,
            fmu("Dahlquist")
        ),
    );
    let (out, header, rows) = run(&path);
    assert_eq!(out.outcome, Outcome::TimeLimit);
    assert_eq!(rows.len(), 101);
    let c = column(&header, "d.x");
    // The error against what CVODE holds each step's local error to, rtol |x| + atol with
    // rtol = atol = 1e-8 (nominal 1).
    let mut worst: f64 = 0.0;
    for row in &rows {
        let exact = (-2.0 * row[0]).exp();
        worst = worst.max((row[c] - exact).abs() / (1e-8 * exact + 1e-8));
    }
    eprintln!("Dahlquist: largest error {worst:.1} local tolerances");
    // The global error of this stable linear decay stays within a few tens of local
    // tolerances (measured: about 10); 100 bounds it.
    assert!(worst < 100.0, "error {worst} local tolerances");
}

/// Stair: time events every second (nextEventTime), the counter goes up at each, and at
/// counter = 10 (t = 9 s) the FMU sets terminateSimulation, which ends the run as a
/// co-simulation FMU's Discard with fmi2Terminated does.
#[test]
fn time_events_and_terminate_simulation() {
    let path = write_system(
        "stair",
        &format!(
            r#"
[experiment]
stop_time = 20.0
step_size = 0.25
mode = "model-exchange"

[fmus.stair]
path = "{}"

[metrics]
end = "terminated:stair"
top = "max:stair.counter"
"#,
            fmu("Stair")
        ),
    );
    let (out, header, rows) = run(&path);
    assert_eq!(out.outcome, Outcome::Impact);
    let t = out.terminated_by.as_ref().unwrap();
    assert_eq!((t.fmu.as_str(), t.time_s), ("stair", 9.0));
    assert_eq!(out.metrics["end"], Some(9.0));
    assert_eq!(out.metrics["top"], Some(10.0));
    assert_eq!(out.final_time, 9.0);
    assert_eq!(out.event_times, (1..=9).map(f64::from).collect::<Vec<_>>());
    let c = column(&header, "stair.counter");
    for row in &rows {
        // At an event time the row shows the value after it.
        let want = (row[0].floor() + 1.0).min(10.0);
        assert_eq!(row[c], want, "counter at t = {}", row[0]);
    }
    assert_eq!(rows.last().unwrap()[0], 9.0, "the last row is at the end");
}

/// A chain ball.h -> f1 (Feedthrough) -> f2 (Feedthrough), the connections listed backwards:
/// the master orders them by dependency and passes them without delay, so f2's output is the
/// ball's height at every grid point (bit for bit), and that height is the analytic one.
#[test]
fn a_coupled_chain_is_evaluated_in_dependency_order_without_delay() {
    let path = write_system(
        "chain",
        &format!(
            r#"
[experiment]
stop_time = 0.4
step_size = 0.01
tolerance = 1e-9
mode = "model-exchange"

[fmus.ball]
path = "{ball}"
[fmus.f1]
path = "{ft}"
[fmus.f2]
path = "{ft}"

[[connections]]
from = "f1.Float64_continuous_output"
to = "f2.Float64_continuous_input"
[[connections]]
from = "ball.h"
to = "f1.Float64_continuous_input"
"#,
            ball = fmu("BouncingBall"),
            ft = fmu("Feedthrough")
        ),
    );
    let (out, header, rows) = run(&path);
    assert_eq!(out.outcome, Outcome::TimeLimit);
    let (ch, cf) = (
        column(&header, "ball.h"),
        column(&header, "f2.Float64_continuous_output"),
    );
    for row in &rows {
        assert_eq!(row[cf], row[ch], "t = {}", row[0]);
        let exact = 1.0 - 9.81 / 2.0 * row[0] * row[0];
        assert!((row[ch] - exact).abs() < 1e-7, "t = {}", row[0]);
    }
    assert_eq!(rows.len(), 41);
}

/// Two Feedthrough FMUs in a ring: each output depends directly on its input (ModelStructure),
/// an algebraic loop the master refuses, naming it; co-simulation (a step's delay) takes it.
#[test]
fn an_algebraic_loop_is_refused_with_its_cycle() {
    let ring = |mode: &str| {
        format!(
            r#"
[experiment]
stop_time = 1.0
step_size = 0.1
mode = "{mode}"

[fmus.f1]
path = "{ft}"
[fmus.f2]
path = "{ft}"

[[connections]]
from = "f1.Float64_continuous_output"
to = "f2.Float64_continuous_input"
[[connections]]
from = "f2.Float64_continuous_output"
to = "f1.Float64_continuous_input"
"#,
            ft = fmu("Feedthrough")
        )
    };
    let path = write_system("ring", &ring("model-exchange"));
    let err = prepare_file(&path).err().expect("refused").to_string();
    assert!(err.starts_with(&path.display().to_string()), "{err}");
    assert!(
        err.contains(
            "algebraic loop f2.Float64_continuous_output -> f1.Float64_continuous_input -> f1.Float64_continuous_output -> f2.Float64_continuous_input -> f2.Float64_continuous_output"
        ),
        "{err}"
    );
    assert!(prepare_file(&write_system("ring-cs", &ring("co-simulation"))).is_ok());

    // A ring of three with a tail out of it (listed first): the message names the ring only.
    let mut text = format!(
        "[experiment]\nstop_time = 1.0\nstep_size = 0.1\nmode = \"model-exchange\"\n{}",
        (0..4)
            .map(|i| format!("[fmus.f{i}]\npath = \"{}\"\n", fmu("Feedthrough")))
            .collect::<String>()
    );
    for (a, b) in [(3, 0), (1, 2), (2, 3), (3, 1)] {
        text += &format!(
            "[[connections]]\nfrom = \"f{a}.Float64_continuous_output\"\nto = \"f{b}.Float64_continuous_input\"\n"
        );
    }
    let err = prepare_file(&write_system("ring3", &text))
        .err()
        .expect("refused")
        .to_string();
    let ring3 = "f3.Float64_continuous_output -> f1.Float64_continuous_input -> f1.Float64_continuous_output -> f2.Float64_continuous_input -> f2.Float64_continuous_output -> f3.Float64_continuous_input -> f3.Float64_continuous_output";
    assert!(err.contains(&format!("algebraic loop {ring3} (")), "{err}");
}

/// An FMU without <ModelExchange> in a model-exchange system is refused, named.
#[test]
fn a_co_simulation_only_fmu_is_refused_in_model_exchange() {
    let cs = reference_fmu_cs_only("Dahlquist");
    let path = write_system(
        "cs-only",
        &format!(
            r#"
[experiment]
stop_time = 1.0
step_size = 0.1
mode = "model-exchange"

[fmus.ok]
path = "{}"
[fmus.d]
path = "{}"
"#,
            fmu("Dahlquist"),
            cs.display()
        ),
    );
    let err = prepare_file(&path).err().expect("refused").to_string();
    assert!(
        err.contains(&format!(
            "fmus.d: {} is not a Model Exchange FMU (its modelDescription.xml has no <ModelExchange>)",
            cs.display()
        )),
        "{err}"
    );
    let bad = write_system(
        "bad-mode",
        "[experiment]\nstop_time = 1.0\nstep_size = 0.1\nmode = \"exchange\"\n[fmus]\n",
    );
    let err = prepare_file(&bad).err().expect("refused").to_string();
    assert!(
        err.contains("unknown variant `exchange`, expected `co-simulation` or `model-exchange`"),
        "{err}"
    );
}

/// `aem cosim` in both modes on Van der Pol: summary.json has the mode and
/// `simulation_wall_time_s` (> 0, no timing asserted), results.csv the run; the ME run's
/// last row matches the high-accuracy solution (rtol 1e-8: within 1000 rtol, as above).
#[test]
fn aem_cosim_reports_the_mode_and_the_simulation_wall_time() {
    let reference = vdp_rk4();
    for mode in ["model-exchange", "co-simulation"] {
        let path = write_system(
            &format!("cli-{mode}"),
            &vdp_system(1e-8).replace("model-exchange", mode),
        );
        let out_dir = path.parent().unwrap().join("out");
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_aem"))
            .arg("cosim")
            .arg(&path)
            .arg("--out")
            .arg(&out_dir)
            .arg("--allow-incomplete")
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "{mode}: {stderr}");
        assert!(stderr.contains("outcome time_limit"), "{stderr}");
        let summary: serde_json::Value =
            serde_json::from_slice(&std::fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
        assert_eq!(summary["mode"], mode);
        assert_eq!(summary["outcome"], "time_limit");
        let wall = summary["simulation_wall_time_s"].as_f64().unwrap();
        assert!(wall > 0.0, "{mode}: {summary}");
        let (header, rows) = parse_csv(&std::fs::read(out_dir.join("results.csv")).unwrap());
        assert_eq!(rows.len(), 2001);
        let last = rows.last().unwrap();
        assert_eq!(last[0], 20.0);
        if mode == "model-exchange" {
            assert!(summary["integrator_steps"].as_u64().unwrap() > 0);
            let x0 = last[column(&header, "vdp.x0")];
            assert!((x0 - reference[2000][0]).abs() < 1e-5, "x0(20) = {x0}");
        } else {
            // The FMU's own co-simulation is its forward Euler: the reference CSV's last row.
            let text = std::fs::read(source_file("VanDerPol", "VanDerPol_out.csv")).unwrap();
            let (_, csv_rows) = parse_csv(&text);
            let x0 = last[column(&header, "vdp.x0")];
            assert!((x0 - csv_rows[2000][1]).abs() < 1e-12, "x0(20) = {x0}");
        }
    }
}

/// `aem sweep` runs a model-exchange system like any other: Dahlquist's final x for three k
/// against e^(-k t_end).
#[test]
fn a_sweep_runs_in_model_exchange() {
    let path = write_system(
        "sweep",
        &format!(
            r#"
[experiment]
stop_time = 3.0
step_size = 0.5
tolerance = 1e-8
mode = "model-exchange"

[fmus.d]
path = "{}"

[metrics]
x_final = "final:d.x"
"#,
            fmu("Dahlquist")
        ),
    );
    let out_dir = path.parent().unwrap().join("sweep");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_aem"))
        .args(["sweep", "--system"])
        .arg(&path)
        .args(["--param", "d.k=0.5,1,2", "--metric", "x_final", "--out"])
        .arg(&out_dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (header, rows) =
        parse_csv_text(&std::fs::read_to_string(out_dir.join("sweep.csv")).unwrap());
    let (ck, cx) = (column(&header, "d.k"), column(&header, "x_final"));
    assert_eq!(rows.len(), 3);
    for row in &rows {
        let k: f64 = row[ck].parse().unwrap();
        let x: f64 = row[cx].parse().unwrap();
        let exact = (-k * 3.0).exp();
        assert!(
            (x - exact).abs() < 100.0 * (1e-8 * exact + 1e-8),
            "k = {k}: {x} vs {exact}"
        );
    }
}

/// (header, rows) of a CSV as text fields (a sweep's `error` column is empty text).
fn parse_csv_text(text: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| rec.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

/// The ChipSat FMUs' outputs depend on their continuous states too (ModelStructure `<Outputs>`
/// in Model Exchange), which is no algebraic loop: the two-way coupling
/// thermal.surface_temperature -> entry.wall_temperature (the surface temperature is a function
/// of thermal's state) plans. A cycle through direct feedthroughs (entry's acceleration load
/// depends on its wall_temperature input, thermal's heat flux on its knudsen input) is
/// refused, named.
#[test]
fn state_dependencies_are_no_algebraic_loop() {
    let system = |back: &str, forth: &str| {
        format!(
            r#"
connections = [
    {{ from = "entry.density", to = "thermal.density" }},
    {{ from = "entry.airspeed", to = "thermal.velocity" }},
    {{ from = "{forth}", to = "thermal.knudsen" }},
    {{ from = "{back}", to = "entry.wall_temperature" }},
]

[experiment]
mode = "model-exchange"
stop_time = 10.0
step_size = 1.0

[fmus.entry]
fmu = "ChipSatEntry"
[fmus.entry.parameters]
reemission_temperature = "wall"
[fmus.thermal]
fmu = "ChipSatThermal"
"#
        )
    };
    let two_way = write_system(
        "chipsat-two-way",
        &system("thermal.surface_temperature", "entry.knudsen"),
    );
    if let Err(e) = prepare_file(&two_way) {
        panic!("{e}");
    }
    let ring = write_system(
        "chipsat-ring",
        &system("thermal.heat_flux", "entry.acceleration_load"),
    );
    let err = prepare_file(&ring).err().expect("refused").to_string();
    assert!(
        err.contains(
            "algebraic loop entry.acceleration_load -> thermal.knudsen -> thermal.heat_flux -> entry.wall_temperature -> entry.acceleration_load"
        ) || err.contains(
            "algebraic loop thermal.heat_flux -> entry.wall_temperature -> entry.acceleration_load -> thermal.knudsen -> thermal.heat_flux"
        ),
        "{err}"
    );
}
