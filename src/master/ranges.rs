//! The declared ranges of an FMU's Real variables (`min`, `max`, `unit`, `displayUnit`), as
//! [`super::load`] read them from the model description into each [`super::VarInfo`], keyed by
//! variable name for the campaigns' grid checks.

use std::collections::HashMap;

pub use super::types::DisplayUnit;
use super::types::{MasterError, VarType};
use super::Unit;

/// What a model description declares about one Real variable's values.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DeclaredRange {
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// The unit of the values (`unit`), e.g. "rad".
    pub unit: Option<String>,
    /// The display unit and its conversion from the unit: display = factor · value + offset.
    pub display: Option<DisplayUnit>,
}

/// The Real variables' declared ranges of one FMU, by variable name.
pub fn declared_ranges(unit: &Unit) -> Result<HashMap<String, DeclaredRange>, MasterError> {
    Ok(unit
        .vars
        .iter()
        .filter(|v| v.ty == VarType::Real)
        .map(|v| {
            let range = DeclaredRange {
                min: v.min,
                max: v.max,
                unit: v.unit.clone(),
                display: v.display_unit.clone(),
            };
            (v.name.clone(), range)
        })
        .collect())
}
