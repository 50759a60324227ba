//! What the fuzzer needs from `modelDescription.xml`: the model identifier, the GUID, the
//! state capabilities and every scalar variable with its type, causality, variability and
//! declared range (the variable's own `min`/`max`, else its declared type's).

use quick_xml::events::Event;
use quick_xml::Reader;
use std::collections::HashMap;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Debug, Clone)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    pub ty: Type,
    pub causality: Causality,
    pub variability: Variability,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub start: Option<String>,
    /// The words its description quotes (a String parameter's keywords: "venus", "tumbling").
    pub keywords: Vec<String>,
}

/// The words between double quotes in a description.
fn quoted_words(description: &str) -> Vec<String> {
    description
        .split('"')
        .skip(1)
        .step_by(2)
        .filter(|w| !w.is_empty() && w.len() <= 40 && !w.contains(' '))
        .map(str::to_string)
        .collect()
}

impl Variable {
    /// May `fmi2Set*` be called on it in this phase (FMI 2.0.4 §4.2.4, the table's
    /// fmi2SetXXX rows: before initialization every non-constant variable with a start value,
    /// in Initialization Mode the same, in Step Mode inputs and tunable parameters)?
    pub fn settable(&self, phase: Phase) -> bool {
        let before_init_ok = self.variability != Variability::Constant
            && matches!(self.causality, Causality::Parameter | Causality::Input);
        match phase {
            Phase::Instantiated | Phase::Initialization => before_init_ok,
            Phase::Step => {
                self.causality == Causality::Input
                    || (self.causality == Causality::Parameter
                        && self.variability == Variability::Tunable)
            }
        }
    }
    /// Checked by `fmi2OK implies finite outputs`: Real outputs and calculated parameters.
    pub fn is_checked_output(&self) -> bool {
        self.ty == Type::Real
            && matches!(
                self.causality,
                Causality::Output | Causality::CalculatedParameter
            )
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    Initialization,
    Step,
}

#[derive(Debug, Clone)]
pub struct ModelDescription {
    pub model_identifier: String,
    pub guid: String,
    pub can_get_set_state: bool,
    pub can_serialize_state: bool,
    pub can_interpolate_inputs: bool,
    /// It declares `<ModelExchange>` too (the fuzzer drives the Co-Simulation interface).
    pub model_exchange: bool,
    pub max_output_derivative_order: u32,
    pub log_categories: Vec<String>,
    pub variables: Vec<Variable>,
}

fn attrs(e: &quick_xml::events::BytesStart<'_>) -> Result<HashMap<String, String>, String> {
    let mut m = HashMap::new();
    for a in e.attributes() {
        let a = a.map_err(|e| format!("modelDescription.xml: {e}"))?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        let value = a
            .unescape_value()
            .map_err(|e| format!("modelDescription.xml: {e}"))?
            .into_owned();
        m.insert(key, value);
    }
    Ok(m)
}

fn num(m: &HashMap<String, String>, k: &str) -> Result<Option<f64>, String> {
    m.get(k)
        .map(|s| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| format!("modelDescription.xml: {k}={s:?} is not a number"))
        })
        .transpose()
}

