//! `aem verify --generate`: a case's reference, made in the high-accuracy mode.

use std::path::Path;

use super::{simulate_case, Case, VerifyError};

/// Generates a case's reference (high-accuracy mode) and its provenance note.
pub fn generate(case: &Case, fmu_dir: &Path, command: &str) -> Result<(), VerifyError> {
    let table = simulate_case(
        &case.dir,
        &case.options,
        fmu_dir,
        Some(case.options.reference_tolerance),
    )?
    .table;
    let csv = case.dir.join("reference.csv");
    std::fs::write(&csv, table.to_csv()).map_err(|e| VerifyError::file(&csv, e))?;
    let commit = std::process::Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .current_dir(&case.dir)
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into());
    let note = format!(
        "# Reference of case `{}`\n\n{}\n\n- tool: aem {} at commit {commit} (`aem verify --generate`), FMUs from `{}`\n- tolerance: {:e} (the FMUs' relative tolerance: the high-accuracy mode)\n- command: `{}`\n- generated: {} UTC\n",
        case.name,
        case.options.description,
        env!("CARGO_PKG_VERSION"),
        fmu_dir.file_name().map_or(String::new(), |n| format!("<target>/{}", n.to_string_lossy())),
        case.options.reference_tolerance,
        command,
        utc_now()
    );
    let md = case.dir.join("reference.md");
    std::fs::write(&md, note).map_err(|e| VerifyError::file(&md, e))
}

/// The current UTC date and time, "YYYY-MM-DD HH:MM:SS".
fn utc_now() -> String {
    let t = time::OffsetDateTime::now_utc();
    format!(
        "{:04}-{:02}-{:02} {:02}:{:02}:{:02}",
        t.year(),
        u8::from(t.month()),
        t.day(),
        t.hour(),
        t.minute(),
        t.second()
    )
}
