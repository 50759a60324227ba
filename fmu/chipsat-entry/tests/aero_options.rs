//! ChipSatEntry's options beyond the paper (issue #15, sections 2–4) through the C ABI: the
//! `wall_temperature` input driven by a master, the `reynolds` output, the keyword parameters.

mod common;
use aem_chipsat_entry::vr;
use aem_model::continuum::GasViscosity;
use common::descent::real_vrs;
use common::*;

/// Initializes an FMU on the isothermal Mars table (T = 210 K everywhere) with the strings
/// and reals given.
fn mars(strings: &[(u32, &str)], reals: &[(u32, f64)]) -> Fmu {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup_experiment(None, 0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    for (v, x) in [
        (vr::PLANET_RADIUS, 3389.5e3),
        (vr::SURFACE_GRAVITY, 3.71),
        (vr::V0, 3470.0),
    ]
    .iter()
    .chain(reals)
    {
        assert_eq!(fmu.set_real(*v, *x), OK);
    }
    for (v, s) in [(vr::PLANET, "custom"), (vr::ATMOSPHERE_FILE, MARS_CSV)]
        .iter()
        .chain(strings)
    {
        assert_eq!(fmu.set_string(*v, s), OK);
    }
    assert_eq!(fmu.exit(), OK, "{:#?}", take_log());
    fmu
}

/// The bits of every Real output (and the regime and flags) after each 5 s step until the
/// impact, with `drive` called before each step.
fn bits(fmu: &Fmu, drive: impl Fn(&Fmu)) -> Vec<Vec<u64>> {
    let mut rows = vec![];
    let mut t = 0.0;
    loop {
        drive(fmu);
        let st = fmu.step(t, 5.0);
        let mut row: Vec<u64> = real_vrs()
            .into_iter()
            .chain([vr::REYNOLDS])
            .map(|v| fmu.real(v).to_bits())
            .collect();
        row.extend([
            fmu.integer(vr::REGIME) as u64,
            fmu.boolean(vr::IN_BAND) as u64,
        ]);
        rows.push(row);
        t += 5.0;
        if st == DISCARD {
            return rows;
        }
        assert_eq!(st, OK, "{:#?}", take_log());
    }
}

#[test]
fn a_wall_driven_at_the_gas_temperature_is_bit_identical_to_gas() {
    for rule in ["linear_altitude", "sine_squared_bridge"] {
        let gas = mars(&[(vr::TRANSITIONAL_MODEL, rule)], &[]);
        let want = bits(&gas, |_| {});
        // The master's two-way loop with a wall at the gas temperature: the input starts at
        // the initial gas temperature (as an initialization from a connection would set it)
        // and follows the FMU's own temperature output at every step.
        let wall = mars(
            &[
                (vr::TRANSITIONAL_MODEL, rule),
                (vr::REEMISSION_TEMPERATURE, "wall"),
            ],
            &[(vr::WALL_TEMPERATURE, 210.0)],
        );
        let got = bits(&wall, |f| {
            assert_eq!(
                f.set_real(vr::WALL_TEMPERATURE, f.real(vr::TEMPERATURE)),
                OK
            );
        });
        assert!(want.len() > 500, "{} steps", want.len());
        assert_eq!(got, want, "{rule}");
        // and a wall at another temperature is another trajectory
        let hot = mars(
            &[
                (vr::TRANSITIONAL_MODEL, rule),
                (vr::REEMISSION_TEMPERATURE, "wall"),
            ],
            &[(vr::WALL_TEMPERATURE, 600.0)],
        );
        assert_ne!(bits(&hot, |_| {}), want, "{rule}");
    }
}

#[test]
fn the_wall_temperature_input_is_checked_and_acts_from_the_current_point() {
    // Refused at the exit of initialization, and at the set while running.
    let bad = Fmu::instantiate();
    assert_eq!(bad.setup_experiment(None, 0.0, None), OK);
    assert_eq!(bad.enter(), OK);
    assert_eq!(bad.set_real(vr::WALL_TEMPERATURE, 0.0), OK);
    take_log();
    assert_eq!(bad.exit(), ERROR);
    assert_logged(&["'wall_temperature'", "> 0 K"]);
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup_experiment(None, 0.0, None), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_string(vr::REEMISSION_TEMPERATURE, "wall"), OK);
    assert_eq!(fmu.set_real(vr::WALL_TEMPERATURE, 456.0), OK);
    assert_eq!(fmu.exit(), OK);
    take_log();
    assert_eq!(fmu.set_real(vr::WALL_TEMPERATURE, 0.0), ERROR);
    assert_logged(&["'wall_temperature' must be > 0 K"]);
    assert_eq!(fmu.set_real(vr::WALL_TEMPERATURE, -5.0), ERROR);
    assert_eq!(fmu.set_real(vr::WALL_TEMPERATURE, 456.0), OK);
    // Face on, fully diffuse, free molecular: C_D = 2 + 2 v_w / v, v_w = sqrt(pi R T_w / 2)
    // with Venus's gas constant at 150 km from the built-in table.
    let r = aem_model::EntryConfig::chipsat_venus()
        .atmosphere
        .at(150e3)
        .unwrap()
        .gas_constant_J_kgK;
    let vw = |t: f64| (std::f64::consts::PI * r * t / 2.0).sqrt();
    let cd = fmu.real(vr::DRAG_COEFFICIENT);
    assert!(
        (cd - (2.0 + 2.0 * vw(456.0) / 7237.0)).abs() < 1e-14,
        "{cd}"
    );
    // A new value acts from the next step's start, and the state keeps it.
    assert_eq!(fmu.step(0.0, 10.0), OK);
    assert_eq!(fmu.set_real(vr::WALL_TEMPERATURE, 900.0), OK);
    let s = fmu.get_state();
    assert_eq!(fmu.step(10.0, 10.0), OK);
    let h20 = fmu.real(vr::ALTITUDE);
    let (v, alt) = (fmu.real(vr::VELOCITY), h20);
    let r20 = aem_model::EntryConfig::chipsat_venus()
        .atmosphere
        .at(alt)
        .unwrap()
        .gas_constant_J_kgK;
    let cd = fmu.real(vr::DRAG_COEFFICIENT);
    let want = 2.0 + 2.0 * (std::f64::consts::PI * r20 * 900.0 / 2.0).sqrt() / v;
    assert!((cd - want).abs() < 1e-14, "{cd} vs {want}");
    assert_eq!(fmu.set_real(vr::WALL_TEMPERATURE, 300.0), OK);
    assert_eq!(fmu.set_state(s), OK);
    assert_eq!(fmu.real(vr::WALL_TEMPERATURE), 900.0);
    assert_eq!(fmu.step(10.0, 10.0), OK);
    assert_eq!(fmu.real(vr::ALTITUDE).to_bits(), h20.to_bits());
    fmu.free_state(s);
}

