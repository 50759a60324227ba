//! `cargo xtask dist DIR`: a relocatable distribution. It is made once (twice over the same
//! folder: re-running works and drops what is stale), then moved; from an empty working
//! folder, without AEM_FMU_DIR, the moved `bin/aem` runs the mission and verifies the FMUs,
//! and nothing it prints or writes names the source tree or the folder it was made in. The
//! FMU folder's precedence: --fmu-dir, then AEM_FMU_DIR, then the distribution.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

struct Dist {
    tmp: PathBuf,
    /// Where `cargo xtask dist` wrote it (gone: moved to `moved`).
    built: PathBuf,
    moved: PathBuf,
}

impl Dist {
    fn aem(&self, cwd: &Path) -> Command {
        let mut c = Command::new(self.moved.join("bin/aem"));
        c.current_dir(cwd).env_remove("AEM_FMU_DIR");
        c
    }

    fn fmus(&self) -> PathBuf {
        self.moved.join("share/aem/fmu")
    }

    /// A new empty folder.
    fn empty(&self, name: &str) -> PathBuf {
        let d = self.tmp.join(name);
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Fails if `text` names the source tree or the folder the distribution was made in.
    fn assert_no_build_path(&self, what: &str, text: &[u8]) {
        let root = repo();
        let mut paths = vec![root.display().to_string(), self.built.display().to_string()];
        if let Ok(c) = root.canonicalize() {
            paths.push(c.display().to_string());
        }
        for p in paths {
            assert!(
                !text.windows(p.len()).any(|w| w == p.as_bytes()),
                "{what} names {p}:\n{}",
                String::from_utf8_lossy(text)
            );
        }
    }
}

fn xtask_dist(dir: &Path) -> String {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let r = run(Command::new(cargo)
        .current_dir(repo())
        .args(["xtask", "dist"])
        .arg(dir));
    assert!(r.ok, "cargo xtask dist failed:\n{r}");
    r.stdout
}

/// The distribution, made once for every test of this file.
fn dist() -> &'static Dist {
    static DIST: OnceLock<Dist> = OnceLock::new();
    DIST.get_or_init(|| {
        let tmp = std::env::temp_dir().join(format!("aem-dist-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&tmp);
        std::fs::create_dir_all(&tmp).unwrap();
        let built = tmp.join("built");
        let stdout = xtask_dist(&built);
        let fmus = built.join("share/aem/fmu");
        for f in ["ChipSatEntry.fmu", "ChipSatThermal.fmu", "ChipSatPower.fmu"] {
            assert!(
                stdout.contains(&fmus.join(f).display().to_string()),
                "{stdout}"
            );
        }
        assert!(
            !fmus.join("AemDahlquist.fmu").exists(),
            "the test model is not shipped"
        );
        // Re-running over the same folder works and leaves no stale file.
        std::fs::write(fmus.join("Stale.fmu"), "").unwrap();
        let stdout = xtask_dist(&built);
        assert!(
            stdout.contains(&built.join("bin/aem").display().to_string()),
            "{stdout}"
        );
        assert!(!fmus.join("Stale.fmu").exists());
        for f in [
            "bin/aem",
            "share/aem/examples/venus_mission.toml",
            "share/aem/examples/entry_venus.toml",
            "share/aem/benchmarks/venus_mission/options.toml",
            "share/aem/benchmarks/venus_mission/venus_mission.toml",
            "share/aem/benchmarks/table8_thickness/reference.csv",
        ] {
            assert!(built.join(f).is_file(), "{f}");
        }
        let moved = tmp.join("moved");
        std::fs::rename(&built, &moved).unwrap();
        Dist { tmp, built, moved }
    })
}

/// A finished command: whether it succeeded, its stdout and its stderr.
struct Ran {
    ok: bool,
    stdout: String,
    stderr: String,
}

fn run(c: &mut Command) -> Ran {
    let o = c.output().unwrap();
    Ran {
        ok: o.status.success(),
        stdout: String::from_utf8_lossy(&o.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&o.stderr).into_owned(),
    }
}

impl std::fmt::Display for Ran {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        write!(f, "{}\n{}", self.stdout, self.stderr)
    }
}

fn files_under(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(files_under(&p));
        } else {
            out.push(p);
        }
    }
    out
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn the_moved_distribution_runs_the_mission_and_verify_from_an_empty_folder() {
    let d = dist();
    let work = d.empty("work");
    let r = run(d.aem(&work).args(["mission", "--out", "X"]));
    assert!(r.ok, "{r}");
    for said in [
        format!(
            "FMUs from the distribution next to the executable: {}",
            d.fmus().display()
        ),
        format!(
            "the default system file examples/venus_mission.toml from the distribution next to the executable: {}",
            d.moved.join("share/aem/examples/venus_mission.toml").display()
        ),
    ] {
        assert!(r.stderr.contains(&said), "{said}:\n{}", r.stderr);
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(work.join("X/summary.json")).unwrap())
            .unwrap();
    let get = |k: &str| s[k].as_f64().unwrap_or_else(|| panic!("{k}: {s}"));
    let t = get("time_to_ground_s");
    assert!((t / 248_224.0 - 1.0).abs() < 0.01, "time to ground {t} s");
    let u = get("useful_time_s");
    assert!((u / 5_982.0 - 1.0).abs() < 0.01, "useful time {u} s");
    let tb = get("brownout_time_s");
    assert!(tb > 25.0 && tb < 35.0, "brown-out {tb} s");
    assert!(s["error"].is_null(), "{s}");
    assert_eq!(s["system"], "examples/venus_mission.toml");
    assert!(
        r.stdout.contains("time to surface") && r.stdout.contains("68.9"),
        "{r}"
    );
    d.assert_no_build_path("mission output", r.to_string().as_bytes());
    let written = files_under(&work.join("X"));
    assert!(written.len() >= 8, "{written:?}");
    for f in &written {
        d.assert_no_build_path(&f.display().to_string(), &std::fs::read(f).unwrap());
    }
    assert_eq!(names(&work), ["X"], "nothing written outside --out");

    // Every shipped scenario runs, with the files it names (the Mars atmosphere table).
    let examples = d.moved.join("share/aem/examples");
    let scenarios: Vec<PathBuf> = files_under(&examples)
        .into_iter()
        .filter(|f| std::fs::read_to_string(f).is_ok_and(|t| t.contains("[planet]")))
        .collect();
    assert!(
        scenarios.iter().any(|f| f.ends_with("chipsat_mars.toml")),
        "{scenarios:?}"
    );
    for f in &scenarios {
        let out = work.join("simulate").join(f.file_stem().unwrap());
        let r = run(d.aem(&work).arg("simulate").arg(f).arg("--out").arg(&out));
        assert!(
            r.ok && out.join("trajectory.csv").is_file(),
            "{}:\n{r}",
            f.display()
        );
        d.assert_no_build_path("simulate output", r.to_string().as_bytes());
    }

    // Every case of the shipped benchmark set runs and passes.
    let bench = d.moved.join("share/aem/benchmarks");
    let cases: Vec<String> = names(&bench)
        .into_iter()
        .filter(|c| bench.join(c).join("options.toml").is_file())
        .collect();
    assert!(
        cases.len() >= 7 && cases.contains(&"venus_mission".to_string()),
        "{cases:?}"
    );
    let work = d.empty("work-verify");
    let r = run(d.aem(&work).arg("verify"));
    assert!(r.ok, "{r}");
    for case in &cases {
        assert!(
            r.stdout
                .lines()
                .any(|l| l.starts_with(case.as_str()) && l.ends_with("pass")),
            "case {case}:\n{r}"
        );
    }
    assert!(
        r.stdout.contains(" 0 failed") && !r.stdout.contains("FAIL"),
        "{r}"
    );
    let said = format!(
        "the benchmark set from the distribution next to the executable: {}",
        bench.display()
    );
    assert!(r.stderr.contains(&said), "{said}:\n{r}");
    d.assert_no_build_path("verify output", r.to_string().as_bytes());
    assert!(names(&work).is_empty(), "verify writes nothing here");
}

