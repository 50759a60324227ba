//! The model part of an FMU state: a header (the layer's own format tag and the model's format
//! version), then the model's saved value in a binary serde format (postcard) in which every
//! `f64` is its 8 bytes: NaN (with its payload), ±inf and -0 round-trip bit-exactly. Every
//! model's saved state goes through here.

use serde::de::DeserializeOwned;
use serde::Serialize;

use crate::model::ModelError;

/// Marks a model state written by this module (and which of its formats). Format 1 (before
/// this tag) was the model version followed by JSON, which wrote NaN and inf as `null`.
const TAG: &[u8; 4] = b"AMS2";

/// [`TAG`], `version` (u32, little endian), then `value` (postcard).
pub fn encode<T: Serialize>(version: u32, value: &T) -> Vec<u8> {
    let mut bytes = TAG.to_vec();
    bytes.extend_from_slice(&version.to_le_bytes());
    postcard::to_extend(value, bytes).expect("a saved model state serializes")
}

/// The value [`encode`] wrote with this `version`; a state of another format or format
/// version, or a corrupt one, is an error naming the model.
pub fn decode<T: DeserializeOwned>(
    model: &str,
    version: u32,
    bytes: &[u8],
) -> Result<T, ModelError> {
    let corrupt = |why: String| ModelError::error(format!("{model}: corrupt model state: {why}"));
    let (tag, rest) = bytes
        .split_at_checked(TAG.len())
        .ok_or_else(|| corrupt(format!("{} bytes, no header", bytes.len())))?;
    if tag != TAG {
        return Err(corrupt(
            "not a binary model state (a state of an older AEM FMU?)".into(),
        ));
    }
    let (head, body) = rest
        .split_at_checked(4)
        .ok_or_else(|| corrupt(format!("{} bytes, no format version", bytes.len())))?;
    let found = u32::from_le_bytes(head.try_into().expect("4 bytes"));
    if found != version {
        return Err(ModelError::error(format!(
            "{model}: model state format version {found}, this FMU reads version {version}"
        )));
    }
    match postcard::take_from_bytes(body) {
        Ok((value, [])) => Ok(value),
        Ok((_, rest)) => Err(corrupt(format!("{} trailing bytes", rest.len()))),
        Err(e) => Err(corrupt(e.to_string())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, Serialize, serde::Deserialize)]
    struct State {
        x: Vec<f64>,
        t: Option<f64>,
        name: String,
        n: u64,
    }

    #[test]
    fn every_f64_round_trips_bit_exactly() {
        let payload_nan = f64::from_bits(0x7ff8_dead_beef_0001);
        let negative_nan = f64::from_bits(0xfff0_0000_0000_0002);
        let xs = vec![
            payload_nan,
            negative_nan,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            f64::MIN_POSITIVE / 3.0,
            f64::MAX,
            0.1,
        ];
        let state = State {
            x: xs.clone(),
            t: Some(f64::NAN),
            name: "a".into(),
            n: u64::MAX,
        };
        let bytes = encode(7, &state);
        let back: State = decode("M", 7, &bytes).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back.x), bits(&xs));
        assert_eq!(back.t.unwrap().to_bits(), f64::NAN.to_bits());
        assert_eq!((back.name.as_str(), back.n), ("a", u64::MAX));
    }

    #[test]
    fn wrong_version_old_format_and_corruption_are_errors() {
        let bytes = encode(2, &(1.0f64, 3u32));
        let e = decode::<(f64, u32)>("M", 3, &bytes).unwrap_err();
        assert_eq!(
            e.message,
            "M: model state format version 2, this FMU reads version 3"
        );
        let mut json = 2u32.to_le_bytes().to_vec();
        json.extend_from_slice(b"[1.0,3]");
        let e = decode::<(f64, u32)>("M", 2, &json).unwrap_err();
        assert_eq!(
            e.message,
            "M: corrupt model state: not a binary model state (a state of an older AEM FMU?)"
        );
        let e = decode::<(f64, u32)>("M", 2, &bytes[..bytes.len() - 1]).unwrap_err();
        assert!(e.message.starts_with("M: corrupt model state: "), "{e}");
        let mut long = bytes.clone();
        long.push(0);
        let e = decode::<(f64, u32)>("M", 2, &long).unwrap_err();
        assert_eq!(e.message, "M: corrupt model state: 1 trailing bytes");
        let e = decode::<(f64, u32)>("M", 2, &bytes[..3]).unwrap_err();
        assert_eq!(e.message, "M: corrupt model state: 3 bytes, no header");
    }
}
