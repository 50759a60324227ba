//! The model part of an FMU state: a format version, then the model's saved value
//! (serde_json, float exact). Every model's saved state goes through here.

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::model::ModelError;

/// `version` (u32, little endian), then `value` as JSON.
pub fn encode<T: Serialize>(version: u32, value: &T) -> Vec<u8> {
    let mut bytes = version.to_le_bytes().to_vec();
    serde_json::to_writer(&mut bytes, value).expect("a saved model state serializes");
    bytes
}

/// The value [`encode`] wrote with this `version`; a state of another format version or a
/// corrupt one is an error naming the model.
pub fn decode<T: DeserializeOwned>(
    model: &str,
    version: u32,
    bytes: &[u8],
) -> Result<T, ModelError> {
    let (head, body) = bytes.split_at_checked(4).ok_or_else(|| {
        ModelError::error(format!(
            "{model}: corrupt model state: {} bytes, no format version",
            bytes.len()
        ))
    })?;
    let found = u32::from_le_bytes(head.try_into().expect("4 bytes"));
    if found != version {
        return Err(ModelError::error(format!(
            "{model}: model state format version {found}, this FMU reads version {version}"
        )));
    }
    serde_json::from_slice(body)
        .map_err(|e| ModelError::error(format!("{model}: corrupt model state: {e}")))
}
