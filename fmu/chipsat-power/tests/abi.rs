//! ChipSatPower through its generated fmi2* functions, in-process.

mod common;
use aem_chipsat_power::vr;
use common::*;

const C: f64 = 0.805 * 1e-4; // default areal capacitance x area, F
const P_PAYLOAD: f64 = 3e-3 + 1e-3 + 0.1 * 25e-3; // active + payload + duty x radio, W
const P_SLEEP: f64 = 5e-6;
const RATE_DUTY: f64 = 84e3 * 0.1; // bit/s

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Ideal capacitor: no ESR, no leakage; tight tolerance for analytic checks
/// (the default rtol 1e-10 gives ~1e-8 relative on the brown-out time).
fn ideal(fmu: &Fmu) {
    assert_eq!(fmu.set_real(vr::ESR, 0.0), OK);
    assert_eq!(fmu.set_real(vr::LEAKAGE_CONDUCTANCE, 0.0), OK);
    assert_eq!(fmu.set_real(vr::RTOL, 1e-12), OK);
}

fn run(fmu: &Fmu, t0: f64, h: f64, n: usize) -> f64 {
    for i in 0..n {
        let t = t0 + i as f64 * h;
        assert_eq!(fmu.step(t, h), OK, "step {i} at t={t}");
    }
    t0 + n as f64 * h
}

#[test]
fn brownout_time_under_constant_load_is_analytic() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 0.05), OK);
    assert_eq!(fmu.enter(), OK);
    ideal(&fmu);
    assert_eq!(fmu.set_boolean(vr::PAYLOAD_ENABLE, true), OK);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.real(vr::VOLTAGE), 2.7);
    assert_eq!(fmu.real(vr::LOAD_POWER), P_PAYLOAD);
    assert_eq!(fmu.real(vr::STATE_OF_CHARGE), 1.0);
    assert!(!fmu.boolean(vr::BROWNOUT));
    assert_eq!(fmu.real(vr::BROWNOUT_TIME), 0.0, "no brown-out yet");
    assert_eq!(fmu.integer(vr::BROWNOUT_COUNT), 0);
    take_log();
    let t_bo = 0.5 * C * (2.7f64 * 2.7 - 1.8 * 1.8) / P_PAYLOAD; // 25.08 ms
                                                                 // 1 ms steps: the brown-out falls inside step 26; every step returns OK
    run(&fmu, 0.0, 1e-3, 50);
    assert!(fmu.boolean(vr::BROWNOUT));
    assert_eq!(fmu.integer(vr::BROWNOUT_COUNT), 1);
    let got = fmu.real(vr::BROWNOUT_TIME);
    assert!(rel(got, t_bo) < 1e-9, "brown-out at {got}, want {t_bo}");
    assert_logged(&["ChipSatPower: brown-out at t = ", "stays dead"]);
    // bits = rate x duty x on-time; the chip is dead afterwards
    assert!(rel(fmu.real(vr::PAYLOAD_ON_TIME), t_bo) < 1e-9);
    assert!(rel(fmu.real(vr::BITS_TRANSMITTED), RATE_DUTY * t_bo) < 1e-9);
    assert!(rel(fmu.real(vr::ENERGY_DELIVERED), P_PAYLOAD * t_bo) < 1e-9);
    // consistent dead-chip outputs: no load, the voltage stays at V_min
    assert_eq!(fmu.real(vr::LOAD_POWER), 0.0);
    assert!(rel(fmu.real(vr::VOLTAGE), 1.8) < 1e-9);
    assert_eq!(fmu.real(vr::TERMINAL_VOLTAGE), fmu.real(vr::VOLTAGE));
    assert_eq!(fmu.real(vr::CURRENT), 0.0);
    assert!(fmu.real(vr::STATE_OF_CHARGE) < 1e-7);
    assert!(fmu.real(vr::ENERGY_BALANCE_RESIDUAL).abs() < 1e-9 * 0.5 * C * 2.7 * 2.7);
    let bits = fmu.real(vr::BITS_TRANSMITTED);
    run(&fmu, 0.05, 1e-2, 5);
    assert_eq!(fmu.real(vr::BITS_TRANSMITTED), bits);
    assert_eq!(fmu.real(vr::BROWNOUT_TIME), got);
    assert_eq!(fmu.integer(vr::BROWNOUT_COUNT), 1);
    assert_eq!(fmu.terminated(), (OK, false));
}

