//! ChipSatThermal through its generated fmi2* functions, in-process.

mod common;
use aem_chipsat_thermal::vr;
use aem_thermal::STEFAN_BOLTZMANN;
use common::*;

/// Free-molecular inputs (Kn = 1e12: no convection) with flux q = rho v^3 / 2.
fn set_free_molecular(fmu: &Fmu, rho: f64, v: f64, t_gas: f64) {
    assert_eq!(fmu.set_real(vr::DENSITY, rho), OK);
    assert_eq!(fmu.set_real(vr::VELOCITY, v), OK);
    assert_eq!(fmu.set_real(vr::TEMPERATURE, t_gas), OK);
    assert_eq!(fmu.set_real(vr::KNUDSEN, 1e12), OK);
}

fn run(fmu: &Fmu, t0: f64, h: f64, n: usize) -> f64 {
    let mut t = t0;
    for i in 0..n {
        assert_eq!(fmu.step(t, h), OK, "step {i} at t={t}");
        t = t0 + (i + 1) as f64 * h;
    }
    t
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

#[test]
fn radiative_equilibrium_ambient_sink() {
    let (rho, v, t_gas, eps) = (1e-6, 3000.0, 200.0, 0.8);
    let q = 0.5 * rho * v * v * v; // 13.5 kW/m2, alpha = 1
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 30.0), OK);
    assert_eq!(fmu.enter(), OK);
    set_free_molecular(&fmu, rho, v, t_gas);
    assert_eq!(fmu.exit(), OK);
    assert!(rel(fmu.real(vr::HEAT_FLUX), q) < 1e-14);
    let q = fmu.real(vr::HEAT_FLUX);
    assert_eq!(fmu.real(vr::CHIP_TEMPERATURE), 300.0);
    assert_eq!(fmu.integer(vr::FLOW_REGIME), 0);
    assert_eq!(fmu.real(vr::HEAT_TRANSFER_COEFFICIENT), 0.0);
    let t_end = run(&fmu, 0.0, 0.1, 300);
    // bare chip, both faces radiate: q = 2 eps sigma (T^4 - Ts^4)
    let want = (q / (2.0 * eps * STEFAN_BOLTZMANN) + t_gas.powi(4)).powf(0.25);
    let tc = fmu.real(vr::CHIP_TEMPERATURE);
    assert!(rel(tc, want) < 1e-7, "T = {tc}, want {want}");
    assert_eq!(fmu.real(vr::SURFACE_TEMPERATURE), tc);
    assert!(rel(fmu.real(vr::RADIATED_FLUX), q) < 1e-6);
    assert_eq!(fmu.real(vr::CONVECTIVE_FLUX), 0.0);
    // heat_load = integral of heat_flux (constant here)
    assert!(rel(fmu.real(vr::HEAT_LOAD), q * t_end) < 1e-12);
    assert_eq!(fmu.real(vr::ABSORBED_ENERGY), fmu.real(vr::HEAT_LOAD));
    assert_eq!(fmu.real(vr::PEAK_HEAT_FLUX), q);
    // equilibrium is approached from below: the peak is the final value
    assert!(fmu.real(vr::PEAK_CHIP_TEMPERATURE) >= tc);
    assert!(rel(fmu.real(vr::PEAK_CHIP_TEMPERATURE), want) < 1e-7);
    assert!(fmu.real(vr::STORED_ENERGY) > 0.0);
    let res = fmu.real(vr::ENERGY_BALANCE_RESIDUAL);
    assert!(res.abs() < 1e-5 * q * t_end, "residual {res}");
    let sum = fmu.real(vr::RADIATED_ENERGY)
        + fmu.real(vr::CONVECTED_ENERGY)
        + fmu.real(vr::STORED_ENERGY)
        + res;
    assert!(rel(sum, fmu.real(vr::ABSORBED_ENERGY)) < 1e-12);
    // 661 K > 398.15 K: one crossing of the limit, logged
    assert!(fmu.boolean(vr::CHIP_OVER_LIMIT));
    assert_eq!(fmu.integer(vr::LIMIT_CROSSINGS), 1);
    assert!(!fmu.boolean(vr::MELTED));
    assert_eq!(fmu.real(vr::MELT_TIME), 0.0);
    assert_logged(&["crossed temperature_limit = 398.15 K"]);
}

