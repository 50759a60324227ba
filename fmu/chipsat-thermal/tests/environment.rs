//! ChipSatThermal's incidence, attitude, sunlight and pressure-dependent aerogel conductivity
//! (issue 15, section 5), in-process through the generated fmi2* functions.

mod common;
use aem_chipsat_thermal::vr;
use common::*;

/// An initialized instance (default inputs: the Venus peak heating, free molecular, Kn = 56)
/// after `setup` ran in Initialization Mode.
fn with(setup: impl Fn(&Fmu)) -> Fmu {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 100.0), OK);
    assert_eq!(fmu.enter(), OK);
    setup(&fmu);
    assert_eq!(fmu.exit(), OK);
    fmu
}

#[test]
fn the_free_molecular_flux_at_30_deg_is_half_that_at_90_deg() {
    let broadside = with(|_| {});
    let inclined = with(|f| assert_eq!(f.set_real(vr::ANGLE_OF_ATTACK, 30f64.to_radians()), OK));
    let tumbling = with(|f| assert_eq!(f.set_string(vr::ATTITUDE, "tumbling"), OK));
    assert_eq!(broadside.integer(vr::FLOW_REGIME), 0);
    let (rho, v) = (broadside.real(vr::DENSITY), broadside.real(vr::VELOCITY));
    let q90 = broadside.real(vr::HEAT_FLUX);
    assert!((q90 / (0.5 * rho * v * v * v) - 1.0).abs() < 1e-14);
    let q30 = inclined.real(vr::HEAT_FLUX);
    assert!((q30 / q90 - 0.5).abs() < 1e-12, "{q30} / {q90}");
    assert_eq!(tumbling.real(vr::HEAT_FLUX), 0.5 * q90);
    // The chip then settles at the radiative equilibrium of half the flux.
    let eq =
        |q: f64, tg: f64| (q / (2.0 * 0.8 * aem_thermal::STEFAN_BOLTZMANN) + tg.powi(4)).powf(0.25);
    let tg = broadside.real(vr::TEMPERATURE);
    for f in [&inclined, &tumbling] {
        for i in 0..100 {
            assert_eq!(f.step(i as f64, 1.0), OK);
        }
        let tc = f.real(vr::CHIP_TEMPERATURE);
        assert!((tc / eq(0.5 * q90, tg) - 1.0).abs() < 1e-6, "{tc}");
    }
    // Tumbling averages over every orientation: an angle of attack with it is refused.
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 100.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_string(vr::ATTITUDE, "tumbling"), OK);
    assert_eq!(fmu.set_real(vr::ANGLE_OF_ATTACK, 0.5), OK);
    take_log();
    assert_eq!(fmu.exit(), ERROR);
    assert_logged(&["'angle_of_attack'", "attitude = broadside"]);
}

#[test]
fn sunlight_is_absorbed_on_the_chip_face_and_closes_the_energy_balance() {
    let fmu = with(|f| {
        assert_eq!(f.set_real(vr::SOLAR_FLUX, 2600.0), OK);
        assert_eq!(f.set_real(vr::SOLAR_ZENITH_ANGLE, 60f64.to_radians()), OK);
    });
    let absorbed = 0.7 * 2600.0 * 60f64.to_radians().cos();
    assert!((fmu.real(vr::SOLAR_FLUX_ABSORBED) / absorbed - 1.0).abs() < 1e-12);
    assert_eq!(with(|_| {}).real(vr::SOLAR_FLUX_ABSORBED), 0.0);
    for i in 0..100 {
        assert_eq!(fmu.step(i as f64, 1.0), OK);
    }
    let q = fmu.real(vr::HEAT_FLUX) + absorbed;
    let tg = fmu.real(vr::TEMPERATURE);
    let eq = (q / (2.0 * 0.8 * aem_thermal::STEFAN_BOLTZMANN) + tg.powi(4)).powf(0.25);
    let tc = fmu.real(vr::CHIP_TEMPERATURE);
    assert!((tc / eq - 1.0).abs() < 1e-6, "{tc} vs {eq}");
    let scale = fmu.real(vr::RADIATED_ENERGY);
    assert!(fmu.real(vr::ENERGY_BALANCE_RESIDUAL).abs() < 1e-6 * scale);
    // Out of range: the FMU names the variable and the range.
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 100.0), OK);
    assert_eq!(fmu.enter(), OK);
    take_log();
    assert_eq!(fmu.set_real(vr::SOLAR_FLUX, -1.0), ERROR);
    assert_logged(&["solar_flux"]);
}

#[test]
fn the_pressure_model_follows_the_pressure_input() {
    let fmu = with(|f| {
        assert_eq!(f.set_real(vr::AEROGEL_THICKNESS, 1e-3), OK);
        assert_eq!(f.set_string(vr::AEROGEL_CONDUCTIVITY_MODEL, "pressure"), OK);
        assert_eq!(f.set_real(vr::PRESSURE, 101_325.0), OK);
    });
    let k = fmu.real(vr::AEROGEL_SOLID_GAS_CONDUCTIVITY);
    assert!((k / 9.3e-3 - 1.0).abs() < 1e-12, "{k}");
    assert_eq!(fmu.set_real(vr::PRESSURE, 10_132.5), OK);
    let k = fmu.real(vr::AEROGEL_SOLID_GAS_CONDUCTIVITY);
    assert!((k / 3.2e-3 - 1.0).abs() < 1e-12, "{k}");
    assert_eq!(fmu.set_real(vr::PRESSURE, 0.0), OK);
    let k0 = fmu.real(vr::AEROGEL_SOLID_GAS_CONDUCTIVITY);
    assert_eq!(k0, aem_thermal::KnudsenFit::published().k_solid_W_mK);
    assert_eq!(fmu.step(0.0, 1.0), OK);
    // The constant model: the parameter, whatever the pressure.
    let constant = with(|f| assert_eq!(f.set_real(vr::PRESSURE, 10.0), OK));
    assert_eq!(constant.real(vr::AEROGEL_SOLID_GAS_CONDUCTIVITY), 9.3e-3);
}
