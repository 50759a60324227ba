//! The build id of the FMU binaries: a SHA-256 over the workspace files that go into them.
//!
//! One function, [`source_build_id`], used three times: by aem-fmu's build script (the id
//! compiled into every FMU binary, `crate::BUILD_ID`), by `cargo xtask fmu` (the id written
//! into the packaged `modelDescription.xml`) and by the tests (the id of the source tree a
//! packaged FMU must have been built from). This file is included by `fmu/build.rs` too, so it
//! uses only `std` and `sha2`.

use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// The workspace's lock file and manifest, hashed as they are.
pub const SOURCE_FILES: &[&str] = &["Cargo.toml", "Cargo.lock"];

/// The workspace crates (folders relative to the workspace root) an FMU binary is built from:
/// aem-fmu, every FMU crate and every workspace crate they depend on. Of each: `Cargo.toml`,
/// `build.rs`, and every file under `src/` and `data/` (tracked or not; names starting with
/// `.` and ending in `~` are left out), but not its tests, examples or checked-in
/// `modelDescription.xml`.
pub const SOURCE_CRATES: &[&str] = &[
    "solver",
    "model",
    "thermal",
    "power",
    "fmu",
    "fmu/testmodel",
    "fmu/chipsat-thermal",
    "fmu/chipsat-power",
    "fmu/chipsat-entry",
];

/// The folders of a crate whose every file is hashed.
pub const SOURCE_FOLDERS: &[&str] = &["src", "data"];

/// The files of a crate hashed if present.
pub const CRATE_FILES: &[&str] = &["Cargo.toml", "build.rs"];

/// The files [`source_build_id`] hashes, relative to `root` (with `/`), sorted.
pub fn source_files(root: &Path) -> std::io::Result<Vec<String>> {
    fn walk(root: &Path, rel: &str, out: &mut Vec<String>) -> std::io::Result<()> {
        for e in std::fs::read_dir(root.join(rel))? {
            let e = e?;
            let name = e.file_name();
            let Some(name) = name.to_str() else {
                return Err(std::io::Error::other(format!(
                    "{}: a file name that is not UTF-8",
                    e.path().display()
                )));
            };
            if name.starts_with('.') || name.ends_with('~') {
                continue;
            }
            let child = format!("{rel}/{name}");
            if e.file_type()?.is_dir() {
                walk(root, &child, out)?;
            } else {
                out.push(child);
            }
        }
        Ok(())
    }
    let mut files: Vec<String> = SOURCE_FILES.iter().map(|f| f.to_string()).collect();
    for c in SOURCE_CRATES {
        if !root.join(c).join("Cargo.toml").is_file() {
            return Err(std::io::Error::other(format!(
                "{}: no Cargo.toml (is {} the AEM workspace?)",
                root.join(c).display(),
                root.display()
            )));
        }
        for f in CRATE_FILES {
            if root.join(c).join(f).is_file() {
                files.push(format!("{c}/{f}"));
            }
        }
        for d in SOURCE_FOLDERS {
            if root.join(c).join(d).is_dir() {
                walk(root, &format!("{c}/{d}"), &mut files)?;
            }
        }
    }
    files.sort();
    files.dedup();
    Ok(files)
}

/// The paths a build of the FMU binaries depends on (for the build script's
/// `rerun-if-changed`): the files of [`SOURCE_FILES`] and [`CRATE_FILES`] and the folders of
/// [`SOURCE_FOLDERS`] that exist.
pub fn source_paths(root: &Path) -> Vec<PathBuf> {
    let mut paths: Vec<PathBuf> = SOURCE_FILES.iter().map(|f| root.join(f)).collect();
    for c in SOURCE_CRATES {
        for f in CRATE_FILES.iter().chain(SOURCE_FOLDERS) {
            paths.push(root.join(c).join(f));
        }
    }
    paths.retain(|p| p.exists());
    paths
}

/// The build id of the source tree at `root` (the workspace root): 64 lowercase hex digits,
/// the SHA-256 over the relative path, length and bytes of each of [`source_files`] in order.
/// The same files give the same id wherever the tree lies; any change of a byte, a file
/// added, removed or renamed, gives another.
pub fn source_build_id(root: &Path) -> std::io::Result<String> {
    let mut h = Sha256::new();
    for rel in source_files(root)? {
        let bytes = std::fs::read(root.join(&rel))
            .map_err(|e| std::io::Error::new(e.kind(), format!("{rel}: {e}")))?;
        h.update(rel.as_bytes());
        h.update([0]);
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(&bytes);
    }
    Ok(h.finalize().iter().map(|b| format!("{b:02x}")).collect())
}
