//! `modelDescription.xml` generated from the [`ModelInfo`] table with
//! quick-xml + serde.

use crate::error::PackageError;
use crate::guid::guid;
use crate::log::LOG_CATEGORIES;
use crate::model::Model;
use crate::variable::{Causality, Initial, ModelInfo, Start, VarType, Variable};
use serde::Serialize;

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct Fmd {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@description", skip_serializing_if = "str::is_empty")]
    description: &'static str,
    #[serde(rename = "@author", skip_serializing_if = "str::is_empty")]
    author: &'static str,
    #[serde(rename = "@version", skip_serializing_if = "str::is_empty")]
    version: &'static str,
    #[serde(rename = "@copyright", skip_serializing_if = "str::is_empty")]
    copyright: &'static str,
    #[serde(rename = "@license", skip_serializing_if = "str::is_empty")]
    license: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'static str,
    #[serde(
        rename = "@generationDateAndTime",
        skip_serializing_if = "Option::is_none"
    )]
    generation_date_and_time: Option<String>,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "@numberOfEventIndicators")]
    n_event_indicators: usize,
    #[serde(rename = "ModelExchange", skip_serializing_if = "Option::is_none")]
    model_exchange: Option<ModelEx>,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSim,
    #[serde(rename = "UnitDefinitions", skip_serializing_if = "Option::is_none")]
    units: Option<Units>,
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Option::is_none")]
    types: Option<Types>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCats,
    #[serde(rename = "DefaultExperiment", skip_serializing_if = "Option::is_none")]
    default_experiment: Option<DefExp>,
    #[serde(rename = "VendorAnnotations", skip_serializing_if = "Option::is_none")]
    vendor_annotations: Option<VendorAnnotations>,
    #[serde(rename = "ModelVariables")]
    variables: Vars,
    #[serde(rename = "ModelStructure")]
    structure: Structure,
}

#[derive(Serialize)]
struct CoSim {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canInterpolateInputs")]
    interpolate_inputs: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    asynchronous: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

/// `<ModelExchange>`: the same binary (`modelIdentifier`) and the same capabilities as
/// `<CoSimulation>`; `fmi2CompletedIntegratorStep` is needed (a model may record at the
/// accepted points, see `ModelExchange::completed_integrator_step`).
#[derive(Serialize)]
struct ModelEx {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@completedIntegratorStepNotNeeded")]
    completed_integrator_step_not_needed: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
struct Units {
    #[serde(rename = "Unit")]
    units: Vec<Unit>,
}

#[derive(Serialize)]
struct Unit {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit", skip_serializing_if = "Option::is_none")]
    base: Option<Base>,
    #[serde(rename = "DisplayUnit", skip_serializing_if = "Vec::is_empty")]
    display: Vec<Display>,
}

#[derive(Serialize)]
struct Display {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@factor", skip_serializing_if = "Option::is_none")]
    factor: Option<R>,
    #[serde(rename = "@offset", skip_serializing_if = "Option::is_none")]
    offset: Option<R>,
}

#[derive(Serialize)]
struct Types {
    #[serde(rename = "SimpleType")]
    types: Vec<SimpleType>,
}

#[derive(Serialize)]
struct SimpleType {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "Real")]
    real: TypeReal,
}

#[derive(Serialize)]
struct TypeReal {
    #[serde(rename = "@quantity")]
    quantity: &'static str,
    #[serde(rename = "@unit")]
    unit: &'static str,
    #[serde(rename = "@displayUnit", skip_serializing_if = "Option::is_none")]
    display_unit: Option<&'static str>,
}

#[derive(Serialize)]
struct Base {
    #[serde(rename = "@kg", skip_serializing_if = "is_zero")]
    kg: i32,
    #[serde(rename = "@m", skip_serializing_if = "is_zero")]
    m: i32,
    #[serde(rename = "@s", skip_serializing_if = "is_zero")]
    s: i32,
    #[serde(rename = "@A", skip_serializing_if = "is_zero")]
    a: i32,
    #[serde(rename = "@K", skip_serializing_if = "is_zero")]
    k: i32,
    #[serde(rename = "@mol", skip_serializing_if = "is_zero")]
    mol: i32,
    #[serde(rename = "@cd", skip_serializing_if = "is_zero")]
    cd: i32,
    #[serde(rename = "@rad", skip_serializing_if = "is_zero")]
    rad: i32,
    #[serde(rename = "@factor", skip_serializing_if = "Option::is_none")]
    factor: Option<R>,
    #[serde(rename = "@offset", skip_serializing_if = "Option::is_none")]
    offset: Option<R>,
}