#[test]
fn radiative_equilibrium_fixed_sink_and_start_time() {
    let (rho, v, eps, ts) = (2e-7, 4000.0, 0.5, 50.0);
    let q = 0.5 * rho * v * v * v;
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(100.0, 200.0), OK);
    assert_eq!(fmu.enter(), OK);
    set_free_molecular(&fmu, rho, v, 700.0); // gas temperature ignored by a fixed sink
    assert_eq!(fmu.set_real(vr::EMISSIVITY, eps), OK);
    assert_eq!(fmu.set_string(vr::SINK_MODE, "fixed"), OK);
    assert_eq!(fmu.set_real(vr::SINK_TEMPERATURE, ts), OK);
    assert_eq!(fmu.exit(), OK);
    let t_end = run(&fmu, 100.0, 0.5, 100);
    assert!((fmu.real(vr::TIME) - 150.0).abs() < 1e-12);
    let want = (q / (2.0 * eps * STEFAN_BOLTZMANN) + ts.powi(4)).powf(0.25);
    let tc = fmu.real(vr::CHIP_TEMPERATURE);
    assert!(rel(tc, want) < 1e-7, "T = {tc}, want {want}");
    assert!(rel(fmu.real(vr::HEAT_LOAD), q * (t_end - 100.0)) < 1e-12);
}

#[test]
fn heat_load_is_the_integral_of_the_heat_flux_with_changing_inputs() {
    let fmu = Fmu::instantiate();
    fmu.init();
    let mut t = 0.0;
    let mut load = 0.0;
    let mut peak: f64 = 0.0;
    for i in 0..40 {
        let v = 1000.0 + 100.0 * (i as f64 * 0.7).sin().abs() * 20.0;
        let h = 0.05 + 0.01 * (i % 3) as f64;
        set_free_molecular(&fmu, 1e-6, v, 250.0);
        let q = 0.5e-6 * v * v * v;
        // direct feedthrough: the flux follows the input at once, the load
        // (an integral) only with the next step
        assert!(rel(fmu.real(vr::HEAT_FLUX), q) < 1e-14);
        let q = fmu.real(vr::HEAT_FLUX);
        assert!(rel(fmu.real(vr::HEAT_LOAD), load) < 1e-13 || load == 0.0);
        assert_eq!(fmu.step(t, h), OK);
        load += q * h;
        peak = peak.max(q);
        t += h;
    }
    assert!(rel(fmu.real(vr::HEAT_LOAD), load) < 1e-12);
    assert_eq!(fmu.real(vr::PEAK_HEAT_FLUX), peak);
    let res = fmu.real(vr::ENERGY_BALANCE_RESIDUAL);
    assert!(res.abs() < 1e-5 * load, "residual {res} of {load}");
    // inputs back to vacuum: the flux drops, the peak stays
    set_free_molecular(&fmu, 0.0, 0.0, 250.0);
    assert_eq!(fmu.real(vr::HEAT_FLUX), 0.0);
    assert_eq!(fmu.real(vr::PEAK_HEAT_FLUX), peak);
}

