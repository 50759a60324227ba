//! Monte Carlo throughput and memory: members per second of the default coupled Venus mission
//! (examples/venus_mission.toml, the full 69 h descent on a 1 s grid) with 1 and 2 worker
//! threads, and the memory per concurrent member; and the same members in Model Exchange
//! (examples/venus_mission_me.toml: one CVODE over the coupled system, the metrics on the same
//! 1 s grid by interpolation) with 1 and 2 workers, and in Model Exchange on a 60 s metric
//! grid (the system file's step_size = 60 s, no output schedule: the loop of `aem mission`'s
//! 60 s benchmark; its sampled maxima, e.g. the peak heat flux, are then those of a 60 s grid).
//!
//! Each configuration runs in a child process of this binary so that its peak resident memory
//! (VmHWM) is its own. A third configuration is the machine's own ceiling: two independent
//! child processes with one worker and half the members each, side by side (members per second
//! = all members / the slower one's wall time). Run:
//! `cargo bench -p aem-benches --bench montecarlo` (needs `cargo xtask fmu` first).
//! Environment: AEM_BENCH_MEMBERS (default 24: 12 per worker, so that the last member's tail,
//! when one worker idles, is a small part of the run), AEM_BENCH_ROUNDS (rounds of the
//! configurations in turn, default 5), AEM_BENCH_MODES (`cs,me,me60`, the default: which
//! systems run; `cs` alone is the bench before Model Exchange). Memory per concurrent member: the peak
//! RSS of 8 members on 8 threads at once minus that of 1 worker, over 7.

use std::process::Command;

/// Worker threads (and members) of the memory configuration.
const MEMORY_JOBS: usize = 8;
use std::time::Instant;

use aem::campaign::{draw_members, resolve_param, run_all, Distribution};
use aem::master::prepare;
use aem::system::SystemFile;

fn vm_hwm_kib() -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with("VmHWM:"))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

/// The system of a configuration: `cs` (venus_mission.toml), `me` (venus_mission_me.toml) or
/// `me60` (that on a 60 s grid).
fn system_of(which: &str) -> (SystemFile, std::path::PathBuf) {
    let cs = aem::mission::default_system();
    let path = match which {
        "cs" => cs,
        "me" | "me60" => cs.with_file_name("venus_mission_me.toml"),
        other => panic!("AEM_BENCH_CHILD_SYSTEM={other}: expected cs, me or me60"),
    };
    let mut system = SystemFile::load(&path).unwrap();
    if which == "me60" {
        system.experiment.step_size = 60.0;
        system.experiment.output_schedule.clear();
    }
    (system, path.parent().unwrap().to_path_buf())
}

fn child(jobs: usize, members: usize, which: &str) {
    let (system, dir) = system_of(which);
    let prepared = prepare(system, &dir).unwrap();
    let params = vec![
        resolve_param(&prepared, "density_scale").unwrap(),
        resolve_param(&prepared, "v0").unwrap(),
    ];
    let dists = [
        Distribution::parse("lognormal:0:0.1").unwrap(),
        Distribution::parse("normal:7237:20").unwrap(),
    ];
    let runs = draw_members(&dists, members, 1);
    let t0 = Instant::now();
    let records = run_all(&prepared, &params, &runs, jobs, &|_| {}).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    assert!(records.iter().all(|r| r.error.is_none()));
    println!(
        "RESULT system={which} jobs={jobs} members={members} wall_s={wall:.3} members_per_s={:.4} vm_hwm_kib={}",
        members as f64 / wall,
        vm_hwm_kib()
    );
}

