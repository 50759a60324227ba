//! FMU states (`fmi2GetFMUstate` & co.) and their byte serialization.
//!
//! Format (little endian): magic `AEMFMUS\0`, format version (u32), GUID
//! (u32 length + UTF-8), instance state (u8), terminated (u8), time (f64),
//! last successful time (f64), value counts (4 x u32), reals, the input
//! derivatives (one f64 per real), integers,
//! booleans (u8), strings (u32 length + bytes each), model bytes (u64 length
//! + bytes), then a SHA-256 of everything before it.

use crate::state::State;
use crate::store::Values;
use crate::variable::ModelInfo;
use sha2::{Digest, Sha256};
use std::ffi::CString;

const MAGIC: &[u8; 8] = b"AEMFMUS\0";
const FORMAT_VERSION: u32 = 2;

/// An opaque snapshot of one instance.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuState {
    pub(crate) guid: String,
    pub(crate) state: State,
    pub(crate) time: f64,
    pub(crate) terminated: bool,
    pub(crate) last_successful_time: f64,
    pub(crate) values: Values,
    pub(crate) model: Vec<u8>,
}

impl FmuState {
    pub fn serialize(&self) -> Vec<u8> {
        let mut b = Vec::with_capacity(128 + self.model.len() + 8 * self.values.reals.len());
        b.extend_from_slice(MAGIC);
        b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        b.extend_from_slice(&(self.guid.len() as u32).to_le_bytes());
        b.extend_from_slice(self.guid.as_bytes());
        b.push(self.state.to_u8());
        b.push(self.terminated as u8);
        b.extend_from_slice(&self.time.to_le_bytes());
        b.extend_from_slice(&self.last_successful_time.to_le_bytes());
        let (nr, ni, nb, ns) = self.values.shape();
        for n in [nr, ni, nb, ns] {
            b.extend_from_slice(&(n as u32).to_le_bytes());
        }
        for x in self.values.reals.iter().chain(&self.values.derivatives) {
            b.extend_from_slice(&x.to_le_bytes());
        }
        for x in &self.values.integers {
            b.extend_from_slice(&x.to_le_bytes());
        }
        for x in &self.values.booleans {
            b.push(*x as u8);
        }
        for s in &self.values.strings {
            let s = s.as_bytes();
            b.extend_from_slice(&(s.len() as u32).to_le_bytes());
            b.extend_from_slice(s);
        }
        b.extend_from_slice(&(self.model.len() as u64).to_le_bytes());
        b.extend_from_slice(&self.model);
        let digest = Sha256::digest(&b);
        b.extend_from_slice(&digest);
        b
    }

    /// Parse bytes produced by [`FmuState::serialize`] for the model `info`
    /// with GUID `guid`. Every inconsistency is an error, never a panic.
    pub(crate) fn deserialize(
        bytes: &[u8],
        info: &'static ModelInfo,
        guid: &str,
    ) -> Result<Self, String> {
        if bytes.len() < MAGIC.len() + 4 + 32 {
            return Err(format!(
                "serialized FMU state too short ({} bytes)",
                bytes.len()
            ));
        }
        if &bytes[..8] != MAGIC {
            return Err("not a serialized AEM FMU state (bad magic)".into());
        }
        let (body, digest) = bytes.split_at(bytes.len() - 32);
        let mut r = Reader { b: body, at: 8 };
        let version = r.u32()?;
        if version != FORMAT_VERSION {
            return Err(format!(
                "serialized FMU state has format version {version}, expected {FORMAT_VERSION}"
            ));
        }
        if Sha256::digest(body).as_slice() != digest {
            return Err("serialized FMU state is corrupt (checksum mismatch)".into());
        }
        let glen = r.u32()? as usize;
        let g = std::str::from_utf8(r.take(glen)?).map_err(|_| "GUID is not UTF-8".to_string())?;
        if g != guid {
            return Err(format!(
                "serialized FMU state belongs to GUID {g}, this FMU is {guid}"
            ));
        }
        let state = State::from_u8(r.u8()?).ok_or("invalid instance state")?;
        let terminated = r.u8()? != 0;
        let time = r.f64()?;
        let last_successful_time = r.f64()?;
        let mut values = Values::new(info);
        let (nr, ni, nb, ns) = values.shape();
        let counts = [r.u32()?, r.u32()?, r.u32()?, r.u32()?];
        if counts != [nr as u32, ni as u32, nb as u32, ns as u32] {
            return Err(format!(
                "serialized FMU state has {counts:?} values, model has {:?}",
                [nr, ni, nb, ns]
            ));
        }
        for x in values.reals.iter_mut().chain(values.derivatives.iter_mut()) {
            *x = r.f64()?;
        }
        for x in values.integers.iter_mut() {
            *x = i32::from_le_bytes(r.array()?);
        }
        for x in values.booleans.iter_mut() {
            *x = r.u8()? != 0;
        }
        for s in values.strings.iter_mut() {
            let n = r.u32()? as usize;
            *s = CString::new(r.take(n)?.to_vec()).map_err(|_| "string contains NUL")?;
        }
        let mlen = u64::from_le_bytes(r.array()?);
        let model = r.take(usize::try_from(mlen).map_err(|_| "model state too long")?)?;
        if r.at != body.len() {
            return Err(format!(
                "serialized FMU state has {} trailing bytes",
                body.len() - r.at
            ));
        }
        Ok(FmuState {
            guid: guid.to_owned(),
            state,
            time,
            terminated,
            last_successful_time,
            values,
            model: model.to_vec(),
        })
    }
}

struct Reader<'a> {
    b: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self
            .at
            .checked_add(n)
            .filter(|&e| e <= self.b.len())
            .ok_or_else(|| format!("serialized FMU state truncated at byte {}", self.at))?;
        let s = &self.b[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn array<const N: usize>(&mut self) -> Result<[u8; N], String> {
        let mut a = [0u8; N];
        a.copy_from_slice(self.take(N)?);
        Ok(a)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.array()?))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.array()?))
    }
}
