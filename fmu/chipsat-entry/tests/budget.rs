//! ChipSatEntry's work per doStep is bounded and its time is relative to the start (issue #14,
//! items 1, 6 and 9): a huge communication step returns at once, a start at 1e17 s integrates
//! like one at 0, and SUNDIALS writes nothing to the process stdout.

mod common;
use aem_chipsat_entry::vr;
use common::*;

const BUDGET: &str = "needed more than 100000 internal steps";

/// In orbit (a 10⁶ kg vehicle with a 0.01 m2 reference area at 140 km over Venus, inside the
/// VIRA table's 150 km top, at the circular speed √(g0 R0² / r), horizontal) the vehicle
/// hardly decelerates (ρv²·A·C_D/2m ≈ 6e-9 m/s²; at 10³ kg it lands after 9 days) and does
/// not land for decades: a 1e15 s step runs out of its step budget, returns fmi2Discard with a
/// message, and a state taken before restores.
#[test]
fn a_huge_step_in_orbit_is_discarded_after_the_step_budget_and_a_state_restores() {
    let (g0, r0, h0): (f64, f64, f64) = (8.87, 6051.8e3, 140e3);
    let v_circular = (g0 * r0 * r0 / (r0 + h0)).sqrt();
    for h in [1e15, f64::MAX] {
        let fmu = Fmu::instantiate();
        assert_eq!(fmu.setup(0.0, f64::MAX), OK);
        assert_eq!(fmu.enter(), OK);
        assert_eq!(fmu.set_string(vr::SHAPE, "fixed_coefficients"), OK);
        assert_eq!(fmu.set_real(vr::MASS, 1e6), OK);
        assert_eq!(fmu.set_real(vr::REFERENCE_AREA, 0.01), OK);
        assert_eq!(fmu.set_real(vr::CD, 2.2), OK);
        assert_eq!(fmu.set_real(vr::H0, h0), OK);
        assert_eq!(fmu.set_real(vr::V0, v_circular), OK);
        assert_eq!(fmu.set_real(vr::GAMMA0, 0.0), OK);
        assert_eq!(fmu.exit(), OK, "{:?}", take_log());
        let s0 = fmu.get_state();
        take_log();
        assert_eq!(fmu.step(0.0, h), DISCARD, "h = {h}");
        assert_logged(&["fmi2DoStep: ", "integrator: the step [0, ", BUDGET]);
        assert_eq!(fmu.set_state(s0), OK);
        assert_eq!(fmu.real(vr::TIME), 0.0);
        assert_eq!(fmu.step(0.0, 10.0), OK);
        assert_eq!(fmu.real(vr::TIME), 10.0);
        assert!(fmu.real(vr::ALTITUDE) > h0 - 1e3);
        fmu.free_state(s0);
    }
}

/// A grazing plate (angle of attack 1e-308: no drag to speak of) from the default entry: a
/// 1e15 s step returns at once, on the step budget or on the ground.
#[test]
fn a_huge_step_with_a_grazing_plate_returns() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, f64::MAX), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::ANGLE_OF_ATTACK, 1e-308), OK);
    assert_eq!(fmu.exit(), OK);
    take_log();
    assert_eq!(fmu.step(0.0, 1e15), DISCARD);
    assert_logged(&[
        "fmi2DoStep: integrator: the step [0, 1000000000000000] ",
        BUDGET,
    ]);
}

/// Started at t0 = 1e17 s (where an f64 resolves 16 s), the entry integrates in time since the
/// start: after 16 s its state is the one of a start at 0, to 1e-9 relative.
#[test]
fn a_start_at_1e17_integrates_like_a_start_at_0() {
    let run = |t0: f64| {
        let fmu = Fmu::instantiate();
        assert_eq!(fmu.setup(t0, f64::MAX), OK);
        assert_eq!(fmu.enter(), OK);
        assert_eq!(fmu.exit(), OK);
        take_log();
        assert_eq!(fmu.step(t0, 16.0), OK, "{:#?}", take_log());
        assert_eq!(fmu.real(vr::TIME), t0 + 16.0);
        [fmu.real(vr::VELOCITY), fmu.real(vr::ALTITUDE)]
    };
    let (a, b) = (run(0.0), run(1e17));
    for (x, y) in a.iter().zip(b) {
        assert!((x - y).abs() <= 1e-9 * x.abs(), "{a:?} vs {b:?}");
    }
}

/// Runs the test `test` in a child process (this test binary again, with AEM_BUDGET_CHILD set)
/// and returns its stdout.
fn child_stdout(test: &str) -> String {
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", test, "--nocapture", "--test-threads=1"])
        .env("AEM_BUDGET_CHILD", "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "child failed: {stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// density_scale = 1e20 after 1e4 s of flight: steps below the resolution of t. SUNDIALS'
/// "[WARNING] ... t + h = t" went to the process stdout; now it is a warning in the FMU log
/// (the step then fails with fmi2Error and CVODE's message), and stdout holds only the test
/// harness's lines.
#[test]
fn sundials_warnings_reach_the_log_not_stdout() {
    const NAME: &str = "sundials_warnings_reach_the_log_not_stdout";
    if std::env::var_os("AEM_BUDGET_CHILD").is_none() {
        let stdout = child_stdout(NAME);
        assert!(stdout.contains("CHILD DONE"), "{stdout}");
        assert!(
            !stdout.contains("[WARNING]") && !stdout.contains("t + h = t"),
            "{stdout}"
        );
        return;
    }
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, f64::MAX), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.step(0.0, 1e4), OK);
    assert_eq!(fmu.set_real(vr::DENSITY_SCALE, 1e20), OK);
    take_log();
    assert_eq!(fmu.step(1e4, 100.0), ERROR);
    let log = take_log();
    let warned = |m: &str| {
        m.starts_with("CVODE: at t = 10000 the step size h = ")
            && m.ends_with(" is below the resolution of t (t + h = t)")
    };
    assert!(
        log.iter()
            .any(|(l, m)| l.to_string() == "WARN" && warned(m)),
        "{log:#?}"
    );
    assert!(
        log.iter().any(|(l, m)| l.to_string() == "ERROR"
            && m.starts_with(
                "fmi2DoStep: integrator: CVode(CV_ONE_STEP) failed (flag -4): CV_CONV_FAILURE"
            )),
        "{log:#?}"
    );
    println!("CHILD DONE");
}
