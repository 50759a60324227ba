//! One full Venus descent (paper case, rtol 1e-8): the library against a bare CVODE loop on the
//! same equations (the floor: no events, no discrete state, no outputs, CV_NORMAL to the
//! library's impact time). Prints wall time (median of repeated runs), steps and RHS
//! evaluations. Run: `cargo bench -p aem-benches --bench descent`; figures go into
//! BENCHMARKS.md. The Python/scipy baseline of the same descent is `scipy_baseline.py` beside
//! this file.

use std::time::Instant;

use aem_model::aero::{thermal_velocity_m_s, FlatPlateAero};
use aem_model::{simulate, Atmosphere, EntryConfig};
use aem_solver::cvode::{Cvode, CvodeOptions, OdeSystem, RhsResult};

/// The same equations with the regime chosen from Kn at each evaluation and the transitional
/// C_D linear in altitude with a fixed Kn = 10 value: the floor a hand-written loop reaches.
struct Bare {
    atm: std::sync::Arc<Atmosphere>,
    plate: FlatPlateAero,
    cd10: f64,
    h10: f64,
    h01: f64,
    r0: f64,
    g0: f64,
    a_over_m: f64,
}

impl OdeSystem for Bare {
    fn rhs(&mut self, _t: f64, y: &[f64], yd: &mut [f64]) -> RhsResult {
        let (h, v, gam) = (y[0], y[1], y[2]);
        let s = self.atm.local(h.max(0.0));
        let kn = s.mean_free_path_m() / 0.01;
        let cd = if kn > 10.0 {
            self.plate
                .storch(
                    v,
                    thermal_velocity_m_s(s.gas_constant_J_kgK(), s.temperature_K()),
                )
                .0
        } else if kn >= 0.1 {
            1.28 + (self.cd10 - 1.28) * ((h - self.h01) / (self.h10 - self.h01)).clamp(0.0, 1.0)
        } else {
            1.28
        };
        let r = self.r0 + h;
        let g = self.g0 * self.r0 * self.r0 / (r * r);
        let (sg, cg) = gam.sin_cos();
        let q = 0.5 * s.density_kg_m3() * v * v * self.a_over_m;
        yd[0] = -v * sg;
        yd[1] = -q * cd + g * sg;
        yd[2] = (g * cg - v * v * cg / r) / v;
        yd[3] = v * cg * self.r0 / r;
        RhsResult::Ok
    }
}

#[inline(never)]
fn bare_descent(cfg: &EntryConfig, sys: Bare, t_end: f64) -> aem_solver::cvode::SolverStats {
    let mut opts = CvodeOptions::new(4, cfg.rtol, 0.0);
    opts.atol = vec![cfg.rtol, cfg.rtol * 1e-3, cfg.rtol * 1e-6, cfg.rtol];
    opts.max_num_steps = 1_000_000;
    let mut cv = Cvode::new(
        sys,
        0.0,
        &[cfg.h0_m, cfg.v0_m_s, cfg.gamma0_rad, 0.0],
        &opts,
    )
    .unwrap();
    cv.set_stop_time(t_end).unwrap();
    cv.advance(t_end).unwrap();
    cv.stats()
}

#[inline(never)]
fn library_descent(cfg: &EntryConfig) -> aem_solver::cvode::SolverStats {
    let mut sim = aem_model::EntrySim::new(cfg).unwrap();
    sim.advance_to(1e6).unwrap();
    sim.stats()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}

fn main() {
    let cfg = EntryConfig::chipsat_venus();
    // AEM_BENCH_REPS=1 runs each variant once (for `valgrind --tool=callgrind` instruction
    // counts, which do not depend on machine load).
    let reps: usize = std::env::var("AEM_BENCH_REPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(300);
    // Library.
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..reps {
        let t0 = Instant::now();
        let r = simulate(&cfg, 1e6, None, |_| {}).unwrap();
        times.push(t0.elapsed().as_secs_f64());
        last = Some(r);
    }
    let (metrics, stats) = last.unwrap();
    let lib = median(times);
    let t_end = metrics.time_to_ground_s.unwrap();
    println!(
        "library  : {:8.3} ms  steps {:5}  rhs {:5}  (simulate(), events, metrics)",
        lib * 1e3,
        stats.steps,
        stats.rhs_evals
    );

    // Bare CVODE loop.
    let atm = cfg.atmosphere.clone();
    let h10 = metrics.kn10_altitude_m.unwrap();
    let h01 = metrics.kn01_altitude_m.unwrap();
    let mut times = Vec::new();
    let mut bare_stats = None;
    for _ in 0..reps {
        let t0 = Instant::now();
        let sys = Bare {
            atm: atm.clone(),
            plate: FlatPlateAero {
                angle_of_attack_rad: std::f64::consts::FRAC_PI_2,
                eta_n: 1.0,
                eta_t: 1.0,
            },
            cd10: 2.0 * (1.0 + 0.26),
            h10,
            h01,
            r0: cfg.planet.radius_m,
            g0: cfg.planet.g0_m_s2,
            a_over_m: cfg.vehicle.reference_area_m2() / cfg.vehicle.mass_kg(),
        };
        let st = bare_descent(&cfg, sys, t_end * 0.999);
        times.push(t0.elapsed().as_secs_f64());
        bare_stats = Some(st);
    }
    let bare = median(times);
    let bs = bare_stats.unwrap();
    println!(
        "bare loop: {:8.3} ms  steps {:5}  rhs {:5}  (CV_NORMAL, no events)",
        bare * 1e3,
        bs.steps,
        bs.rhs_evals
    );
    // Library, one advance to the end (as an FMU does in a single doStep).
    let mut times = Vec::new();
    let mut st = None;
    for _ in 0..reps {
        let t0 = Instant::now();
        let stats = library_descent(&cfg);
        times.push(t0.elapsed().as_secs_f64());
        st = Some(stats);
    }
    let adv = median(times);
    let st = st.unwrap();
    println!(
        "advance  : {:8.3} ms  steps {:5}  rhs {:5}  (EntrySim::advance_to(end), events, metrics)",
        adv * 1e3,
        st.steps,
        st.rhs_evals
    );
    println!(
        "ratio simulate / bare = {:.3}, advance_to / bare = {:.3}",
        lib / bare,
        adv / bare
    );
}
