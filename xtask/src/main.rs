//! `cargo xtask fmu`: build every FMU crate in release mode and package
//! `target/fmu/<ModelIdentifier>.fmu`; also rewrite each FMU crate's
//! checked-in `modelDescription.xml`. The packaged description carries the build id of the
//! sources (`aem_fmu::build_id`), which its binary names too (aem-fmu's build script compiles
//! it in): the tests tell a stale FMU by it.
//!
//! `cargo xtask dist DIR`: a relocatable distribution in DIR: `bin/aem` and
//! `share/aem/{fmu,examples,benchmarks}` (see `aem::locate`, which finds them
//! from the executable's place).

use aem_fmu::{Model, ModelInfo};
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// One FMU crate: its cargo package, the checked-in `modelDescription.xml` files
/// it (re)writes (relative to the workspace root) and its model type.
struct FmuCrate {
    package: &'static str,
    xml_paths: &'static [&'static str],
    info: &'static ModelInfo,
    xml: fn() -> String,
    packaged_xml: fn(Option<&str>, Option<&str>) -> String,
    /// Shipped in a distribution (not a test model).
    dist: bool,
}

macro_rules! fmu_crate {
    ($package:literal, $xml_paths:expr, $model:ty) => {
        fmu_crate!($package, $xml_paths, $model, true)
    };
    ($package:literal, $xml_paths:expr, $model:ty, $dist:literal) => {
        FmuCrate {
            package: $package,
            xml_paths: $xml_paths,
            info: <$model as Model>::info(),
            xml: aem_fmu::model_description_xml::<$model>,
            packaged_xml: aem_fmu::model_description_xml_packaged::<$model>,
            dist: $dist,
        }
    };
}

/// THE list of FMU crates. Adding an FMU = one line here (plus the
/// dependency in xtask/Cargo.toml).
fn fmu_crates() -> Vec<FmuCrate> {
    vec![
        fmu_crate!(
            "aem-testmodel",
            &["fmu/testmodel/modelDescription.xml"],
            aem_testmodel::Dahlquist,
            false
        ),
        fmu_crate!(
            "aem-chipsat-entry",
            // The top-level description stays ChipSatEntry's.
            &[
                "fmu/chipsat-entry/modelDescription.xml",
                "modelDescription.xml"
            ],
            aem_chipsat_entry::Entry
        ),
        fmu_crate!(
            "aem-chipsat-thermal",
            &["fmu/chipsat-thermal/modelDescription.xml"],
            aem_chipsat_thermal::ChipSatThermal
        ),
        fmu_crate!(
            "aem-chipsat-power",
            &["fmu/chipsat-power/modelDescription.xml"],
            aem_chipsat_power::ChipSatPower
        ),
    ]
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace root")
        .to_path_buf()
}

fn cargo() -> String {
    std::env::var("CARGO").unwrap_or_else(|_| "cargo".into())
}

