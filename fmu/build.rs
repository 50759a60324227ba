//! Compiles the build id of the source tree (`build_id::source_build_id` over the workspace
//! files the FMU binaries are built from) into aem-fmu as `AEM_BUILD_ID`: every FMU binary
//! reports the sources it was built from, and a test binary built from the same sources
//! reports the same id. Cargo reruns this script when any of those files changes.

#[allow(dead_code)]
#[path = "src/build_id.rs"]
mod build_id;

use std::path::Path;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let id = match build_id::source_build_id(&root) {
        Ok(id) => {
            for p in build_id::source_paths(&root) {
                println!("cargo::rerun-if-changed={}", p.display());
            }
            id
        }
        // aem-fmu outside the AEM workspace: no source tree to identify.
        Err(e) => {
            println!("cargo::warning=no AEM build id: {e}");
            println!("cargo::rerun-if-changed=build.rs");
            "unknown".into()
        }
    };
    println!("cargo::rustc-env=AEM_BUILD_ID={id}");
}
