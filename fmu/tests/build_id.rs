//! The build id: one function of the source tree, compiled into the binaries by aem-fmu's
//! build script and written into packaged descriptions by `cargo xtask fmu`; a packaged FMU
//! whose id is not the sources' is stale, whatever its GUID.

use aem_fmu::build_id::{source_build_id, source_files, SOURCE_CRATES};
use aem_fmu::package::{binary_build_ids, check_fresh, package_fmu, packaged_build};
use aem_fmu::xml::{build_id_of_description, model_description_xml_packaged_for};
use aem_fmu::{guid, BaseUnit, ModelInfo, UnitDef, Variable};
use std::path::{Path, PathBuf};

fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A copy of the hashed files of the workspace (only those) under `to`.
fn copy_sources(to: &Path) {
    for rel in source_files(&workspace()).unwrap() {
        let dst = to.join(&rel);
        std::fs::create_dir_all(dst.parent().unwrap()).unwrap();
        std::fs::copy(workspace().join(&rel), dst).unwrap();
    }
}

#[test]
fn the_compiled_in_id_is_the_id_of_the_sources() {
    let id = source_build_id(&workspace()).unwrap();
    assert_eq!(id.len(), 64);
    assert!(id
        .bytes()
        .all(|b| b.is_ascii_hexdigit() && !b.is_ascii_uppercase()));
    assert_eq!(
        aem_fmu::BUILD_ID,
        id,
        "fmu/build.rs and source_build_id disagree"
    );
    assert_eq!(aem_fmu::BUILD_STAMP, format!("aem-fmu build {id}"));
}

#[test]
fn the_id_follows_every_source_byte_and_nothing_else() {
    let root = workspace();
    let files = source_files(&root).unwrap();
    for f in [
        "Cargo.lock",
        "Cargo.toml",
        "fmu/build.rs",
        "fmu/src/build_id.rs",
        "thermal/src/lib.rs",
        "thermal/Cargo.toml",
        "model/data/vira_venus.csv",
        "fmu/chipsat-thermal/src/lib.rs",
    ] {
        assert!(files.iter().any(|x| x == f), "{f} is not hashed: {files:?}");
    }
    for f in &files {
        assert!(
            !f.contains("/tests/") && !f.ends_with("modelDescription.xml"),
            "{f} is hashed"
        );
    }

    // Same files elsewhere: same id.
    let copy = scratch("build-id-copy");
    copy_sources(&copy);
    let id = source_build_id(&root).unwrap();
    assert_eq!(source_build_id(&copy).unwrap(), id);
    assert_eq!(source_build_id(&copy).unwrap(), id, "not deterministic");

    // Tests, examples and the checked-in descriptions are not in the binaries.
    std::fs::create_dir_all(copy.join("thermal/tests")).unwrap();
    std::fs::write(copy.join("thermal/tests/new.rs"), "").unwrap();
    std::fs::write(
        copy.join("fmu/chipsat-thermal/modelDescription.xml"),
        "<x/>",
    )
    .unwrap();
    std::fs::write(copy.join("thermal/src/.lib.rs.swp"), "x").unwrap();
    assert_eq!(source_build_id(&copy).unwrap(), id);

    // A comment: another id; and back.
    let lib = copy.join("thermal/src/lib.rs");
    let text = std::fs::read_to_string(&lib).unwrap();
    std::fs::write(&lib, format!("{text}// a comment\n")).unwrap();
    let commented = source_build_id(&copy).unwrap();
    assert_ne!(commented, id);
    std::fs::write(&lib, &text).unwrap();
    assert_eq!(source_build_id(&copy).unwrap(), id);

    // A new (untracked) source file, a renamed one: other ids.
    std::fs::write(copy.join("power/src/extra.rs"), "").unwrap();
    let added = source_build_id(&copy).unwrap();
    assert_ne!(added, id);
    std::fs::rename(
        copy.join("power/src/extra.rs"),
        copy.join("power/src/other.rs"),
    )
    .unwrap();
    assert_ne!(source_build_id(&copy).unwrap(), added);
    std::fs::remove_file(copy.join("power/src/other.rs")).unwrap();
    assert_eq!(source_build_id(&copy).unwrap(), id);

    // Not a workspace: an error naming what is missing.
    std::fs::remove_file(copy.join("power/Cargo.toml")).unwrap();
    let e = source_build_id(&copy).unwrap_err().to_string();
    assert!(e.contains("power") && e.contains("no Cargo.toml"), "{e}");
}

