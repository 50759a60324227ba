//! ChipSatThermal as a Model Exchange FMU, in-process: the bare chip's states and right-hand
//! side against the Co-Simulation outputs they integrate, bad state vectors, and the shielded
//! chip (a parameter-dependent number of nodes), which Model Exchange refuses with a message.

mod common;
use aem_chipsat_thermal::vr;
use common::*;

const N: usize = 4;

fn me(aerogel_thickness: f64) -> Fmu {
    let fmu = Fmu::instantiate_me();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    assert_eq!(fmu.set_real(vr::AEROGEL_THICKNESS, aerogel_thickness), OK);
    assert_eq!(fmu.exit(), OK);
    if aerogel_thickness == 0.0 {
        assert_eq!(fmu.new_discrete_states().0, OK);
        assert_eq!(fmu.enter_continuous_time_mode(), OK);
    }
    fmu
}

#[test]
fn the_bare_chips_derivatives_are_its_fluxes() {
    let fmu = me(0.0);
    assert_eq!(fmu.states(N), (OK, vec![300.0, 0.0, 0.0, 0.0]));
    assert_eq!(fmu.nominals(N), (OK, vec![500.0, 1e5, 1e5, 1e5]));
    // at 400 K under the peak heating: the energies' rates are the fluxes the CS outputs report
    assert_eq!(fmu.set_states(&[400.0, 1.0, 2.0, 3.0]), OK);
    let (st, dx) = fmu.derivatives(N);
    assert_eq!(st, OK);
    assert_eq!(dx[3], fmu.real(vr::HEAT_FLUX));
    assert_eq!(dx[1], fmu.real(vr::RADIATED_FLUX));
    assert_eq!(dx[2], -fmu.real(vr::CONVECTIVE_FLUX));
    // chip: (absorbed + convected - radiated) / heat capacity per area, > 0 below equilibrium
    let net = fmu.real(vr::HEAT_FLUX) + fmu.real(vr::CONVECTIVE_FLUX) - fmu.real(vr::RADIATED_FLUX);
    assert!(dx[0] > 0.0 && net > 0.0);
    // rho d c_p(400 K) = 2329 kg/m3 x 25 um x c_p: dT/dt = net / that, c_p in 700..800 J/(kg K)
    let c_p = net / (dx[0] * 2329.0 * 25e-6);
    assert!((700.0..800.0).contains(&c_p), "{c_p}");
    assert_eq!(fmu.real(vr::DER_CHIP_TEMPERATURE), dx[0]);
    // the indicators: melt, limit, heating rate, regime edges (Kn = 35.5 at the peak heating)
    let (st, z) = fmu.event_indicators(5);
    assert_eq!(st, OK);
    assert_eq!(z[0], 400.0 - 1687.0);
    assert!((z[1] - (400.0 - 398.15)).abs() < 1e-12, "{z:?}");
    assert_eq!(z[2], dx[0]);
    assert!(z[3] > 0.0 && z[4] > 0.0, "{z:?}");
}

#[test]
fn bad_state_vectors_are_refused_with_a_message() {
    let fmu = me(0.0);
    for (x, msg) in [
        (
            vec![f64::NAN, 0.0, 0.0, 0.0],
            "fmi2SetContinuousStates: x[0] (variable 'chip_temperature' (vr=42)) must be finite, got NaN",
        ),
        (
            vec![-5.0, 0.0, 0.0, 0.0],
            "state chip_temperature_K = -5 K is outside the model's domain (> 0 K)",
        ),
        (vec![300.0], "fmi2SetContinuousStates: nx = 1, but ChipSatThermal has 4"),
    ] {
        assert_eq!(fmu.set_states(&x), ERROR, "{x:?}");
        assert_logged(&[msg]);
        assert_eq!(fmu.states(N), (OK, vec![300.0, 0.0, 0.0, 0.0]));
    }
}

#[test]
fn a_shielded_chip_is_refused_in_model_exchange() {
    let fmu = me(1e-3);
    let why = "Model Exchange integrates the bare chip only (aerogel_thickness = 0, 4 states); this configuration has 9 nodes: use Co-Simulation";
    assert_eq!(fmu.states(N).0, ERROR);
    assert_logged(&["fmi2GetContinuousStates: thermal model: ", why]);
    assert_eq!(fmu.new_discrete_states().0, ERROR);
    assert_logged(&["fmi2NewDiscreteStates: ", why]);
    assert_eq!(fmu.derivatives(N).0, ERROR);
    // the same configuration in Co-Simulation runs
    let cs = Fmu::instantiate();
    assert_eq!(cs.setup(0.0, 10.0), OK);
    assert_eq!(cs.enter(), OK);
    assert_eq!(cs.set_real(vr::AEROGEL_THICKNESS, 1e-3), OK);
    assert_eq!(cs.exit(), OK);
    assert_eq!(cs.step(0.0, 0.1), OK);
    // and Model Exchange functions on it are refused
    assert_eq!(cs.set_time(1.0), ERROR);
    assert_logged(&[
        "fmi2SetTime: a Model Exchange function, but the instance was instantiated as fmi2CoSimulation",
    ]);
}
