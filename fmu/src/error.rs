//! The errors of aem-fmu's public functions outside an FMU instance: packaging, the drift check
//! of a checked-in description, build ids, dates. (Inside an instance, errors are fmi2 status
//! codes with a log message.)

use std::path::PathBuf;

/// Why packaging or checking an FMU or a description failed. Each message names the file.
#[derive(Debug, thiserror::Error)]
pub enum PackageError {
    /// A file could not be read, created or written.
    #[error("{action} {}: {source}", path.display())]
    Io {
        /// What was being done: "cannot read", "cannot create"...
        action: &'static str,
        path: PathBuf,
        source: std::io::Error,
    },
    /// An entry of the archive could not be written or read.
    #[error("{}: {entry}: {source}", path.display())]
    Zip {
        path: PathBuf,
        entry: String,
        source: zip::result::ZipError,
    },
    /// A `modelDescription.xml` that cannot be read as XML.
    #[error("{}modelDescription.xml: {reason}", in_file(path))]
    Description {
        /// The `.fmu` holding it, if the description came from one.
        path: Option<PathBuf>,
        reason: String,
    },
    /// The FMU was built from other sources than the tree's.
    #[error("{} is stale: {reason}, sources are {now}; run `cargo xtask fmu`", path.display())]
    Stale {
        path: PathBuf,
        reason: String,
        now: String,
    },
    /// An `.fmu` without a binary.
    #[error("{} has no binary", path.display())]
    NoBinary { path: PathBuf },
    /// A checked-in description that is not the generated one.
    #[error(
        "{} is out of date with the {model} variable table (first difference at line {line}); run `cargo xtask fmu` to regenerate it",
        path.display()
    )]
    OutOfDate {
        path: PathBuf,
        model: &'static str,
        line: usize,
    },
    /// A time that has no `xs:dateTime`.
    #[error("time {seconds} s: {reason}")]
    Date { seconds: i64, reason: String },
}

fn in_file(path: &Option<PathBuf>) -> String {
    path.as_ref()
        .map_or_else(String::new, |p| format!("{}: ", p.display()))
}
