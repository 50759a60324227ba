//! Where `aem` finds its data (the FMU folder, the example system files, the benchmark set),
//! with no path compiled in: everything is found from the command line, the environment or the
//! executable's own place (`std::env::current_exe`).
//!
//! Two layouts are recognised around the executable:
//!
//! - a distribution (`cargo xtask dist DIR`): `DIR/bin/aem` beside `DIR/share/aem/`, which
//!   holds `fmu/*.fmu`, `examples/` and `benchmarks/`;
//! - the source tree, for developers (`cargo run`, the tests): the executable inside a cargo
//!   target folder (`<target>/release/aem`, a test in `<target>/release/deps/`), the FMUs in
//!   `<target>/fmu` (`cargo xtask fmu`), `examples/` and `tests/benchmarks/` in the workspace
//!   that holds `<target>` (or, for a `CARGO_TARGET_DIR` elsewhere, the checkout around the
//!   working directory).
//!
//! The FMU folder is, in this order: `--fmu-dir`, `$AEM_FMU_DIR`, the distribution's
//! `share/aem/fmu`, the source tree's `<target>/fmu`. The default system files and the
//! benchmark set: the distribution's, then the source tree's (a flag names any other).

use std::path::{Component, Path, PathBuf};
use std::sync::OnceLock;

mod fmu_dir;

pub use fmu_dir::{fmu_dir, set_fmu_dir_flag, FmuDir, Origin};

/// Where something `aem` needs was not found, and what to do.
#[derive(Debug, Clone, thiserror::Error)]
pub enum LocateError {
    /// `--fmu-dir` or `AEM_FMU_DIR` (`name`) names something that is not a folder.
    #[error("{name} {}: not a folder (it should hold the .fmu files)", path.display())]
    NotAFolder { name: String, path: PathBuf },
    #[error(
        "no FMU folder found; looked at:\n  {}\nPass --fmu-dir DIR or set AEM_FMU_DIR=DIR (a folder of .fmu files), \
         install a distribution (`cargo xtask dist DIR`, then run DIR/bin/aem), \
         or, in the source tree, run `cargo xtask fmu`",
        looked.join("\n  ")
    )]
    NoFmuFolder { looked: Vec<String> },
    /// FMUs or data files that are not where they should be (the message says where).
    #[error("{0}")]
    Missing(String),
    /// `cargo xtask fmu` could not build the missing FMUs.
    #[error("{0}")]
    Build(String),
}

/// The distribution's data folder, relative to the folder above `bin/`.
pub const SHARE: &str = "share/aem";

/// What surrounds the executable.
#[derive(Debug, Clone)]
pub enum Layout {
    /// `<prefix>/bin/aem` with `<prefix>/share/aem/`.
    Distribution { exe: PathBuf, share: PathBuf },
    /// The executable inside a cargo target folder; the workspace root: the folder holding
    /// the target folder if it is the checkout, else (a `CARGO_TARGET_DIR` elsewhere) the
    /// checkout that holds the working directory, if any.
    SourceTree {
        exe: PathBuf,
        target: PathBuf,
        root: Option<PathBuf>,
    },
    /// Neither.
    Unknown { exe: Option<PathBuf> },
}

impl Layout {
    /// The layout around the running executable (computed once).
    pub fn current() -> &'static Layout {
        static LAYOUT: OnceLock<Layout> = OnceLock::new();
        LAYOUT.get_or_init(|| {
            let cwd = std::env::current_dir().ok();
            match std::env::current_exe().and_then(|e| e.canonicalize()) {
                Ok(exe) => Layout::around(&exe, cwd.as_deref()),
                Err(_) => Layout::Unknown { exe: None },
            }
        })
    }

    /// The layout around an executable at `exe` (an absolute path), run in `cwd`.
    pub fn around(exe: &Path, cwd: Option<&Path>) -> Layout {
        let exe = exe.to_path_buf();
        let share = distribution_share(&exe);
        if share.is_dir() {
            return Layout::Distribution { exe, share };
        }
        // <target>/release/aem, <target>/release/deps/test-…, <target>/<triple>/release/deps/….
        let target = exe
            .ancestors()
            .skip(1)
            .take(4)
            .find(|a| a.join("CACHEDIR.TAG").is_file())
            .map(Path::to_path_buf);
        match target {
            Some(target) => {
                let checkout = |r: &&Path| {
                    r.join("Cargo.toml").is_file()
                        && r.join("examples").is_dir()
                        && r.join("tests/benchmarks").is_dir()
                };
                let root = target
                    .parent()
                    .filter(checkout)
                    .or_else(|| cwd.and_then(|c| c.ancestors().find(checkout)))
                    .map(Path::to_path_buf);
                Layout::SourceTree { exe, target, root }
            }
            None => Layout::Unknown { exe: Some(exe) },
        }
    }

    /// The folder that `examples/` (and, in a distribution, `benchmarks/`) are relative to.
    fn data_root(&self) -> Option<&Path> {
        match self {
            Layout::Distribution { share, .. } => Some(share),
            Layout::SourceTree { root, .. } => root.as_deref(),
            Layout::Unknown { .. } => None,
        }
    }

    fn exe(&self) -> Option<&Path> {
        match self {
            Layout::Distribution { exe, .. } | Layout::SourceTree { exe, .. } => Some(exe),
            Layout::Unknown { exe } => exe.as_deref(),
        }
    }
}