/// A Real attribute, written in Rust's shortest round-trip form with an
/// exponent for very large/small magnitudes (`1e300`, `0.1`, `3.0`).
struct R(f64);

impl Serialize for R {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(&format_args!("{:?}", self.0))
    }
}

fn is_zero(x: &i32) -> bool {
    *x == 0
}

#[derive(Serialize)]
struct LogCats {
    #[serde(rename = "Category")]
    cats: Vec<LogCat>,
}

#[derive(Serialize)]
struct LogCat {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
struct DefExp {
    #[serde(rename = "@startTime", skip_serializing_if = "Option::is_none")]
    start_time: Option<R>,
    #[serde(rename = "@stopTime", skip_serializing_if = "Option::is_none")]
    stop_time: Option<R>,
    #[serde(rename = "@tolerance", skip_serializing_if = "Option::is_none")]
    tolerance: Option<R>,
    #[serde(rename = "@stepSize", skip_serializing_if = "Option::is_none")]
    step_size: Option<R>,
}

/// `<VendorAnnotations><Tool name="aem-fmu"><Build id="..."/></Tool></VendorAnnotations>`: the
/// build id of a packaged FMU (FMI 2.0 puts tool-specific data there, between
/// DefaultExperiment and ModelVariables; other tools ignore it).
#[derive(Serialize)]
struct VendorAnnotations {
    #[serde(rename = "Tool")]
    tool: Tool,
}

#[derive(Serialize)]
struct Tool {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "Build")]
    build: Build,
}

#[derive(Serialize)]
struct Build {
    #[serde(rename = "@id")]
    id: String,
}

/// The `name` of the `Tool` annotation holding the build id.
pub const ANNOTATION_TOOL: &str = "aem-fmu";

#[derive(Serialize)]
struct Vars {
    #[serde(rename = "ScalarVariable")]
    vars: Vec<ScalarVariable>,
}

#[derive(Serialize)]
struct ScalarVariable {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@valueReference")]
    vr: u32,
    #[serde(rename = "@description", skip_serializing_if = "str::is_empty")]
    description: &'static str,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
    #[serde(rename = "$value")]
    typed: Typed,
}

#[derive(Serialize)]
enum Typed {
    Real(RealAttrs),
    Integer(Num<i32>),
    Boolean(Plain<bool>),
    String(Plain<&'static str>),
}

#[derive(Serialize)]
struct RealAttrs {
    #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
    declared_type: Option<&'static str>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<R>,
    #[serde(rename = "@derivative", skip_serializing_if = "Option::is_none")]
    derivative: Option<usize>,
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    unit: Option<&'static str>,
    #[serde(rename = "@displayUnit", skip_serializing_if = "Option::is_none")]
    display_unit: Option<&'static str>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<R>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<R>,
    #[serde(rename = "@nominal", skip_serializing_if = "Option::is_none")]
    nominal: Option<R>,
}

#[derive(Serialize)]
struct Num<T> {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<T>,
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    unit: Option<&'static str>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<T>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<T>,
}

#[derive(Serialize)]
struct Plain<T> {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<T>,
}

#[derive(Serialize)]
struct Structure {
    #[serde(rename = "Outputs", skip_serializing_if = "Option::is_none")]
    outputs: Option<Unknowns>,
    #[serde(rename = "Derivatives", skip_serializing_if = "Option::is_none")]
    derivatives: Option<Unknowns>,
    #[serde(rename = "InitialUnknowns", skip_serializing_if = "Option::is_none")]
    initial_unknowns: Option<Unknowns>,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<Unknown>,
}

#[derive(Serialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: usize,
    /// Space-separated 1-based indices of the knowns, ascending (`""`: none).
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
    /// `dependent` for each of `dependencies` (no particular structure: the models are
    /// nonlinear in their knowns); absent where `dependencies` is empty or absent.
    #[serde(rename = "@dependenciesKind", skip_serializing_if = "Option::is_none")]
    dependencies_kind: Option<String>,
}

impl Unknown {
    /// The unknown at (0-based) table position `i`, depending on the value references `vrs`.
    fn new(info: &ModelInfo, i: usize, vrs: Option<&[u32]>) -> Self {
        let dependencies = dependency_indices(info, vrs);
        let n = dependencies
            .as_deref()
            .map_or(0, |d| d.split_whitespace().count());
        Unknown {
            index: i + 1,
            dependencies,
            dependencies_kind: (n > 0).then(|| vec!["dependent"; n].join(" ")),
        }
    }
}

