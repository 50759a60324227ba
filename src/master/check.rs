//! The system check: every FMU loaded, and the system file's parameters, connections and
//! metrics checked against the model descriptions before anything runs. A parameter (or a
//! start value of an input) must lie in the variable's declared `[min, max]`; the message
//! gives the range in the declared unit and its display unit, e.g.
//! "entry.gamma0 = 5 rad is outside [-1.5708, 1.5708] rad ([-90, 90] deg); for degrees write
//! gamma0_deg = 5".

use std::collections::{BTreeMap, HashMap};
use std::path::Path;

use fmi::fmi2::schema::{Causality, Variability};

use crate::system::{deg_key, resolve_fmu_path, Mode, ParamValue, SystemFile, VarRef, DEG_SUFFIX};

use super::links::{group_links, init_order, Link};
use super::me::{self, NamedLink};
use super::metrics::MetricSet;
use super::output::OutputColumns;
use super::text::{digits_to_tell, plain};
use super::types::{config_error, MasterError, VarInfo, VarType};
use super::{Prepared, Unit};

/// Checks that `key` of `u` can be set before initialisation to `value`: the variable exists,
/// is a parameter or an input, takes the value's type, and the value lies in its declared
/// `[min, max]`. A key `NAME_deg` sets the variable `NAME`, declared in rad, from degrees.
/// Returns the variable's name and the value to set (in the variable's unit).
pub fn resolve_parameter(
    u: &Unit,
    key: &str,
    value: &ParamValue,
) -> Result<(String, ParamValue), MasterError> {
    let name = &u.name;
    let what = format!("fmus.{name}.parameters.{key}");
    let (v, in_deg) = match (u.var(key), deg_key(key)) {
        (Some(v), _) => (v, false),
        (None, Some(base)) => {
            let v = u.var(base).ok_or_else(|| {
                config_error(format!(
                    "{what}: FMU '{name}' has no variable '{base}' (nor '{key}')"
                ))
            })?;
            if !v.is_rad() {
                let unit = v
                    .unit
                    .as_deref()
                    .map_or("no unit".to_string(), |u| format!("unit {u}"));
                return Err(config_error(format!(
                    "{what}: '{base}' is declared with {unit}, not rad; a {DEG_SUFFIX} key sets an angle in rad from degrees"
                )));
            }
            (v, true)
        }
        (None, None) => {
            return Err(config_error(format!(
                "{what}: FMU '{name}' has no variable '{key}'"
            )))
        }
    };
    if !matches!(v.causality, Causality::Parameter | Causality::Input) {
        return Err(config_error(format!(
            "{what}: '{}' has causality {}, not a parameter or input",
            v.name, v.causality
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
            "{what}: '{}' is a {} variable, got {value}",
            v.name, v.ty
        )));
    }
    if let (VarType::Integer | VarType::Enumeration, ParamValue::Int(i)) = (v.ty, value) {
        if i32::try_from(*i).is_err() {
            return Err(config_error(format!(
                "{what}: {i} does not fit a 32-bit Integer"
            )));
        }
    }
    let number = match value {
        ParamValue::Real(x) => Some(*x),
        ParamValue::Int(i) => Some(*i as f64),
        _ => None,
    };
    let Some(x) = number else {
        return Ok((v.name.clone(), value.clone()));
    };
    if in_deg {
        let rad = x.to_radians();
        check_range(u, v, key, x, true)?;
        return Ok((v.name.clone(), ParamValue::Real(rad)));
    }
    check_range(u, v, key, x, false)?;
    Ok((v.name.clone(), value.clone()))
}

/// Checks that `pname` of `u` can be set before initialisation to `value`
/// ([`resolve_parameter`]).
pub fn check_parameter(u: &Unit, pname: &str, value: &ParamValue) -> Result<(), MasterError> {
    resolve_parameter(u, pname, value).map(|_| ())
}

/// A table of parameters (the system file's of one FMU, or overrides) with every key resolved
/// to its variable and every value checked ([`resolve_parameter`]); `NAME` and `NAME_deg`
/// both given is an error.
pub fn resolve_parameters(
    u: &Unit,
    params: &BTreeMap<String, ParamValue>,
) -> Result<BTreeMap<String, ParamValue>, MasterError> {
    let mut out: BTreeMap<String, ParamValue> = BTreeMap::new();
    let mut written: BTreeMap<String, &str> = BTreeMap::new();
    for (key, value) in params {
        let (var, v) = resolve_parameter(u, key, value)?;
        if let Some(first) = written.insert(var.clone(), key) {
            return Err(config_error(format!(
                "fmus.{}.parameters: both '{first}' and '{key}' set '{var}'; keep one",
                u.name
            )));
        }
        out.insert(var, v);
    }
    Ok(out)
}

