//! ChipSatThermal declares no continuous states (it is a Co-Simulation FMU only, for now): its
//! description has no <ModelExchange> and fmi2Instantiate(fmi2ModelExchange) is refused with a
//! message, while its Model Exchange functions exist and refuse on a Co-Simulation instance.

mod common;
use common::*;

#[test]
fn model_exchange_is_refused_with_a_message() {
    assert!(!aem_chipsat_thermal::INFO.is_model_exchange());
    let xml = aem_fmu::model_description_xml::<aem_chipsat_thermal::ChipSatThermal>();
    assert!(!xml.contains("<ModelExchange"));
    assert!(Fmu::try_instantiate(&guid(), sys::fmi2Type_fmi2ModelExchange).is_none());
    assert_logged(&[
        "fmi2Instantiate: ChipSatThermal supports only fmi2CoSimulation, not fmi2ModelExchange (its description has no <ModelExchange>)",
    ]);
    let fmu = Fmu::instantiate();
    fmu.init();
    assert_eq!(fmu.set_time(1.0), ERROR);
    assert_logged(&[
        "fmi2SetTime: a Model Exchange function, but the instance was instantiated as fmi2CoSimulation",
    ]);
    assert_eq!(fmu.derivatives(0).0, ERROR);
    // the instance goes on
    assert_eq!(fmu.step(0.0, 0.1), OK);
}