/// Inputs set one at a time pass through mixtures that never act on the chip: here the new
/// density with the old speed, 10x the flux of either step. The peak counts only the fluxes
/// held over steps (and the current one).
#[test]
fn peak_heat_flux_ignores_the_mixtures_of_one_at_a_time_sets() {
    let fmu = Fmu::instantiate();
    fmu.init();
    set_free_molecular(&fmu, 1e-6, 1000.0, 250.0);
    let q1 = fmu.real(vr::HEAT_FLUX);
    assert!(rel(q1, 500.0) < 1e-14);
    assert_eq!(fmu.step(0.0, 1.0), OK);
    assert_eq!(fmu.set_real(vr::DENSITY, 1e-5), OK);
    let mixture = fmu.real(vr::HEAT_FLUX);
    assert!(rel(mixture, 5000.0) < 1e-14);
    assert_eq!(fmu.set_real(vr::VELOCITY, 400.0), OK);
    let q2 = fmu.real(vr::HEAT_FLUX);
    assert!(rel(q2, 320.0) < 1e-14);
    assert_eq!(fmu.real(vr::PEAK_HEAT_FLUX), q1);
    assert_eq!(fmu.step(1.0, 1.0), OK);
    assert_eq!(fmu.real(vr::PEAK_HEAT_FLUX), q1);
    assert!(rel(fmu.real(vr::HEAT_LOAD), q1 + q2) < 1e-12);
}

#[test]
fn step_size_does_not_change_the_answer() {
    // unchanged inputs carry the integrator across steps; many small steps
    // and one long step agree to the integration tolerance
    let make = || {
        let fmu = Fmu::instantiate();
        assert_eq!(fmu.setup(0.0, 10.0), OK);
        assert_eq!(fmu.enter(), OK);
        set_free_molecular(&fmu, 1e-6, 2500.0, 220.0);
        assert_eq!(fmu.set_real(vr::AEROGEL_THICKNESS, 1e-3), OK);
        assert_eq!(fmu.set_integer(vr::AEROGEL_NODES, 4), OK);
        assert_eq!(fmu.exit(), OK);
        fmu
    };
    let a = make();
    run(&a, 0.0, 0.01, 1000);
    let b = make();
    run(&b, 0.0, 10.0, 1);
    for v in [
        vr::CHIP_TEMPERATURE,
        vr::SURFACE_TEMPERATURE,
        vr::RADIATED_ENERGY,
        vr::STORED_ENERGY,
    ] {
        let (x, y) = (a.real(v), b.real(v));
        assert!(rel(x, y) < 1e-6, "vr {v}: {x} vs {y}");
    }
    assert!(rel(a.real(vr::HEAT_LOAD), b.real(vr::HEAT_LOAD)) < 1e-12);
}

#[test]
fn aerogel_shield_energy_balance() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 20.0), OK);
    assert_eq!(fmu.enter(), OK);
    set_free_molecular(&fmu, 1e-6, 3000.0, 200.0);
    assert_eq!(fmu.set_real(vr::AEROGEL_THICKNESS, 2e-3), OK);
    assert_eq!(fmu.set_integer(vr::AEROGEL_NODES, 8), OK);
    assert_eq!(fmu.exit(), OK);
    run(&fmu, 0.0, 0.1, 100);
    let (ts, tc) = (
        fmu.real(vr::SURFACE_TEMPERATURE),
        fmu.real(vr::CHIP_TEMPERATURE),
    );
    assert!(
        ts > tc + 50.0,
        "the shield insulates: surface {ts}, chip {tc}"
    );
    let absorbed = fmu.real(vr::ABSORBED_ENERGY);
    let res = fmu.real(vr::ENERGY_BALANCE_RESIDUAL);
    assert!(res.abs() < 1e-5 * absorbed, "residual {res} of {absorbed}");
}

