//! Loading one FMU: its model description, read into [`VarInfo`]s.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::schema::ScalarVariableElement;
use fmi::traits::FmiImport;

use super::types::{config_error, MasterError, VarInfo, VarType};

/// One loaded FMU (not yet instantiated).
pub struct Unit {
    pub name: String,
    pub path: PathBuf,
    pub(crate) import: Fmi2Import,
    pub vars: Vec<VarInfo>,
    by_name: HashMap<String, usize>,
}

impl Unit {
    pub(crate) fn load(name: &str, path: &Path) -> Result<Unit, MasterError> {
        if !path.is_file() {
            return Err(config_error(format!(
                "fmus.{name}: FMU file {} does not exist",
                path.display()
            )));
        }
        let import: Fmi2Import = fmi::import::from_path(path).map_err(|e| {
            config_error(format!("fmus.{name}: cannot open {}: {e}", path.display()))
        })?;
        let md = import.model_description();
        if md.co_simulation.is_none() {
            return Err(config_error(format!(
                "fmus.{name}: {} is not a Co-Simulation FMU",
                path.display()
            )));
        }
        let mut vars = Vec::new();
        let mut by_name = HashMap::new();
        for sv in &md.model_variables.variables {
            let ty = match sv.elem {
                ScalarVariableElement::Real(_) => VarType::Real,
                ScalarVariableElement::Integer(_) => VarType::Integer,
                ScalarVariableElement::Boolean(_) => VarType::Boolean,
                ScalarVariableElement::String => VarType::String,
                ScalarVariableElement::Enumeration => VarType::Enumeration,
            };
            by_name.insert(sv.name.clone(), vars.len());
            vars.push(VarInfo {
                name: sv.name.clone(),
                vr: sv.value_reference,
                ty,
                causality: sv.causality.clone(),
                variability: sv.variability,
            });
        }
        Ok(Unit {
            name: name.to_string(),
            path: path.to_path_buf(),
            import,
            vars,
            by_name,
        })
    }

    /// The variable called `name`.
    pub fn var(&self, name: &str) -> Option<&VarInfo> {
        self.by_name.get(name).map(|&i| &self.vars[i])
    }

    /// The FMU's `maxOutputDerivativeOrder` (0 when not given).
    pub(crate) fn max_output_derivative_order(&self) -> u32 {
        self.import
            .model_description()
            .co_simulation
            .as_ref()
            .and_then(|c| c.max_output_derivative_order)
            .unwrap_or(0)
    }

    /// The FMU's `canInterpolateInputs` (false when not given).
    pub(crate) fn can_interpolate_inputs(&self) -> bool {
        self.import
            .model_description()
            .co_simulation
            .as_ref()
            .and_then(|c| c.can_interpolate_inputs)
            .unwrap_or(false)
    }
}
