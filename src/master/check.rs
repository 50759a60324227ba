//! The system check: every FMU loaded, and the system file's parameters, connections and
//! metrics checked against the model descriptions before anything runs.

use std::collections::HashMap;
use std::path::Path;

use fmi::fmi2::schema::{Causality, Variability};

use crate::system::{resolve_fmu_path, ParamValue, SystemFile, VarRef};

use super::links::{group_links, init_order, Link};
use super::metrics::MetricSet;
use super::output::OutputColumns;
use super::types::{config_error, MasterError, VarInfo, VarType};
use super::{Prepared, Unit};

/// Checks that `pname` of `u` can be set before initialisation to `value`.
pub fn check_parameter(u: &Unit, pname: &str, value: &ParamValue) -> Result<(), MasterError> {
    let name = &u.name;
    let what = format!("fmus.{name}.parameters.{pname}");
    let v = u
        .var(pname)
        .ok_or_else(|| config_error(format!("{what}: FMU '{name}' has no variable '{pname}'")))?;
    if !matches!(v.causality, Causality::Parameter | Causality::Input) {
        return Err(config_error(format!(
            "{what}: '{pname}' has causality {:?}, not a parameter or input",
            v.causality
        )));
    }
    let ok = matches!(
        (v.ty, value),
        (VarType::Real, ParamValue::Real(_) | ParamValue::Int(_))
            | (VarType::Integer | VarType::Enumeration, ParamValue::Int(_))
            | (VarType::Boolean, ParamValue::Bool(_))
            | (VarType::String, ParamValue::Str(_))
    );
    if !ok {
        return Err(config_error(format!(
            "{what}: '{pname}' is a {} variable, got {value:?}",
            v.ty
        )));
    }
    Ok(())
}

/// Loads every FMU of the system and checks names, types and causalities.
pub fn prepare(system: SystemFile, system_dir: &Path) -> Result<Prepared, MasterError> {
    let mut units = Vec::new();
    for (name, entry) in &system.fmus {
        units.push(Unit::load(name, &resolve_fmu_path(entry, system_dir))?);
    }
    let index: HashMap<&str, usize> = units
        .iter()
        .enumerate()
        .map(|(i, u)| (u.name.as_str(), i))
        .collect();
    let lookup = |what: &str, r: &VarRef| -> Result<(usize, VarInfo), MasterError> {
        let (inst, var) = (&r.instance, &r.variable);
        let &ui = index.get(inst.as_str()).ok_or_else(|| {
            config_error(format!("{what}: no FMU instance named '{inst}' (in '{r}')"))
        })?;
        let v = units[ui].var(var).ok_or_else(|| {
            config_error(format!(
                "{what}: FMU '{inst}' has no variable '{var}' (in '{r}')"
            ))
        })?;
        Ok((ui, v.clone()))
    };

    // Parameters: the variable exists, can be set before initialisation, and the value fits.
    for (name, entry) in &system.fmus {
        let u = &units[index[name.as_str()]];
        for (pname, value) in &entry.parameters {
            check_parameter(u, pname, value)?;
        }
    }

    // Connections: output → input, same type, each input fed once.
    let mut links = Vec::new();
    let mut derivative_links = Vec::new();
    let mut fed: HashMap<(usize, u32), String> = HashMap::new();
    for (k, c) in system.connections.iter().enumerate() {
        let what = format!("connections[{k}] ({} -> {})", c.from, c.to);
        let var_ref = |s: &str| VarRef::parse(s).map_err(|e| config_error(format!("{what}: {e}")));
        let (fu, fv) = lookup(&what, &var_ref(&c.from)?)?;
        let (tu, tv) = lookup(&what, &var_ref(&c.to)?)?;
        if fv.causality != Causality::Output {
            return Err(config_error(format!(
                "{what}: '{}' has causality {:?}; a connection starts at an output",
                c.from, fv.causality
            )));
        }
        if tv.causality != Causality::Input {
            return Err(config_error(format!(
                "{what}: '{}' has causality {:?}; a connection ends at an input",
                c.to, tv.causality
            )));
        }
        if fv.ty != tv.ty {
            return Err(config_error(format!(
                "{what}: incompatible types, {} is {} but {} is {}",
                c.from, fv.ty, c.to, tv.ty
            )));
        }
        if matches!(fv.ty, VarType::String) {
            return Err(config_error(format!(
                "{what}: String connections are not supported"
            )));
        }
        if let Some(prev) = fed.insert((tu, tv.vr), c.from.clone()) {
            return Err(config_error(format!(
                "{what}: input '{}' is already fed by '{prev}'",
                c.to
            )));
        }
        if let Some(p) = system.fmus[&units[tu].name].parameters.get(&tv.name) {
            return Err(config_error(format!(
                "{what}: input '{}' is connected and also set to {p:?}",
                c.to
            )));
        }
        let link = Link {
            from: (fu, fv.vr),
            to: (tu, tv.vr),
            ty: fv.ty,
        };
        // First-order coupling where both sides can: the source's output derivative at the
        // communication point becomes the target's input derivative for the step.
        if system.experiment.input_interpolation
            && fv.ty == VarType::Real
            && matches!(fv.variability, None | Some(Variability::Continuous))
            && matches!(tv.variability, None | Some(Variability::Continuous))
            && units[fu].max_output_derivative_order() >= 1
            && units[tu].can_interpolate_inputs()
        {
            derivative_links.push(link.clone());
        }
        links.push(link);
    }

    let metrics = MetricSet::resolve(&system.metrics, &index, &lookup)?;
    let links = group_links(&links);
    Ok(Prepared {
        system,
        init_order: init_order(&links, units.len()),
        columns: OutputColumns::new(&units),
        units,
        links,
        derivative_links: group_links(&derivative_links),
        metrics,
    })
}