fn unknowns(list: Vec<Unknown>) -> Option<Unknowns> {
    (!list.is_empty()).then_some(Unknowns { unknowns: list })
}

/// The `dependencies` attribute for the value references `vrs`.
fn dependency_indices(info: &ModelInfo, vrs: Option<&[u32]>) -> Option<String> {
    let vrs = vrs?;
    let mut idx: Vec<usize> = vrs
        .iter()
        .filter_map(|vr| info.variables.iter().position(|v| v.vr == *vr))
        .map(|i| i + 1)
        .collect();
    idx.sort_unstable();
    Some(
        idx.iter()
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(" "),
    )
}

/// `generationDateAndTime` (xs:dateTime, UTC) of a Unix time in seconds.
pub fn generation_date_and_time(unix_seconds: i64) -> Result<String, PackageError> {
    let date = |e: &dyn std::fmt::Display| PackageError::Date {
        seconds: unix_seconds,
        reason: e.to_string(),
    };
    let t = time::OffsetDateTime::from_unix_timestamp(unix_seconds).map_err(|e| date(&e))?;
    t.format(&time::format_description::well_known::Rfc3339)
        .map_err(|e| date(&e))
}

/// Generate `modelDescription.xml` for `info`.
///
/// Panics with the table errors if the table is invalid (use
/// [`ModelInfo::validate`] for a `Result`).
pub fn model_description_xml_for(info: &ModelInfo) -> String {
    model_description_xml_dated_for(info, None)
}

/// [`model_description_xml_for`] with a `generationDateAndTime` (the
/// packaged FMUs carry one; the checked-in descriptions do not, so that they
/// do not change with every commit).
pub fn model_description_xml_dated_for(info: &ModelInfo, date: Option<&str>) -> String {
    model_description_with_guid(info, &guid(info), date, None)
}

/// The packaged description: [`model_description_xml_dated_for`] plus, with a `build_id`,
/// `<VendorAnnotations><Tool name="aem-fmu"><Build id="<build_id>"/></Tool></VendorAnnotations>`
/// (the id of the sources its binary was built from; see [`crate::build_id`]). Neither the
/// date nor the build id goes into the GUID.
pub fn model_description_xml_packaged_for(
    info: &ModelInfo,
    date: Option<&str>,
    build_id: Option<&str>,
) -> String {
    model_description_with_guid(info, &guid(info), date, build_id)
}

/// The build id in a description's `<VendorAnnotations><Tool name="aem-fmu"><Build id=.../>`,
/// if any; an error if the XML cannot be read.
pub fn build_id_of_description(xml: &str) -> Result<Option<String>, PackageError> {
    let bad = |e: &dyn std::fmt::Display| PackageError::Description {
        path: None,
        reason: e.to_string(),
    };
    use quick_xml::events::Event;
    let mut r = quick_xml::Reader::from_str(xml);
    // The open elements' names.
    let mut path: Vec<String> = Vec::new();
    let mut in_tool = false;
    loop {
        let ev = r.read_event().map_err(|e| bad(&e))?;
        let (start, empty) = match &ev {
            Event::Start(e) => (Some(e), false),
            Event::Empty(e) => (Some(e), true),
            Event::End(_) => {
                if path.pop().as_deref() == Some("Tool") {
                    in_tool = false;
                }
                continue;
            }
            Event::Eof => return Ok(None),
            _ => continue,
        };
        let e = start.expect("a start tag");
        let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
        let attr = |key: &str| -> Result<Option<String>, PackageError> {
            let bad = |e: &dyn std::fmt::Display| PackageError::Description {
                path: None,
                reason: e.to_string(),
            };
            for a in e.attributes() {
                let a = a.map_err(|e| bad(&e))?;
                if a.key.as_ref() == key.as_bytes() {
                    let v = a.unescape_value().map_err(|e| bad(&e))?;
                    return Ok(Some(v.into_owned()));
                }
            }
            Ok(None)
        };
        let parents: Vec<&str> = path.iter().map(String::as_str).collect();
        if name == "Tool"
            && parents == ["fmiModelDescription", "VendorAnnotations"]
            && attr("name")?.as_deref() == Some(ANNOTATION_TOOL)
        {
            in_tool = !empty;
        } else if name == "Build" && in_tool && parents.len() == 3 {
            return attr("id")?
                .map(Some)
                .ok_or_else(|| bad(&"<Build> without an id"));
        }
        if !empty {
            path.push(name);
        }
    }
}

