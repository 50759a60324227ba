//! The FMI 2.0 rules a [`ModelInfo`] must follow ([`ModelInfo::validate`]): identity, units,
//! types, each variable (causality, variability, initial, start, unit, bounds) and the
//! `ModelStructure` dependencies. Each check appends its findings to `errs`.

use std::collections::HashSet;

use crate::variable::{
    Causality as C, Initial, ModelInfo, Start, VarType, Variability as V, Variable, MAX_VR,
};

/// Every rule the description breaks, in order.
pub(crate) fn errors(info: &ModelInfo) -> Vec<String> {
    let mut errs = Vec::new();
    identity(info, &mut errs);
    units(info, &mut errs);
    types(info, &mut errs);
    variables(info, &mut errs);
    dependencies(info, &mut errs);
    model_exchange(info, &mut errs);
    if info.capabilities.max_output_derivative_order > 1 {
        errs.push("maxOutputDerivativeOrder > 1 is not supported by the layer".into());
    }
    errs
}

fn identity(info: &ModelInfo, errs: &mut Vec<String>) {
    if info.model_identifier.is_empty()
        || !info
            .model_identifier
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_')
        || info
            .model_identifier
            .starts_with(|c: char| c.is_ascii_digit())
    {
        errs.push(format!(
            "modelIdentifier {:?} must be a non-empty C identifier",
            info.model_identifier
        ));
    }
    if info.model_name.is_empty() {
        errs.push("modelName must not be empty".into());
    }
}

fn units(info: &ModelInfo, errs: &mut Vec<String>) {
    let mut unit_names = HashSet::new();
    for u in info.units {
        if u.name.is_empty() {
            errs.push("unit with empty name".into());
        }
        if !unit_names.insert(u.name) {
            errs.push(format!("unit {:?} declared twice", u.name));
        }
    }
    for u in info.units {
        let mut seen = HashSet::new();
        for d in u.display {
            if !seen.insert(d.name) || d.name == u.name {
                errs.push(format!(
                    "unit {:?}: display unit {:?} declared twice",
                    u.name, d.name
                ));
            }
            if !(d.factor.is_finite() && d.factor != 0.0 && d.offset.is_finite()) {
                errs.push(format!(
                    "unit {:?}: display unit {:?} needs a finite non-zero factor and a finite offset",
                    u.name, d.name
                ));
            }
        }
    }
}

fn types(info: &ModelInfo, errs: &mut Vec<String>) {
    let mut type_names = HashSet::new();
    for t in info.types {
        if !type_names.insert(t.name) {
            errs.push(format!("type {:?} declared twice", t.name));
        }
        match info.units.iter().find(|u| u.name == t.unit) {
            None => errs.push(format!(
                "type {:?}: unit {:?} is not declared in the unit definitions",
                t.name, t.unit
            )),
            Some(u) => {
                if let Some(d) = t.display_unit {
                    if !u.display.iter().any(|x| x.name == d) {
                        errs.push(format!(
                            "type {:?}: display unit {d:?} is not a display unit of {:?}",
                            t.name, t.unit
                        ));
                    }
                }
            }
        }
    }
}

fn variables(info: &ModelInfo, errs: &mut Vec<String>) {
    let mut names = HashSet::new();
    let mut vrs = HashSet::new();
    let mut n_independent = 0;
    for v in info.variables {
        let id = format!("variable {:?} (vr={})", v.name, v.vr);
        if v.name.is_empty() {
            errs.push(format!("{id}: empty name"));
        }
        if !names.insert(v.name) {
            errs.push(format!("{id}: duplicate name"));
        }
        if !vrs.insert(v.vr) {
            errs.push(format!("{id}: duplicate value reference {}", v.vr));
        }
        if v.vr >= MAX_VR {
            errs.push(format!("{id}: value reference must be < {MAX_VR}"));
        }
        causality_and_initial(v, &id, errs);
        start_value(v, &id, errs);
        // independent
        if v.causality == C::Independent {
            n_independent += 1;
            if v.ty != VarType::Real || v.variability != V::Continuous {
                errs.push(format!(
                    "{id}: the independent variable must be a continuous Real"
                ));
            }
        }
        unit_and_type(info, v, &id, errs);
        bounds(v, &id, errs);
    }
    if n_independent > 1 {
        errs.push("at most one independent variable is allowed".into());
    }
}

