//! The atmosphere table reader opens only regular files of at most 64 MiB (issue #14, item 7):
//! a FIFO used to block fmi2ExitInitializationMode forever and /dev/zero was read whole (about
//! 1 GB before the allocation failed). Each refusal names the file and the rule.

use std::path::{Path, PathBuf};

use aem_model::Atmosphere;

/// A fresh, empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("aem-atm-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn refusal(path: &Path) -> String {
    Atmosphere::from_csv_file(path).unwrap_err().to_string()
}

#[test]
fn a_fifo_is_refused_without_opening_it() {
    let dir = scratch("fifo");
    let fifo = dir.join("table.csv");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    // Opening a FIFO without a writer blocks: reaching the assertion shows it was not opened.
    assert_eq!(
        refusal(&fifo),
        format!("{}: is not a regular file (a FIFO)", fifo.display())
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn dev_zero_and_a_directory_are_refused() {
    assert_eq!(
        refusal(Path::new("/dev/zero")),
        "/dev/zero: is not a regular file (a character device)"
    );
    let dir = scratch("dir");
    assert_eq!(
        refusal(&dir),
        format!("{}: is not a regular file (a directory)", dir.display())
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_file_over_64_mib_is_refused_and_one_at_the_limit_is_read() {
    let dir = scratch("size");
    let big = dir.join("big.csv");
    // Sparse: no 65 MiB written to the disk.
    std::fs::File::create(&big)
        .unwrap()
        .set_len(65 << 20)
        .unwrap();
    assert_eq!(
        refusal(&big),
        format!("{}: is 68.2 MB, more than the 64 MiB limit", big.display())
    );
    // At the limit the size rule passes: the refusal is the parser's (NUL bytes), not the size.
    std::fs::File::create(&big)
        .unwrap()
        .set_len(64 << 20)
        .unwrap();
    let at_limit = refusal(&big);
    assert!(!at_limit.contains("limit"), "{at_limit}");
    std::fs::remove_dir_all(&dir).unwrap();
}