/// One `ScalarVariable`.
fn scalar_variable(info: &ModelInfo, v: &Variable) -> ScalarVariable {
    let (smin, smax) = (v.min, v.max);
    let typed = match v.ty {
        VarType::Real => Typed::Real(RealAttrs {
            declared_type: v.declared_type,
            start: match v.start {
                Some(Start::Real(x)) => Some(R(x)),
                _ => None,
            },
            derivative: v
                .derivative_of
                .and_then(|s| info.variables.iter().position(|k| k.vr == s))
                .map(|i| i + 1),
            unit: v.unit,
            display_unit: v
                .declared_type
                .and_then(|t| info.types.iter().find(|d| d.name == t))
                .and_then(|d| d.display_unit),
            min: smin.map(R),
            max: smax.map(R),
            nominal: v.nominal.map(R),
        }),
        VarType::Integer => Typed::Integer(Num {
            start: match v.start {
                Some(Start::Integer(x)) => Some(x),
                _ => None,
            },
            unit: None,
            min: smin.map(|x| x as i32),
            max: smax.map(|x| x as i32),
        }),
        VarType::Boolean => Typed::Boolean(Plain {
            start: match v.start {
                Some(Start::Boolean(x)) => Some(x),
                _ => None,
            },
        }),
        VarType::String => Typed::String(Plain {
            start: match v.start {
                Some(Start::String(x)) => Some(x),
                _ => None,
            },
        }),
    };
    ScalarVariable {
        name: v.name,
        vr: v.vr,
        description: v.description,
        causality: v.causality.as_str(),
        variability: v.variability.as_str(),
        initial: v.initial.map(Initial::as_str),
        typed,
    }
}

/// `UnitDefinitions`.
fn unit_definitions(info: &ModelInfo) -> Option<Units> {
    (!info.units.is_empty()).then(|| Units {
        units: info
            .units
            .iter()
            .map(|u| Unit {
                name: u.name,
                base: u.base.map(|b| Base {
                    kg: b.kg,
                    m: b.m,
                    s: b.s,
                    a: b.a,
                    k: b.k,
                    mol: b.mol,
                    cd: b.cd,
                    rad: b.rad,
                    factor: (b.factor != 1.0).then_some(R(b.factor)),
                    offset: (b.offset != 0.0).then_some(R(b.offset)),
                }),
                display: u
                    .display
                    .iter()
                    .map(|d| Display {
                        name: d.name,
                        factor: (d.factor != 1.0).then_some(R(d.factor)),
                        offset: (d.offset != 0.0).then_some(R(d.offset)),
                    })
                    .collect(),
            })
            .collect(),
    })
}

/// `TypeDefinitions`.
fn type_definitions(info: &ModelInfo) -> Option<Types> {
    (!info.types.is_empty()).then(|| Types {
        types: info
            .types
            .iter()
            .map(|t| SimpleType {
                name: t.name,
                real: TypeReal {
                    quantity: t.quantity,
                    unit: t.unit,
                    display_unit: t.display_unit,
                },
            })
            .collect(),
    })
}

/// `ModelStructure`: the outputs and the initial unknowns with their dependencies.
fn model_structure(info: &ModelInfo) -> Structure {
    let outputs: Vec<Unknown> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| Unknown::new(info, i, v.output_dependencies))
        .collect();
    // Model Exchange: every derivative, with the states and inputs it depends on.
    let derivatives: Vec<Unknown> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.derivative_of.is_some())
        .map(|(i, v)| Unknown::new(info, i, v.output_dependencies))
        .collect();
    let is_state = |v: &Variable| info.variables.iter().any(|d| d.derivative_of == Some(v.vr));
    // FMI 2.0 §2.2.8 InitialUnknowns: outputs with initial approx/calculated, calculated
    // parameters, and (Model Exchange) continuous states and derivatives with initial
    // approx/calculated, in index order.
    let initial_unknowns: Vec<Unknown> = info
        .variables
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            let not_exact = v.effective_initial() != Some(Initial::Exact);
            (v.causality == Causality::Output && not_exact)
                || v.causality == Causality::CalculatedParameter
                || ((v.derivative_of.is_some() || is_state(v)) && not_exact)
        })
        .map(|(i, v)| Unknown::new(info, i, v.initial_dependencies))
        .collect();
    Structure {
        outputs: unknowns(outputs),
        derivatives: unknowns(derivatives),
        initial_unknowns: unknowns(initial_unknowns),
    }
}