#[test]
fn payload_switched_on_at_a_communication_point() {
    // sleep for 10 ms, then payload on: the input applies from t = 10 ms
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(5.0, 6.0), OK); // nonzero start time
    assert_eq!(fmu.enter(), OK);
    ideal(&fmu);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.real(vr::LOAD_POWER), P_SLEEP);
    let t = run(&fmu, 5.0, 1e-3, 10);
    assert_eq!(fmu.set_boolean(vr::PAYLOAD_ENABLE, true), OK);
    assert_eq!(fmu.real(vr::LOAD_POWER), P_PAYLOAD, "direct feedthrough");
    run(&fmu, t, 2e-3, 25);
    let e_usable = 0.5 * C * (2.7f64 * 2.7 - 1.8 * 1.8);
    let t_on = (e_usable - P_SLEEP * 0.010) / P_PAYLOAD;
    let want = 5.0 + 0.010 + t_on;
    let got = fmu.real(vr::BROWNOUT_TIME);
    assert!(
        (got - want).abs() < 1e-10,
        "brown-out at {got}, want {want}"
    );
    assert!(rel(fmu.real(vr::PAYLOAD_ON_TIME), t_on) < 1e-9);
    assert!(rel(fmu.real(vr::BITS_TRANSMITTED), RATE_DUTY * t_on) < 1e-9);
}

#[test]
fn load_that_cannot_be_supplied_browns_out_when_switched_on() {
    // ESR 100 ohm: max power v^2/(4R) = 18 mW at 2.7 V; a 30 mW radio collapses it
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 1.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::ESR, 100.0), OK);
    assert_eq!(fmu.set_real(vr::RADIO_DUTY_CYCLE, 1.0), OK);
    assert_eq!(fmu.set_real(vr::RADIO_POWER, 30e-3), OK);
    assert_eq!(fmu.exit(), OK);
    run(&fmu, 0.0, 0.1, 2);
    take_log();
    assert_eq!(fmu.set_boolean(vr::PAYLOAD_ENABLE, true), OK);
    assert!(fmu.boolean(vr::BROWNOUT));
    assert_eq!(fmu.real(vr::BROWNOUT_TIME), 0.2);
    assert_logged(&["brown-out at t = 0.2"]);
    assert_eq!(fmu.step(0.2, 0.1), OK);
    assert_eq!(fmu.real(vr::BITS_TRANSMITTED), 0.0);
    assert_eq!(fmu.real(vr::LOAD_POWER), 0.0);
}

#[test]
fn harvesting_restarts_the_chip_when_allowed() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 1.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_boolean(vr::ALLOW_RESTART, true), OK);
    assert_eq!(fmu.set_boolean(vr::PAYLOAD_ENABLE, true), OK);
    assert_eq!(fmu.exit(), OK);
    take_log();
    let t = run(&fmu, 0.0, 5e-3, 10); // brown-out near 25 ms
    assert!(fmu.boolean(vr::BROWNOUT));
    assert_logged(&["brown-out at t = ", "restarts when harvesting"]);
    assert_eq!(fmu.set_real(vr::HARVEST_POWER, 1e-2), OK);
    let mut t = t;
    while fmu.boolean(vr::BROWNOUT) {
        assert_eq!(fmu.step(t, 5e-3), OK);
        t += 5e-3;
        assert!(t < 1.0, "never restarted");
    }
    assert_logged(&["restart in the step", "restart_voltage = 2.2 V"]);
    assert!(fmu.real(vr::LOAD_POWER) > 0.0);
    let e0 = 0.5 * C * 2.7 * 2.7;
    assert!(fmu.real(vr::ENERGY_BALANCE_RESIDUAL).abs() < 1e-8 * e0);
    assert!(fmu.real(vr::ENERGY_HARVESTED) > 0.0);
}

