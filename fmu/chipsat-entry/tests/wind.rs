//! Winds through the FMU (issue #15, section 1): the turbulent trajectory does not depend on
//! the communication step, and continues bit-identically after an FMU state save/restore and
//! a serialize/deserialize; the wind inputs act from the communication point they are set
//! at and are part of the state.

mod common;
use aem_chipsat_entry::{vr, INFO};
use aem_fmu::{Causality, VarType};
use common::*;

/// Every Real output's value reference.
fn real_outputs() -> Vec<u32> {
    INFO.variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.ty == VarType::Real)
        .map(|v| v.vr)
        .collect()
}

/// The bits of every Real output.
fn read(fmu: &Fmu, vrs: &[u32]) -> Vec<u64> {
    vrs.iter().map(|&v| fmu.real(v).to_bits()).collect()
}

/// The paper's entry with the mean zonal wind and turbulence (sigma = 1 m/s, tau = 1000 s,
/// the 48-55 km layer), initialized at t = 0.
fn windy_entry() -> Fmu {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 3e5), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_string(vr::WIND_MODEL, "venus_zonal_mean"), OK);
    assert_eq!(fmu.set_real(vr::LATITUDE, 0.2), OK);
    assert_eq!(fmu.set_real(vr::TURBULENCE_SIGMA, 1.0), OK);
    assert_eq!(fmu.set_real(vr::TURBULENCE_TIME, 1000.0), OK);
    assert_eq!(fmu.set_integer(vr::SEED, 7), OK);
    assert_eq!(fmu.exit(), OK, "{:?}", take_log());
    fmu
}

/// Steps `fmu` from `t0` to `t1` on steps of `h`, recording every output at the multiples of
/// `every` (h divides every).
fn run(fmu: &Fmu, t0: f64, t1: f64, h: f64, every: f64) -> Vec<(f64, Vec<u64>)> {
    let vrs = real_outputs();
    let per = (every / h).round() as u64;
    let n = ((t1 - t0) / h).round() as u64;
    let mut rows = Vec::new();
    for k in 0..n {
        let t = t0 + k as f64 * h;
        assert_eq!(fmu.step(t, h), OK, "step at {t}: {:?}", take_log());
        if (k + 1) % per == 0 {
            rows.push((t + h, read(fmu, &vrs)));
        }
    }
    rows
}

#[test]
fn the_turbulent_trajectory_is_the_same_at_1_s_and_60_s_steps() {
    // Through the cloud layer (48-55 km from about 3.5 h) into the band and below it.
    let t_end = 30_000.0;
    let fine = run(&windy_entry(), 0.0, t_end, 1.0, 60.0);
    let coarse = run(&windy_entry(), 0.0, t_end, 60.0, 60.0);
    assert_eq!(fine.len(), coarse.len());
    for ((t, a), (_, b)) in fine.iter().zip(&coarse) {
        assert_eq!(a, b, "outputs differ at t = {t} s");
    }
    // The run went through the layer with a turbulent wind, and reached the band.
    let vrs = real_outputs();
    let col = |v: u32| vrs.iter().position(|&x| x == v).unwrap();
    let (h, w) = (col(vr::ALTITUDE), col(vr::WIND_VERTICAL_TOTAL));
    let inside: Vec<f64> = fine
        .iter()
        .filter(|(_, r)| {
            let h = f64::from_bits(r[h]);
            h > 48.5e3 && h < 54.5e3
        })
        .map(|(_, r)| f64::from_bits(r[w]))
        .collect();
    assert!(inside.len() > 60, "{} minutes in the layer", inside.len());
    assert!(
        inside.iter().any(|w| w.abs() > 0.3),
        "a turbulent wind: {inside:?}"
    );
    let last = &fine.last().unwrap().1;
    assert!(f64::from_bits(last[col(vr::TIME_IN_BAND)]) > 0.0);
}

