//! `cargo bench -p aem-benches --bench coupling`: the coupling error of ChipSatEntry -> ChipSatThermal over
//! the Venus entry pulse, zero-order hold against first order (`aem::coupling`), for the
//! communication steps 1, 2, 5, 10 and 30 s, with the observed orders between 2 and 10 s.
//! Prints the Markdown table of BENCHMARKS.md. An accuracy figure, not a timing: the wall
//! time of each run is printed for information only.

use std::time::Instant;

use aem::coupling::{coupling_error, observed_order, trajectory, REFERENCE_STEP_S};
use aem::system::fmu_dir;

fn main() {
    let dir = fmu_dir();
    let t0 = Instant::now();
    let reference = trajectory(&dir, REFERENCE_STEP_S, false).expect("reference run");
    println!(
        "reference: {REFERENCE_STEP_S} s zero-order hold, {} points, {:.2} s",
        reference.len(),
        t0.elapsed().as_secs_f64()
    );
    println!();
    println!(
        "| step | chip_temperature, ZOH | first order | heat_load at t, ZOH | first order | t |"
    );
    println!("|---|---|---|---|---|---|");
    let mut rows = Vec::new();
    for h in [1.0, 2.0, 5.0, 10.0, 30.0] {
        let zoh = coupling_error(&dir, &reference, h, false).expect("zero-order hold run");
        let foh = coupling_error(&dir, &reference, h, true).expect("first-order run");
        println!(
            "| {h} s | {:.3e} K | {:.3e} K | {:.3e} J/m2 | {:.3e} J/m2 | {} s |",
            zoh.chip_temperature_K,
            foh.chip_temperature_K,
            zoh.heat_load_J_m2,
            foh.heat_load_J_m2,
            zoh.heat_load_time_s
        );
        rows.push((h, zoh, foh));
    }
    let (_, z2, f2) = rows[1];
    let (_, z10, f10) = rows[3];
    println!();
    println!(
        "observed order 2 -> 10 s: chip_temperature ZOH {:.2}, first order {:.2}; heat_load ZOH {:.2}, first order {:.2}",
        observed_order(2.0, z2.chip_temperature_K, 10.0, z10.chip_temperature_K),
        observed_order(2.0, f2.chip_temperature_K, 10.0, f10.chip_temperature_K),
        observed_order(2.0, z2.heat_load_J_m2, 10.0, z10.heat_load_J_m2),
        observed_order(2.0, f2.heat_load_J_m2, 10.0, f10.heat_load_J_m2),
    );
}