/// Checks `x` against the declared range of `v`: in the variable's unit, or in degrees when
/// the key (`key`) was written in degrees (`in_deg`).
fn check_range(u: &Unit, v: &VarInfo, key: &str, x: f64, in_deg: bool) -> Result<(), MasterError> {
    let to_key_unit = |b: f64| if in_deg { b.to_degrees() } else { b };
    let (min, max) = (v.min.map(to_key_unit), v.max.map(to_key_unit));
    let inside = min.is_none_or(|m| x >= m) && max.is_none_or(|m| x <= m);
    if inside {
        return Ok(());
    }
    let bounds: Vec<f64> = min.into_iter().chain(max).collect();
    let d = digits_to_tell(x, &bounds);
    let unit = if in_deg { "deg" } else { v.unit_text() };
    let with_unit = |s: String, unit: &str| {
        if unit.is_empty() {
            s
        } else {
            format!("{s} {unit}")
        }
    };
    // The bounds through `f` in `unit`: "[a, b] unit", or the one bound of a one-sided range.
    let shown = |f: &dyn Fn(f64) -> f64, unit: &str| -> String {
        let p = |b: f64| plain(f(b), d);
        let s = match (v.min, v.max) {
            (Some(a), Some(b)) => format!("[{}, {}]", p(a), p(b)),
            (Some(a), None) => p(a),
            (None, Some(b)) => p(b),
            (None, None) => unreachable!("a range violated has a bound"),
        };
        with_unit(s, unit)
    };
    let phrase = match (v.min, v.max) {
        (Some(_), Some(_)) => "outside",
        (Some(_), None) => "below the minimum",
        _ => "above the maximum",
    };
    // The range in the key's unit, then in the other one (rad, or the display unit).
    let mut text = format!("{phrase} {}", shown(&to_key_unit, unit));
    if in_deg {
        text += &format!(" ({})", shown(&|b| b, "rad"));
    } else if let Some(du) = v
        .display_unit
        .as_ref()
        .filter(|du| Some(du.name.as_str()) != v.unit.as_deref())
    {
        text += &format!(" ({})", shown(&|b| du.show(b), &du.name));
    }
    let mut message = format!(
        "{}.{key} = {} is {text}",
        u.name,
        with_unit(plain(x, d), unit)
    );
    // A value in degrees written for a variable in rad: well past the range in rad (not
    // just a rounding past a bound), inside it in degrees.
    if !in_deg && v.is_rad() {
        let r = x.to_radians();
        let scale = match (v.min, v.max) {
            (Some(a), Some(b)) => b - a,
            (a, b) => a.or(b).map_or(0.0, f64::abs),
        };
        let excess = v
            .min
            .map_or(0.0, |m| m - x)
            .max(v.max.map_or(0.0, |m| x - m));
        let fits = v.min.is_none_or(|m| r >= m) && v.max.is_none_or(|m| r <= m);
        if fits && excess > 0.01 * scale {
            message += &format!(
                "; for degrees write {}{DEG_SUFFIX} = {}",
                v.name,
                plain(x, d)
            );
        }
    }
    Err(config_error(message))
}

/// Loads every FMU of the system and checks names, types and causalities.
pub fn prepare(mut system: SystemFile, system_dir: &Path) -> Result<Prepared, MasterError> {
    let mode = system.experiment.mode;
    let mut units = Vec::new();
    for (name, entry) in &system.fmus {
        units.push(Unit::load(
            name,
            &resolve_fmu_path(entry, system_dir),
            mode,
        )?);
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

    // Parameters: the variable exists, can be set before initialisation, and the value fits
    // its type and declared range; `_deg` keys become the variable in rad.
    for (name, entry) in system.fmus.iter_mut() {
        let u = &units[index[name.as_str()]];
        entry.parameters = resolve_parameters(u, &entry.parameters)?;
    }

    // Connections: output → input, same type, each input fed once.
    let mut links = Vec::new();
    let mut named = Vec::new();
    let mut derivative_links = Vec::new();
    let mut fed: HashMap<(usize, u32), String> = HashMap::new();
    for (k, c) in system.connections.iter().enumerate() {
        let what = format!("connections[{k}] ({} -> {})", c.from, c.to);
        let var_ref = |s: &str| VarRef::parse(s).map_err(|e| config_error(format!("{what}: {e}")));
        let (fu, fv) = lookup(&what, &var_ref(&c.from)?)?;
        let (tu, tv) = lookup(&what, &var_ref(&c.to)?)?;
        if fv.causality != Causality::Output {
            return Err(config_error(format!(
                "{what}: '{}' has causality {}; a connection starts at an output",
                c.from, fv.causality
            )));
        }
        if tv.causality != Causality::Input {
            return Err(config_error(format!(
                "{what}: '{}' has causality {}; a connection ends at an input",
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
                "{what}: input '{}' is connected and also set to {p}",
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
        let continuous =
            |v: &VarInfo| matches!(v.variability, None | Some(Variability::Continuous));
        named.push(NamedLink {
            link: link.clone(),
            from: c.from.clone(),
            to: c.to.clone(),
            from_var: units[fu].var_index(&fv.name).expect("looked up"),
            to_var: units[tu].var_index(&tv.name).expect("looked up"),
            continuous: fv.ty == VarType::Real && continuous(&fv) && continuous(&tv),
        });
        if mode == Mode::CoSimulation
            && system.experiment.input_interpolation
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
    // Model Exchange evaluates the connections without delay: they need an order, and an
    // algebraic loop (outputs feeding back to their own inputs at once) is refused.
    let me_plan = match mode {
        Mode::ModelExchange => Some(me::plan(&units, &named)?),
        Mode::CoSimulation => None,
    };
    let links = group_links(&links);
    Ok(Prepared {
        me_plan,
        system,
        init_order: init_order(&links, units.len()),
        columns: OutputColumns::new(&units),
        units,
        links,
        derivative_links: group_links(&derivative_links),
        metrics,
    })
}
