//! The FMU folder: `--fmu-dir`, `$AEM_FMU_DIR`, the distribution's, the source tree's.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use super::{distribution_share, Layout, LocateError, SHARE};

/// Why an FMU folder was chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    Flag,
    Env,
    Distribution,
    SourceTree,
}

impl Origin {
    /// "from --fmu-dir" and so on.
    pub fn describe(self) -> &'static str {
        match self {
            Origin::Flag => "from --fmu-dir",
            Origin::Env => "from AEM_FMU_DIR",
            Origin::Distribution => "from the distribution next to the executable",
            Origin::SourceTree => "from the source tree's target folder (cargo xtask fmu)",
        }
    }

    /// What to do when FMUs are missing from a folder of this origin.
    pub fn fix(self) -> &'static str {
        match self {
            Origin::Flag => "pass --fmu-dir a folder that holds them",
            Origin::Env => "set AEM_FMU_DIR to a folder that holds them, or unset it",
            Origin::Distribution => {
                "make the distribution again (`cargo xtask dist DIR`), or pass --fmu-dir DIR"
            }
            Origin::SourceTree => "build them with `cargo xtask fmu`, or pass --fmu-dir DIR",
        }
    }
}

/// The chosen FMU folder.
#[derive(Debug, Clone)]
pub struct FmuDir {
    pub path: PathBuf,
    pub origin: Origin,
    /// The workspace that can build missing FMUs (`cargo xtask fmu`), for the source tree.
    pub workspace: Option<PathBuf>,
}

impl FmuDir {
    /// The FMU folder: `flag` (`--fmu-dir`), else `$AEM_FMU_DIR`, else the distribution's,
    /// else the source tree's. A relative flag or variable is relative to the working
    /// directory. A folder named by the flag or the variable must exist; an error names every
    /// place looked at when none is found.
    pub fn find(flag: Option<&Path>) -> Result<FmuDir, LocateError> {
        Self::find_in(flag, std::env::var_os("AEM_FMU_DIR"), Layout::current())
    }

    pub(super) fn find_in(
        flag: Option<&Path>,
        env: Option<std::ffi::OsString>,
        layout: &Layout,
    ) -> Result<FmuDir, LocateError> {
        let given = |p: &Path, origin: Origin, name: &str| {
            let path = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
            if path.is_dir() {
                Ok(FmuDir {
                    path,
                    origin,
                    workspace: None,
                })
            } else {
                Err(LocateError::NotAFolder {
                    name: name.to_string(),
                    path: p.to_path_buf(),
                })
            }
        };
        if let Some(p) = flag {
            return given(p, Origin::Flag, "--fmu-dir");
        }
        if let Some(p) = env.filter(|p| !p.is_empty()) {
            return given(Path::new(&p), Origin::Env, "AEM_FMU_DIR");
        }
        let mut looked = vec![
            "--fmu-dir: not given".to_string(),
            "AEM_FMU_DIR: not set".to_string(),
        ];
        match layout {
            Layout::Distribution { share, .. } if share.join("fmu").is_dir() => {
                return Ok(FmuDir {
                    path: share.join("fmu"),
                    origin: Origin::Distribution,
                    workspace: None,
                })
            }
            Layout::SourceTree { target, root, .. }
                if target.join("fmu").is_dir() || root.is_some() =>
            {
                return Ok(FmuDir {
                    path: target.join("fmu"),
                    origin: Origin::SourceTree,
                    workspace: root.clone(),
                })
            }
            Layout::Distribution { share, .. } => {
                looked.push(format!("{}: missing", share.join("fmu").display()))
            }
            Layout::SourceTree { target, .. } => {
                looked.push(format!("{}: not built", target.join("fmu").display()))
            }
            Layout::Unknown { exe } => {
                let share = exe.as_deref().map_or_else(
                    || format!("<executable>/../../{SHARE}/fmu"),
                    |e| distribution_share(e).join("fmu").display().to_string(),
                );
                looked.push(format!("{share}: no distribution next to the executable"));
                looked.push("no cargo target folder above the executable".into());
            }
        }
        Err(LocateError::NoFmuFolder { looked })
    }

    /// "FMUs from AEM_FMU_DIR: /some/where".
    pub fn describe(&self) -> String {
        format!("FMUs {}: {}", self.origin.describe(), self.path.display())
    }

    /// Checks that `<id>.fmu` is here for every model identifier; builds missing ones with
    /// `cargo xtask fmu` in the source tree, and otherwise names the folder and its origin.
    pub fn ensure(&self, ids: &[String]) -> Result<(), LocateError> {
        let missing = |d: &FmuDir| -> Vec<String> {
            ids.iter()
                .filter(|id| !d.path.join(format!("{id}.fmu")).is_file())
                .cloned()
                .collect()
        };
        let absent = missing(self);
        if absent.is_empty() {
            return Ok(());
        }
        let Some(root) = &self.workspace else {
            return Err(LocateError::Missing(format!(
                "{} not found in {} (the FMU folder {}): {}",
                absent
                    .iter()
                    .map(|id| format!("{id}.fmu"))
                    .collect::<Vec<_>>()
                    .join(", "),
                self.path.display(),
                self.origin.describe(),
                self.origin.fix()
            )));
        };
        eprintln!(
            "building the FMUs ({} missing): cargo xtask fmu",
            absent.join(", ")
        );
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let status = std::process::Command::new(cargo)
            .current_dir(root)
            .args(["xtask", "fmu"])
            .status()
            .map_err(|e| LocateError::Build(format!("cannot run cargo xtask fmu: {e}")))?;
        if !status.success() {
            return Err(LocateError::Build("cargo xtask fmu failed".into()));
        }
        match missing(self).first() {
            Some(id) => Err(LocateError::Missing(format!(
                "{} is still missing after cargo xtask fmu",
                self.path.join(format!("{id}.fmu")).display()
            ))),
            None => Ok(()),
        }
    }
}

static FMU_DIR_FLAG: OnceLock<PathBuf> = OnceLock::new();
static FMU_DIR: OnceLock<FmuDir> = OnceLock::new();

/// Records `--fmu-dir` for [`fmu_dir`] (the command line does, before anything runs).
pub fn set_fmu_dir_flag(dir: PathBuf) {
    let _ = FMU_DIR_FLAG.set(dir);
}

/// The process's FMU folder ([`FmuDir::find`] with the recorded `--fmu-dir`), found on first
/// use, which prints to stderr which folder it is and why.
pub fn fmu_dir() -> Result<&'static FmuDir, LocateError> {
    if let Some(d) = FMU_DIR.get() {
        return Ok(d);
    }
    let found = FmuDir::find(FMU_DIR_FLAG.get().map(PathBuf::as_path))?;
    Ok(FMU_DIR.get_or_init(|| {
        eprintln!("aem: {}", found.describe());
        found
    }))
}