/// `<exe>/../../share/aem`: the data folder of a distribution holding `exe` in its `bin/`.
pub(crate) fn distribution_share(exe: &Path) -> PathBuf {
    exe.parent()
        .and_then(Path::parent)
        .unwrap_or(Path::new("/"))
        .join(SHARE)
}

/// A data file or folder shipped with `aem`, by its path relative to the distribution's
/// `share/aem/` and, if it differs, to the source tree's root.
fn data(what: &str, in_share: &str, in_source: &str, flag: &str) -> Result<PathBuf, LocateError> {
    let layout = Layout::current();
    let (path, origin) = match layout {
        Layout::Distribution { share, .. } => (
            share.join(in_share),
            "from the distribution next to the executable",
        ),
        Layout::SourceTree {
            root: Some(root), ..
        } => (root.join(in_source), "from the source tree"),
        _ => {
            let place = layout.exe().map_or_else(
                || format!("<executable>/../../{SHARE}/{in_share}"),
                |e| distribution_share(e).join(in_share).display().to_string(),
            );
            return Err(LocateError::Missing(format!(
                "{what} not found: no distribution next to the executable ({place}) and no source tree around it; pass {flag}"
            )));
        }
    };
    if !path.exists() {
        return Err(LocateError::Missing(format!(
            "{what} not found: {} ({origin}) does not exist; pass {flag}",
            path.display()
        )));
    }
    eprintln!("aem: {what} {origin}: {}", path.display());
    Ok(path)
}

/// A default system file, `examples/<name>` of the distribution or of the source tree.
pub fn example(name: &str) -> Result<PathBuf, LocateError> {
    let rel = format!("examples/{name}");
    data(
        &format!("the default system file {rel}"),
        &rel,
        &rel,
        "--system FILE",
    )
}

/// The benchmark set: the distribution's `benchmarks/`, or the source tree's
/// `tests/benchmarks/`.
pub fn benchmarks() -> Result<PathBuf, LocateError> {
    data(
        "the benchmark set",
        "benchmarks",
        "tests/benchmarks",
        "--benchmarks DIR",
    )
}

/// A path as written into result files: relative to the distribution's `share/aem/` or the
/// source tree's root when it lies there (`examples/venus_mission.toml`), else as given.
pub fn shown(path: &Path) -> String {
    Layout::current()
        .data_root()
        .and_then(|root| path.strip_prefix(root).ok())
        .unwrap_or(path)
        .display()
        .to_string()
}

