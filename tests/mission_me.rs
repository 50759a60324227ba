//! The coupled Venus mission in Model Exchange (examples/venus_mission_me.toml, one CVODE over
//! entry, thermal and power) against co-simulation (examples/venus_mission.toml): over the
//! entry pulse against CS at 0.05 s steps (the reference without zero-order hold, #16 §3),
//! over the whole descent against the CS mission, and its solver statistics pinned.

use std::path::Path;

use aem::master::{prepare, RunOutcome};
use aem::system::{fmu_dir, SystemFile};

fn require_fmus() {
    for id in ["ChipSatEntry", "ChipSatThermal", "ChipSatPower"] {
        assert!(
            fmu_dir().join(format!("{id}.fmu")).is_file(),
            "run `cargo xtask fmu` first (run-tests.sh does)"
        );
    }
}

/// Runs an example system with another stop time, step size (the CS communication step, the
/// ME metric grid) and relative tolerance; no CSV.
fn run(file: &str, stop_time: f64, step_size: f64, tolerance: Option<f64>) -> RunOutcome {
    require_fmus();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
    let mut sys = SystemFile::load(&path).unwrap_or_else(|e| panic!("{file}: {e}"));
    sys.experiment.stop_time = stop_time;
    sys.experiment.step_size = step_size;
    sys.experiment.output_schedule = vec![];
    sys.experiment.output_interval = None;
    if tolerance.is_some() {
        sys.experiment.tolerance = tolerance;
    }
    let prepared = prepare(sys, path.parent().unwrap()).unwrap_or_else(|e| panic!("{e}"));
    let out = prepared.run(None, |_| {});
    assert!(out.error.is_none(), "{file}: {:?}", out.error);
    out
}

fn metric(out: &RunOutcome, name: &str) -> f64 {
    out.metrics[name].unwrap_or_else(|| panic!("metric {name} has no value"))
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

const CS: &str = "examples/venus_mission.toml";
const ME: &str = "examples/venus_mission_me.toml";

/// #16 §3: over the entry pulse (the first 1500 s), ME agrees with CS at 0.05 s steps to 1e-4
/// on the peak heat flux, the peak chip temperature and the heat load, and CS at 1 s does
/// worse on each (its zero-order hold of the entry's outputs over each step).
#[test]
fn over_the_entry_pulse_me_matches_cs_at_small_steps_and_cs_at_one_second_does_worse() {
    let reference = run(CS, 1500.0, 0.05, None);
    let me = run(ME, 1500.0, 1.0, None);
    let cs1 = run(CS, 1500.0, 1.0, None);
    for name in [
        "peak_heat_flux_W_m2",
        "peak_chip_temperature_K",
        "heat_load_J_m2",
    ] {
        let r = metric(&reference, name);
        let (e_me, e_cs) = (rel(metric(&me, name), r), rel(metric(&cs1, name), r));
        assert!(
            e_me < 1e-4,
            "{name}: ME {} against {r}: {e_me:e}",
            metric(&me, name)
        );
        assert!(
            e_cs > e_me,
            "{name}: CS at 1 s ({e_cs:e}) should do worse than ME ({e_me:e})"
        );
    }
    // On a 60 s grid the peak heat flux comes from CVODE's steps (the sampled extrema are
    // also taken at every step's end): the grid alone would give 9573.7 W/m2, 5e-4 low.
    let me60 = run(ME, 1500.0, 60.0, None);
    let (q60, q_ref) = (
        metric(&me60, "peak_heat_flux_W_m2"),
        metric(&reference, "peak_heat_flux_W_m2"),
    );
    assert!(
        rel(q60, q_ref) < 1e-4,
        "peak heat flux on a 60 s grid {q60}, reference {q_ref}"
    );
    // The limit crossing is an event in ME, the end of the 0.05 s step it falls in for CS;
    // the ME event to 0.01 s (3e-5 relative: rtol 1e-6 placed it 5 ms early against rtol
    // 1e-8's 333.7031 s).
    let t_limit = metric(&me, "first_over_limit_s");
    let t_ref = metric(&reference, "first_over_limit_s");
    assert!(
        t_limit <= t_ref && t_limit > t_ref - 0.05 - 0.01,
        "limit crossed at {t_limit} s in ME, {t_ref} s in CS at 0.05 s"
    );
}

/// The whole descent: ME (60 s metric grid, the default rtol 1e-6) reproduces the CS
/// mission's metrics; the brown-out, which CS at 1 s places 65 ms early (the chip temperature
/// held over each step), against CS at 0.01 s. The solver statistics are pinned: a change in
/// any of them is a change in how the mission is integrated (update them deliberately).
#[test]
fn the_me_mission_reproduces_the_cs_mission_and_its_solver_statistics_are_pinned() {
    let me = run(ME, 300_000.0, 60.0, None);
    let cs = run(CS, 300_000.0, 1.0, None);
    for (name, rtol) in [
        ("time_to_ground_s", 1e-5),
        ("useful_time_s", 1e-5),
        ("peak_acceleration_load", 1e-4),
        ("peak_chip_temperature_K", 1e-4),
        ("heat_load_J_m2", 1e-4),
        // CS at 1 s is 5e-4 high (above).
        ("peak_heat_flux_W_m2", 2e-3),
    ] {
        let (a, b) = (metric(&me, name), metric(&cs, name));
        assert!(rel(a, b) < rtol, "{name}: ME {a}, CS {b}: {:e}", rel(a, b));
    }
    assert_eq!(metric(&me, "brownout"), metric(&cs, "brownout"));
    let fine = run(CS, 100.0, 0.01, None);
    let (a, b) = (
        metric(&me, "brownout_time_s"),
        metric(&fine, "brownout_time_s"),
    );
    assert!(rel(a, b) < 1e-4, "brown-out: ME {a} s, CS at 0.01 s {b} s");
    assert!(
        rel(metric(&cs, "brownout_time_s"), b) > rel(a, b),
        "CS at 1 s places the brown-out worse than ME"
    );
    let stats = (
        me.integrator_steps,
        me.rhs_evaluations,
        me.event_indicator_evaluations,
        me.event_times.len(),
    );
    assert_eq!(
        stats,
        (2126, 5067, 2356, 19),
        "(integrator steps, rhs evaluations, event-indicator evaluations, events)"
    );
}
