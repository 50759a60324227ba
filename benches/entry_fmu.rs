//! ChipSatEntry.fmu (packaged by `cargo xtask fmu`) through the Rust `fmi` crate
//! against the library it wraps. Not a timed test: prints medians.
//!
//! ```sh
//! cargo xtask fmu && cargo bench -p aem-benches --bench entry_fmu
//! ```
//!
//! (a) one full Venus descent (paper case, rtol 1e-8) inside a single doStep vs
//!     `EntrySim::advance_to(end)`;
//! (b) the same descent on a 1 s communication grid: one doStep + one
//!     getReal(altitude) per second (~248,000), and the cost per communication
//!     step beyond the descent itself ((b) − (a)) / steps; the library on the
//!     same grid (`advance_to` + `outputs()` per second) for comparison.
//!
//! The FMU is found like in `tests/entry_fmu.rs`: `$AEM_FMU_DIR`, else
//! `$CARGO_TARGET_DIR/fmu`, else `target/fmu`. `AEM_BENCH_REPS` sets the
//! number of repetitions (default 31); `AEM_BENCH_PHASES` (comma separated
//! subset of `lib_one,fmu_one,lib_grid,fmu_grid`, or `none`) runs only some
//! phases, for instruction counts with
//! `AEM_BENCH_REPS=1 AEM_BENCH_PHASES=fmu_grid valgrind --tool=callgrind <bench binary>`
//! minus the same with `AEM_BENCH_PHASES=none`.

use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

use aem_chipsat_entry::vr;
use aem_model::{Advance, EntryConfig, EntrySim};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::Fmi2Error;
use fmi::traits::FmiImport;

const END: f64 = 300_000.0;
/// The Python/scipy baseline of BENCHMARKS.md (solve_ivp LSODA, best of 3).
const SCIPY_MS: f64 = 321.6;

fn fmu_path() -> PathBuf {
    // The workspace root (this package is its benches/ folder).
    let root = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/.."));
    let dir = if let Some(d) = std::env::var_os("AEM_FMU_DIR") {
        PathBuf::from(d)
    } else if let Some(d) = std::env::var_os("CARGO_TARGET_DIR") {
        let d = PathBuf::from(d);
        if d.is_absolute() { d } else { root.join(d) }.join("fmu")
    } else {
        root.join("target/fmu")
    };
    let p = dir.join("ChipSatEntry.fmu");
    assert!(
        p.is_file(),
        "{} does not exist: run `cargo xtask fmu` first",
        p.display()
    );
    p
}

