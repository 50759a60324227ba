//! FMU states (`fmi2GetFMUstate` & co.) and their byte serialization.
//!
//! Format (little endian; every f64 as its 8 bytes, so NaN payloads and ±inf round-trip):
//! magic `AEMFMUS\0`, format version (u32), GUID
//! (u32 length + UTF-8), instance state (u8), terminated (u8), time (f64),
//! last successful time (f64), the `fmi2SetupExperiment` values (start time (f64), stop time
//! defined (u8), stop time (f64), tolerance defined (u8), tolerance (f64)),
//! value counts (4 x u32), reals, the input
//! derivatives (one f64 per real), integers,
//! booleans (u8), strings (u32 length + bytes each), model bytes (u64 length
//! + bytes), then a SHA-256 of everything before it.

use crate::state::{mask, State};
use crate::store::Values;
use crate::variable::ModelInfo;
use sha2::{Digest, Sha256};
use std::ffi::CString;

const MAGIC: &[u8; 8] = b"AEMFMUS\0";
/// 3: the setup experiment; the model part in `saved`'s binary format.
const FORMAT_VERSION: u32 = 3;

/// What `fmi2SetupExperiment` gave (part of an FMU state).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Experiment {
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
}

impl Experiment {
    /// The values `fmi2SetupExperiment` accepts: a finite start time, a finite stop time not
    /// before it, a finite tolerance > 0.
    pub(crate) fn check(&self) -> Result<(), String> {
        let start = self.start_time;
        if !start.is_finite() {
            return Err(format!("startTime {start} is not finite"));
        }
        if let Some(stop) = self.stop_time {
            if !(stop.is_finite() && stop >= start) {
                return Err(format!(
                    "stopTime {stop} must be finite and >= startTime {start}"
                ));
            }
        }
        if let Some(tol) = self.tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(format!("tolerance {tol} must be finite and > 0"));
            }
        }
        Ok(())
    }
}

/// An opaque snapshot of one instance.
#[derive(Debug, Clone, PartialEq)]
pub struct FmuState {
    pub(crate) guid: String,
    pub(crate) state: State,
    pub(crate) time: f64,
    pub(crate) terminated: bool,
    pub(crate) last_successful_time: f64,
    pub(crate) experiment: Experiment,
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
        let e = &self.experiment;
        b.extend_from_slice(&e.start_time.to_le_bytes());
        for x in [e.stop_time, e.tolerance] {
            b.push(x.is_some() as u8);
            b.extend_from_slice(&x.unwrap_or(0.0).to_le_bytes());
        }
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
        let state = State::from_u8(r.u8()?)
            .filter(|s| s.bit() & mask::GET_FMU_STATE != 0)
            .ok_or("invalid instance state")?;
        let terminated = r.u8()? != 0;
        let time = r.f64()?;
        let last_successful_time = r.f64()?;
        if !(time.is_finite() && last_successful_time.is_finite()) {
            return Err(format!(
                "serialized FMU state has time {time}, last successful time {last_successful_time}: not finite"
            ));
        }
        let start_time = r.f64()?;
        let stop_time = r.optional_f64()?;
        let tolerance = r.optional_f64()?;
        let experiment = Experiment {
            start_time,
            stop_time,
            tolerance,
        };
        experiment
            .check()
            .map_err(|e| format!("serialized FMU state has an invalid setup experiment: {e}"))?;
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
            let bytes = r.take(n)?;
            std::str::from_utf8(bytes).map_err(|_| "a string is not valid UTF-8")?;
            *s = CString::new(bytes.to_vec()).map_err(|_| "a string contains NUL")?;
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
            experiment,
            values,
            model: model.to_vec(),
        })
    }
}

/// An FMU state handed out to the master (`fmi2GetFMUstate`, `fmi2DeSerializeFMUstate`), held
/// by its instance until the master frees it or frees the instance.
pub(crate) struct Held {
    pub(crate) state: FmuState,
    /// serialized bytes, cached between `fmi2SerializedFMUstateSize` and
    /// `fmi2SerializeFMUstate`
    pub(crate) bytes: Option<Vec<u8>>,
}

impl Held {
    pub(crate) fn new(state: FmuState) -> Self {
        Held { state, bytes: None }
    }
    /// The serialized bytes (computed once per content).
    pub(crate) fn bytes(&mut self) -> &[u8] {
        self.bytes.get_or_insert_with(|| self.state.serialize())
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
    /// A defined flag (u8: 0 or 1), then an f64 (ignored when not defined).
    fn optional_f64(&mut self) -> Result<Option<f64>, String> {
        match (self.u8()?, self.f64()?) {
            (0, _) => Ok(None),
            (1, x) => Ok(Some(x)),
            (d, _) => Err(format!("serialized FMU state has a defined flag {d}")),
        }
    }
}
