//! ChipSatEntry's `ModelStructure` against the model: each state, each input and the time
//! perturbed in Model Exchange at points of the descent (free molecular, transitional,
//! continuum, in the turbulence layer), with the gas and with the wall re-emission, the mean
//! wind and the turbulence on. Every output and derivative that changes declares the known,
//! and every declared input feedthrough is real (aem_fmu_testkit::structure).

mod common;
use aem_chipsat_entry::vr;
use aem_fmu_testkit::structure::Structure;
use common::*;

const N: usize = 4;

/// A Model Exchange instance with `setup` applied in Initialization Mode, in Continuous-Time
/// Mode at t = 0.
fn me(setup: impl Fn(&Fmu)) -> Fmu {
    let fmu = Fmu::instantiate_me();
    assert_eq!(fmu.setup(0.0, 5000.0), OK);
    assert_eq!(fmu.enter(), OK);
    // below the table's top (150 km), where a grazing start first rises
    assert_eq!(fmu.set_real(vr::H0, 140e3), OK);
    setup(&fmu);
    assert_eq!(fmu.exit(), OK, "{:?}", take_log());
    events(&fmu);
    fmu
}

/// Event iterations until none is needed, then Continuous-Time Mode.
fn events(fmu: &Fmu) {
    loop {
        let (st, e) = fmu.new_discrete_states();
        assert_eq!(st, OK, "{:?}", take_log());
        if e.newDiscreteStatesNeeded == 0 {
            break;
        }
    }
    assert_eq!(fmu.enter_continuous_time_mode(), OK);
}

/// Explicit Euler steps (a tenth of the speed's time scale, at most 1 s) through the Model Exchange functions (an event where an
/// indicator changed sign, or the step asks for one) until the altitude is below `h_stop`.
/// Returns the time reached.
fn fly_to(fmu: &Fmu, mut t: f64, h_stop: f64) -> f64 {
    const NZ: usize = 11;
    let (_, mut z0) = fmu.event_indicators(NZ);
    loop {
        let (_, x) = fmu.states(N);
        if x[0] < h_stop {
            return t;
        }
        let (st, dx) = fmu.derivatives(N);
        assert_eq!(st, OK, "{:?}", take_log());
        let h = (0.1 * x[1] / dx[1].abs()).min(1.0);
        let x: Vec<f64> = x.iter().zip(&dx).map(|(x, d)| x + h * d).collect();
        t += h;
        assert_eq!(fmu.set_time(t), OK);
        assert_eq!(fmu.set_states(&x), OK, "{:?}", take_log());
        let (_, z) = fmu.event_indicators(NZ);
        let crossed = z.iter().zip(&z0).any(|(a, b)| (*a > 0.0) != (*b > 0.0));
        let (st, enter, _) = fmu.completed_integrator_step();
        assert_eq!(st, OK, "{:?}", take_log());
        if crossed || enter {
            assert_eq!(fmu.enter_event_mode(), OK);
            events(fmu);
        }
        z0 = fmu.event_indicators(NZ).1;
    }
}

/// Free molecular at the start, then down through the transitional and continuum regimes into
/// the turbulence layer (48 - 55 km).
fn descent(fmu: &Fmu, s: &mut Structure) {
    s.perturb(fmu, 0.0);
    let mut t = 0.0;
    for h in [110e3, 95e3, 85e3, 70e3, 52e3] {
        t = fly_to(fmu, t, h);
        s.perturb(fmu, t);
    }
}

#[test]
fn the_declared_dependencies_are_the_models() {
    let mut s = Structure::new(EXPORTS.info);
    descent(&me(|_| {}), &mut s);
    let windy = me(|f| {
        assert_eq!(f.set_string(vr::REEMISSION_TEMPERATURE, "wall"), OK);
        assert_eq!(f.set_string(vr::WIND_MODEL, "venus_zonal_mean"), OK);
        assert_eq!(f.set_real(vr::TURBULENCE_SIGMA, 5.0), OK);
        assert_eq!(f.set_real(vr::WIND_HORIZONTAL, 3.0), OK);
        assert_eq!(f.set_real(vr::WIND_VERTICAL, -1.0), OK);
        assert_eq!(f.set_real(vr::WALL_TEMPERATURE, 500.0), OK);
    });
    descent(&windy, &mut s);
    s.assert_declared();
}