fn started(imp: &Fmi2Import) -> InstanceCS {
    let mut i = imp.instantiate_cs("bench", false, false).unwrap();
    Common::setup_experiment(&mut i, None, 0.0, None).unwrap();
    <_ as Common>::enter_initialization_mode(&mut i).unwrap();
    Common::exit_initialization_mode(&mut i).unwrap();
    i
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

/// One run of the selected phases, for instruction counts (no timing).
fn run_phases(imp: &Fmi2Import, cfg: &EntryConfig, on: &dyn Fn(&str) -> bool) {
    if on("lib_one") {
        let mut sim = EntrySim::new(cfg).unwrap();
        black_box(sim.advance_to(END).unwrap());
    }
    if on("fmu_one") {
        let inst = started(imp);
        black_box(inst.do_step(0.0, END, true)).unwrap_err();
    }
    if on("lib_grid") {
        let mut sim = EntrySim::new(cfg).unwrap();
        let mut n = 0u64;
        loop {
            n += 1;
            let r = sim.advance_to(n as f64).unwrap();
            black_box(sim.outputs().altitude_m);
            if matches!(r, Advance::Impact(_)) {
                break;
            }
        }
    }
    if on("fmu_grid") {
        let mut inst = started(imp);
        let mut h = [0.0];
        let mut n = 0u64;
        loop {
            let r = inst.do_step(n as f64, 1.0, true);
            n += 1;
            Common::get_real(&mut inst, &[vr::ALTITUDE], &mut h).unwrap();
            black_box(h[0]);
            if r.is_err() {
                break;
            }
        }
        println!("{n} steps");
    }
}

fn main() {
    let reps: usize = std::env::var("AEM_BENCH_REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(31);
    let path = fmu_path();
    let imp: Fmi2Import = fmi::import::from_path(&path).unwrap();
    assert_eq!(
        imp.model_description().guid,
        aem_fmu::guid(&aem_chipsat_entry::INFO),
        "{} is stale: run `cargo xtask fmu`",
        path.display()
    );
    let cfg = EntryConfig::chipsat_venus();
    let phases = std::env::var("AEM_BENCH_PHASES").unwrap_or_else(|_| "all".into());
    let on = |p: &str| phases == "all" || phases.split(',').any(|x| x.trim() == p);
    if !["lib_one", "fmu_one", "lib_grid", "fmu_grid"]
        .iter()
        .all(|p| on(p))
    {
        run_phases(&imp, &cfg, &on);
        return;
    }

    let (mut lib_one, mut fmu_one, mut lib_grid, mut fmu_grid) = (vec![], vec![], vec![], vec![]);
    let mut steps = 0u64;
    let mut t_impact = 0.0;
    for _ in 0..reps {
        // library, one call
        let mut sim = EntrySim::new(&cfg).unwrap();
        let t = Instant::now();
        let r = sim.advance_to(END).unwrap();
        lib_one.push(t.elapsed().as_secs_f64());
        let Advance::Impact(ti) = r else {
            panic!("no impact")
        };
        t_impact = ti;

        // FMU, one doStep
        let inst = started(&imp);
        let t = Instant::now();
        let r = inst.do_step(0.0, END, true);
        fmu_one.push(t.elapsed().as_secs_f64());
        assert!(matches!(r, Err(Fmi2Error::Discard)), "{r:?}");
        drop(inst);

        // library on the 1 s grid
        let mut sim = EntrySim::new(&cfg).unwrap();
        let t = Instant::now();
        let mut n = 0u64;
        loop {
            n += 1;
            let r = sim.advance_to(n as f64).unwrap();
            black_box(sim.outputs().altitude_m);
            if matches!(r, Advance::Impact(_)) {
                break;
            }
        }
        lib_grid.push(t.elapsed().as_secs_f64());

        // FMU on the 1 s grid
        let mut inst = started(&imp);
        let mut h = [0.0];
        let t = Instant::now();
        let mut n = 0u64;
        loop {
            let r = inst.do_step(n as f64, 1.0, true);
            n += 1;
            Common::get_real(&mut inst, &[vr::ALTITUDE], &mut h).unwrap();
            black_box(h[0]);
            match r {
                Ok(_) => {}
                Err(Fmi2Error::Discard) => break,
                Err(e) => panic!("{e}"),
            }
        }
        fmu_grid.push(t.elapsed().as_secs_f64());
        steps = n;
    }
    let lo = median(&mut lib_one) * 1e3;
    let fo = median(&mut fmu_one) * 1e3;
    let lg = median(&mut lib_grid) * 1e3;
    let fg = median(&mut fmu_grid) * 1e3;
    let per_step_us = (fg - fo) * 1e3 / steps as f64;
    let lib_per_step_us = (lg - lo) * 1e3 / steps as f64;
    println!(
        "ChipSatEntry.fmu, Venus paper case, impact at {:.4} h, {reps} repetitions (medians)",
        t_impact / 3600.0
    );
    println!("(a) one descent, library EntrySim::advance_to(end): {lo:8.3} ms");
    println!(
        "(a) one descent, FMU, one doStep(0, {END}):      {fo:8.3} ms   FMU / library {:.3}x   scipy / FMU {:.0}x",
        fo / lo,
        SCIPY_MS / fo
    );
    println!(
        "(b) 1 s grid, library advance_to + outputs():      {lg:8.3} ms   ({lib_per_step_us:.3} us per step beyond the descent)"
    );
    println!(
        "(b) 1 s grid, FMU doStep + getReal(altitude):      {fg:8.3} ms   {steps} steps, {per_step_us:.3} us per communication step beyond the descent   scipy / FMU {:.1}x",
        SCIPY_MS / fg
    );
}
