//! ChipSatPower's `ModelStructure` against the model: each state, each input and the time
//! perturbed in Model Exchange, charged and nearly empty, harvesting and not, hot and cold,
//! with the payload on and off, the temperature derating off (the default) and on.
//! Every output and derivative that changes declares the known, and every declared input
//! feedthrough is real (aem_fmu_testkit::structure).

mod common;
use aem_chipsat_power::vr;
use aem_fmu_testkit::structure::Structure;
use common::*;

#[test]
fn the_declared_dependencies_are_the_models() {
    let mut s = Structure::new(EXPORTS.info);
    for (payload, derated) in [(false, false), (true, false), (true, true)] {
        let fmu = Fmu::instantiate_me();
        assert_eq!(fmu.setup(0.0, 60.0), OK);
        assert_eq!(fmu.enter(), OK);
        assert_eq!(fmu.set_boolean(vr::PAYLOAD_ENABLE, payload), OK);
        if derated {
            assert_eq!(fmu.set_real(vr::CAPACITANCE_TEMP_COEFF, -1e-3), OK);
            assert_eq!(fmu.set_real(vr::ESR_TEMP_COEFF, 4e-3), OK);
        }
        assert_eq!(fmu.exit(), OK, "{:?}", take_log());
        assert_eq!(fmu.new_discrete_states().0, OK);
        assert_eq!(fmu.enter_continuous_time_mode(), OK);
        let (_, x0) = fmu.states(6);
        // (charge fraction, harvest power W, chip temperature K): full and floating at the
        // charging limit on a harvest above the load, then discharging
        for (i, (q, p, temp)) in [(1.0, 8e-3, 300.0), (0.9, 5e-3, 400.0), (0.8, 1e-3, 250.0)]
            .into_iter()
            .enumerate()
        {
            let t = 10.0 * i as f64;
            let mut x = x0.clone();
            x[0] *= q;
            x[1..].iter_mut().for_each(|e| *e = 1e-3 * (i as f64));
            assert_eq!(fmu.set_time(t), OK);
            assert_eq!(fmu.set_states(&x), OK, "{:?}", take_log());
            assert_eq!(fmu.set_real(vr::HARVEST_POWER, p), OK);
            assert_eq!(fmu.set_real(vr::CHIP_TEMPERATURE, temp), OK);
            // an event there: the discrete states (the charging limit) follow
            assert_eq!(fmu.enter_event_mode(), OK);
            assert_eq!(fmu.new_discrete_states().0, OK, "{:?}", take_log());
            assert_eq!(fmu.enter_continuous_time_mode(), OK);
            s.perturb(&fmu, t);
        }
    }
    s.assert_declared();
}
