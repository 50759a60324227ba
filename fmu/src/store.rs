//! The value store: one slot per variable of the table, indexed by value
//! reference in O(1), initialized from the start values.

use crate::variable::{ModelInfo, Start, VarType, Variable};
use std::ffi::{CStr, CString};

const NONE: u32 = u32::MAX;

/// One value kept by [`Values::keep`].
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Kept {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(CString),
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Slot {
    /// index into `ModelInfo::variables`
    var: u32,
    /// index into the typed vector
    pos: u32,
    /// the variable's type (kept here so that typed access needs no table lookup)
    ty: VarType,
}

/// The values of all variables of one instance.
///
/// Models read parameters/inputs and write outputs with the typed accessors.
/// Accessing an unknown vr or the wrong type is a programming error in the
/// model and panics (the layer turns the panic into `fmi2Error`).
#[derive(Debug, Clone, PartialEq)]
pub struct Values {
    info: &'static ModelInfo,
    /// dense: vr -> slot index (NONE if absent)
    by_vr: Vec<u32>,
    slots: Vec<Slot>,
    pub(crate) reals: Vec<f64>,
    /// First time derivatives of the Real inputs, set by
    /// `fmi2SetRealInputDerivatives` for the next `fmi2DoStep` (0 otherwise;
    /// parallel to `reals`).
    pub(crate) derivatives: Vec<f64>,
    pub(crate) integers: Vec<i32>,
    pub(crate) booleans: Vec<bool>,
    pub(crate) strings: Vec<CString>,
}

impl Values {
    /// Build the store from the table's start values (0 / false / "" when a
    /// variable has no start value).
    pub fn new(info: &'static ModelInfo) -> Self {
        let max_vr = info.variables.iter().map(|v| v.vr).max().unwrap_or(0);
        let mut s = Values {
            info,
            by_vr: vec![NONE; max_vr as usize + 1],
            slots: Vec::with_capacity(info.variables.len()),
            reals: Vec::new(),
            derivatives: Vec::new(),
            integers: Vec::new(),
            booleans: Vec::new(),
            strings: Vec::new(),
        };
        for (i, v) in info.variables.iter().enumerate() {
            let pos = match v.ty {
                VarType::Real => {
                    s.reals.push(match v.start {
                        Some(Start::Real(x)) => x,
                        _ => 0.0,
                    });
                    s.reals.len() - 1
                }
                VarType::Integer => {
                    s.integers.push(match v.start {
                        Some(Start::Integer(x)) => x,
                        _ => 0,
                    });
                    s.integers.len() - 1
                }
                VarType::Boolean => {
                    s.booleans
                        .push(matches!(v.start, Some(Start::Boolean(true))));
                    s.booleans.len() - 1
                }
                VarType::String => {
                    let text = match v.start {
                        Some(Start::String(x)) => x,
                        _ => "",
                    };
                    s.strings
                        .push(CString::new(text).unwrap_or_else(|_| CString::default()));
                    s.strings.len() - 1
                }
            };
            s.by_vr[v.vr as usize] = s.slots.len() as u32;
            s.slots.push(Slot {
                var: i as u32,
                pos: pos as u32,
                ty: v.ty,
            });
        }
        s.derivatives = vec![0.0; s.reals.len()];
        s
    }

    /// Reset all values to their start values.
    pub fn reset(&mut self) {
        *self = Values::new(self.info);
    }

    pub fn info(&self) -> &'static ModelInfo {
        self.info
    }

    #[inline]
    fn slot(&self, vr: u32) -> Option<Slot> {
        match self.by_vr.get(vr as usize) {
            Some(&i) if i != NONE => Some(self.slots[i as usize]),
            _ => None,
        }
    }

    /// The table entry and typed position of `vr`, if it exists.
    #[inline]
    pub fn lookup(&self, vr: u32) -> Option<(&'static Variable, usize)> {
        self.slot(vr)
            .map(|s| (&self.info.variables[s.var as usize], s.pos as usize))
    }

    /// The table entry and typed position of `vr` if it exists and is of type `ty` (the
    /// FMI layer's hot path: one index, one compare).
    #[inline(always)]
    pub fn lookup_typed(&self, vr: u32, ty: VarType) -> Option<(&'static Variable, usize)> {
        match self.by_vr.get(vr as usize) {
            Some(&i) if i != NONE => {
                let s = self.slots[i as usize];
                (s.ty == ty).then(|| (&self.info.variables[s.var as usize], s.pos as usize))
            }
            _ => None,
        }
    }

    /// Typed position of `vr`: the hot path of every model's reads and writes (a few
    /// instructions, inlined); a wrong vr or type goes to the cold panic path.
    #[inline(always)]
    fn pos(&self, vr: u32, ty: VarType) -> usize {
        if let Some(&i) = self.by_vr.get(vr as usize) {
            if let Some(s) = self.slots.get(i as usize) {
                if s.ty == ty {
                    return s.pos as usize;
                }
            }
        }
        self.bad_access(vr, ty)
    }

    #[cold]
    #[inline(never)]
    fn bad_access(&self, vr: u32, ty: VarType) -> ! {
        match self.lookup(vr) {
            Some((v, _)) => panic!(
                "model bug: variable {:?} (vr={vr}) is {}, accessed as {}",
                v.name,
                v.ty.as_str(),
                ty.as_str()
            ),
            None => panic!("model bug: no variable with vr={vr}"),
        }
    }

    #[inline]
    pub fn real(&self, vr: u32) -> f64 {
        self.reals[self.pos(vr, VarType::Real)]
    }
    #[inline]
    pub fn set_real(&mut self, vr: u32, x: f64) {
        let p = self.pos(vr, VarType::Real);
        self.reals[p] = x;
    }
    /// The first time derivative of the Real input `vr` that the master gave
    /// for the current communication step (`fmi2SetRealInputDerivatives`,
    /// valid from the current communication point until the end of the next
    /// `fmi2DoStep`), or 0.
    #[inline]
    pub fn real_derivative(&self, vr: u32) -> f64 {
        self.derivatives[self.pos(vr, VarType::Real)]
    }
    /// Forget every input derivative (after a step: the next step holds the
    /// inputs unless the master gives derivatives again).
    pub(crate) fn clear_derivatives(&mut self) {
        self.derivatives.iter_mut().for_each(|d| *d = 0.0);
    }
    #[inline]
    pub fn integer(&self, vr: u32) -> i32 {
        self.integers[self.pos(vr, VarType::Integer)]
    }
    #[inline]
    pub fn set_integer(&mut self, vr: u32, x: i32) {
        let p = self.pos(vr, VarType::Integer);
        self.integers[p] = x;
    }
    #[inline]
    pub fn boolean(&self, vr: u32) -> bool {
        self.booleans[self.pos(vr, VarType::Boolean)]
    }
    #[inline]
    pub fn set_boolean(&mut self, vr: u32, x: bool) {
        let p = self.pos(vr, VarType::Boolean);
        self.booleans[p] = x;
    }
    #[track_caller]
    pub fn string(&self, vr: u32) -> &str {
        self.strings[self.pos(vr, VarType::String)]
            .to_str()
            .unwrap_or("")
    }
    /// Interior NUL bytes are dropped.
    #[track_caller]
    pub fn set_string(&mut self, vr: u32, x: &str) {
        let p = self.pos(vr, VarType::String);
        self.strings[p] = CString::new(x.replace('\0', "")).unwrap_or_default();
    }

    /// The current values of `vrs` (unknown ones skipped), to [`Values::put_back`] later.
    pub(crate) fn keep(&self, vrs: &[u32]) -> Vec<(usize, Kept)> {
        vrs.iter()
            .filter_map(|&vr| self.lookup(vr))
            .map(|(v, pos)| {
                let k = match v.ty {
                    VarType::Real => Kept::Real(self.reals[pos]),
                    VarType::Integer => Kept::Integer(self.integers[pos]),
                    VarType::Boolean => Kept::Boolean(self.booleans[pos]),
                    VarType::String => Kept::String(self.strings[pos].clone()),
                };
                (pos, k)
            })
            .collect()
    }

    /// Write back what [`Values::keep`] kept (in reverse order: a vr given twice gets its
    /// first, oldest value).
    pub(crate) fn put_back(&mut self, kept: Vec<(usize, Kept)>) {
        for (pos, k) in kept.into_iter().rev() {
            match k {
                Kept::Real(x) => self.reals[pos] = x,
                Kept::Integer(x) => self.integers[pos] = x,
                Kept::Boolean(x) => self.booleans[pos] = x,
                Kept::String(x) => self.strings[pos] = x,
            }
        }
    }

    pub(crate) fn c_string(&self, pos: usize) -> &CStr {
        &self.strings[pos]
    }

    /// Number of values per type: (reals, integers, booleans, strings).
    pub(crate) fn shape(&self) -> (usize, usize, usize, usize) {
        (
            self.reals.len(),
            self.integers.len(),
            self.booleans.len(),
            self.strings.len(),
        )
    }
}