#[test]
fn melting_is_latched_and_logged() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(10.0, 20.0), OK);
    assert_eq!(fmu.enter(), OK);
    set_free_molecular(&fmu, 1e-4, 6000.0, 200.0); // 10.8 MW/m2
    assert_eq!(fmu.exit(), OK);
    take_log();
    let mut t = 10.0;
    while !fmu.boolean(vr::MELTED) {
        assert_eq!(fmu.step(t, 0.01), OK);
        t += 0.01;
        assert!(t < 12.0, "never melted");
    }
    assert_logged(&["reached melting_temperature = 1687 K", "continues"]);
    let tm = fmu.real(vr::MELT_TIME);
    assert!(tm > 10.0 && tm <= t + 1e-12, "melt_time {tm} (FMU time)");
    // latched, and stepping continues
    set_free_molecular(&fmu, 0.0, 0.0, 200.0);
    run(&fmu, t, 1.0, 3);
    assert!(fmu.boolean(vr::MELTED));
    assert_eq!(fmu.real(vr::MELT_TIME), tm);
    assert!(fmu.real(vr::PEAK_CHIP_TEMPERATURE) >= 1687.0);
}

#[test]
fn events_are_only_logged_with_log_events_on() {
    let fmu = Fmu::instantiate_quiet();
    fmu.init();
    set_free_molecular(&fmu, 1e-6, 3000.0, 200.0);
    take_log();
    run(&fmu, 0.0, 1.0, 10);
    assert_eq!(fmu.integer(vr::LIMIT_CROSSINGS), 1);
    assert!(take_log().is_empty());
}

/// Sets one parameter before initialization and expects exit to fail
/// naming the FMU variable (never the Rust field name).
fn bad_parameter(set: impl Fn(&Fmu) -> u32, needles: &[&str], not: &str) {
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
                && needles.iter().all(|n| m.contains(n))
                && !m.contains(not)),
        "{needles:?} not in {log:#?}"
    );
    assert_eq!(fmu.step(0.0, 0.1), ERROR);
    // reset makes the instance usable again
    assert_eq!(fmu.reset(), OK);
    fmu.init();
    assert_eq!(fmu.step(0.0, 0.1), OK);
}

#[test]
fn bad_parameters_are_named() {
    bad_parameter(
        |f| f.set_real(vr::CHIP_THICKNESS, 0.0),
        &["parameter 'chip_thickness' must be > 0, got 0"],
        "chip_thickness_m",
    );
    bad_parameter(
        |f| f.set_real(vr::EMISSIVITY, 0.0),
        &["parameter 'emissivity' must be in (0, 1], got 0"],
        "_m",
    );
    bad_parameter(
        |f| f.set_real(vr::INITIAL_TEMPERATURE, 2000.0),
        &["parameter 'initial_temperature' must be > 0 and below melting_temperature, got 2000"],
        "_K",
    );
    // 0.1: the declared max, but the model needs rtol < 0.1.
    bad_parameter(|f| f.set_real(vr::RTOL, 0.1), &["parameter 'rtol'"], "_K");
    bad_parameter(
        |f| f.set_real(vr::ATOL_ENERGY, 0.0),
        &["parameter 'atol_energy'"],
        "atol_energy_J_m2",
    );
    bad_parameter(
        |f| {
            f.set_real(vr::AEROGEL_THICKNESS, 1e-3);
            f.set_real(vr::AEROGEL_CONDUCTIVITY, 0.0)
        },
        &["parameter 'aerogel_conductivity' must be > 0"],
        "_W_mK",
    );
    bad_parameter(
        |f| f.set_string(vr::GAS, "mars"),
        &["parameter 'gas'", "\"mars\""],
        "Gas",
    );
    bad_parameter(
        |f| f.set_string(vr::SINK_MODE, "space"),
        &["parameter 'sink_mode'", "\"space\""],
        "SinkMode",
    );
    // the inputs are checked at initialization too
    bad_parameter(
        |f| f.set_real(vr::TEMPERATURE, 0.0),
        &["input 'temperature' must be finite and > 0, got 0"],
        "temperature_K",
    );
}