fn main() {
    let members: usize = std::env::var("AEM_BENCH_MEMBERS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(24);
    if let Ok(j) = std::env::var("AEM_BENCH_CHILD_JOBS") {
        let which = std::env::var("AEM_BENCH_CHILD_SYSTEM").unwrap_or_else(|_| "cs".into());
        child(j.parse().unwrap(), members, &which);
        return;
    }
    let modes = std::env::var("AEM_BENCH_MODES").unwrap_or_else(|_| "cs,me,me60".into());
    let modes: Vec<&str> = modes.split(',').map(str::trim).collect();
    if let Some(bad) = modes.iter().find(|m| !["cs", "me", "me60"].contains(m)) {
        eprintln!("AEM_BENCH_MODES: unknown system '{bad}' (expected cs, me, me60)");
        std::process::exit(2);
    }
    let cs = modes.contains(&"cs");
    let exe = std::env::current_exe().unwrap();
    let rounds: usize = std::env::var("AEM_BENCH_ROUNDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(5);
    // The configurations take turns, so that slow phases of a shared host hit them alike; the
    // medians are compared.
    let spawn_on = |which: &str, jobs: usize, members: usize| {
        Command::new(&exe)
            .env("AEM_BENCH_CHILD_SYSTEM", which)
            .env("AEM_BENCH_CHILD_JOBS", jobs.to_string())
            .env("AEM_BENCH_MEMBERS", members.to_string())
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap()
    };
    let spawn = |jobs: usize, members: usize| spawn_on("cs", jobs, members);
    let result = |child: std::process::Child| -> (f64, f64) {
        let out = child.wait_with_output().unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        let line = text
            .lines()
            .find(|l| l.starts_with("RESULT"))
            .unwrap_or_else(|| panic!("child failed: {}", String::from_utf8_lossy(&out.stderr)));
        println!("{line}");
        let field = |k: &str| {
            line.split_whitespace()
                .find_map(|f| f.strip_prefix(k))
                .unwrap()
                .parse::<f64>()
                .unwrap()
        };
        (field("wall_s="), field("vm_hwm_kib="))
    };
    let mut rates = [Vec::new(), Vec::new(), Vec::new()];
    let mut hwm = [Vec::new(), Vec::new(), Vec::new()];
    // Model Exchange: (system, workers) -> members/s per round.
    let me_configs: Vec<(&str, usize)> = ["me", "me60"]
        .into_iter()
        .filter(|m| modes.contains(m))
        .flat_map(|m| [(m, 1), (m, 2)])
        .collect();
    let mut me_rates = vec![Vec::new(); me_configs.len()];
    for _ in 0..rounds {
        for (k, &(which, jobs)) in me_configs.iter().enumerate() {
            let (wall, _) = result(spawn_on(which, jobs, members));
            me_rates[k].push(members as f64 / wall);
        }
        if !cs {
            continue;
        }
        for (k, jobs) in [1usize, 2].into_iter().enumerate() {
            let (wall, kib) = result(spawn(jobs, members));
            rates[k].push(members as f64 / wall);
            hwm[k].push(kib);
        }
        let (a, b) = (spawn(1, members / 2), spawn(1, members - members / 2));
        let (wa, _) = result(a);
        let (wb, _) = result(b);
        rates[2].push(members as f64 / wa.max(wb));
        // Memory: 8 members at once on 8 worker threads (oversubscribed; only the memory
        // counts) against the 1-worker run: the peak-RSS difference per extra live member
        // (its FMU instances, integrator memory, thread stack and allocator arena).
        let (_, kib8) = result(spawn(MEMORY_JOBS, MEMORY_JOBS));
        hwm[2].push(kib8);
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        v[v.len() / 2]
    };
    let me_medians: Vec<f64> = me_rates.iter_mut().map(median).collect();
    for (&(which, jobs), r) in me_configs.iter().zip(&me_medians) {
        println!("median members/s: Model Exchange ({which}), {jobs} worker(s) {r:.4}");
    }
    if !cs {
        return;
    }
    let (r1, r2, rp) = (
        median(&mut rates[0]),
        median(&mut rates[1]),
        median(&mut rates[2]),
    );
    let (m1, m2, m8) = (
        median(&mut hwm[0]),
        median(&mut hwm[1]),
        median(&mut hwm[2]),
    );
    println!(
        "median members/s: 1 worker {r1:.4}, 2 workers {r2:.4}, 2 independent processes {rp:.4}; speed-up {:.3} (the machine's: {:.3})",
        r2 / r1,
        rp / r1
    );
    println!(
        "median peak RSS: 1 worker {:.1} MiB, 2 workers {:.1} MiB, {MEMORY_JOBS} workers {:.1} MiB; per extra concurrent member {:.3} MiB",
        m1 / 1024.0,
        m2 / 1024.0,
        m8 / 1024.0,
        (m8 - m1) / 1024.0 / (MEMORY_JOBS - 1) as f64
    );
    for (&(which, jobs), r) in me_configs.iter().zip(&me_medians) {
        let cs_rate = if jobs == 1 { r1 } else { r2 };
        println!(
            "Model Exchange ({which}) / Co-Simulation, {jobs} worker(s): {:.2}x the members per second",
            r / cs_rate
        );
    }
}
