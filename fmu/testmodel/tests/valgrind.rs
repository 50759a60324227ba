//! No FMU state leaks: a C master (tests/valgrind/states_left_live.c) loads the packaged
//! AemDahlquist, and 100 times instantiates it, takes 10 FMU states and frees only the
//! instance; under valgrind, nothing is definitely or indirectly lost. Skipped with a message
//! when valgrind or a C compiler is missing, or the FMU is not packaged (`cargo xtask fmu`).

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;

fn runs(tool: &str) -> bool {
    Command::new(tool)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// `<entry>` of the zip archive `fmu`, written into `dir`.
fn extract(fmu: &Path, entry: &str, dir: &Path) -> PathBuf {
    let mut zip = zip::ZipArchive::new(std::fs::File::open(fmu).unwrap()).unwrap();
    let mut bytes = Vec::new();
    zip.by_name(entry)
        .unwrap_or_else(|e| panic!("{}: {entry}: {e}", fmu.display()))
        .read_to_end(&mut bytes)
        .unwrap();
    let out = dir.join(Path::new(entry).file_name().unwrap());
    std::fs::write(&out, bytes).unwrap();
    out
}

/// "definitely lost: 1,234 bytes in 5 blocks" -> 1234 (0 when valgrind says "no leaks").
fn lost(report: &str, kind: &str) -> u64 {
    if report.contains("All heap blocks were freed -- no leaks are possible") {
        return 0;
    }
    let line = report
        .lines()
        .find(|l| l.contains(&format!("{kind} lost:")))
        .unwrap_or_else(|| panic!("no '{kind} lost' in the valgrind report:\n{report}"));
    let n = line.split(&format!("{kind} lost:")).nth(1).unwrap();
    let n = n.split("bytes").next().unwrap().trim().replace(',', "");
    n.parse()
        .unwrap_or_else(|e| panic!("{line}: {e}\n{report}"))
}

#[test]
fn states_left_live_are_freed_with_the_instance() {
    for tool in ["valgrind", "cc"] {
        if !runs(tool) {
            eprintln!("SKIPPED: {tool} is not installed (apt-get install valgrind gcc)");
            return;
        }
    }
    let fmu = aem_fmu_testkit::packaged_fmu("AemDahlquist");
    if !fmu.is_file() {
        return aem_fmu_testkit::skip(&format!(
            "{} is missing (run `cargo xtask fmu`)",
            fmu.display()
        ));
    }
    aem_fmu_testkit::assert_fresh(&fmu);
    let dir = std::env::temp_dir().join(format!("aem-valgrind-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let so = extract(&fmu, "binaries/linux64/AemDahlquist.so", &dir);
    let exe = dir.join("states_left_live");
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/valgrind/states_left_live.c");
    let cc = Command::new("cc")
        .args(["-O0", "-g", "-o"])
        .arg(&exe)
        .arg(&src)
        .arg("-ldl")
        .output()
        .unwrap();
    assert!(
        cc.status.success(),
        "cc: {}",
        String::from_utf8_lossy(&cc.stderr)
    );
    let guid = aem_fmu::guid(&aem_testmodel::INFO);
    let out = Command::new("valgrind")
        .args(["--leak-check=full", "--show-leak-kinds=definite,indirect"])
        .arg(&exe)
        .arg(&so)
        .arg(&guid)
        .output()
        .unwrap();
    let report = String::from_utf8_lossy(&out.stderr).into_owned();
    std::fs::remove_dir_all(&dir).ok();
    assert!(out.status.success(), "the C master failed:\n{report}");
    assert_eq!(lost(&report, "definitely"), 0, "{report}");
    assert_eq!(lost(&report, "indirectly"), 0, "{report}");
}