#[test]
fn brownout_is_only_logged_with_log_events_on() {
    let fmu = Fmu::instantiate_quiet();
    assert_eq!(fmu.setup(0.0, 1.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_boolean(vr::PAYLOAD_ENABLE, true), OK);
    assert_eq!(fmu.exit(), OK);
    take_log();
    run(&fmu, 0.0, 0.01, 5);
    assert!(fmu.boolean(vr::BROWNOUT));
    assert!(take_log().is_empty());
    // with logEvents enabled it is
    let fmu = Fmu::instantiate_quiet();
    assert_eq!(fmu.debug_logging(true, &[c"logEvents"]), OK);
    assert_eq!(fmu.setup(0.0, 1.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_boolean(vr::PAYLOAD_ENABLE, true), OK);
    assert_eq!(fmu.exit(), OK);
    run(&fmu, 0.0, 0.01, 5);
    assert_logged(&["ChipSatPower: brown-out at t = "]);
}

fn bad_parameter(set: impl Fn(&Fmu) -> u32, needle: &str) {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 1.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(set(&fmu), OK);
    take_log();
    assert_eq!(fmu.exit(), ERROR);
    let log = take_log();
    assert!(
        log.iter()
            .any(|(_, m)| m.contains("fmi2ExitInitializationMode")
                && m.contains(needle)
                && !m.contains("_V ")
                && !m.contains("_V,")
                && !m.contains("_m2")),
        "{needle:?} not in {log:#?}"
    );
    assert_eq!(fmu.reset(), OK);
    fmu.init();
    assert_eq!(fmu.step(0.0, 0.1), OK);
}

#[test]
fn bad_parameters_are_named() {
    bad_parameter(
        |f| f.set_real(vr::AREA, 0.0),
        "parameter 'area' must be > 0, got 0",
    );
    bad_parameter(
        |f| f.set_real(vr::INITIAL_VOLTAGE, 1.5),
        "parameter 'initial_voltage' must be > min_voltage, got 1.5",
    );
    bad_parameter(
        |f| f.set_real(vr::MAX_VOLTAGE, 2.5),
        "parameter 'max_voltage' must be >= initial_voltage, got 2.5",
    );
    bad_parameter(
        |f| f.set_real(vr::RESTART_VOLTAGE, 1.0),
        "parameter 'restart_voltage' must be > min_voltage and <= max_voltage, got 1",
    );
    bad_parameter(
        |f| f.set_real(vr::LEAKAGE_DOUBLING, 0.0),
        "parameter 'leakage_doubling' must be > 0, got 0",
    );
    // 0.1 is the declared max; the model needs rtol < 0.1.
    bad_parameter(|f| f.set_real(vr::RTOL, 0.1), "parameter 'rtol'");
    bad_parameter(
        |f| f.set_real(vr::ATOL_CHARGE, 0.0),
        "parameter 'atol_charge' must be in (0, 1e-9] (a looser one lets the charge chatter across the charging limit), got 0",
    );
    bad_parameter(
        |f| f.set_real(vr::CHIP_TEMPERATURE, 0.0),
        "input 'chip_temperature' must be finite and > 0, got 0",
    );
}

#[test]
fn values_the_layer_rejects_are_named() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.set_real(vr::ESR, -1.0), ERROR);
    assert_logged(&["fmi2SetReal", "'esr'", "outside"]);
    assert_eq!(fmu.set_real(vr::RADIO_DUTY_CYCLE, 1.1), ERROR);
    assert_logged(&["'radio_duty_cycle'", "outside"]);
    assert_eq!(fmu.set_real(vr::AREA, f64::NAN), ERROR);
    assert_logged(&["'area'", "finite"]);
    fmu.init();
    assert_eq!(fmu.set_real(vr::HARVEST_POWER, -1e-3), ERROR);
    assert_logged(&["fmi2SetReal", "'harvest_power'", "outside"]);
    assert_eq!(fmu.set_real(vr::CHIP_TEMPERATURE, f64::NAN), ERROR);
    assert_logged(&["'chip_temperature'", "finite"]);
    assert_eq!(fmu.step(0.0, 0.1), OK, "rejected values change nothing");
}

#[test]
fn bad_input_during_stepping_is_an_error_naming_the_input() {
    let fmu = Fmu::instantiate();
    fmu.init();
    assert_eq!(fmu.step(0.0, 0.1), OK);
    assert_eq!(fmu.set_real(vr::CHIP_TEMPERATURE, -3.0), ERROR);
    assert_logged(&["fmi2SetReal", "'chip_temperature'", "outside"]);
    let before = fmu.real(vr::CHIP_TEMPERATURE);
    assert_eq!(fmu.set_real(vr::CHIP_TEMPERATURE, 0.0), ERROR);
    assert_logged(&[
        "fmi2SetReal",
        "input 'chip_temperature' must be finite and > 0, got 0 (the call changed nothing)",
    ]);
    // a refused set changes nothing: the instance steps on with the old value
    assert_eq!(fmu.real(vr::CHIP_TEMPERATURE), before);
    assert_eq!(fmu.step(0.1, 0.1), OK);
}

