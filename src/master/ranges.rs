//! The declared ranges of an FMU's Real variables: `min`, `max`, `unit` and `displayUnit` of
//! each `<Real>`, inherited from its `declaredType` where the variable does not give them, and
//! the display units' `factor`/`offset` from `<UnitDefinitions>`. The `fmi` crate's schema
//! does not read these attributes, so this module reads the unpacked `modelDescription.xml`.

use std::collections::HashMap;

use fmi::traits::FmiImport;
use quick_xml::events::{BytesStart, Event};

use super::types::{config_error, MasterError};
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

/// A display unit of a unit definition.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayUnit {
    pub name: String,
    pub factor: f64,
    pub offset: f64,
}

impl DisplayUnit {
    /// `value` (in the unit) in this display unit.
    pub fn convert(&self, value: f64) -> f64 {
        self.factor * value + self.offset
    }
}

/// The Real variables' declared ranges of one FMU, by variable name.
pub fn declared_ranges(unit: &Unit) -> Result<HashMap<String, DeclaredRange>, MasterError> {
    let path = unit.import.archive_path().join("modelDescription.xml");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        config_error(format!(
            "fmus.{}: cannot read {}: {e}",
            unit.name,
            path.display()
        ))
    })?;
    parse_ranges(&text).map_err(|e| {
        config_error(format!(
            "fmus.{}: {} of {}: {e}",
            unit.name,
            path.display(),
            unit.path.display()
        ))
    })
}

/// The attributes of a `<Real>` (or a `SimpleType`'s `<Real>`) that make its range.
#[derive(Default, Clone)]
struct RealAttrs {
    declared_type: Option<String>,
    min: Option<f64>,
    max: Option<f64>,
    unit: Option<String>,
    display_unit: Option<String>,
}

fn attr(e: &BytesStart, name: &[u8]) -> Result<Option<String>, String> {
    for a in e.attributes() {
        let a = a.map_err(|err| err.to_string())?;
        if a.key.as_ref() == name {
            let v = a.unescape_value().map_err(|err| err.to_string())?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

fn number(e: &BytesStart, name: &[u8]) -> Result<Option<f64>, String> {
    match attr(e, name)? {
        None => Ok(None),
        Some(s) => s.trim().parse::<f64>().map(Some).map_err(|_| {
            format!(
                "attribute {}=\"{s}\" is not a number",
                String::from_utf8_lossy(name)
            )
        }),
    }
}

fn real_attrs(e: &BytesStart) -> Result<RealAttrs, String> {
    Ok(RealAttrs {
        declared_type: attr(e, b"declaredType")?,
        min: number(e, b"min")?,
        max: number(e, b"max")?,
        unit: attr(e, b"unit")?,
        display_unit: attr(e, b"displayUnit")?,
    })
}

/// Reads the ranges out of a model description's text.
pub fn parse_ranges(xml: &str) -> Result<HashMap<String, DeclaredRange>, String> {
    let mut reader = quick_xml::Reader::from_str(xml);
    // unit name -> its display units
    let mut units: HashMap<String, Vec<DisplayUnit>> = HashMap::new();
    let mut types: HashMap<String, RealAttrs> = HashMap::new();
    let mut vars: Vec<(String, RealAttrs)> = Vec::new();
    let (mut current_unit, mut current_type, mut current_var) = (None, None, None);
    loop {
        let ev = reader.read_event().map_err(|e| e.to_string())?;
        let (e, empty) = match &ev {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) => {
                match e.name().as_ref() {
                    b"Unit" => current_unit = None,
                    b"SimpleType" => current_type = None,
                    b"ScalarVariable" => current_var = None,
                    _ => {}
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        match e.name().as_ref() {
            b"Unit" if !empty => current_unit = attr(e, b"name")?,
            b"DisplayUnit" => {
                if let (Some(u), Some(name)) = (&current_unit, attr(e, b"name")?) {
                    units.entry(u.clone()).or_default().push(DisplayUnit {
                        name,
                        factor: number(e, b"factor")?.unwrap_or(1.0),
                        offset: number(e, b"offset")?.unwrap_or(0.0),
                    });
                }
            }
            b"SimpleType" if !empty => current_type = attr(e, b"name")?,
            b"ScalarVariable" if !empty => current_var = attr(e, b"name")?,
            b"Real" => {
                let a = real_attrs(e)?;
                if let Some(v) = &current_var {
                    vars.push((v.clone(), a));
                } else if let Some(t) = &current_type {
                    types.insert(t.clone(), a);
                }
            }
            _ => {}
        }
    }
    let mut out = HashMap::new();
    for (name, a) in vars {
        let base = a
            .declared_type
            .as_ref()
            .and_then(|t| types.get(t))
            .cloned()
            .unwrap_or_default();
        let unit = a.unit.or(base.unit);
        let display_name = a.display_unit.or(base.display_unit);
        let display = match (&unit, display_name) {
            (Some(u), Some(d)) => units
                .get(u)
                .and_then(|list| list.iter().find(|x| x.name == d))
                .cloned(),
            _ => None,
        };
        out.insert(
            name,
            DeclaredRange {
                min: a.min.or(base.min),
                max: a.max.or(base.max),
                unit,
                display,
            },
        );
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_units_and_display_units_come_from_the_variable_or_its_type() {
        let xml = r#"<fmiModelDescription>
  <UnitDefinitions>
    <Unit name="rad"><BaseUnit rad="1"/><DisplayUnit name="deg" factor="57.29577951308232"/></Unit>
    <Unit name="K"><BaseUnit K="1"/><DisplayUnit name="degC" offset="-273.15"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Angle"><Real quantity="Angle" unit="rad" displayUnit="deg"/></SimpleType>
    <SimpleType name="Temperature"><Real unit="K" displayUnit="degC" min="0.0"/></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="angle_of_attack" valueReference="13" causality="parameter">
      <Real declaredType="Angle" start="1.5707963267948966" min="0.0" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="wall" valueReference="14" causality="parameter">
      <Real declaredType="Temperature" start="300" max="2000"/>
    </ScalarVariable>
    <ScalarVariable name="planet" valueReference="1" causality="parameter"><String start="venus"/></ScalarVariable>
    <ScalarVariable name="cl" valueReference="23" causality="parameter"><Real start="0.0" unit="1"/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
        let r = parse_ranges(xml).unwrap();
        let a = &r["angle_of_attack"];
        assert_eq!(a.min, Some(0.0));
        assert_eq!(a.max, Some(std::f64::consts::FRAC_PI_2));
        assert_eq!(a.unit.as_deref(), Some("rad"));
        let d = a.display.as_ref().unwrap();
        assert_eq!(d.name, "deg");
        assert!((d.convert(std::f64::consts::FRAC_PI_2) - 90.0).abs() < 1e-12);
        let w = &r["wall"];
        assert_eq!(
            (w.min, w.max),
            (Some(0.0), Some(2000.0)),
            "min from the type"
        );
        assert_eq!(w.display.as_ref().unwrap().convert(273.15), 0.0);
        assert_eq!(
            r["cl"],
            DeclaredRange {
                unit: Some("1".into()),
                ..Default::default()
            }
        );
        assert!(!r.contains_key("planet"), "only Real variables");
        assert!(parse_ranges(
            r#"<a><ScalarVariable name="x"><Real min="low"/></ScalarVariable></a>"#
        )
        .unwrap_err()
        .contains("min=\"low\""));
    }
}
