//! The thermal model on the co-simulation grid: the default Venus descent's entry outputs
//! (aem-model, 1 s grid) replayed as held inputs, one `set_inputs` + `advance_to` per second,
//! as the ChipSatThermal FMU does in the mission. Prints the time per step (median of repeated
//! runs) and the integrator's work per step. Run:
//! `cargo bench -p aem-benches --bench thermal_step`; the figures go into BENCHMARKS.md.
//! AEM_BENCH_STEPS (default 30000, the entry pulse and the first 8 h), AEM_BENCH_REPS (default
//! 5), AEM_RTOL and AEM_ATOL (the model's rtol and atol_temperature_K; defaults 1e-8 and
//! 1e-6 K).

use std::time::Instant;

use aem_model::{EntryConfig, EntrySim};
use aem_thermal::{ThermalConfig, ThermalInputs, ThermalModel};

fn main() {
    let steps: usize = std::env::var("AEM_BENCH_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(30_000);
    let reps: usize = std::env::var("AEM_BENCH_REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    let mut entry = EntrySim::new(&EntryConfig::chipsat_venus()).unwrap();
    let mut inputs = Vec::with_capacity(steps);
    for n in 0..steps {
        let o = entry.outputs();
        inputs.push(ThermalInputs {
            density_kg_m3: o.density_kg_m3,
            velocity_m_s: o.velocity_m_s,
            temperature_K: o.temperature_K,
            pressure_Pa: o.pressure_Pa,
            knudsen: o.knudsen,
        });
        if entry.impacted() {
            break;
        }
        entry.advance_to((n + 1) as f64).unwrap();
    }
    let n = inputs.len();
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..reps {
        let mut cfg = ThermalConfig::default();
        if let Ok(r) = std::env::var("AEM_RTOL") {
            cfg.rtol = r.parse().unwrap();
        }
        if let Ok(r) = std::env::var("AEM_ATOL") {
            cfg.atol_temperature_K = r.parse().unwrap();
        }
        let mut th = ThermalModel::new(cfg).unwrap();
        let t0 = Instant::now();
        for (k, i) in inputs.iter().enumerate() {
            th.set_inputs(*i).unwrap();
            th.advance_to((k + 1) as f64).unwrap();
        }
        times.push(t0.elapsed().as_secs_f64());
        last = Some(th);
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let th = last.unwrap();
    let s = th.solver_stats();
    let per = |x: u64| x as f64 / n as f64;
    println!(
        "thermal, {n} steps of 1 s: {:.3} us/step (median of {reps}; {:.3}-{:.3}); per step: {:.2} internal steps, {:.2} RHS evals, {:.2} Jacobians, {:.3} rejected steps",
        times[reps / 2] / n as f64 * 1e6,
        times[0] / n as f64 * 1e6,
        times[reps - 1] / n as f64 * 1e6,
        per(s.steps),
        per(s.rhs_evals),
        per(s.jacobians),
        per(s.rejected),
    );
    println!(
        "peak chip temperature {:.4} K, heat load {:.6e} J/m2, energy residual {:.3e} J/m2",
        th.peak_chip_temperature_K(),
        th.heat_load_J_m2(),
        th.energy_balance_residual_J_m2()
    );
}