fn outputs(fmu: &Fmu) -> Vec<u64> {
    let mut v: Vec<u64> = [
        vr::VOLTAGE,
        vr::TERMINAL_VOLTAGE,
        vr::STORED_ENERGY,
        vr::STATE_OF_CHARGE,
        vr::BROWNOUT_TIME,
        vr::ENERGY_DELIVERED,
        vr::ENERGY_HARVESTED,
        vr::ESR_LOSS,
        vr::LEAKAGE_LOSS,
        vr::DERATING_ENERGY,
        vr::BITS_TRANSMITTED,
        vr::PAYLOAD_ON_TIME,
        vr::LOAD_POWER,
        vr::CAPACITANCE,
        vr::CHARGE,
        vr::ENERGY_BALANCE_RESIDUAL,
        vr::CURRENT,
    ]
    .iter()
    .map(|&r| fmu.real(r).to_bits())
    .collect();
    v.push(fmu.integer(vr::BROWNOUT_COUNT) as u64);
    v.push(fmu.boolean(vr::BROWNOUT) as u64);
    v.push(fmu.boolean(vr::AT_CHARGE_LIMIT) as u64);
    v
}

/// Payload toggling, temperature drift and harvesting through a brown-out
/// and a restart.
fn drive(fmu: &Fmu, t0: f64, n: usize) -> Vec<Vec<u64>> {
    let h = 2e-3;
    let mut rows = Vec::new();
    for i in 0..n {
        let t = t0 + i as f64 * h;
        let k = (t / h).round() as i64;
        assert_eq!(fmu.set_boolean(vr::PAYLOAD_ENABLE, k % 7 != 0), OK);
        assert_eq!(
            fmu.set_real(vr::CHIP_TEMPERATURE, 300.0 + 2.0 * k as f64),
            OK
        );
        let harvest = if k > 20 { 8e-3 } else { 0.0 };
        assert_eq!(fmu.set_real(vr::HARVEST_POWER, harvest), OK);
        assert_eq!(fmu.step(t, h), OK);
        rows.push(outputs(fmu));
    }
    rows
}

fn setup_derated(fmu: &Fmu) {
    assert_eq!(fmu.setup(0.0, 1.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_boolean(vr::ALLOW_RESTART, true), OK);
    assert_eq!(fmu.set_real(vr::CAPACITANCE_TEMP_COEFF, -1e-3), OK);
    assert_eq!(fmu.set_real(vr::ESR_TEMP_COEFF, 2e-3), OK);
    assert_eq!(fmu.exit(), OK);
}

#[test]
fn fmu_state_get_set_and_serialize_continue_bit_identically() {
    let a = Fmu::instantiate();
    setup_derated(&a);
    let at_s = drive(&a, 0.0, 10).pop().unwrap();
    let s = a.get_state();
    let first = drive(&a, 0.02, 40);
    // the run crosses a brown-out and a restart
    let counts: Vec<u64> = first.iter().map(|r| r[17]).collect();
    assert!(counts.iter().any(|&c| c >= 1), "no brown-out in {counts:?}");
    assert_eq!(a.set_state(s), OK);
    assert_eq!(outputs(&a), at_s, "the outputs are restored");
    assert_eq!(drive(&a, 0.02, 40), first, "set state in the same instance");
    assert_eq!(a.set_state(s), OK);
    let bytes = a.serialize(s);
    let b = Fmu::instantiate();
    let sb = b.deserialize(&bytes).expect("deserialize");
    assert_eq!(b.serialize(sb), bytes, "round trip");
    assert_eq!(b.set_state(sb), OK);
    assert_eq!(
        drive(&b, 0.02, 40),
        first,
        "deserialized into another instance"
    );
    b.free_state(sb);
    a.free_state(s);
}

#[test]
fn harvester_floats_a_full_capacitor() {
    let fmu = Fmu::instantiate();
    fmu.init();
    assert!(!fmu.boolean(vr::AT_CHARGE_LIMIT));
    assert_eq!(fmu.set_real(vr::HARVEST_POWER, 1e-3), OK);
    assert!(
        fmu.boolean(vr::AT_CHARGE_LIMIT),
        "V0 = max_voltage: floats at once"
    );
    run(&fmu, 0.0, 0.01, 10);
    assert_eq!(fmu.real(vr::VOLTAGE), 2.7);
    assert!(fmu.boolean(vr::AT_CHARGE_LIMIT));
    // only what the sleeping MCU and the leakage need is taken in
    let used = fmu.real(vr::ENERGY_HARVESTED) / 0.1;
    assert!(used > P_SLEEP && used < 1e-3, "harvest used {used} W");
    let e0 = 0.5 * C * 2.7 * 2.7;
    assert!(fmu.real(vr::ENERGY_BALANCE_RESIDUAL).abs() < 1e-9 * e0);
}
