//! First-order coupling against zero-order hold on the Venus entry pulse (ChipSatEntry ->
//! ChipSatThermal, `aem::coupling`): with the entry FMU's output derivatives set as the thermal
//! FMU's input derivatives, the coupling error is smaller at every communication step and
//! falls about as h^2 between 2 and 10 s, against about h for zero-order hold. The figures
//! are in BENCHMARKS.md (`cargo bench -p aem-benches --bench coupling`).

use aem::coupling::{coupling_error, observed_order, trajectory, REFERENCE_STEP_S};
use aem::system::fmu_dir;

#[test]
fn first_order_coupling_beats_zero_order_hold_at_second_order() {
    let dir = fmu_dir();
    if !dir.join("ChipSatEntry.fmu").is_file() {
        panic!("no FMUs in {} (cargo xtask fmu)", dir.display());
    }
    let reference = trajectory(&dir, REFERENCE_STEP_S, false).unwrap();
    let mut rows = Vec::new();
    for h in [1.0, 2.0, 5.0, 10.0, 30.0] {
        let zoh = coupling_error(&dir, &reference, h, false).unwrap();
        let foh = coupling_error(&dir, &reference, h, true).unwrap();
        assert!(
            foh.chip_temperature_K < zoh.chip_temperature_K,
            "h = {h} s: first order {} K, zero-order hold {} K",
            foh.chip_temperature_K,
            zoh.chip_temperature_K
        );
        assert!(
            foh.heat_load_J_m2 < zoh.heat_load_J_m2,
            "h = {h} s: heat load first order {}, zero-order hold {}",
            foh.heat_load_J_m2,
            zoh.heat_load_J_m2
        );
        rows.push((h, zoh, foh));
    }
    let (_, z2, f2) = rows[1];
    let (_, z10, f10) = rows[3];
    let order_z = observed_order(2.0, z2.chip_temperature_K, 10.0, z10.chip_temperature_K);
    let order_f = observed_order(2.0, f2.chip_temperature_K, 10.0, f10.chip_temperature_K);
    assert!(
        (0.7..1.4).contains(&order_z),
        "zero-order hold: order {order_z}"
    );
    assert!(
        (1.6..2.6).contains(&order_f),
        "first order: order {order_f}"
    );
}