/// A short run of the power FMU alone, named by identifier.
fn power_system(dir: &Path) -> PathBuf {
    let p = dir.join("power.toml");
    std::fs::write(
        &p,
        "[experiment]\nstop_time = 0.01\nstep_size = 0.001\n[fmus.power]\nfmu = \"ChipSatPower\"\n[metrics]\nvoltage = \"final:power.voltage\"\n",
    )
    .unwrap();
    p
}

#[test]
fn fmu_dir_beats_aem_fmu_dir_beats_the_distribution() {
    let d = dist();
    let work = d.empty("work-order");
    let system = power_system(&work);
    let empty = d.empty("no-fmus");
    let only_power = d.empty("only-power");
    std::fs::copy(
        d.fmus().join("ChipSatPower.fmu"),
        only_power.join("ChipSatPower.fmu"),
    )
    .unwrap();
    // `aem [--fmu-dir F] cosim power.toml` with AEM_FMU_DIR = env.
    let aem = |env: Option<&Path>, flag: Option<&Path>| {
        let mut c = d.aem(&work);
        if let Some(e) = env {
            c.env("AEM_FMU_DIR", e);
        }
        if let Some(f) = flag {
            c.arg("--fmu-dir").arg(f);
        }
        c
    };
    let cosim = |out: &str, env: Option<&Path>, flag: Option<&Path>| {
        let r = run(aem(env, flag)
            .arg("cosim")
            .arg(&system)
            // The power FMU alone runs to its stop time (outcome time_limit).
            .args(["--out", out, "--allow-incomplete"]));
        if r.ok {
            let s: serde_json::Value = serde_json::from_str(
                &std::fs::read_to_string(work.join(out).join("summary.json")).unwrap(),
            )
            .unwrap();
            let v = s["metrics"]["voltage"].as_f64().unwrap();
            // 2.7 V less the sleeping MCU's 10 ms of drain.
            assert!(v > 2.6 && v < 2.7, "{v}");
        }
        r
    };

    let r = cosim("dist", None, None);
    assert!(
        r.ok && r
            .stderr
            .contains("FMUs from the distribution next to the executable"),
        "{r}"
    );
    let r = cosim("env", Some(&only_power), None);
    let said = format!("FMUs from AEM_FMU_DIR: {}", only_power.display());
    assert!(r.ok && r.stderr.contains(&said), "{r}");
    let r = cosim("empty", Some(&empty), None);
    let said = format!(
        "ChipSatPower.fmu not found in {} (the FMU folder from AEM_FMU_DIR)",
        empty.display()
    );
    assert!(!r.ok && r.stderr.contains(&said), "{r}");
    let r = cosim("flag", Some(&empty), Some(&d.fmus()));
    let said = format!("FMUs from --fmu-dir: {}", d.fmus().display());
    assert!(r.ok && r.stderr.contains(&said), "{r}");

    // The mission and verify, too, take an empty AEM_FMU_DIR and say so.
    let r = run(aem(Some(&empty), None).args(["mission", "--out", "m"]));
    assert!(
        !r.ok && r.stderr.contains("ChipSatEntry.fmu") && r.stderr.contains("AEM_FMU_DIR"),
        "{r}"
    );
    assert!(!work.join("m").exists());
    let r = run(aem(Some(&empty), None).arg("verify"));
    assert!(
        !r.ok
            && r.stderr
                .contains("no .fmu files (the FMU folder from AEM_FMU_DIR"),
        "{r}"
    );
}

