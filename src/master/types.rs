//! The variable types and variable descriptions the master moves between FMUs, and its error.

use std::fmt;

use fmi::fmi2::schema::{Causality, Variability};

/// Variable types the master moves between FMUs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl VarType {
    /// The type of the fmi2Get*/fmi2Set* call that carries it (an Enumeration is an Integer).
    pub(crate) fn call_type(self) -> VarType {
        match self {
            VarType::Enumeration => VarType::Integer,
            t => t,
        }
    }

    /// Whether a metric can take its value (a number or a Boolean as 0/1).
    pub(crate) fn is_numeric(self) -> bool {
        matches!(self, VarType::Real | VarType::Integer | VarType::Boolean)
    }
}

impl fmt::Display for VarType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration => "Enumeration",
        };
        f.write_str(s)
    }
}

/// What the master knows of one model variable.
#[derive(Debug, Clone)]
pub struct VarInfo {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Option<Variability>,
    /// The declared `min` and `max` (Real and Integer; from the variable, else its
    /// `declaredType`).
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The declared `unit` (Real; from the variable, else its `declaredType`).
    pub unit: Option<String>,
    /// The declared `displayUnit` with its conversion from `unit`, where the unit
    /// definitions give one.
    pub display_unit: Option<DisplayUnit>,
}

/// A display unit: `display = factor · value + offset` (FMI 2.0, `UnitDefinitions`).
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayUnit {
    pub name: String,
    pub factor: f64,
    pub offset: f64,
}

impl DisplayUnit {
    /// `x` (in the variable's unit) in this display unit.
    pub fn show(&self, x: f64) -> f64 {
        self.factor * x + self.offset
    }
}

impl VarInfo {
    /// Whether the variable is declared in radians.
    pub fn is_rad(&self) -> bool {
        self.unit.as_deref() == Some("rad")
    }

    /// The declared unit for a message: "" when none or dimensionless ("1").
    pub fn unit_text(&self) -> &str {
        match self.unit.as_deref() {
            None | Some("1") => "",
            Some(u) => u,
        }
    }
}

/// An error of the master: the call that failed, why, and the FMU's log.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{call}: {message}{}", log_lines(.log))]
pub struct MasterError {
    pub call: String,
    pub message: String,
    pub log: Vec<String>,
}

/// "\nFMU log:\n  line…" for a non-empty log, else nothing.
fn log_lines(log: &[String]) -> String {
    if log.is_empty() {
        return String::new();
    }
    let mut s = String::from("\nFMU log:");
    for l in log {
        s += "\n  ";
        s += l;
    }
    s
}

/// The `call` of an error in the system file (or the overrides), until
/// [`MasterError::in_file`] names the file.
pub(crate) const SYSTEM_FILE: &str = "system file";

impl MasterError {
    /// The error with the system file's path in place of "system file" (an error of a call
    /// keeps its call).
    pub fn in_file(mut self, path: &std::path::Path) -> MasterError {
        if self.call == SYSTEM_FILE {
            self.call = path.display().to_string();
        }
        self
    }
}

/// An error in the system file (or the overrides): `call` is "system file".
pub(crate) fn config_error(message: impl Into<String>) -> MasterError {
    MasterError {
        call: SYSTEM_FILE.into(),
        message: message.into(),
        log: vec![],
    }
}