impl ModelDescription {
    pub fn parse(xml: &str) -> Result<ModelDescription, String> {
        let mut reader = Reader::from_str(xml);
        let mut md = ModelDescription {
            model_identifier: String::new(),
            guid: String::new(),
            can_get_set_state: false,
            can_serialize_state: false,
            can_interpolate_inputs: false,
            model_exchange: false,
            max_output_derivative_order: 0,
            log_categories: Vec::new(),
            variables: Vec::new(),
        };
        // (name, min, max) of each SimpleType.
        let mut types: HashMap<String, (Option<f64>, Option<f64>)> = HashMap::new();
        let mut simple_type: Option<String> = None;
        let mut var: Option<HashMap<String, String>> = None;
        loop {
            let ev = reader
                .read_event()
                .map_err(|e| format!("modelDescription.xml: {e}"))?;
            let (e, empty) = match &ev {
                Event::Start(e) => (e, false),
                Event::Empty(e) => (e, true),
                Event::End(e) => {
                    match e.name().as_ref() {
                        b"SimpleType" => simple_type = None,
                        b"ScalarVariable" => var = None,
                        _ => {}
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            let a = attrs(e)?;
            let flag = |k: &str| a.get(k).is_some_and(|v| v == "true");
            match e.name().as_ref() {
                b"fmiModelDescription" => md.guid = a.get("guid").cloned().unwrap_or_default(),
                b"CoSimulation" => {
                    md.model_identifier = a.get("modelIdentifier").cloned().unwrap_or_default();
                    md.can_get_set_state = flag("canGetAndSetFMUstate");
                    md.can_serialize_state = flag("canSerializeFMUstate");
                    md.can_interpolate_inputs = flag("canInterpolateInputs");
                    md.max_output_derivative_order = a
                        .get("maxOutputDerivativeOrder")
                        .and_then(|s| s.parse().ok())
                        .unwrap_or(0);
                }
                b"ModelExchange" => md.model_exchange = true,
                b"Category" => md.log_categories.extend(a.get("name").cloned()),
                b"SimpleType" if !empty => simple_type = a.get("name").cloned(),
                b"ScalarVariable" if !empty => var = Some(a),
                b"Real" | b"Integer" | b"Boolean" | b"String" | b"Enumeration" => {
                    let ty = match e.name().as_ref() {
                        b"Real" => Type::Real,
                        b"Integer" => Type::Integer,
                        b"Boolean" => Type::Boolean,
                        b"String" => Type::String,
                        _ => Type::Enumeration,
                    };
                    if let Some(t) = &simple_type {
                        types.insert(t.clone(), (num(&a, "min")?, num(&a, "max")?));
                    } else if let Some(v) = &var {
                        let declared = a.get("declaredType").and_then(|t| types.get(t));
                        md.variables.push(Variable {
                            name: v.get("name").cloned().unwrap_or_default(),
                            vr: v.get("valueReference").and_then(|s| s.parse().ok()).ok_or(
                                "modelDescription.xml: a variable without a valueReference",
                            )?,
                            ty,
                            causality: match v.get("causality").map(String::as_str) {
                                Some("parameter") => Causality::Parameter,
                                Some("calculatedParameter") => Causality::CalculatedParameter,
                                Some("input") => Causality::Input,
                                Some("output") => Causality::Output,
                                Some("independent") => Causality::Independent,
                                _ => Causality::Local,
                            },
                            variability: match v.get("variability").map(String::as_str) {
                                Some("constant") => Variability::Constant,
                                Some("fixed") => Variability::Fixed,
                                Some("tunable") => Variability::Tunable,
                                Some("discrete") => Variability::Discrete,
                                _ => Variability::Continuous,
                            },
                            min: num(&a, "min")?.or(declared.and_then(|d| d.0)),
                            max: num(&a, "max")?.or(declared.and_then(|d| d.1)),
                            start: a.get("start").cloned(),
                            keywords: v
                                .get("description")
                                .map(|d| quoted_words(d))
                                .unwrap_or_default(),
                        });
                    }
                }
                _ => {}
            }
        }
        if md.model_identifier.is_empty() {
            return Err("modelDescription.xml: no <CoSimulation modelIdentifier=...>".into());
        }
        Ok(md)
    }

    pub fn by_vr(&self, ty: Type, vr: u32) -> Option<&Variable> {
        self.variables.iter().find(|v| v.ty == ty && v.vr == vr)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keywords_are_the_quoted_words_of_the_description() {
        assert_eq!(
            quoted_words(r#"Attitude: "broadside" (default) or "tumbling"; "a b" is no keyword"#),
            ["broadside", "tumbling"]
        );
        assert!(quoted_words("no quotes").is_empty());
    }
    #[test]
    fn parses_types_ranges_and_causality() {
        let md = ModelDescription::parse(
            r#"<?xml version="1.0"?><fmiModelDescription guid="{g}">
<CoSimulation modelIdentifier="M" canGetAndSetFMUstate="true" canSerializeFMUstate="false"/>
<TypeDefinitions><SimpleType name="T"><Real min="1.5" max="2.5"/></SimpleType></TypeDefinitions>
<LogCategories><Category name="logAll"/></LogCategories>
<ModelVariables>
<ScalarVariable name="a" valueReference="3" causality="parameter" variability="tunable"><Real declaredType="T" start="2" max="2.25"/></ScalarVariable>
<ScalarVariable name="b" valueReference="4" causality="output"><Integer/></ScalarVariable>
</ModelVariables></fmiModelDescription>"#,
        )
        .unwrap();
        assert_eq!(
            (md.model_identifier.as_str(), md.guid.as_str()),
            ("M", "{g}")
        );
        assert!(md.can_get_set_state && !md.can_serialize_state);
        assert_eq!(md.log_categories, ["logAll"]);
        let a = &md.variables[0];
        assert_eq!(
            (a.vr, a.ty, a.min, a.max),
            (3, Type::Real, Some(1.5), Some(2.25))
        );
        assert_eq!(
            (a.causality, a.variability),
            (Causality::Parameter, Variability::Tunable)
        );
        assert!(a.settable(Phase::Step));
        let b = &md.variables[1];
        assert_eq!(
            (b.ty, b.causality, b.variability),
            (Type::Integer, Causality::Output, Variability::Continuous)
        );
        assert!(!b.settable(Phase::Instantiated));
    }
}
