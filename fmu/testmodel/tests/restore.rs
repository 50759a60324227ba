//! Every parameter is restored with the FMU state: a serialized state of an instance with one
//! parameter perturbed continues bit-identically in a fresh default instance.

mod common;
use aem_fmu_testkit::interop::{check_state_restore_per_parameter, RestoreCheck, Value};
use common::*;

#[test]
fn the_state_of_every_parameter_is_restored() {
    check_state_restore_per_parameter(
        &EXPORTS,
        &RestoreCheck {
            base: &[],
            probes: &[("label", Value::String("restored".into()))],
            along: &[],
            unprobed: &[(
                "fault",
                "a test hook that makes the next doStep panic, fail or discard",
            )],
            steps_before: 3,
            steps_after: 10,
            step: 0.1,
            // k, x0 and frozen change the run; label (free text) and x_min (a termination
            // threshold, far below x here: reaching it ends the run with fmi2Discard) do not
            min_effective: 0.6,
        },
    );
}