/// Causality, variability and initial (FMI 2.0 section 2.2.7).
fn causality_and_initial(v: &Variable, id: &str, errs: &mut Vec<String>) {
    // causality/variability combinations (FMI 2.0 section 2.2.7 table)
    let legal = match v.variability {
        V::Constant => matches!(v.causality, C::Output | C::Local),
        V::Fixed | V::Tunable => {
            matches!(
                v.causality,
                C::Parameter | C::CalculatedParameter | C::Local
            )
        }
        V::Discrete => matches!(v.causality, C::Input | C::Output | C::Local),
        V::Continuous => {
            matches!(
                v.causality,
                C::Input | C::Output | C::Local | C::Independent
            )
        }
    };
    if !legal {
        errs.push(format!(
            "{id}: causality={} with variability={} is not allowed by FMI 2.0",
            v.causality.as_str(),
            v.variability.as_str()
        ));
    }
    if v.variability == V::Continuous && v.ty != VarType::Real {
        errs.push(format!(
            "{id}: only Real variables may be continuous ({} must be discrete or less)",
            v.ty.as_str()
        ));
    }
    // initial
    if let Some(i) = v.initial {
        let ok = match (v.causality, v.variability) {
            (C::Input, _) | (C::Independent, _) => false,
            (_, V::Constant) => i == Initial::Exact,
            (C::Parameter, _) => i == Initial::Exact,
            (C::CalculatedParameter, _) | (C::Local, V::Fixed | V::Tunable) => i != Initial::Exact,
            _ => true,
        };
        if !ok {
            errs.push(format!(
                "{id}: initial={} is not allowed for causality={} variability={}",
                i.as_str(),
                v.causality.as_str(),
                v.variability.as_str()
            ));
        }
    }
}

/// The start value: required, forbidden, typed, finite.
fn start_value(v: &Variable, id: &str, errs: &mut Vec<String>) {
    // start
    let needs_start = v.causality == C::Input
        || matches!(
            v.effective_initial(),
            Some(Initial::Exact) | Some(Initial::Approx)
        );
    let forbids_start =
        v.causality == C::Independent || v.effective_initial() == Some(Initial::Calculated);
    match v.start {
        None if needs_start => errs.push(format!(
            "{id}: a start value is required (causality={}, initial={})",
            v.causality.as_str(),
            v.effective_initial().map_or("none", Initial::as_str)
        )),
        Some(_) if forbids_start => errs.push(format!(
            "{id}: a start value is not allowed (causality={}, initial={})",
            v.causality.as_str(),
            v.effective_initial().map_or("none", Initial::as_str)
        )),
        Some(s) if s.var_type() != v.ty => errs.push(format!(
            "{id}: start value of type {} for a {} variable",
            s.var_type().as_str(),
            v.ty.as_str()
        )),
        _ => {}
    }
    if let Some(Start::Real(x)) = v.start {
        if !x.is_finite() {
            errs.push(format!("{id}: start value {x} is not finite"));
        }
    }
    if let Some(Start::String(s)) = v.start {
        if s.contains('\0') {
            errs.push(format!("{id}: start string contains NUL"));
        }
    }
}

/// The unit and the declared type.
fn unit_and_type(info: &ModelInfo, v: &Variable, id: &str, errs: &mut Vec<String>) {
    // unit / bounds
    match (v.ty, v.unit) {
        (VarType::Real, None) => errs.push(format!(
            "{id}: every Real needs a unit (use \"1\" for dimensionless)"
        )),
        (VarType::Real, Some(u)) if !info.units.iter().any(|d| d.name == u) => errs.push(format!(
            "{id}: unit {u:?} is not declared in the unit definitions"
        )),
        (VarType::Integer | VarType::Boolean | VarType::String, Some(_)) => {
            errs.push(format!("{id}: only Real variables may have a unit"))
        }
        _ => {}
    }
    if let Some(tn) = v.declared_type {
        match info.types.iter().find(|t| t.name == tn) {
            None => errs.push(format!("{id}: declared type {tn:?} is not defined")),
            Some(t) if v.ty != VarType::Real || v.unit != Some(t.unit) => errs.push(format!(
                "{id}: declared type {tn:?} is a Real in {:?}, the variable a {} in {:?}",
                t.unit,
                v.ty.as_str(),
                v.unit
            )),
            _ => {}
        }
    }
}