/// Every workspace crate an FMU crate (a `cdylib`) is built from, through normal and build
/// dependencies, is hashed.
#[test]
fn every_crate_an_fmu_is_built_from_is_hashed() {
    let root = workspace().canonicalize().unwrap();
    let out = std::process::Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()))
        .current_dir(&root)
        .args([
            "metadata",
            "--format-version",
            "1",
            "--no-deps",
            "--offline",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let packages = v["packages"].as_array().unwrap();
    let dir = |p: &serde_json::Value| {
        Path::new(p["manifest_path"].as_str().unwrap())
            .parent()
            .unwrap()
            .to_path_buf()
    };
    let mut todo: Vec<PathBuf> = packages
        .iter()
        .filter(|p| {
            p["targets"].as_array().unwrap().iter().any(|t| {
                t["crate_types"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|c| c == "cdylib")
            })
        })
        // The FMUs the layer exports (fuzz/badfmu, a deliberately bad test FMU of the fuzzer,
        // is a cdylib of its own, without the layer, and never packaged by xtask).
        .filter(|p| {
            p["dependencies"]
                .as_array()
                .unwrap()
                .iter()
                .any(|d| d["name"] == "aem-fmu")
                || p["name"] == "aem-fmu"
        })
        .map(dir)
        .collect();
    assert!(todo.len() >= 4, "the FMU crates: {todo:?}");
    let mut seen: Vec<PathBuf> = Vec::new();
    while let Some(d) = todo.pop() {
        if seen.contains(&d) {
            continue;
        }
        let p = packages.iter().find(|p| dir(p) == d).unwrap();
        for dep in p["dependencies"].as_array().unwrap() {
            if dep["kind"] != "dev" {
                if let Some(path) = dep["path"].as_str() {
                    todo.push(PathBuf::from(path));
                }
            }
        }
        seen.push(d);
    }
    for d in &seen {
        let rel = d.strip_prefix(&root).unwrap().to_str().unwrap().to_owned();
        assert!(
            SOURCE_CRATES.contains(&rel.as_str()),
            "{rel} goes into an FMU but is not in aem_fmu::build_id::SOURCE_CRATES"
        );
    }
}

#[test]
fn a_binary_names_its_build_id() {
    let id = "0123456789abcdef".repeat(4);
    let bytes = format!("\0junk aem-fmu build {id}\0 more aem-fmu build {id}) aem-fmu build 12\0");
    assert_eq!(
        binary_build_ids(bytes.as_bytes()),
        std::slice::from_ref(&id)
    );
    assert_eq!(binary_build_ids(b"aem-fmu build unknown\0"), ["unknown"]);
    assert!(binary_build_ids(b"fmi2DoStep\0").is_empty());
    let other = "f".repeat(64);
    assert_eq!(
        binary_build_ids(format!("aem-fmu build {id}aem-fmu build {other}").as_bytes()),
        [id, other]
    );
}

static UNITS: &[UnitDef] = &[UnitDef::new("1", BaseUnit::ONE)];
static VARS: &[Variable] = &[Variable::real("y", 1).output().unit("1")];
static INFO: ModelInfo = ModelInfo {
    model_name: "T",
    model_identifier: "T",
    description: "",
    author: "",
    version: "",
    copyright: aem_fmu::COPYRIGHT,
    license: aem_fmu::LICENSE,
    units: UNITS,
    types: &[],
    capabilities: aem_fmu::Capabilities::NONE,
    variables: VARS,
    default_experiment: None,
};

#[test]
fn the_packaged_description_carries_the_build_id_outside_the_guid() {
    let id = "ab".repeat(32);
    let date = "2025-12-06T05:46:40Z";
    let plain = aem_fmu::xml::model_description_xml_for(&INFO);
    let packaged = model_description_xml_packaged_for(&INFO, Some(date), Some(&id));
    assert_eq!(
        build_id_of_description(&packaged).unwrap(),
        Some(id.clone())
    );
    assert_eq!(build_id_of_description(&plain).unwrap(), None);
    assert!(packaged.contains(&format!("guid=\"{}\"", guid(&INFO))));
    // Exactly the date and the annotation (before ModelVariables, as FMI 2.0 orders them) more.
    let want_annotation = format!(
        "  <VendorAnnotations>\n    <Tool name=\"aem-fmu\">\n      <Build id=\"{id}\"/>\n    </Tool>\n  </VendorAnnotations>\n  <ModelVariables>"
    );
    assert!(packaged.contains(&want_annotation), "{packaged}");
    let stripped = packaged
        .replace(&format!(" generationDateAndTime=\"{date}\""), "")
        .replace(&want_annotation, "  <ModelVariables>");
    assert_eq!(stripped, plain);
    // Another tool's annotation is not ours.
    let foreign = packaged.replace("name=\"aem-fmu\"", "name=\"other\"");
    assert_eq!(build_id_of_description(&foreign).unwrap(), None);
}

#[test]
fn a_stale_fmu_is_told_by_its_build_id_not_its_guid() {
    let tree = scratch("build-id-tree");
    copy_sources(&tree);
    let now = source_build_id(&tree).unwrap();
    let dir = scratch("build-id-fmus");
    let fmu = |name: &str, xml_id: Option<&str>, so_id: &str| -> PathBuf {
        let so = dir.join(format!("{name}.so"));
        std::fs::write(&so, format!("\x7fELF...aem-fmu build {so_id}\0...")).unwrap();
        let xml = model_description_xml_packaged_for(&INFO, Some("2025-12-06T05:46:40Z"), xml_id);
        let out = dir.join(format!("{name}.fmu"));
        package_fmu(&xml, &so, "T", "<html/>", &out).unwrap();
        out
    };
    let fresh = fmu("fresh", Some(&now), &now);
    check_fresh(&fresh, &tree).unwrap();
    let b = packaged_build(&fresh).unwrap();
    assert_eq!(b.description.as_deref(), Some(now.as_str()));
    assert_eq!(
        b.binaries,
        [("binaries/linux64/T.so".to_string(), vec![now.clone()])]
    );

    // A comment edited in the sources (same variable table, same GUID): stale.
    let lib = tree.join("thermal/src/lib.rs");
    let text = std::fs::read_to_string(&lib).unwrap();
    std::fs::write(&lib, format!("// edited\n{text}")).unwrap();
    let edited = source_build_id(&tree).unwrap();
    let e = check_fresh(&fresh, &tree).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{} is stale: built from {now}, sources are {edited}; run `cargo xtask fmu`",
            fresh.display()
        )
    );
    // Repackaged from the edited sources: fresh again.
    check_fresh(&fmu("repackaged", Some(&edited), &edited), &tree).unwrap();
    std::fs::write(&lib, &text).unwrap();
    check_fresh(&fresh, &tree).unwrap();

    // A description and a binary of different builds; no id in the description or the binary.
    let e = check_fresh(&fmu("mixed", Some(&now), &edited), &tree)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("is stale: its modelDescription.xml says built from")
            && e.contains(&format!("binaries/linux64/T.so was built from {edited}"))
            && e.ends_with(&format!("sources are {now}; run `cargo xtask fmu`")),
        "{e}"
    );
    let e = check_fresh(&fmu("undescribed", None, &now), &tree)
        .unwrap_err()
        .to_string();
    assert!(e.contains("is stale: built from unknown sources"), "{e}");
    let e = check_fresh(&fmu("unstamped", Some(&now), "none"), &tree)
        .unwrap_err()
        .to_string();
    assert!(e.contains("T.so names no build id"), "{e}");
}
