//! The units of the compared variables, from the FMUs' model descriptions: a Real's `unit`
//! and `displayUnit` (or its `declaredType`'s), the display unit's `factor` and `offset`
//! from `<UnitDefinitions>`.
//!
//! The values of a check (got, reference, error, tolerance) are shown in the variable's
//! `unit`, the unit of its `rtol`/`atol`; the abscissa in its display unit (an altitude in km).

use std::collections::BTreeMap;
use std::path::Path;

use quick_xml::events::{BytesStart, Event};

/// A unit, as a model description declares it.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Unit {
    /// The unit of the values ("m/s"); empty when dimensionless ("1") or not given.
    pub name: String,
    /// The display unit, if the variable names one: display = factor · value + offset.
    pub display: Option<DisplayUnit>,
}

/// A `<DisplayUnit>`.
#[derive(Debug, Clone, PartialEq)]
pub struct DisplayUnit {
    pub name: String,
    pub factor: f64,
    pub offset: f64,
}

impl Unit {
    /// A unit without a display unit.
    pub fn plain(name: &str) -> Unit {
        Unit {
            name: if name == "1" {
                String::new()
            } else {
                name.into()
            },
            display: None,
        }
    }

    /// `x` (in [`Unit::name`]) in the display unit, and that unit's name.
    pub fn to_display(&self, x: f64) -> (f64, &str) {
        match &self.display {
            Some(d) => (d.factor * x + d.offset, d.name.as_str()),
            None => (x, self.name.as_str()),
        }
    }
}

/// A `<Real>`'s (unit, displayUnit).
type Declared = (Option<String>, Option<String>);

/// The unit of every Real variable of a model description, by name.
pub fn units_of_description(xml: &str) -> Result<BTreeMap<String, Unit>, String> {
    // Unit name -> its display units; SimpleType name -> (unit, displayUnit); the variables'
    // own (unit, displayUnit, declaredType).
    let mut displays: BTreeMap<String, Vec<DisplayUnit>> = BTreeMap::new();
    let mut types: BTreeMap<String, Declared> = BTreeMap::new();
    let mut vars: Vec<(String, Declared, Option<String>)> = Vec::new();
    let (mut unit, mut simple_type, mut variable) = (None::<String>, None::<String>, None);
    let mut r = quick_xml::Reader::from_str(xml);
    loop {
        let ev = r.read_event().map_err(|e| e.to_string())?;
        let (e, empty) = match &ev {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) => {
                match e.name().as_ref() {
                    b"Unit" => unit = None,
                    b"SimpleType" => simple_type = None,
                    b"ScalarVariable" => variable = None,
                    _ => {}
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        match e.name().as_ref() {
            b"Unit" if !empty => unit = attr(e, "name")?,
            b"DisplayUnit" => {
                if let (Some(u), Some(name)) = (&unit, attr(e, "name")?) {
                    let number = |key: &str, default: f64| -> Result<f64, String> {
                        attr(e, key)?.map_or(Ok(default), |s| {
                            s.parse()
                                .map_err(|_| format!("DisplayUnit {name}: {key} = '{s}'"))
                        })
                    };
                    let d = DisplayUnit {
                        factor: number("factor", 1.0)?,
                        offset: number("offset", 0.0)?,
                        name,
                    };
                    displays.entry(u.clone()).or_default().push(d);
                }
            }
            b"SimpleType" if !empty => simple_type = attr(e, "name")?,
            b"ScalarVariable" if !empty => variable = attr(e, "name")?,
            b"Real" => {
                let (u, d) = (attr(e, "unit")?, attr(e, "displayUnit")?);
                if let Some(v) = &variable {
                    vars.push((v.clone(), (u, d), attr(e, "declaredType")?));
                } else if let Some(t) = &simple_type {
                    types.insert(t.clone(), (u, d));
                }
            }
            _ => {}
        }
    }
    let mut out = BTreeMap::new();
    for (name, (u, d), declared) in vars {
        let from_type = declared.and_then(|t| types.get(&t).cloned());
        let u = u.or_else(|| from_type.as_ref().and_then(|t| t.0.clone()));
        let d = d.or_else(|| from_type.and_then(|t| t.1));
        let Some(u) = u else {
            out.insert(name, Unit::default());
            continue;
        };
        let display = d.and_then(|d| {
            displays
                .get(&u)
                .and_then(|ds| ds.iter().find(|x| x.name == d))
                .cloned()
        });
        out.insert(
            name,
            Unit {
                display,
                ..Unit::plain(&u)
            },
        );
    }
    Ok(out)
}

fn attr(e: &BytesStart, key: &str) -> Result<Option<String>, String> {
    for a in e.attributes() {
        let a = a.map_err(|e| e.to_string())?;
        if a.key.as_ref() == key.as_bytes() {
            return Ok(Some(
                a.unescape_value().map_err(|e| e.to_string())?.into_owned(),
            ));
        }
    }
    Ok(None)
}

/// The units of an unpacked FMU (its folder's `modelDescription.xml`).
pub fn units_of_fmu_folder(dir: &Path) -> Result<BTreeMap<String, Unit>, String> {
    let path = dir.join("modelDescription.xml");
    let xml = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    units_of_description(&xml).map_err(|e| format!("{}: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_come_from_the_variable_or_its_declared_type() {
        let xml = r#"<?xml version="1.0"?>
<fmiModelDescription>
  <UnitDefinitions>
    <Unit name="m"><BaseUnit m="1"/><DisplayUnit name="km" factor="0.001"/></Unit>
    <Unit name="K"><BaseUnit K="1"/><DisplayUnit name="degC" offset="-273.15"/></Unit>
  </UnitDefinitions>
  <TypeDefinitions>
    <SimpleType name="Altitude"><Real quantity="Length" unit="m" displayUnit="km"/></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="altitude" valueReference="1"><Real declaredType="Altitude"/></ScalarVariable>
    <ScalarVariable name="velocity" valueReference="2"><Real unit="m/s"/></ScalarVariable>
    <ScalarVariable name="mach" valueReference="3"><Real unit="1"/></ScalarVariable>
    <ScalarVariable name="t" valueReference="4"><Real unit="K" displayUnit="degC"/></ScalarVariable>
    <ScalarVariable name="regime" valueReference="5"><Integer/></ScalarVariable>
  </ModelVariables>
</fmiModelDescription>"#;
        let u = units_of_description(xml).unwrap();
        let (km, name) = u["altitude"].to_display(149_920.0);
        assert!((km - 149.92).abs() < 1e-12 && name == "km", "{km} {name}");
        assert_eq!(u["altitude"].name, "m");
        assert_eq!(u["velocity"], Unit::plain("m/s"));
        assert_eq!(u["mach"].name, "");
        assert_eq!(u["t"].to_display(300.0).1, "degC");
        assert!((u["t"].to_display(300.0).0 - 26.85).abs() < 1e-12);
        assert!(!u.contains_key("regime"), "only Reals have units");
    }
}