fn target_dir(root: &Path) -> Result<PathBuf, String> {
    let out = Command::new(cargo())
        .current_dir(root)
        .args(["metadata", "--format-version", "1", "--no-deps"])
        .output()
        .map_err(|e| format!("cannot run cargo metadata: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "cargo metadata failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    let v: serde_json::Value =
        serde_json::from_slice(&out.stdout).map_err(|e| format!("cargo metadata: {e}"))?;
    v["target_directory"]
        .as_str()
        .map(PathBuf::from)
        .ok_or_else(|| "cargo metadata has no target_directory".into())
}

/// `generationDateAndTime`: `SOURCE_DATE_EPOCH` (the reproducible-builds convention) if set,
/// else the commit time of `HEAD`, else the Unix epoch (a source tree without git).
fn generation_date(root: &Path) -> Result<String, String> {
    let seconds = match std::env::var("SOURCE_DATE_EPOCH") {
        Ok(v) => v
            .trim()
            .parse::<i64>()
            .map_err(|e| format!("SOURCE_DATE_EPOCH={v:?} is not a Unix time in seconds: {e}"))?,
        Err(_) => Command::new("git")
            .current_dir(root)
            .args(["log", "-1", "--format=%ct", "HEAD"])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .and_then(|o| {
                String::from_utf8_lossy(&o.stdout)
                    .trim()
                    .parse::<i64>()
                    .ok()
            })
            .unwrap_or(0),
    };
    aem_fmu::generation_date_and_time(seconds).map_err(|e| e.to_string())
}

/// Builds and packages one FMU from the sources whose build id is `build_id`.
fn build_fmu(root: &Path, target: &Path, c: &FmuCrate, build_id: &str) -> Result<PathBuf, String> {
    let id = c.info.model_identifier;
    let status = Command::new(cargo())
        .current_dir(root)
        .args(["build", "--release", "-p", c.package])
        .status()
        .map_err(|e| format!("cannot run cargo build: {e}"))?;
    if !status.success() {
        return Err(format!("cargo build --release -p {} failed", c.package));
    }
    let so = target
        .join("release")
        .join(format!("lib{}.so", c.package.replace('-', "_")));
    let bytes = std::fs::read(&so).map_err(|e| format!("{}: {e}", so.display()))?;
    if !bytes.windows(11).any(|w| w == b"fmi2DoStep\0") {
        return Err(format!(
            "{} does not export fmi2DoStep (was it built with aem-fmu/no-export?)",
            so.display()
        ));
    }
    // aem-fmu's build script compiled the build id of the sources into the binary; it must be
    // the one this packaging writes into the description.
    let ids = aem_fmu::package::binary_build_ids(&bytes);
    if ids != [build_id] {
        return Err(format!(
            "{} names the build ids {ids:?}, but the sources are {build_id} (were they edited during the build?)",
            so.display()
        ));
    }
    let xml = (c.xml)();
    for xml_path in c.xml_paths.iter().map(|p| root.join(p)) {
        if std::fs::read_to_string(&xml_path).ok().as_deref() != Some(xml.as_str()) {
            std::fs::write(&xml_path, &xml).map_err(|e| format!("{}: {e}", xml_path.display()))?;
            eprintln!("xtask: wrote {}", xml_path.display());
        }
    }
    // The packaged description carries the generation date and the build id: reproducible,
    // so that two builds of one source tree give the same bytes.
    let date = generation_date(root)?;
    let packaged = (c.packaged_xml)(Some(&date), Some(build_id));
    let out = target.join("fmu").join(format!("{id}.fmu"));
    aem_fmu::package_fmu(
        &packaged,
        &so,
        id,
        &aem_fmu::documentation_html(c.info),
        &out,
    )
    .map_err(|e| e.to_string())?;
    aem_fmu::package::check_fresh(&out, root).map_err(|e| e.to_string())?;
    Ok(out)
}

/// Builds and packages the FMUs named in `only` (every one if empty); their paths.
fn fmu(only: &[String]) -> Result<Vec<PathBuf>, String> {
    let root = workspace_root();
    let target = target_dir(&root)?;
    let crates = fmu_crates();
    for o in only {
        if !crates
            .iter()
            .any(|c| c.package == o || c.info.model_identifier == o)
        {
            return Err(format!("unknown FMU {o:?}"));
        }
    }
    let build_id = aem_fmu::package::source_build_id(&root)
        .map_err(|e| format!("the build id of {}: {e}", root.display()))?;
    eprintln!("xtask: sources {build_id}");
    let mut built = Vec::new();
    for c in &crates {
        if !only.is_empty()
            && !only
                .iter()
                .any(|o| o == c.package || o == c.info.model_identifier)
        {
            continue;
        }
        let out = build_fmu(&root, &target, c, &build_id)?;
        println!("{}", out.display());
        built.push(out);
    }
    Ok(built)
}

/// Copies every file under `from` into `to` (made anew), keeping the relative paths;
/// the number of files.
fn copy_tree(from: &Path, to: &Path) -> Result<usize, String> {
    let err = |p: &Path, e: std::io::Error| format!("{}: {e}", p.display());
    std::fs::create_dir_all(to).map_err(|e| err(to, e))?;
    let mut n = 0;
    for e in std::fs::read_dir(from).map_err(|e| err(from, e))? {
        let src = e.map_err(|e| err(from, e))?.path();
        let dst = to.join(src.file_name().unwrap());
        if src.is_dir() {
            n += copy_tree(&src, &dst)?;
        } else {
            std::fs::copy(&src, &dst).map_err(|e| err(&src, e))?;
            n += 1;
        }
    }
    Ok(n)
}

/// The files outside `examples` that its TOML files name by a relative path (an atmosphere
/// table, say), relative to `root`: every string value naming an existing file.
fn referenced_files(root: &Path, examples: &Path) -> Result<Vec<PathBuf>, String> {
    fn strings<'a>(v: &'a toml::Value, out: &mut Vec<&'a str>) {
        match v {
            toml::Value::String(s) => out.push(s),
            toml::Value::Array(a) => a.iter().for_each(|v| strings(v, out)),
            toml::Value::Table(t) => t.values().for_each(|v| strings(v, out)),
            _ => {}
        }
    }
    let err = |p: &Path, e: &dyn std::fmt::Display| format!("{}: {e}", p.display());
    let canon = |p: &Path| p.canonicalize().map_err(|e| err(p, &e));
    let (root, examples) = (canon(root)?, canon(examples)?);
    let mut found = Vec::new();
    for e in std::fs::read_dir(&examples).map_err(|e| err(&examples, &e))? {
        let file = e.map_err(|e| err(&examples, &e))?.path();
        if file.extension() != Some(std::ffi::OsStr::new("toml")) {
            continue;
        }
        let text = std::fs::read_to_string(&file).map_err(|e| err(&file, &e))?;
        let value: toml::Value = toml::from_str(&text).map_err(|e| err(&file, &e))?;
        let mut values = Vec::new();
        strings(&value, &mut values);
        for s in values {
            let named = examples.join(s);
            if s.is_empty() || Path::new(s).is_absolute() || !named.is_file() {
                continue;
            }
            let named = canon(&named)?;
            if named.starts_with(&examples) {
                continue;
            }
            let rel = named.strip_prefix(&root).map_err(|_| {
                format!(
                    "{} names {s}, outside the workspace: it cannot be shipped",
                    file.display()
                )
            })?;
            if !found.iter().any(|f| f == rel) {
                found.push(rel.to_path_buf());
            }
        }
    }
    Ok(found)
}

/// Copies a file to `to` through a temporary name, so that a running `to` is replaced.
fn replace_file(from: &Path, to: &Path) -> Result<(), String> {
    let tmp = to.with_extension("new");
    std::fs::copy(from, &tmp)
        .map_err(|e| format!("{} -> {}: {e}", from.display(), tmp.display()))?;
    std::fs::rename(&tmp, to).map_err(|e| format!("{}: {e}", to.display()))
}

/// `cargo xtask dist DIR`: the release `aem` and the shipped FMUs, built, then copied with
/// the examples (and the files they name, e.g. an atmosphere table, at the same relative
/// place) and the benchmark set into DIR/bin and DIR/share/aem (which it replaces).
fn dist(dir: &Path) -> Result<(), String> {
    let root = workspace_root();
    let dir = std::path::absolute(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let (examples, benchmarks) = (root.join("examples"), root.join("tests/benchmarks"));
    if dir.starts_with(&examples) || dir.starts_with(&benchmarks) {
        return Err(format!(
            "{}: a distribution cannot lie inside what it copies",
            dir.display()
        ));
    }
    let target = target_dir(&root)?;
    let status = Command::new(cargo())
        .current_dir(&root)
        .args(["build", "--release", "-p", "aem", "--bin", "aem"])
        .status()
        .map_err(|e| format!("cannot run cargo build: {e}"))?;
    if !status.success() {
        return Err("cargo build --release -p aem failed".into());
    }
    let shipped: Vec<String> = fmu_crates()
        .iter()
        .filter(|c| c.dist)
        .map(|c| c.package.to_string())
        .collect();
    let fmus = fmu(&shipped)?;

    let (bin, share) = (dir.join("bin"), dir.join("share/aem"));
    if share.exists() {
        std::fs::remove_dir_all(&share).map_err(|e| format!("{}: {e}", share.display()))?;
    }
    for d in [&bin, &share.join("fmu")] {
        std::fs::create_dir_all(d).map_err(|e| format!("{}: {e}", d.display()))?;
    }
    let exe = bin.join("aem");
    replace_file(&target.join("release/aem"), &exe)?;
    println!("dist: {}", exe.display());
    for f in &fmus {
        let to = share.join("fmu").join(f.file_name().unwrap());
        std::fs::copy(f, &to).map_err(|e| format!("{}: {e}", to.display()))?;
        println!("dist: {}", to.display());
    }
    for (from, name) in [(&examples, "examples"), (&benchmarks, "benchmarks")] {
        let to = share.join(name);
        let n = copy_tree(from, &to)?;
        println!("dist: {}/ ({n} files)", to.display());
    }
    // What the examples name outside examples/, at the same relative place.
    for rel in referenced_files(&root, &examples)? {
        let to = share.join(&rel);
        std::fs::create_dir_all(to.parent().unwrap())
            .map_err(|e| format!("{}: {e}", to.display()))?;
        std::fs::copy(root.join(&rel), &to).map_err(|e| format!("{}: {e}", to.display()))?;
        println!("dist: {} (named by an example)", to.display());
    }
    println!(
        "dist: done; run {} (it finds its FMUs, examples and benchmarks in {})",
        exe.display(),
        share.display()
    );
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let r = match args.first().map(String::as_str) {
        Some("fmu") => fmu(&args[1..]).map(|_| ()),
        Some("dist") if args.len() == 2 => dist(Path::new(&args[1])),
        _ => Err("usage:\n  cargo xtask fmu [PACKAGE|MODEL_IDENTIFIER...]\n    builds target/fmu/<ModelIdentifier>.fmu for every FMU crate\n  cargo xtask dist DIR\n    writes DIR/bin/aem and DIR/share/aem/{fmu,examples,benchmarks}".into()),
    };
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: {e}");
            ExitCode::FAILURE
        }
    }
}
