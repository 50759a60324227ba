//! The `.fmu` packager (a zip archive), and the check that a packaged FMU was built from the
//! current sources ([`check_fresh`]).

use std::io::Write;
use std::path::Path;

use crate::error::PackageError;
use zip::write::SimpleFileOptions;

/// Write `out_path` holding `modelDescription.xml`,
/// `binaries/linux64/<model_identifier>.so` (copied from `so_path`) and
/// `documentation/index.html`.
pub fn package_fmu(
    model_description_xml: &str,
    so_path: &Path,
    model_identifier: &str,
    documentation_html: &str,
    out_path: &Path,
) -> Result<(), PackageError> {
    let io = |action, path: &Path| {
        let path = path.to_path_buf();
        move |source| PackageError::Io {
            action,
            path,
            source,
        }
    };
    let so = std::fs::read(so_path).map_err(io("cannot read shared library", so_path))?;
    if let Some(dir) = out_path.parent() {
        std::fs::create_dir_all(dir).map_err(io("cannot create", dir))?;
    }
    let file = std::fs::File::create(out_path).map_err(io("cannot create", out_path))?;
    let zip_err = |entry: &str| {
        let entry = entry.to_owned();
        move |source| PackageError::Zip {
            path: out_path.to_path_buf(),
            entry,
            source,
        }
    };
    let mut zip = zip::ZipWriter::new(file);
    let opts = SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let entries: [(String, &[u8]); 3] = [
        (
            "modelDescription.xml".into(),
            model_description_xml.as_bytes(),
        ),
        (format!("binaries/linux64/{model_identifier}.so"), &so),
        (
            "documentation/index.html".into(),
            documentation_html.as_bytes(),
        ),
    ];
    for (name, data) in entries {
        zip.start_file(name.as_str(), opts)
            .and_then(|_| zip.write_all(data).map_err(Into::into))
            .map_err(zip_err(&name))?;
    }
    zip.finish().map_err(zip_err("(finishing the archive)"))?;
    Ok(())
}

pub use crate::build_id::source_build_id;

/// The build ids a binary names ([`crate::BUILD_STAMP`]: `aem-fmu build ` then 64 hex digits
/// or `unknown`), each once, in the order found.
pub fn binary_build_ids(bytes: &[u8]) -> Vec<String> {
    const PREFIX: &[u8] = b"aem-fmu build ";
    let mut ids: Vec<String> = Vec::new();
    let mut at = 0;
    while let Some(i) = bytes[at..].windows(PREFIX.len()).position(|w| w == PREFIX) {
        let rest = &bytes[at + i + PREFIX.len()..];
        let hex = rest
            .iter()
            .take(64)
            .take_while(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(b))
            .count();
        let id = if hex == 64 {
            Some(&rest[..64])
        } else if rest.starts_with(b"unknown") {
            Some(&b"unknown"[..])
        } else {
            None
        };
        if let Some(id) = id {
            let id = String::from_utf8_lossy(id).into_owned();
            if !ids.contains(&id) {
                ids.push(id);
            }
        }
        at += i + PREFIX.len();
    }
    ids
}

/// What a packaged `.fmu` says it was built from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PackagedBuild {
    /// The build id of its `modelDescription.xml` (None: it has none).
    pub description: Option<String>,
    /// Each binary (`binaries/...`, by its name in the archive) and the build ids it names.
    pub binaries: Vec<(String, Vec<String>)>,
}

/// The build ids of the packaged FMU `fmu`: of its description and of its binaries.
pub fn packaged_build(fmu: &Path) -> Result<PackagedBuild, PackageError> {
    use std::io::Read;
    let zip_err = |entry: &str| {
        let entry = entry.to_owned();
        move |source| PackageError::Zip {
            path: fmu.to_path_buf(),
            entry,
            source,
        }
    };
    let file = std::fs::File::open(fmu).map_err(|source| PackageError::Io {
        action: "cannot open",
        path: fmu.to_path_buf(),
        source,
    })?;
    let mut zip = zip::ZipArchive::new(file).map_err(zip_err("(the archive)"))?;
    let mut names: Vec<String> = zip
        .file_names()
        .filter(|n| n.starts_with("binaries/") && !n.ends_with('/'))
        .map(str::to_owned)
        .collect();
    names.sort();
    let mut read = |name: &str| -> Result<Vec<u8>, PackageError> {
        let mut entry = zip.by_name(name).map_err(zip_err(name))?;
        let mut bytes = Vec::new();
        entry
            .read_to_end(&mut bytes)
            .map_err(|e| zip_err(name)(e.into()))?;
        Ok(bytes)
    };
    let in_fmu = |e: PackageError| match e {
        PackageError::Description { reason, .. } => PackageError::Description {
            path: Some(fmu.to_path_buf()),
            reason,
        },
        e => e,
    };
    let xml = read("modelDescription.xml")?;
    let xml = String::from_utf8(xml).map_err(|e| PackageError::Description {
        path: Some(fmu.to_path_buf()),
        reason: e.to_string(),
    })?;
    let description = crate::xml::build_id_of_description(&xml).map_err(in_fmu)?;
    let mut binaries = Vec::new();
    for n in names {
        let bytes = read(&n)?;
        binaries.push((n, binary_build_ids(&bytes)));
    }
    Ok(PackagedBuild {
        description,
        binaries,
    })
}

/// Checks that the packaged FMU `fmu` was built from the source tree at `workspace_root` as it
/// is now: the build id of its description and of every binary is
/// [`source_build_id`]`(workspace_root)`. The error of a stale FMU reads `<fmu> is stale:
/// built from <old>, sources are <new>; run `cargo xtask fmu``.
pub fn check_fresh(fmu: &Path, workspace_root: &Path) -> Result<(), PackageError> {
    let now = source_build_id(workspace_root).map_err(|source| PackageError::Io {
        action: "cannot hash the sources in",
        path: workspace_root.to_path_buf(),
        source,
    })?;
    let packaged = packaged_build(fmu)?;
    let stale = |reason: String| {
        Err(PackageError::Stale {
            path: fmu.to_path_buf(),
            reason,
            now: now.clone(),
        })
    };
    let Some(old) = packaged.description else {
        return stale(
            "built from unknown sources (its modelDescription.xml has no build id)".into(),
        );
    };
    if packaged.binaries.is_empty() {
        return Err(PackageError::NoBinary {
            path: fmu.to_path_buf(),
        });
    }
    for (name, ids) in &packaged.binaries {
        match ids.as_slice() {
            [id] if *id == old => {}
            [id] => {
                return stale(format!(
                    "its modelDescription.xml says built from {old}, but {name} was built from {id}"
                ))
            }
            [] => return stale(format!("built from {old}, but {name} names no build id")),
            _ => {
                return stale(format!(
                    "built from {old}, but {name} names several build ids ({})",
                    ids.join(", ")
                ))
            }
        }
    }
    if old != now {
        return stale(format!("built from {old}"));
    }
    Ok(())
}
