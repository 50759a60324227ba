//! The packager is reproducible: the same inputs give the same bytes, whenever they are
//! packaged (no file times from the clock), and the dated description carries its
//! generationDateAndTime.

use aem_fmu::{generation_date_and_time, package_fmu};

#[test]
fn packaging_twice_gives_the_same_bytes() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("package-repro");
    std::fs::create_dir_all(&dir).unwrap();
    let so = dir.join("lib.so");
    std::fs::write(&so, b"\x7fELF not really a library").unwrap();
    let date = generation_date_and_time(1_765_000_000).unwrap();
    assert_eq!(date, "2025-12-06T05:46:40Z");
    let xml = format!("<fmiModelDescription generationDateAndTime=\"{date}\"/>");
    let (a, b) = (dir.join("a.fmu"), dir.join("b.fmu"));
    package_fmu(&xml, &so, "X", "<html/>", &a).unwrap();
    std::thread::sleep(std::time::Duration::from_millis(2100));
    package_fmu(&xml, &so, "X", "<html/>", &b).unwrap();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    assert!(generation_date_and_time(i64::MAX).is_err());
}
