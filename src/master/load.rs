//! Loading one FMU: its model description, read into [`VarInfo`]s.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::schema::Fmi2ModelDescription;
use fmi::fmi2::schema::ScalarVariableElement;
use fmi::traits::FmiImport;

use super::types::{config_error, DisplayUnit, MasterError, VarInfo, VarType};
use crate::system::Mode;

/// One loaded FMU (not yet instantiated).
pub struct Unit {
    pub name: String,
    pub path: PathBuf,
    pub(crate) import: Fmi2Import,
    pub vars: Vec<VarInfo>,
    by_name: HashMap<String, usize>,
    /// `<ModelStructure><Outputs>`: per output (index into `vars`), the variables it depends
    /// on directly (indices into `vars`), or None when `dependencies` is absent (it depends
    /// on every known).
    pub(crate) output_dependencies: HashMap<usize, Option<Vec<usize>>>,
}

impl Unit {
    /// Loads the FMU for `mode`: it must declare that interface (`<CoSimulation>` or
    /// `<ModelExchange>`).
    pub(crate) fn load(name: &str, path: &Path, mode: Mode) -> Result<Unit, MasterError> {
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
        match mode {
            Mode::CoSimulation if md.co_simulation.is_none() => {
                return Err(config_error(format!(
                    "fmus.{name}: {} is not a Co-Simulation FMU",
                    path.display()
                )));
            }
            Mode::ModelExchange if md.model_exchange.is_none() => {
                return Err(config_error(format!(
                    "fmus.{name}: {} is not a Model Exchange FMU (its modelDescription.xml has no <ModelExchange>); experiment.mode = \"model-exchange\" needs one, or run the system in co-simulation",
                    path.display()
                )));
            }
            _ => {}
        }
        // The `fmi` crate's schema keeps only `declaredType` and `start` of a variable's type
        // element: its unit and range are read from the description itself.
        let xml_path = import.archive_path().join("modelDescription.xml");
        let (declared, outputs) = std::fs::read_to_string(&xml_path)
            .map_err(|e| e.to_string())
            .and_then(|xml| Ok((declared_attributes(&xml)?, output_dependencies(&xml)?)))
            .map_err(|e| {
                config_error(format!(
                    "fmus.{name}: cannot read the modelDescription.xml of {}: {e}",
                    path.display()
                ))
            })?;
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
            let own = declared.get(&sv.name).cloned().unwrap_or_default();
            let a = own.or_type(md);
            by_name.insert(sv.name.clone(), vars.len());
            vars.push(VarInfo {
                name: sv.name.clone(),
                vr: sv.value_reference,
                ty,
                causality: sv.causality.clone(),
                variability: sv.variability,
                min: a.min,
                max: a.max,
                display_unit: a.display_unit(md),
                unit: a.unit,
            });
        }
        let n = vars.len();
        let in_range = |i: usize| {
            (1..=n).contains(&i).then_some(i - 1).ok_or_else(|| {
                config_error(format!(
                    "fmus.{name}: the ModelStructure of {} names variable index {i}, outside 1..={n}",
                    path.display()
                ))
            })
        };
        let mut output_dependencies = HashMap::new();
        for (out, deps) in outputs {
            let deps = deps
                .map(|d| d.into_iter().map(in_range).collect::<Result<Vec<_>, _>>())
                .transpose()?;
            output_dependencies.insert(in_range(out)?, deps);
        }
        Ok(Unit {
            name: name.to_string(),
            path: path.to_path_buf(),
            import,
            vars,
            by_name,
            output_dependencies,
        })
    }

    /// The `modelIdentifier` of the interface `mode` (empty when the FMU lacks it: refused
    /// by [`Unit::load`]).
    pub(crate) fn model_identifier(&self, mode: Mode) -> String {
        let md = self.import.model_description();
        match mode {
            Mode::CoSimulation => md
                .co_simulation
                .as_ref()
                .map(|c| c.model_identifier.clone()),
            Mode::ModelExchange => md
                .model_exchange
                .as_ref()
                .map(|m| m.model_identifier.clone()),
        }
        .unwrap_or_default()
    }

    /// Whether the output `output` (index into `vars`) depends directly on the input `input`
    /// (ModelStructure `<Outputs>`; an output without a `dependencies` list depends on every
    /// input, as FMI 2.0 says; an output not listed depends on none).
    pub(crate) fn output_depends_on(&self, output: usize, input: usize) -> bool {
        match self.output_dependencies.get(&output) {
            Some(None) => true,
            Some(Some(d)) => d.contains(&input),
            None => false,
        }
    }

    /// The index into `vars` of the variable `name`.
    pub(crate) fn var_index(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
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

/// The unit and range attributes of a variable's type element (`<Real>`, `<Integer>`).
#[derive(Debug, Clone, Default, PartialEq)]
struct Declared {
    declared_type: Option<String>,
    unit: Option<String>,
    display_unit: Option<String>,
    min: Option<f64>,
    max: Option<f64>,
}

impl Declared {
    /// The attributes the variable leaves out, from its `declaredType`.
    fn or_type(self, md: &Fmi2ModelDescription) -> Declared {
        use fmi::fmi2::schema::SimpleTypeElement;
        let simple = self.declared_type.as_ref().and_then(|t| {
            md.type_definitions
                .as_ref()?
                .types
                .iter()
                .find(|s| &s.name == t)
        });
        let (unit, display_unit, min, max) = match simple.map(|s| &s.elem) {
            Some(SimpleTypeElement::Real(r)) => {
                (r.unit.clone(), r.display_unit.clone(), r.min, r.max)
            }
            Some(SimpleTypeElement::Integer(i)) => (None, None, i.min, i.max),
            _ => (None, None, None, None),
        };
        Declared {
            unit: self.unit.or(unit),
            display_unit: self.display_unit.or(display_unit),
            min: self.min.or(min),
            max: self.max.or(max),
            declared_type: self.declared_type,
        }
    }

    /// The display unit with its conversion, if the unit definitions give it.
    fn display_unit(&self, md: &Fmi2ModelDescription) -> Option<DisplayUnit> {
        let (unit, shown) = (self.unit.as_ref()?, self.display_unit.as_ref()?);
        let u = md
            .unit_definitions
            .as_ref()?
            .units
            .iter()
            .find(|u| &u.name == unit)?;
        let d = u.display_unit.iter().find(|d| &d.name == shown)?;
        if d.inverse == Some(true) {
            return None;
        }
        Some(DisplayUnit {
            name: d.name.clone(),
            factor: d.factor.unwrap_or(1.0),
            offset: d.offset.unwrap_or(0.0),
        })
    }
}

/// `<ModelStructure><Outputs>`: every `Unknown`'s `index` with its `dependencies` (1-based
/// ScalarVariable indices; None when the attribute is absent).
#[allow(clippy::type_complexity)]
fn output_dependencies(xml: &str) -> Result<Vec<(usize, Option<Vec<usize>>)>, String> {
    use quick_xml::events::Event;
    let mut r = quick_xml::Reader::from_str(xml);
    let mut out = Vec::new();
    let (mut in_structure, mut in_outputs) = (false, false);
    loop {
        let (e, empty) = match r.read_event().map_err(|e| e.to_string())? {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) => {
                match e.name().as_ref() {
                    b"ModelStructure" => in_structure = false,
                    b"Outputs" => in_outputs = false,
                    _ => {}
                }
                continue;
            }
            Event::Eof => return Ok(out),
            _ => continue,
        };
        match e.name().as_ref() {
            b"ModelStructure" => in_structure = !empty,
            b"Outputs" if in_structure => in_outputs = !empty,
            b"Unknown" if in_outputs => {
                let (mut index, mut deps) = (None, None);
                for a in e.attributes() {
                    let a = a.map_err(|e| e.to_string())?;
                    let v = a.unescape_value().map_err(|e| e.to_string())?;
                    let list = || -> Result<Vec<usize>, String> {
                        v.split_whitespace()
                            .map(|i| {
                                i.parse::<usize>()
                                    .map_err(|_| format!("Outputs: \"{i}\" is not an index"))
                            })
                            .collect()
                    };
                    match a.key.as_ref() {
                        b"index" => index = list()?.first().copied(),
                        b"dependencies" => deps = Some(list()?),
                        _ => {}
                    }
                }
                let index = index.ok_or("Outputs: an Unknown without an index")?;
                out.push((index, deps));
            }
            _ => {}
        }
    }
}

