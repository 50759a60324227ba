//! `aem-fuzz`: a fuzzer of packaged FMI 2.0 Co-Simulation FMUs through their C ABI.
//!
//! The parent ([`fuzz`], [`run_one`]) unzips the FMU once and runs every case in a child
//! process (the same binary with `--case SEED`), so that a crash or a hang of the FMU is
//! caught: the child reports each call's text before the call and its status after it over a
//! socket (its stdin), the parent kills a call that runs longer than [`case::CALL_BUDGET`], and
//! the child's stdout and stderr (where the harness itself never writes) must stay empty. The
//! child ([`child_main`]) runs a [`case::Case`]: a random call sequence from the seed under a
//! mirror of the standard's state machine ([`mirror`]), with the invariants checked after every
//! call.

pub mod case;
pub mod fmu;
pub mod md;
pub mod mirror;
pub mod rng;

use case::{Report, Value};
use md::{ModelDescription, Type, Variable};
use std::io::{BufRead, BufReader, Read, Write};
use std::os::fd::AsFd;
use std::os::unix::net::UnixStream;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::{mpsc, OnceLock};
use std::time::{Duration, Instant};

/// A fuzz run's settings.
#[derive(Debug, Clone)]
pub struct Options {
    /// The `aem-fuzz` executable (re-run with `--case` for each case).
    pub exe: PathBuf,
    pub fmu: PathBuf,
    pub seed: u64,
    pub cases: Option<u64>,
    pub seconds: Option<f64>,
    /// `NAME=VALUE`: parameters set after every instantiate and reset, never fuzzed.
    pub pins: Vec<String>,
    pub max_calls: u64,
    /// Where each finding is written (`<model>-<seed>.txt`); `None`: nowhere.
    pub out: Option<PathBuf>,
    /// Print a line per finding and a summary to stdout.
    pub verbose: bool,
}

/// A violated invariant, with everything needed to reproduce it.
#[derive(Debug, Clone)]
pub struct Finding {
    pub model: String,
    pub seed: u64,
    pub invariant: String,
    pub detail: String,
    pub trace: Vec<String>,
}

impl std::fmt::Display for Finding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "FINDING {} seed {}: {}",
            self.model, self.seed, self.invariant
        )?;
        writeln!(f, "  {}", self.detail)?;
        writeln!(
            f,
            "  replay: cargo run --release -p aem-fuzz -- --replay {} --fmu {}",
            self.seed, self.model
        )?;
        writeln!(f, "  call trace:")?;
        for line in &self.trace {
            writeln!(f, "    {line}")?;
        }
        Ok(())
    }
}

/// One case's outcome.
#[derive(Debug, Clone)]
pub struct CaseResult {
    pub calls: u64,
    /// The longest call (seconds, as the parent timed it) and its text.
    pub slowest: (f64, String),
    pub trace: Vec<String>,
    pub finding: Option<Finding>,
}

/// A run's totals.
#[derive(Debug, Clone, Default)]
pub struct Summary {
    pub model: String,
    pub cases: u64,
    pub calls: u64,
    pub seconds: f64,
    pub findings: Vec<Finding>,
    /// The longest call of the run: seconds, its case's seed, its text.
    pub slowest: (f64, u64, String),
}

impl Summary {
    pub fn calls_per_second(&self) -> f64 {
        self.calls as f64 / self.seconds.max(1e-9)
    }
}

