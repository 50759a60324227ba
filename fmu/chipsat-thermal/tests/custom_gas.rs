//! ChipSatThermal with gas = "custom" (CO2 for Mars), in-process through the generated fmi2*
//! functions.

mod common;
use aem_chipsat_thermal::config;
use aem_chipsat_thermal::vr;
use aem_fmu::Values;
use aem_thermal::{Gas, ThermalInputs, ThermalModel};
use common::*;

/// CO2: M = 0.04401 kg/mol, gamma = 1.29, Sutherland 1.370e-5 Pa s at 273 K with S = 222 K
/// (White, Viscous Fluid Flow), Sutton-Graves k = 1.898e-4 kg^0.5/m (Sutton and Graves 1971).
const CO2: [(u32, f64); 6] = [
    (vr::GAS_MOLAR_MASS, 0.04401),
    (vr::GAS_HEAT_CAPACITY_RATIO, 1.29),
    (vr::GAS_VISCOSITY_REF, 1.370e-5),
    (vr::GAS_VISCOSITY_REF_TEMPERATURE, 273.0),
    (vr::GAS_SUTHERLAND_CONSTANT, 222.0),
    (vr::SUTTON_GRAVES_K, 1.898e-4),
];

/// An instance in initialization mode with gas = "custom" and the CO2 constants except `skip`.
fn custom_co2(skip: Option<u32>) -> Fmu {
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_string(vr::GAS, "custom"), OK);
    for (v, x) in CO2 {
        if Some(v) != skip {
            assert_eq!(fmu.set_real(v, x), OK);
        }
    }
    fmu
}

