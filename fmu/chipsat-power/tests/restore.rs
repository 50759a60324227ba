//! Every parameter is restored with the FMU state: a serialized state of an instance with one
//! parameter perturbed continues bit-identically in a fresh default instance.

mod common;
use aem_fmu_testkit::interop::{check_state_restore_per_parameter, RestoreCheck, Value};
use common::*;

#[test]
fn the_state_of_every_parameter_is_restored() {
    // Payload on (6.5 mW), warm, harvesting 5 mW: the loads, the derating and the leakage all
    // act. The state is taken at 0.06 s; the store browns out at about 0.11 s, then recharges
    // to max_voltage (or, with allow_restart, restarts at restart_voltage) before 0.3 s.
    let base = [
        ("payload_enable", Value::Boolean(true)),
        ("chip_temperature", Value::Real(350.0)),
        ("harvest_power", Value::Real(5e-3)),
    ];
    let restart = [("allow_restart", Value::Boolean(true))];
    check_state_restore_per_parameter(
        &EXPORTS,
        &RestoreCheck {
            base: &base,
            // initial_voltage may not exceed max_voltage (2.7 V): perturbed downwards.
            probes: &[("initial_voltage", Value::Real(2.6))],
            // restart_voltage acts only when the chip may restart.
            along: &[("restart_voltage", &restart)],
            unprobed: &[],
            steps_before: 3,
            steps_after: 12,
            step: 0.02,
            min_effective: 0.8,
        },
    );
}