/// min and max, and the start value within them.
fn bounds(v: &Variable, id: &str, errs: &mut Vec<String>) {
    if (v.min.is_some() || v.max.is_some()) && !matches!(v.ty, VarType::Real | VarType::Integer) {
        errs.push(format!("{id}: min/max only apply to Real and Integer"));
    }
    if let (Some(lo), Some(hi)) = (v.min, v.max) {
        if lo.is_nan() || hi.is_nan() || lo > hi {
            errs.push(format!("{id}: min {lo} > max {hi}"));
        }
    }
    let start_num = match v.start {
        Some(Start::Real(x)) => Some(x),
        Some(Start::Integer(i)) => Some(i as f64),
        _ => None,
    };
    if let Some(x) = start_num {
        if v.min.is_some_and(|lo| x < lo) || v.max.is_some_and(|hi| x > hi) {
            errs.push(format!("{id}: start value {x} outside [min, max]"));
        }
    }
    if v.ty == VarType::Integer {
        for b in [v.min, v.max].into_iter().flatten() {
            if b.fract() != 0.0 || b < i32::MIN as f64 || b > i32::MAX as f64 {
                errs.push(format!("{id}: Integer bound {b} is not a 32-bit integer"));
            }
        }
    }
}

/// Model Exchange: each derivative names a continuous Real state of the table, no state has
/// two derivatives; derivatives and event indicators are continuous Reals that are not set by
/// the master (local or output); nominals are finite and > 0.
fn model_exchange(info: &ModelInfo, errs: &mut Vec<String>) {
    let mut states = HashSet::new();
    for v in info.variables {
        let id = format!("variable {:?} (vr={})", v.name, v.vr);
        let computed = v.ty == VarType::Real
            && v.variability == V::Continuous
            && matches!(v.causality, C::Local | C::Output);
        if let Some(s) = v.derivative_of {
            if !computed {
                errs.push(format!(
                    "{id}: a derivative must be a continuous Real local or output"
                ));
            }
            if !states.insert(s) {
                errs.push(format!("{id}: state vr={s} has two derivatives"));
            }
            match info.variables.iter().find(|k| k.vr == s) {
                None => errs.push(format!("{id}: derivative of vr={s}, which does not exist")),
                Some(k) => {
                    if !(k.ty == VarType::Real
                        && k.variability == V::Continuous
                        && matches!(k.causality, C::Local | C::Output))
                    {
                        errs.push(format!(
                            "{id}: the state {:?} must be a continuous Real local or output",
                            k.name
                        ));
                    }
                    if k.derivative_of.is_some() {
                        errs.push(format!(
                            "{id}: the state {:?} is itself a derivative (second-order states are not supported)",
                            k.name
                        ));
                    }
                }
            }
        }
        if v.event_indicator && !computed {
            errs.push(format!(
                "{id}: an event indicator must be a continuous Real local or output"
            ));
        }
        if v.event_indicator && !info.is_model_exchange() {
            errs.push(format!(
                "{id}: an event indicator needs Model Exchange (a continuous state)"
            ));
        }
        if let Some(n) = v.nominal {
            if v.ty != VarType::Real || !(n.is_finite() && n > 0.0) {
                errs.push(format!("{id}: nominal {n} must be a finite Real > 0"));
            }
        }
    }
}

/// Is `k` a continuous state of `info` (the target of a derivative)?
fn is_state(info: &ModelInfo, k: &Variable) -> bool {
    info.variables.iter().any(|d| d.derivative_of == Some(k.vr))
}

/// Dependencies: knowns only, each at most once.
fn dependencies(info: &ModelInfo, errs: &mut Vec<String>) {
    for v in info.variables {
        let id = format!("variable {:?} (vr={})", v.name, v.vr);
        let lists = [
            ("initial", v.initial_dependencies, true),
            ("output", v.output_dependencies, false),
        ];
        for (what, list, params_ok) in lists {
            let Some(list) = list else { continue };
            let mut seen = HashSet::new();
            for d in list {
                if !seen.insert(d) {
                    errs.push(format!("{id}: {what} dependency vr={d} listed twice"));
                }
                match info.variables.iter().find(|k| k.vr == *d) {
                    None => errs.push(format!("{id}: {what} dependency vr={d} does not exist")),
                    Some(k) => {
                        // continuous states and the time are knowns of outputs and
                        // derivatives (ME)
                        let known = k.causality == C::Input
                            || (!params_ok && (is_state(info, k) || k.causality == C::Independent))
                            || (params_ok
                                && k.causality == C::Parameter
                                && k.effective_initial() == Some(Initial::Exact));
                        if !known {
                            errs.push(format!(
                                "{id}: {what} dependency {:?} is not a known ({})",
                                k.name,
                                if params_ok {
                                    "an input or an exact parameter"
                                } else {
                                    "an input, a continuous state or the time"
                                }
                            ));
                        }
                    }
                }
            }
        }
        if v.output_dependencies.is_some() && v.causality != C::Output && v.derivative_of.is_none()
        {
            errs.push(format!(
                "{id}: output dependencies on a variable that is not an output"
            ));
        }
    }
}
