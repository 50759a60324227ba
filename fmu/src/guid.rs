//! The GUID: a SHA-256 of the canonical model description, so that it changes exactly when
//! the description (variable table, units, identity, default experiment...) changes.

use crate::variable::ModelInfo;
use crate::xml::model_description_with_guid;
use sha2::{Digest, Sha256};

/// `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}` from SHA-256 over the generated
/// `modelDescription.xml` with an empty `guid` and no `generationDateAndTime`: every
/// attribute of every variable, the units, types, capabilities and default experiment, in a
/// canonical text.
pub fn guid(info: &ModelInfo) -> String {
    let canonical = model_description_with_guid(info, "", None, None);
    let d = Sha256::digest(canonical.as_bytes());
    let x: String = d[..16].iter().map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &x[0..8],
        &x[8..12],
        &x[12..16],
        &x[16..20],
        &x[20..32]
    )
}
