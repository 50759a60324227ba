//! ChipSatThermal's `ModelStructure` against the model: each state, each input and the time
//! perturbed in Model Exchange (the bare chip) at the peak heating, in the transitional and
//! continuum regimes, cold and hot, with the pore-gas aerogel conductivity. Every output and
//! derivative that changes declares the known, and every declared input feedthrough is real
//! (aem_fmu_testkit::structure).

mod common;
use aem_chipsat_thermal::vr;
use aem_fmu_testkit::structure::Structure;
use common::*;

/// The bare chip in Model Exchange, `setup` applied in Initialization Mode, in Continuous-Time
/// Mode at t = 0.
fn me(setup: impl Fn(&Fmu)) -> Fmu {
    let fmu = Fmu::instantiate_me();
    assert_eq!(fmu.setup(0.0, 10.0), OK);
    assert_eq!(fmu.enter(), OK);
    setup(&fmu);
    assert_eq!(fmu.exit(), OK, "{:?}", take_log());
    assert_eq!(fmu.new_discrete_states().0, OK);
    assert_eq!(fmu.enter_continuous_time_mode(), OK);
    fmu
}

/// The operating points: (chip temperature and energies, Knudsen number, density, speed).
const POINTS: [([f64; 4], f64, f64, f64); 4] = [
    ([300.0, 0.0, 0.0, 0.0], 35.5, 1e-6, 7000.0),
    ([900.0, 1e3, 2e3, 3e3], 1.0, 1e-5, 5000.0),
    ([600.0, 1e4, -2e3, 3e4], 0.01, 1e-3, 300.0),
    ([250.0, 1e4, -2e3, 3e4], 0.05, 1e-2, 30.0),
];

fn perturb_all(fmu: &Fmu, s: &mut Structure) {
    for (i, (x, kn, rho, v)) in POINTS.into_iter().enumerate() {
        let t = i as f64;
        assert_eq!(fmu.set_time(t), OK);
        assert_eq!(fmu.set_states(&x), OK, "{:?}", take_log());
        assert_eq!(fmu.set_real(vr::KNUDSEN, kn), OK);
        assert_eq!(fmu.set_real(vr::DENSITY, rho), OK);
        assert_eq!(fmu.set_real(vr::VELOCITY, v), OK);
        s.perturb(fmu, t);
    }
}

#[test]
fn the_declared_dependencies_are_the_models() {
    let mut s = Structure::new(EXPORTS.info);
    perturb_all(&me(|_| {}), &mut s);
    perturb_all(
        &me(|f| {
            assert_eq!(f.set_string(vr::AEROGEL_CONDUCTIVITY_MODEL, "pressure"), OK);
            assert_eq!(f.set_string(vr::SINK_MODE, "ambient"), OK);
        }),
        &mut s,
    );
    s.assert_declared();
}