fn set_inputs(fmu: &Fmu, rho: f64, v: f64, t: f64, kn: f64) {
    for (r, x) in [
        (vr::DENSITY, rho),
        (vr::VELOCITY, v),
        (vr::TEMPERATURE, t),
        (vr::KNUDSEN, kn),
    ] {
        assert_eq!(fmu.set_real(r, x), OK);
    }
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn custom_co2_runs_and_matches_the_physics_and_the_venus_gas() {
    let mars = custom_co2(None);
    assert_eq!(mars.exit(), OK);
    let venus = Fmu::instantiate();
    venus.init();
    // free molecular: the same flux as the built-in Venus gas, and the same chip temperature
    for f in [&mars, &venus] {
        set_inputs(f, 1e-6, 3500.0, 150.0, 1e3);
        assert_eq!(f.step(0.0, 5.0), OK);
    }
    assert_eq!(mars.real(vr::HEAT_FLUX), 0.5e-6 * 3500f64.powi(3));
    assert_eq!(mars.real(vr::HEAT_FLUX), venus.real(vr::HEAT_FLUX));
    assert_eq!(
        mars.real(vr::CHIP_TEMPERATURE),
        venus.real(vr::CHIP_TEMPERATURE)
    );
    // continuum: Sutton-Graves with the custom k
    set_inputs(&mars, 1e-3, 2000.0, 150.0, 0.01);
    let q_c = 1.898e-4 * (1e-3f64 / 0.01).sqrt() * 2000f64.powi(3);
    assert!(rel(mars.real(vr::HEAT_FLUX), q_c) < 1e-14);
    assert_eq!(mars.integer(vr::FLOW_REGIME), 2);
    // low-speed convection near the Mars surface (0.020 kg/m3, 210 K, 4 m/s): the FMU is the
    // physics model with the same custom gas
    set_inputs(&mars, 0.020, 4.0, 210.0, 5e-4);
    // (the physics config from a store holding the same parameters)
    let mut store = Values::new(&aem_chipsat_thermal::INFO);
    store.set_string(vr::GAS, "custom");
    for (v, x) in CO2 {
        store.set_real(v, x);
    }
    let cfg = config::read(&store).unwrap();
    assert_eq!(
        (
            cfg.gas,
            cfg.custom_gas().molar_mass_kg_mol,
            cfg.sutton_graves_k
        ),
        (Gas::Custom, 0.04401, 1.898e-4)
    );
    let mut phys = ThermalModel::new(cfg).unwrap();
    phys.set_inputs(ThermalInputs {
        density_kg_m3: 0.020,
        velocity_m_s: 4.0,
        temperature_K: 210.0,
        pressure_Pa: 0.0,
        knudsen: 5e-4,
    })
    .unwrap();
    let h = mars.real(vr::HEAT_TRANSFER_COEFFICIENT);
    assert_eq!(h, phys.heat_transfer_coefficient_W_m2K());
    // the same by hand: mu(210 K), c_p, Eucken k, Nu = 8/pi + 0.664 Re^1/2 Pr^1/3
    let r = 8.314462618 / 0.04401;
    let mu = 1.370e-5 * (210.0f64 / 273.0).powf(1.5) * (273.0 + 222.0) / (210.0 + 222.0);
    let cp = 1.29 / 0.29 * r;
    let k = mu * (cp + 1.25 * r);
    let re = 0.020 * 4.0 * 0.01 / mu;
    let nu = 8.0 / std::f64::consts::PI + 0.664 * re.sqrt() * (mu * cp / k).cbrt();
    assert!(rel(h, nu * k / 0.01) < 1e-12, "{h} vs {}", nu * k / 0.01);
    assert!(h > 5.0 && h < 20.0, "{h}");
}

/// Sets the CO2 constants but one: exit fails naming that FMU variable (not the Rust field).
#[test]
fn a_custom_gas_without_a_constant_is_an_error_naming_it() {
    for (v, name, field) in [
        (
            vr::GAS_MOLAR_MASS,
            "gas_molar_mass",
            "gas_molar_mass_kg_mol",
        ),
        (vr::GAS_HEAT_CAPACITY_RATIO, "gas_heat_capacity_ratio", "_K"),
        (
            vr::GAS_VISCOSITY_REF,
            "gas_viscosity_ref",
            "gas_viscosity_ref_Pa_s",
        ),
        (
            vr::GAS_VISCOSITY_REF_TEMPERATURE,
            "gas_viscosity_ref_temperature",
            "gas_viscosity_ref_temperature_K",
        ),
        (
            vr::GAS_SUTHERLAND_CONSTANT,
            "gas_sutherland_constant",
            "gas_sutherland_constant_K",
        ),
        (vr::SUTTON_GRAVES_K, "sutton_graves_k", "_Pa_s"),
    ] {
        let fmu = custom_co2(Some(v));
        take_log();
        assert_eq!(fmu.exit(), ERROR, "{name}");
        let log = take_log();
        assert!(
            log.iter()
                .any(|(_, m)| m.contains("fmi2ExitInitializationMode")
                    && m.contains(&format!("parameter '{name}' must be set"))
                    && m.contains("gas = custom")
                    && !m.contains(field)),
            "{name}: {log:#?}"
        );
        assert_eq!(fmu.step(0.0, 0.1), ERROR);
    }
    // nonphysical: gamma = 1 (c_p infinite); a negative value is refused by fmi2SetReal (min 0)
    let fmu = custom_co2(None);
    assert_eq!(fmu.set_real(vr::GAS_HEAT_CAPACITY_RATIO, 1.0), OK);
    take_log();
    assert_eq!(fmu.exit(), ERROR);
    assert_logged(&["parameter 'gas_heat_capacity_ratio' must be in (1, 5/3], got 1"]);
    let fmu = custom_co2(None);
    assert_eq!(fmu.set_real(vr::GAS_MOLAR_MASS, -0.044), ERROR);
    // a custom constant with the built-in Venus gas would be ignored: refused
    let fmu = Fmu::instantiate();
    assert_eq!(fmu.setup(0.0, 1.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::SUTTON_GRAVES_K, 1.9e-4), OK);
    take_log();
    assert_eq!(fmu.exit(), ERROR);
    assert_logged(&["parameter 'sutton_graves_k' applies only to gas = custom"]);
}