#[test]
fn a_restored_or_deserialized_state_continues_bit_identically() {
    let fmu = windy_entry();
    // Into the layer, with a wind input set on the way (held, part of the state).
    run(&fmu, 0.0, 12_000.0, 60.0, 60.0);
    assert_eq!(fmu.set_real(vr::WIND_VERTICAL, 0.2), OK);
    assert_eq!(fmu.set_real(vr::WIND_HORIZONTAL, -3.0), OK);
    run(&fmu, 12_000.0, 15_000.0, 10.0, 10.0);
    let h = fmu.real(vr::ALTITUDE);
    assert!(h < 55e3 && h > 48e3, "in the layer at {h} m");
    let state = fmu.get_state();
    let bytes = fmu.serialize(state);
    let original = run(&fmu, 15_000.0, 19_000.0, 10.0, 10.0);
    // The same instance, back to the saved state.
    assert_eq!(fmu.set_state(state), OK, "{:?}", take_log());
    fmu.free_state(state);
    let restored = run(&fmu, 15_000.0, 19_000.0, 10.0, 10.0);
    assert_eq!(original, restored, "after fmi2SetFMUstate");
    // A fresh default instance, from the serialized state (parameters and inputs with it).
    let fresh = Fmu::instantiate();
    assert_eq!(fresh.setup(0.0, 3e5), OK);
    assert_eq!(fresh.enter(), OK);
    assert_eq!(fresh.exit(), OK);
    let s = fresh.deserialize(&bytes).expect("deserializes");
    assert_eq!(fresh.set_state(s), OK, "{:?}", take_log());
    fresh.free_state(s);
    assert_eq!(fresh.real(vr::WIND_VERTICAL), 0.2);
    let deserialized = run(&fresh, 15_000.0, 19_000.0, 10.0, 10.0);
    assert_eq!(original, deserialized, "after fmi2DeSerializeFMUstate");
    // The inputs were in force: the total wind carries them.
    let vrs = real_outputs();
    let col = |v: u32| vrs.iter().position(|&x| x == v).unwrap();
    for (t, row) in &original {
        let h = f64::from_bits(row[col(vr::ALTITUDE)]);
        let profile = aem_model::wind::venus_zonal_mean_speed_m_s(h, 0.2);
        assert_eq!(
            f64::from_bits(row[col(vr::WIND_HORIZONTAL_TOTAL)]),
            -3.0 + profile,
            "t = {t} s"
        );
    }
}

#[test]
fn a_wind_input_equal_to_the_ground_speed_leaves_no_airspeed() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 100.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::H0, 60e3), OK);
    assert_eq!(fmu.set_real(vr::V0, 250.0), OK);
    assert_eq!(fmu.set_real(vr::WIND_HORIZONTAL, 250.0), OK);
    // Already in Initialization Mode the outputs see the input.
    assert_eq!(fmu.real(vr::AIRSPEED), 0.0);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.real(vr::VELOCITY), 250.0);
    assert_eq!(fmu.real(vr::AIRSPEED), 0.0);
    assert_eq!(fmu.real(vr::DYNAMIC_PRESSURE), 0.0);
    assert_eq!(fmu.real(vr::ACCELERATION_LOAD), 0.0);
    assert_eq!(fmu.real(vr::MACH), 0.0);
    assert_eq!(fmu.real(vr::WIND_HORIZONTAL_TOTAL), 250.0);
    // An input beyond the range the model integrates is refused, naming it.
    take_log();
    assert_eq!(fmu.set_real(vr::WIND_VERTICAL, 400.0), ERROR);
    assert_logged(&["wind_vertical"]);
}

#[test]
fn without_wind_airspeed_is_velocity_bit_for_bit() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 1000.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.exit(), OK);
    for k in 0..1000 {
        assert_eq!(fmu.step(k as f64, 1.0), OK);
        assert_eq!(
            fmu.real(vr::AIRSPEED).to_bits(),
            fmu.real(vr::VELOCITY).to_bits()
        );
        let (_, a) = fmu.output_derivative(vr::AIRSPEED, 1);
        let (_, v) = fmu.output_derivative(vr::VELOCITY, 1);
        assert_eq!(a.to_bits(), v.to_bits(), "the rates too (t = {k} s)");
    }
    assert_eq!(fmu.real(vr::WIND_VERTICAL_TOTAL), 0.0);
}