/// `target/fmu/NAME.fmu` when `name` is not an existing path.
pub fn resolve_fmu(name: &str) -> PathBuf {
    let p = PathBuf::from(name);
    if p.exists() {
        return p;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or(root.join("target"));
    target.join("fmu").join(format!("{name}.fmu"))
}

/// Fuzz `opts.fmu` for `opts.cases` cases or `opts.seconds` seconds (whichever ends first;
/// neither: one case), case `i` with seed `opts.seed + i`.
pub fn fuzz(opts: &Options) -> Result<Summary, String> {
    let unpacked = fmu::Unpacked::extract(&opts.fmu)?;
    let md = unpacked.model_description()?;
    parse_pins(&md, &opts.pins)?;
    let start = Instant::now();
    let mut summary = Summary {
        model: md.model_identifier.clone(),
        ..Summary::default()
    };
    let mut last_progress = Instant::now();
    loop {
        let done_by_count = opts.cases.is_some_and(|n| summary.cases >= n);
        let done_by_time = opts
            .seconds
            .is_some_and(|s| start.elapsed().as_secs_f64() >= s);
        if done_by_count
            || done_by_time
            || (opts.cases.is_none() && opts.seconds.is_none() && summary.cases == 1)
        {
            break;
        }
        let seed = opts.seed.wrapping_add(summary.cases);
        let r = run_one(opts, &unpacked.dir, &md.model_identifier, seed)?;
        summary.cases += 1;
        summary.calls += r.calls;
        if r.slowest.0 > summary.slowest.0 {
            summary.slowest = (r.slowest.0, seed, r.slowest.1.clone());
        }
        if let Some(f) = r.finding {
            let mut written = String::new();
            if let Some(out) = &opts.out {
                std::fs::create_dir_all(out).map_err(|e| format!("{}: {e}", out.display()))?;
                let path = out.join(format!("{}-{}.txt", f.model, f.seed));
                std::fs::write(&path, f.to_string())
                    .map_err(|e| format!("{}: {e}", path.display()))?;
                written = format!(" (call trace in {})", path.display());
            }
            if opts.verbose {
                println!(
                    "FINDING {} seed {}: {}: {}{written}",
                    f.model, f.seed, f.invariant, f.detail
                );
            }
            summary.findings.push(f);
        }
        if opts.verbose && last_progress.elapsed() > Duration::from_secs(30) {
            last_progress = Instant::now();
            println!(
                "{}: {} cases, {} calls, {} findings, {:.0} s",
                summary.model,
                summary.cases,
                summary.calls,
                summary.findings.len(),
                start.elapsed().as_secs_f64()
            );
        }
    }
    summary.seconds = start.elapsed().as_secs_f64();
    Ok(summary)
}

/// Messages from the child.
enum Msg {
    Line(String),
    Eof,
}

/// Run case `seed` in a child process and judge it.
pub fn run_one(
    opts: &Options,
    unpacked: &Path,
    model: &str,
    seed: u64,
) -> Result<CaseResult, String> {
    let (ours, theirs) = UnixStream::pair().map_err(|e| e.to_string())?;
    let mut cmd = Command::new(&opts.exe);
    cmd.arg("--case")
        .arg(seed.to_string())
        .arg("--unpacked")
        .arg(unpacked)
        .arg("--fmu")
        .arg(&opts.fmu);
    cmd.arg("--max-calls").arg(opts.max_calls.to_string());
    for p in &opts.pins {
        cmd.arg("--set").arg(p);
    }
    let mut child = cmd
        .stdin(Stdio::from(std::os::fd::OwnedFd::from(theirs)))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("{}: {e}", opts.exe.display()))?;
    // The command holds the child's end of the socket: without this drop, no EOF.
    drop(cmd);
    let drain = |r: Option<Box<dyn Read + Send>>| {
        std::thread::spawn(move || {
            let mut v = Vec::new();
            if let Some(mut r) = r {
                let _ = r.read_to_end(&mut v);
            }
            v
        })
    };
    let out = drain(
        child
            .stdout
            .take()
            .map(|s| Box::new(s) as Box<dyn Read + Send>),
    );
    let err = drain(
        child
            .stderr
            .take()
            .map(|s| Box::new(s) as Box<dyn Read + Send>),
    );
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(ours).lines() {
            match line {
                Ok(l) => {
                    if tx.send(Msg::Line(l)).is_err() {
                        return;
                    }
                }
                Err(_) => break,
            }
        }
        let _ = tx.send(Msg::Eof);
    });

    let mut trace: Vec<String> = Vec::new();
    let mut calls = 0u64;
    let mut open: Option<(Instant, String)> = None;
    let mut slowest = (0.0, String::new());
    let mut reported: Option<(String, String)> = None;
    let mut done = false;
    let mut killed: Option<(String, String)> = None;
    // Between calls (loading the FMU, the harness's own work) the child may be silent this long.
    let idle_budget = Duration::from_secs(20);
    let mut last = Instant::now();
    loop {
        let deadline = match &open {
            Some((t, _)) => *t + case::CALL_BUDGET,
            None => last + idle_budget,
        };
        let wait = deadline.saturating_duration_since(Instant::now());
        match rx.recv_timeout(wait) {
            Ok(Msg::Line(l)) => {
                last = Instant::now();
                let (tag, rest) = l.split_at(l.len().min(2));
                let rest = unescape(rest);
                match tag {
                    "C " => {
                        calls += 1;
                        trace.push(format!("#{calls} {rest}"));
                        open = Some((Instant::now(), rest));
                    }
                    "R " => {
                        let (status, took) = rest.split_once(' ').unwrap_or((&rest, ""));
                        if let Some(line) = trace.last_mut() {
                            line.push_str(&format!(" -> {status}{took}"));
                        }
                        if let Some((t, text)) = open.take() {
                            let took = t.elapsed().as_secs_f64();
                            if took > slowest.0 {
                                slowest = (took, text);
                            }
                        }
                    }
                    "L " => trace.push(format!("      log: {}", truncate(&rest, 300))),
                    "F " => {
                        let (inv, detail) = rest.split_once('\t').unwrap_or((&rest, ""));
                        reported = Some((inv.to_string(), detail.to_string()));
                    }
                    "D " => done = true,
                    _ => trace.push(format!("(unexpected from the child: {l})")),
                }
            }
            Ok(Msg::Eof) | Err(mpsc::RecvTimeoutError::Disconnected) => break,
            Err(mpsc::RecvTimeoutError::Timeout) => {
                let _ = child.kill();
                killed = Some(match open.take() {
                    Some((t, text)) => (
                        "no call over 2 s (watchdog: killed)".into(),
                        format!(
                            "{text} still running after {:.1} s",
                            t.elapsed().as_secs_f64()
                        ),
                    ),
                    None => (
                        "no hang (watchdog: killed)".into(),
                        format!(
                            "the case was silent for {} s between calls",
                            idle_budget.as_secs()
                        ),
                    ),
                });
                if let Some(line) = trace.last_mut() {
                    line.push_str(" -> (killed by the watchdog)");
                }
                break;
            }
        }
    }
    let status = child.wait().map_err(|e| e.to_string())?;
    let stdout = out.join().unwrap_or_default();
    let stderr = err.join().unwrap_or_default();
    let mut finding = killed.or(reported);
    if finding.is_none() && !done {
        use std::os::unix::process::ExitStatusExt;
        let how = match status.signal() {
            Some(sig) => format!("killed by signal {sig}"),
            None => format!("exited with {status}"),
        };
        let last = open
            .map(|(_, t)| format!(" during {t}"))
            .unwrap_or_default();
        finding = Some(("no crash".into(), format!("the case process {how}{last}")));
    }
    if !stdout.is_empty() || !stderr.is_empty() {
        let text = format!(
            "stdout {} bytes {:?}, stderr {} bytes {:?}",
            stdout.len(),
            truncate(&String::from_utf8_lossy(&stdout), 400),
            stderr.len(),
            truncate(&String::from_utf8_lossy(&stderr), 400)
        );
        finding = Some(match finding {
            None => ("nothing on stdout or stderr".into(), text),
            Some((inv, d)) => (inv, format!("{d}; {text}")),
        });
    }
    Ok(CaseResult {
        calls,
        slowest,
        finding: finding.map(|(invariant, detail)| Finding {
            model: model.to_string(),
            seed,
            invariant,
            detail,
            trace: trace.clone(),
        }),
        trace,
    })
}

fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        format!("{}…", s.chars().take(n).collect::<String>())
    }
}

fn escape(s: &str) -> String {
    s.replace('\\', "\\\\")
        .replace('\n', "\\n")
        .replace('\r', "\\r")
}

fn unescape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut it = s.chars();
    while let Some(c) = it.next() {
        if c == '\\' {
            match it.next() {
                Some('n') => out.push('\n'),
                Some('r') => out.push('\r'),
                Some(o) => out.push(o),
                None => {}
            }
        } else {
            out.push(c);
        }
    }
    out
}

/// `NAME=VALUE` pins, checked against the model description.
pub fn parse_pins(
    md: &ModelDescription,
    pins: &[String],
) -> Result<Vec<(Variable, Value)>, String> {
    pins.iter()
        .map(|p| {
            let (name, value) = p
                .split_once('=')
                .ok_or(format!("--set {p}: expected NAME=VALUE"))?;
            let v = md
                .variables
                .iter()
                .find(|v| v.name == name)
                .ok_or(format!("--set {p}: no variable {name:?}"))?;
            let bad = || format!("--set {p}: {value:?} is not a {:?}", v.ty);
            let value = match v.ty {
                Type::Real => Value::Real(value.parse().map_err(|_| bad())?),
                Type::Integer | Type::Enumeration => {
                    Value::Integer(value.parse().map_err(|_| bad())?)
                }
                Type::Boolean => Value::Boolean(match value {
                    "true" | "1" => 1,
                    "false" | "0" => 0,
                    _ => return Err(format!("--set {p}: {value:?} is not a Boolean")),
                }),
                Type::String => Value::String(Some(value.as_bytes().to_vec())),
            };
            Ok((v.clone(), value))
        })
        .collect()
}

