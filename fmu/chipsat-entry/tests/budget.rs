//! ChipSatEntry's work per doStep is bounded and its time is relative to the start (issue #14,
//! items 1 and 9): a huge communication step returns at once and changes nothing, and a start at
//! 1e17 s integrates like one at 0.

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
        // The discarded step changed nothing: the outputs and the last successful time are
        // those of the step's start.
        assert_eq!(fmu.real(vr::TIME), 0.0);
        assert_eq!(fmu.real(vr::ALTITUDE), h0);
        assert_eq!(fmu.last_successful_time(), (OK, 0.0));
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

// SUNDIALS' "t + h = t" warnings: they are queued by the CVODE wrapper, never printed
// (aem-solver's `tiny_step_warnings_are_queued_not_printed` reads a child process's stdout), and
// the glue logs every queued warning (`take_warnings` after each advance). The density_scale
// of 1e20 that used to trigger them here is now outside the declared range.