#[test]
fn reynolds_is_rho_v_l_over_mu() {
    let fmu = Fmu::instantiate();
    fmu.init();
    let mut t = 0.0;
    while t < 20_000.0 {
        assert_eq!(fmu.step(t, 100.0), OK);
        t += 100.0;
        let mu = GasViscosity::Co2.viscosity_Pa_s(fmu.real(vr::TEMPERATURE));
        let want = fmu.real(vr::DENSITY) * fmu.real(vr::VELOCITY) * 0.01 / mu;
        let re = fmu.real(vr::REYNOLDS);
        assert!((re - want).abs() <= 1e-12 * want, "t = {t}: {re} vs {want}");
    }
}

#[test]
fn keyword_parameters_say_what_is_allowed() {
    for (v, name, bad, allowed) in [
        (
            vr::ATTITUDE,
            "attitude",
            "spinning",
            "\"broadside\", \"tumbling\"",
        ),
        (
            vr::CONTINUUM_DRAG,
            "continuum_drag",
            "sphere",
            "\"constant\", \"disc\"",
        ),
        (
            vr::REEMISSION_TEMPERATURE,
            "reemission_temperature",
            "sun",
            "\"gas\", \"wall\"",
        ),
    ] {
        let fmu = Fmu::instantiate();
        assert_eq!(fmu.setup_experiment(None, 0.0, None), OK);
        assert_eq!(fmu.enter(), OK);
        assert_eq!(fmu.set_string(v, bad), OK);
        take_log();
        assert_eq!(fmu.exit(), ERROR);
        assert_logged(&[name, allowed]);
    }
}