/// The child's channel to the parent: its stdin, a socket.
struct Pipe(UnixStream);

impl Pipe {
    fn send(&mut self, tag: &str, text: &str) {
        // A parent that went away (it killed us) is not our problem.
        let _ = writeln!(self.0, "{tag} {}", escape(text));
    }
}

impl Report for Pipe {
    fn call(&mut self, text: &str) {
        self.send("C", text);
    }
    fn returned(&mut self, status: &str, log: &[String]) {
        self.send("R", status);
        for l in log {
            self.send("L", l);
        }
    }
}

static PANIC_PIPE: OnceLock<UnixStream> = OnceLock::new();

/// `--case SEED`: run one case against the FMU unzipped in `unpacked`, reporting over stdin.
/// Writes nothing to stdout or stderr (a panic of the harness goes over the socket too).
pub fn child_main(unpacked: &Path, seed: u64, pins: &[String], max_calls: u64) -> i32 {
    let stream = match std::io::stdin().as_fd().try_clone_to_owned() {
        Ok(fd) => UnixStream::from(fd),
        Err(_) => return 3,
    };
    if let Ok(s) = stream.try_clone() {
        let _ = PANIC_PIPE.set(s);
    }
    std::panic::set_hook(Box::new(|info| {
        if let Some(s) = PANIC_PIPE.get() {
            let mut s = s;
            let _ = writeln!(s, "F harness panic\t{}", escape(&info.to_string()));
        }
    }));
    let mut pipe = Pipe(stream);
    let unpacked = fmu::Unpacked::existing(unpacked.to_path_buf());
    let loaded = match fmu::Loaded::load(&unpacked) {
        Ok(l) => l,
        Err(e) => {
            pipe.send("F", &format!("the FMU loads\t{e}"));
            return 2;
        }
    };
    let pins = match parse_pins(&loaded.md, pins) {
        Ok(p) => p,
        Err(e) => {
            pipe.send("F", &format!("harness\t{e}"));
            return 2;
        }
    };
    let mut report = Pipe(match pipe.0.try_clone() {
        Ok(s) => s,
        Err(_) => return 3,
    });
    let mut case = case::Case::new(&loaded, seed, &pins, &mut report, max_calls);
    let result = case.run();
    let calls = case.calls;
    match result {
        Ok(()) => pipe.send("D", &calls.to_string()),
        Err(v) => pipe.send("F", &format!("{}\t{}", v.invariant, v.detail)),
    }
    0
}