/// Whether a relative path, taken from a folder `depth` levels below some root, stays inside
/// that root (lexically: `..` climbs, symbolic links are not followed).
pub fn stays_inside(path: &Path, depth: usize) -> bool {
    let mut d = depth as isize;
    for c in path.components() {
        match c {
            Component::Normal(_) => d += 1,
            Component::CurDir => {}
            Component::ParentDir => {
                d -= 1;
                if d < 0 {
                    return false;
                }
            }
            Component::RootDir | Component::Prefix(_) => return false,
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("aem-locate-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn layouts_are_recognised_from_the_executable() {
        let d = tmp("layouts");
        std::fs::create_dir_all(d.join("dist/bin")).unwrap();
        std::fs::create_dir_all(d.join("dist/share/aem/fmu")).unwrap();
        assert!(matches!(
            Layout::around(&d.join("dist/bin/aem"), None),
            Layout::Distribution { share, .. } if share == d.join("dist/share/aem")
        ));
        std::fs::create_dir_all(d.join("ws/target/release/deps")).unwrap();
        std::fs::create_dir_all(d.join("ws/examples")).unwrap();
        std::fs::create_dir_all(d.join("ws/tests/benchmarks")).unwrap();
        std::fs::write(d.join("ws/target/CACHEDIR.TAG"), "").unwrap();
        std::fs::write(d.join("ws/Cargo.toml"), "").unwrap();
        for exe in ["ws/target/release/aem", "ws/target/release/deps/cli-0123"] {
            assert!(matches!(
                Layout::around(&d.join(exe), None),
                Layout::SourceTree { target, root: Some(root), .. }
                    if target == d.join("ws/target") && root == d.join("ws")
            ));
        }
        // A CARGO_TARGET_DIR elsewhere: the checkout is the one around the working directory.
        std::fs::create_dir_all(d.join("tgt/release")).unwrap();
        std::fs::write(d.join("tgt/CACHEDIR.TAG"), "").unwrap();
        let exe = d.join("tgt/release/aem");
        assert!(matches!(
            Layout::around(&exe, Some(&d.join("ws/examples"))),
            Layout::SourceTree { target, root: Some(root), .. }
                if target == d.join("tgt") && root == d.join("ws")
        ));
        assert!(matches!(
            Layout::around(&exe, Some(&d)),
            Layout::SourceTree { root: None, .. }
        ));
        assert!(matches!(
            Layout::around(&d.join("elsewhere/aem"), Some(&d.join("ws"))),
            Layout::Unknown { .. }
        ));
    }

    #[test]
    fn the_flag_beats_the_variable_beats_the_layout() {
        let d = tmp("order");
        let (flag, env) = (d.join("flag"), d.join("env"));
        std::fs::create_dir_all(&flag).unwrap();
        std::fs::create_dir_all(&env).unwrap();
        std::fs::create_dir_all(d.join("share/aem/fmu")).unwrap();
        let layout = Layout::Distribution {
            exe: d.join("bin/aem"),
            share: d.join("share/aem"),
        };
        let f = FmuDir::find_in(Some(&flag), Some(env.clone().into()), &layout).unwrap();
        assert_eq!((f.path, f.origin), (flag, Origin::Flag));
        let f = FmuDir::find_in(None, Some(env.clone().into()), &layout).unwrap();
        assert_eq!((f.path, f.origin), (env, Origin::Env));
        let f = FmuDir::find_in(None, Some("".into()), &layout).unwrap();
        assert_eq!(
            (f.path, f.origin),
            (d.join("share/aem/fmu"), Origin::Distribution)
        );
        let e = FmuDir::find_in(None, Some(d.join("nowhere").into()), &layout)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("AEM_FMU_DIR ") && e.contains("not a folder"),
            "{e}"
        );
        let e = FmuDir::find_in(
            None,
            None,
            &Layout::Unknown {
                exe: Some(d.join("x/bin/aem")),
            },
        )
        .unwrap_err()
        .to_string();
        for place in [
            "--fmu-dir",
            "AEM_FMU_DIR",
            &d.join("x/share/aem/fmu").display().to_string(),
            "cargo xtask dist",
        ] {
            assert!(e.contains(place), "{place}: {e}");
        }
    }

    #[test]
    fn missing_fmus_name_the_folder_and_its_origin() {
        let d = FmuDir {
            path: tmp("ensure"),
            origin: Origin::Env,
            workspace: None,
        };
        std::fs::write(d.path.join("A.fmu"), "").unwrap();
        assert!(d.ensure(&["A".into()]).is_ok());
        let e = d.ensure(&["A".into(), "B".into()]).unwrap_err().to_string();
        assert!(
            e.starts_with("B.fmu not found in ") && e.contains("from AEM_FMU_DIR"),
            "{e}"
        );
    }

    #[test]
    fn relative_paths_that_leave_their_root_are_told() {
        assert!(stays_inside(Path::new("venus_mission.toml"), 1));
        assert!(stays_inside(Path::new("../shared/system.toml"), 1));
        assert!(!stays_inside(Path::new("../../examples/x.toml"), 1));
        assert!(!stays_inside(Path::new("../../../examples/x.toml"), 1));
        assert!(!stays_inside(Path::new("/abs/x.toml"), 1));
    }
}