/// The `<Real>`/`<Integer>` attributes of every `ScalarVariable`, by variable name.
fn declared_attributes(xml: &str) -> Result<HashMap<String, Declared>, String> {
    use quick_xml::events::Event;
    let mut r = quick_xml::Reader::from_str(xml);
    let mut out = HashMap::new();
    let mut current: Option<String> = None;
    loop {
        let e = match r.read_event().map_err(|e| e.to_string())? {
            Event::Start(e) | Event::Empty(e) => e,
            Event::End(e) if e.name().as_ref() == b"ScalarVariable" => {
                current = None;
                continue;
            }
            Event::Eof => return Ok(out),
            _ => continue,
        };
        let mut attrs = HashMap::new();
        for a in e.attributes() {
            let a = a.map_err(|e| e.to_string())?;
            let v = a.unescape_value().map_err(|e| e.to_string())?;
            attrs.insert(a.key.as_ref().to_vec(), v.into_owned());
        }
        let number = |key: &[u8]| -> Result<Option<f64>, String> {
            attrs
                .get(key)
                .map(|v| {
                    v.trim().parse::<f64>().map_err(|_| {
                        format!("{}=\"{v}\" is not a number", String::from_utf8_lossy(key))
                    })
                })
                .transpose()
        };
        match e.name().as_ref() {
            b"ScalarVariable" => current = attrs.get(b"name".as_slice()).cloned(),
            b"Real" | b"Integer" => {
                if let Some(name) = &current {
                    let d = Declared {
                        declared_type: attrs.get(b"declaredType".as_slice()).cloned(),
                        unit: attrs.get(b"unit".as_slice()).cloned(),
                        display_unit: attrs.get(b"displayUnit".as_slice()).cloned(),
                        min: number(b"min")?,
                        max: number(b"max")?,
                    };
                    out.insert(name.clone(), d);
                }
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The variable's own attributes, and those it leaves to its declared type.
    #[test]
    fn units_and_ranges_are_read_from_the_variable_and_its_type() {
        let xml = r#"<fmiModelDescription><ModelVariables>
            <ScalarVariable name="gamma0" valueReference="32" causality="parameter">
              <Real declaredType="Angle" start="0.0" unit="rad" displayUnit="deg" min="-1.5" max="1.5"/>
            </ScalarVariable>
            <ScalarVariable name="n" valueReference="1"><Integer min="0" max="3"/></ScalarVariable>
            <ScalarVariable name="s" valueReference="2"><String start="a"/></ScalarVariable>
          </ModelVariables></fmiModelDescription>"#;
        let d = declared_attributes(xml).unwrap();
        assert_eq!(
            d["gamma0"],
            Declared {
                declared_type: Some("Angle".into()),
                unit: Some("rad".into()),
                display_unit: Some("deg".into()),
                min: Some(-1.5),
                max: Some(1.5),
            }
        );
        assert_eq!((d["n"].min, d["n"].max), (Some(0.0), Some(3.0)));
        assert!(!d.contains_key("s"));
        let e = declared_attributes(&xml.replace("max=\"3\"", "max=\"three\"")).unwrap_err();
        assert_eq!(e, "max=\"three\" is not a number");
    }

    /// Outputs' dependencies: a list, an empty list (none) and no attribute (every known);
    /// the Derivatives and InitialUnknowns lists are not outputs.
    #[test]
    fn output_dependencies_distinguish_none_from_all() {
        let xml = r#"<fmiModelDescription><ModelStructure>
            <Outputs><Unknown index="5" dependencies="4 2"/><Unknown index="7" dependencies=""/>
              <Unknown index="9"/></Outputs>
            <Derivatives><Unknown index="3" dependencies="2"/></Derivatives>
            <InitialUnknowns><Unknown index="5" dependencies="1"/></InitialUnknowns>
          </ModelStructure></fmiModelDescription>"#;
        assert_eq!(
            output_dependencies(xml).unwrap(),
            vec![(5, Some(vec![4, 2])), (7, Some(vec![])), (9, None)]
        );
    }
}
