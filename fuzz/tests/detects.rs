//! The fuzzer detects each invariant's violation: `fuzz/badfmu` is a correct FMU with
//! `mode` = 0 (the fuzzer must find nothing) and breaks one invariant per other mode (the
//! fuzzer must report that invariant, with a seed that replays it).

mod common;

use aem_fuzz::{fmu::Unpacked, fuzz, run_one, Finding};

/// The first finding of up to `cases` cases of BadFmu with `mode` pinned.
fn first_finding(mode: u32, cases: u64) -> Finding {
    let mut opts = common::options(common::bad_fmu(), 1, 1, &[]);
    opts.pins = vec![format!("mode={mode}")];
    for seed in 1..=cases {
        opts.seed = seed;
        let s = fuzz(&opts).unwrap();
        if let Some(f) = s.findings.into_iter().next() {
            return f;
        }
    }
    panic!("mode {mode}: no finding in {cases} cases");
}

fn assert_found(mode: u32, invariant: &str, detail_has: &str) -> Finding {
    let f = first_finding(mode, 30);
    assert_eq!(f.invariant, invariant, "mode {mode}:\n{f}");
    assert!(
        f.detail.contains(detail_has),
        "mode {mode}: detail lacks {detail_has:?}:\n{f}"
    );
    assert!(f.trace.iter().any(|l| l.contains("fmi2Instantiate")), "{f}");
    f
}

#[test]
fn a_correct_fmu_gives_no_finding() {
    let mut opts = common::options(common::bad_fmu(), 1000, 60, &["mode=0"]);
    opts.max_calls = 200;
    let s = fuzz(&opts).unwrap();
    assert!(
        s.findings.is_empty(),
        "{}",
        s.findings.iter().map(|f| f.to_string()).collect::<String>()
    );
    assert_eq!(s.cases, 60);
    assert!(s.calls > 60 * 15, "{} calls", s.calls);
}

#[test]
fn output_on_stdout_is_found() {
    assert_found(1, "nothing on stdout or stderr", "hello from the FMU");
}

#[test]
fn nan_output_after_ok_is_found() {
    let f = assert_found(2, "OK implies finite outputs", "x (vr 4) = NaN");
    assert!(
        f.trace
            .iter()
            .any(|l| l.contains("fmi2DoStep") && l.ends_with("-> OK")),
        "{f}"
    );
}

#[test]
fn a_hang_is_killed_by_the_watchdog() {
    let f = assert_found(3, "no call over 2 s (watchdog: killed)", "fmi2DoStep(");
    assert!(
        f.trace
            .last()
            .unwrap()
            .ends_with("(killed by the watchdog)"),
        "{f}"
    );
}

#[test]
fn a_crash_is_found() {
    let f = assert_found(4, "no crash", "killed by signal 6 during fmi2DoStep(");
    assert!(f.trace.last().unwrap().contains("fmi2DoStep("), "{f}");
}

#[test]
fn an_error_without_a_log_line_is_found() {
    assert_found(5, "every error has a log line", "fmi2DoStep(");
}

#[test]
fn an_inexact_restore_is_found() {
    assert_found(6, "restore is bit-exact", "x (0x");
}

#[test]
fn an_illegal_call_that_is_accepted_is_found() {
    assert_found(
        7,
        "status the state machine allows",
        "-> OK, expected Error (instance in Instantiated",
    );
}

#[test]
fn a_refused_set_that_changes_a_value_is_found() {
    assert_found(8, "a refused set changes nothing", "vr 3 u");
}

#[test]
fn a_case_replays_identically_from_its_seed() {
    let fmu = common::bad_fmu();
    let opts = common::options(fmu.clone(), 0, 1, &["mode=2"]);
    let unpacked = Unpacked::extract(&fmu).unwrap();
    let f = first_finding(2, 30);
    let a = run_one(&opts, &unpacked.dir, "BadFmu", f.seed).unwrap();
    let b = run_one(&opts, &unpacked.dir, "BadFmu", f.seed).unwrap();
    assert_eq!(a.trace, f.trace);
    assert_eq!(a.trace, b.trace);
    assert_eq!(b.finding.unwrap().detail, f.detail);
}
