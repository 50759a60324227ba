//! `cargo bench -p aem-benches --bench mission_modes`: in one run, the bare entry descent (the
//! library's `EntrySim::advance_to(end)`, what one ChipSatEntry doStep does), the coupled
//! mission in co-simulation (examples/venus_mission.toml, 1 s steps) and in Model Exchange
//! (examples/venus_mission_me.toml at its default rtol 1e-6, and at rtol 1e-8, the bare
//! descent's), all with the CSV on a 60 s grid (the output schedule dropped; ME's grid
//! `step_size` 60 s). Prints the medians of `simulation_wall_time_s` (the loop alone, #16 §4)
//! and the ratios to the bare descent, for BENCHMARKS.md. `AEM_BENCH_REPS` sets the mission
//! repetitions (default 5).

use std::path::Path;
use std::time::Instant;

use aem::master::prepare;
use aem::system::SystemFile;
use aem_model::{EntryConfig, EntrySim};

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn mission(file: &str, me: bool, rtol: Option<f64>, reps: usize) -> (f64, f64) {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let path = root.join(file);
    let mut sys = SystemFile::load(&path).expect("system file");
    sys.experiment.output_schedule = vec![];
    sys.experiment.output_interval = Some(60.0);
    if me {
        sys.experiment.step_size = 60.0;
    }
    if rtol.is_some() {
        sys.experiment.tolerance = rtol;
    }
    let prepared = prepare(sys, path.parent().unwrap()).expect("prepare");
    let mut walls = Vec::new();
    let mut t_ground = 0.0;
    for _ in 0..reps {
        let mut csv = std::io::sink();
        let out = prepared.run(Some(&mut csv), |_| {});
        walls.push(out.simulation_wall_time_s);
        t_ground = out.metrics["time_to_ground_s"].expect("impact");
    }
    (median(walls), t_ground)
}

fn main() {
    let reps: usize = std::env::var("AEM_BENCH_REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let cfg = EntryConfig::chipsat_venus();
    let mut bare = Vec::new();
    for _ in 0..(20 * reps) {
        let t0 = Instant::now();
        let mut sim = EntrySim::new(&cfg).expect("entry");
        sim.advance_to(300_000.0).expect("descent");
        bare.push(t0.elapsed().as_secs_f64());
    }
    let bare = median(bare);
    let (cs, t_cs) = mission("examples/venus_mission.toml", false, None, reps);
    let (me, t_me) = mission("examples/venus_mission_me.toml", true, None, reps);
    // At the bare descent's own tolerance (and the CS entry FMU's), rtol 1e-8.
    let (me8, t_me8) = mission("examples/venus_mission_me.toml", true, Some(1e-8), reps);
    println!("| run | wall (median of {reps}) | / bare descent | time to ground |");
    println!("|---|---|---|---|");
    println!(
        "| bare entry descent (`EntrySim::advance_to`) | {:.2} ms | 1 | — |",
        bare * 1e3
    );
    println!(
        "| CS mission, 1 s steps, CSV every 60 s | {:.1} ms | {:.1}× | {t_cs:.3} s |",
        cs * 1e3,
        cs / bare
    );
    println!(
        "| ME mission, 60 s grid and CSV | {:.1} ms | {:.1}× | {t_me:.3} s |",
        me * 1e3,
        me / bare
    );
    println!(
        "| ME mission at rtol 1e-8, 60 s grid and CSV | {:.1} ms | {:.1}× | {t_me8:.3} s |",
        me8 * 1e3,
        me8 / bare
    );
}