#[test]
fn values_the_layer_rejects_are_named() {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.set_real(vr::CHIP_THICKNESS, f64::NAN), ERROR);
    assert_logged(&["fmi2SetReal", "'chip_thickness'", "finite"]);
    assert_eq!(fmu.set_real(vr::EMISSIVITY, 1.5), ERROR);
    assert_logged(&["fmi2SetReal", "'emissivity'", "outside"]);
    assert_eq!(fmu.set_integer(vr::AEROGEL_NODES, 0), ERROR);
    assert_logged(&["fmi2SetInteger", "'aerogel_nodes'", "outside"]);
    assert_eq!(fmu.set_real(vr::NOSE_RADIUS, f64::INFINITY), ERROR);
    assert_logged(&["'nose_radius'", "finite"]);
    // the instance is still fine
    fmu.init();
    // fixed parameters cannot change after initialization
    assert_eq!(fmu.set_real(vr::EMISSIVITY, 0.5), ERROR);
    assert_logged(&["'emissivity'", "fixed"]);
}

#[test]
fn bad_inputs_during_stepping_are_errors_naming_the_input() {
    // negative density: rejected by fmi2SetReal (min = 0)
    let fmu = Fmu::instantiate();
    fmu.init();
    assert_eq!(fmu.step(0.0, 0.1), OK);
    assert_eq!(fmu.set_real(vr::DENSITY, -1e-6), ERROR);
    assert_logged(&["fmi2SetReal", "'density'", "outside"]);
    assert_eq!(fmu.set_real(vr::VELOCITY, f64::NAN), ERROR);
    assert_logged(&["fmi2SetReal", "'velocity'", "finite"]);
    assert_eq!(fmu.step(0.1, 0.1), OK, "rejected values change nothing");
    // physically invalid values the table cannot express: fmi2Error naming
    // the input; the set changes nothing (the instance steps on with the old value)
    for (v, x, needle) in [
        (vr::KNUDSEN, 0.0, "input 'knudsen' must be > 0, got 0"),
        (
            vr::TEMPERATURE,
            0.0,
            "input 'temperature' must be finite and > 0, got 0",
        ),
    ] {
        let fmu = Fmu::instantiate();
        fmu.init();
        assert_eq!(fmu.step(0.0, 0.1), OK);
        let before = fmu.real(v);
        assert_eq!(fmu.set_real(v, x), ERROR);
        assert_logged(&["fmi2SetReal", needle, "(the call changed nothing)"]);
        assert_eq!(fmu.real(v).to_bits(), before.to_bits());
        assert_eq!(fmu.step(0.1, 0.1), OK);
    }
}

fn outputs(fmu: &Fmu) -> Vec<u64> {
    let mut v: Vec<u64> = [
        vr::HEAT_FLUX,
        vr::SURFACE_TEMPERATURE,
        vr::CHIP_TEMPERATURE,
        vr::HEAT_LOAD,
        vr::PEAK_CHIP_TEMPERATURE,
        vr::RADIATED_ENERGY,
        vr::CONVECTED_ENERGY,
        vr::STORED_ENERGY,
        vr::ENERGY_BALANCE_RESIDUAL,
        vr::PEAK_HEAT_FLUX,
        vr::RADIATED_FLUX,
        vr::CONVECTIVE_FLUX,
        vr::MELT_TIME,
    ]
    .iter()
    .map(|&r| fmu.real(r).to_bits())
    .collect();
    v.push(fmu.integer(vr::LIMIT_CROSSINGS) as u64);
    v.push(fmu.boolean(vr::CHIP_OVER_LIMIT) as u64);
    v
}

/// A descent-like input history: continuum-to-free-molecular sweep.
fn drive(fmu: &Fmu, t0: f64, n: usize) -> Vec<Vec<u64>> {
    let mut rows = Vec::new();
    for i in 0..n {
        let t = t0 + i as f64 * 0.25;
        let kn = 10f64.powf(2.0 - 0.2 * t);
        assert_eq!(fmu.set_real(vr::KNUDSEN, kn), OK);
        assert_eq!(fmu.set_real(vr::DENSITY, 1e-7 * (1.0 + t)), OK);
        assert_eq!(fmu.set_real(vr::VELOCITY, 3000.0 - 100.0 * t), OK);
        assert_eq!(fmu.set_real(vr::TEMPERATURE, 200.0 + 5.0 * t), OK);
        assert_eq!(fmu.set_real(vr::PRESSURE, 0.01 * t), OK);
        assert_eq!(fmu.step(t, 0.25), OK);
        rows.push(outputs(fmu));
    }
    rows
}