#[test]
fn without_a_distribution_the_errors_name_every_place_and_the_fix() {
    let d = dist();
    let lonely = d.empty("lonely");
    std::fs::create_dir_all(lonely.join("bin")).unwrap();
    std::fs::copy(d.moved.join("bin/aem"), lonely.join("bin/aem")).unwrap();
    let work = d.empty("work-lonely");
    let aem = || {
        let mut c = Command::new(lonely.join("bin/aem"));
        c.current_dir(&work).env_remove("AEM_FMU_DIR");
        c
    };
    let r = run(aem().args(["mission", "--out", "m"]));
    assert!(
        !r.ok
            && r.stderr.contains("examples/venus_mission.toml not found")
            && r.stderr.contains("--system"),
        "{r}"
    );
    let system = d.moved.join("share/aem/examples/venus_mission.toml");
    let r = run(aem()
        .args(["mission", "--out", "m", "--system"])
        .arg(&system));
    assert!(!r.ok, "{r}");
    for place in [
        "no FMU folder found",
        "--fmu-dir: not given",
        "AEM_FMU_DIR: not set",
        &lonely.join("share/aem/fmu").display().to_string(),
        "cargo xtask dist",
        "cargo xtask fmu",
    ] {
        assert!(r.stderr.contains(place), "{place}:\n{r}");
    }
    let r = run(aem().arg("verify").arg("--fmu-dir").arg(d.fmus()));
    assert!(
        !r.ok
            && r.stderr.contains("the benchmark set not found")
            && r.stderr.contains("--benchmarks"),
        "{r}"
    );
    // With the flags, the lone executable runs the coupled case copied anywhere: its system
    // file comes along.
    let set = d.empty("copied-set");
    let case = set.join("venus_mission");
    std::fs::create_dir_all(&case).unwrap();
    for f in files_under(&d.moved.join("share/aem/benchmarks/venus_mission")) {
        std::fs::copy(&f, case.join(f.file_name().unwrap())).unwrap();
    }
    let r = run(aem()
        .arg("verify")
        .arg("--fmu-dir")
        .arg(d.fmus())
        .arg("--benchmarks")
        .arg(&set));
    assert!(r.ok, "{r}");
    let passed = r
        .stdout
        .lines()
        .filter(|l| l.starts_with("venus_mission") && l.ends_with("pass"));
    assert_eq!(passed.count(), 6, "{r}");
    assert!(r.stdout.contains("6 passed, 0 failed"), "{r}");
}