/// `--leak-cycle N`: `n` times instantiate, initialize, step, take three FMU states,
/// serialize and deserialize them, free the states (unless `keep_states`: then
/// fmi2FreeInstance must free them) and the instance, all in this process, for valgrind.
pub fn leak_cycle(fmu_path: &Path, n: u64, keep_states: bool) -> Result<(), String> {
    use fmi_sys::fmi2 as sys;
    let unpacked = fmu::Unpacked::extract(fmu_path)?;
    let f = fmu::Loaded::load(&unpacked)?;
    // A second handle, never closed: the FMU stays mapped after `f` is dropped, so that what it
    // keeps in its statics for the process's lifetime (its model description, say) stays
    // reachable, and valgrind can name the FMU's frames.
    let so = unpacked
        .dir
        .join("binaries/linux64")
        .join(format!("{}.so", f.md.model_identifier));
    // SAFETY: the library `f` already loaded; loading it again only takes a reference.
    std::mem::forget(unsafe { libloading::Library::new(&so) }.map_err(|e| e.to_string())?);
    let lib = &f.lib;
    let check = |what: &str, s: u32| {
        if s == 0 {
            Ok(())
        } else {
            Err(format!("{what} -> {}", mirror::status_name(s)))
        }
    };
    for _ in 0..n {
        // SAFETY: the standard's calling sequence on one live instance; every pointer passed is
        // valid for the call, every state is freed once (or left to fmi2FreeInstance).
        unsafe {
            let c = lib.fmi2Instantiate(
                c"leak".as_ptr(),
                sys::fmi2Type_fmi2CoSimulation,
                f.guid.as_ptr(),
                f.resources.as_ptr(),
                &*f.callbacks,
                0,
                0,
            );
            if c.is_null() {
                return Err("fmi2Instantiate returned NULL".into());
            }
            check(
                "fmi2SetupExperiment",
                lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            )?;
            check(
                "fmi2EnterInitializationMode",
                lib.fmi2EnterInitializationMode(c),
            )?;
            check(
                "fmi2ExitInitializationMode",
                lib.fmi2ExitInitializationMode(c),
            )?;
            check("fmi2DoStep", lib.fmi2DoStep(c, 0.0, 0.01, 0))?;
            let mut states = Vec::new();
            for _ in 0..3 {
                let mut s: sys::fmi2FMUstate = std::ptr::null_mut();
                check("fmi2GetFMUstate", lib.fmi2GetFMUstate(c, &mut s))?;
                let mut size = 0;
                check(
                    "fmi2SerializedFMUstateSize",
                    lib.fmi2SerializedFMUstateSize(c, s, &mut size),
                )?;
                let mut buf = vec![0u8; size];
                check(
                    "fmi2SerializeFMUstate",
                    lib.fmi2SerializeFMUstate(c, s, buf.as_mut_ptr().cast(), size),
                )?;
                let mut d: sys::fmi2FMUstate = std::ptr::null_mut();
                check(
                    "fmi2DeSerializeFMUstate",
                    lib.fmi2DeSerializeFMUstate(c, buf.as_ptr().cast(), size, &mut d),
                )?;
                check("fmi2SetFMUstate", lib.fmi2SetFMUstate(c, d))?;
                states.extend([s, d]);
            }
            if !keep_states {
                for mut s in states {
                    check("fmi2FreeFMUstate", lib.fmi2FreeFMUstate(c, &mut s))?;
                }
            }
            lib.fmi2FreeInstance(c);
        }
    }
    fmu::take_log();
    Ok(())
}