fn setup_shielded(fmu: &Fmu) {
    assert_eq!(fmu.setup(0.0, 100.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::AEROGEL_THICKNESS, 1e-3), OK);
    assert_eq!(fmu.set_integer(vr::AEROGEL_NODES, 3), OK);
    assert_eq!(fmu.exit(), OK);
}

#[test]
fn fmu_state_get_set_and_serialize_continue_bit_identically() {
    let a = Fmu::instantiate();
    setup_shielded(&a);
    let at_s = drive(&a, 0.0, 8).pop().unwrap();
    let s = a.get_state();
    let first = drive(&a, 2.0, 12);
    assert_eq!(a.set_state(s), OK);
    assert_eq!(outputs(&a), at_s, "the outputs are restored");
    let again = drive(&a, 2.0, 12);
    assert_eq!(again, first, "set state in the same instance");
    // serialize, deserialize into a fresh, uninitialized instance
    assert_eq!(a.set_state(s), OK);
    let bytes = a.serialize(s);
    let b = Fmu::instantiate();
    let sb = b.deserialize(&bytes).expect("deserialize");
    assert_eq!(b.serialize(sb), bytes, "round trip");
    assert_eq!(b.set_state(sb), OK);
    assert!((b.real(vr::TIME) - 2.0).abs() < 1e-12);
    let from_b = drive(&b, 2.0, 12);
    assert_eq!(from_b, first, "deserialized state in another instance");
    // a state taken before initialization brings the instance back there
    let c = Fmu::instantiate();
    let s0 = c.get_state();
    c.init();
    drive(&c, 0.0, 2);
    assert_eq!(c.set_state(s0), OK);
    assert_eq!(c.step(0.0, 0.1), ERROR);
    assert_logged(&["fmi2DoStep: illegal call sequence"]);
    c.free_state(s0);
    b.free_state(sb);
    a.free_state(s);
}

#[test]
fn chip_in_dense_still_gas_relaxes_to_the_gas_temperature() {
    // Venus near the surface: continuum regime, slow descent; convection and
    // radiation (ambient sink) both pull the chip to the gas temperature
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 200.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::DENSITY, 60.0), OK);
    assert_eq!(fmu.set_real(vr::VELOCITY, 2.0), OK);
    assert_eq!(fmu.set_real(vr::TEMPERATURE, 700.0), OK);
    assert_eq!(fmu.set_real(vr::PRESSURE, 9e6), OK);
    assert_eq!(fmu.set_real(vr::KNUDSEN, 1e-6), OK);
    assert_eq!(fmu.exit(), OK);
    assert_eq!(fmu.integer(vr::FLOW_REGIME), 2);
    let h = fmu.real(vr::HEAT_TRANSFER_COEFFICIENT);
    assert!(h > 1.0, "h = {h}");
    assert!(
        fmu.real(vr::CONVECTIVE_FLUX) > 0.0,
        "the gas heats the chip"
    );
    run(&fmu, 0.0, 1.0, 200);
    let tc = fmu.real(vr::CHIP_TEMPERATURE);
    assert!((tc - 700.0).abs() < 0.5, "T = {tc}");
    assert!(
        fmu.real(vr::CONVECTED_ENERGY) < 0.0,
        "energy came from the gas"
    );
    assert!(fmu.boolean(vr::CHIP_OVER_LIMIT));
    let stored = fmu.real(vr::STORED_ENERGY);
    let res = fmu.real(vr::ENERGY_BALANCE_RESIDUAL);
    assert!(res.abs() < 1e-5 * stored, "residual {res} of {stored}");
}