/// The description with the given `guid` attribute ([`crate::guid`] hashes it with an empty
/// one).
pub(crate) fn model_description_with_guid(
    info: &ModelInfo,
    guid: &str,
    date: Option<&str>,
    build_id: Option<&str>,
) -> String {
    if let Err(e) = info.validate() {
        panic!("{} : {e}", info.model_identifier);
    }
    let vars = info
        .variables
        .iter()
        .map(|v| scalar_variable(info, v))
        .collect();
    let doc = Fmd {
        fmi_version: "2.0",
        model_name: info.model_name,
        guid: guid.to_owned(),
        description: info.description,
        author: info.author,
        version: info.version,
        copyright: info.copyright,
        license: info.license,
        generation_tool: crate::GENERATION_TOOL,
        generation_date_and_time: date.map(str::to_owned),
        naming: "structured",
        n_event_indicators: info.event_indicators().len(),
        model_exchange: info.is_model_exchange().then_some(ModelEx {
            model_identifier: info.model_identifier,
            needs_execution_tool: false,
            completed_integrator_step_not_needed: false,
            once_per_process: false,
            no_memory_functions: true,
            get_set_state: true,
            serialize_state: true,
            directional_derivative: false,
        }),
        co_simulation: CoSim {
            model_identifier: info.model_identifier,
            needs_execution_tool: false,
            variable_step: true,
            interpolate_inputs: info.capabilities.can_interpolate_inputs,
            max_output_derivative_order: info.capabilities.max_output_derivative_order,
            asynchronous: false,
            once_per_process: false,
            no_memory_functions: true,
            get_set_state: true,
            serialize_state: true,
            directional_derivative: false,
        },
        units: unit_definitions(info),
        types: type_definitions(info),
        log_categories: LogCats {
            cats: LOG_CATEGORIES
                .iter()
                .map(|(_, name, description)| LogCat { name, description })
                .collect(),
        },
        default_experiment: info.default_experiment.map(|d| DefExp {
            start_time: d.start_time.map(R),
            stop_time: d.stop_time.map(R),
            tolerance: d.tolerance.map(R),
            step_size: d.step_size.map(R),
        }),
        vendor_annotations: build_id.map(|id| VendorAnnotations {
            tool: Tool {
                name: ANNOTATION_TOOL,
                build: Build { id: id.to_owned() },
            },
        }),
        variables: Vars { vars },
        structure: model_structure(info),
    };
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    doc.serialize(ser)
        .expect("serializing modelDescription.xml cannot fail");
    format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n")
}

/// Generate `modelDescription.xml` for the model type `M`.
pub fn model_description_xml<M: Model>() -> String {
    model_description_xml_for(M::info())
}

/// Generate `modelDescription.xml` for the model type `M` with a
/// `generationDateAndTime` (see [`model_description_xml_dated_for`]).
pub fn model_description_xml_dated<M: Model>(date: Option<&str>) -> String {
    model_description_xml_dated_for(M::info(), date)
}

/// The packaged `modelDescription.xml` of `M` (see [`model_description_xml_packaged_for`]).
pub fn model_description_xml_packaged<M: Model>(
    date: Option<&str>,
    build_id: Option<&str>,
) -> String {
    model_description_xml_packaged_for(M::info(), date, build_id)
}

/// Compare a checked-in `modelDescription.xml` with the generated one
/// (exact string equality). The error says how to regenerate it.
pub fn check_model_description_file<M: Model>(
    path: impl AsRef<std::path::Path>,
) -> Result<(), PackageError> {
    let path = path.as_ref();
    let want = model_description_xml::<M>();
    let have = std::fs::read_to_string(path).map_err(|source| PackageError::Io {
        action: "cannot read (run `cargo xtask fmu`)",
        path: path.to_path_buf(),
        source,
    })?;
    if have == want {
        return Ok(());
    }
    let line = have
        .lines()
        .zip(want.lines())
        .position(|(a, b)| a != b)
        .map_or_else(
            || have.lines().count().min(want.lines().count()) + 1,
            |i| i + 1,
        );
    Err(PackageError::OutOfDate {
        path: path.to_path_buf(),
        model: M::info().model_identifier,
        line,
    })
}
