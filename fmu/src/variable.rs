//! The static description of a model: variables, units, default experiment.
//!
//! A model crate declares one [`ModelInfo`] (usually a `static`) whose
//! [`Variable`] table is the single source of truth for the value store, the
//! generic `fmi2Get*`/`fmi2Set*` functions, the GUID and `modelDescription.xml`.

use std::fmt;

/// FMI 2.0 base type of a scalar variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

impl VarType {
    pub fn as_str(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
        }
    }
}

/// FMI 2.0 `causality`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

impl Causality {
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
            Causality::Independent => "independent",
        }
    }
}

/// FMI 2.0 `variability`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Variability {
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// FMI 2.0 `initial`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

impl Initial {
    pub fn as_str(self) -> &'static str {
        match self {
            Initial::Exact => "exact",
            Initial::Approx => "approx",
            Initial::Calculated => "calculated",
        }
    }
}

/// A typed start value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(&'static str),
}

impl Start {
    pub fn var_type(&self) -> VarType {
        match self {
            Start::Real(_) => VarType::Real,
            Start::Integer(_) => VarType::Integer,
            Start::Boolean(_) => VarType::Boolean,
            Start::String(_) => VarType::String,
        }
    }
}

/// One scalar variable. The value reference `vr` is pinned explicitly and is
/// never derived from the position in the table.
///
/// Build it with the `const` builder, e.g.
/// `Variable::real("k", 1).parameter().fixed().start_real(1.0).unit("1/s")`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// `None` means the FMI 2.0 default for the causality/variability pair.
    pub initial: Option<Initial>,
    pub start: Option<Start>,
    /// Unit name, must be declared in [`ModelInfo::units`]. Required for Real.
    pub unit: Option<&'static str>,
    pub description: &'static str,
    /// Inclusive bounds (Real and Integer only); enforced by `fmi2Set*`.
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// A [`TypeDef`] of [`ModelInfo::types`] (`declaredType`): its quantity
    /// and display unit (Real only; its unit must equal [`Variable::unit`]).
    pub declared_type: Option<&'static str>,
    /// Value references of the knowns this variable depends on in
    /// Initialization Mode (`InitialUnknowns` `dependencies`: parameters and
    /// inputs). `None`: not declared (a master must assume all knowns).
    pub initial_dependencies: Option<&'static [u32]>,
    /// Value references of the inputs this output depends on directly at a
    /// communication point (`Outputs` `dependencies`): an input set there
    /// changes the output before the next `fmi2DoStep`. `None`: not declared
    /// (a master must assume all inputs).
    pub output_dependencies: Option<&'static [u32]>,
    /// Model Exchange: this variable is the time derivative of the continuous state with this
    /// value reference (`derivative=` in the XML; [`Variable::derivative_of`]). The states
    /// are the variables named so, in the order of their derivatives in the table.
    pub derivative_of: Option<u32>,
    /// Model Exchange: this variable is an event indicator (a Real local or output whose sign
    /// change is an event; [`Variable::event_indicator`]). `numberOfEventIndicators` is their
    /// number; `fmi2GetEventIndicators` returns them in table order.
    pub event_indicator: bool,
    /// `nominal` (Real only): the magnitude of a continuous state, returned by
    /// `fmi2GetNominalsOfContinuousStates` (1 when not declared).
    pub nominal: Option<f64>,
}

impl Variable {
    /// A variable of type `ty` with FMI defaults (causality local, variability
    /// continuous for Real / discrete otherwise).
    pub const fn new(name: &'static str, vr: u32, ty: VarType) -> Self {
        Variable {
            name,
            vr,
            ty,
            causality: Causality::Local,
            variability: match ty {
                VarType::Real => Variability::Continuous,
                _ => Variability::Discrete,
            },
            initial: None,
            start: None,
            unit: None,
            description: "",
            min: None,
            max: None,
            declared_type: None,
            initial_dependencies: None,
            output_dependencies: None,
            derivative_of: None,
            event_indicator: false,
            nominal: None,
        }
    }
    pub const fn real(name: &'static str, vr: u32) -> Self {
        Self::new(name, vr, VarType::Real)
    }
    pub const fn integer(name: &'static str, vr: u32) -> Self {
        Self::new(name, vr, VarType::Integer)
    }
    pub const fn boolean(name: &'static str, vr: u32) -> Self {
        Self::new(name, vr, VarType::Boolean)
    }
    pub const fn string(name: &'static str, vr: u32) -> Self {
        Self::new(name, vr, VarType::String)
    }
    /// The usual Real parameter: fixed, with a unit and a start value.
    pub const fn fixed_real(name: &'static str, vr: u32, unit: &'static str, start: f64) -> Self {
        Self::real(name, vr)
            .parameter()
            .fixed()
            .start_real(start)
            .unit(unit)
    }
    /// The usual String parameter: fixed, with a start value.
    pub const fn fixed_string(name: &'static str, vr: u32, start: &'static str) -> Self {
        Self::string(name, vr)
            .parameter()
            .fixed()
            .start_string(start)
    }
    /// A continuous Real input with a unit and a start value.
    pub const fn real_input(name: &'static str, vr: u32, unit: &'static str, start: f64) -> Self {
        Self::real(name, vr)
            .input()
            .continuous()
            .start_real(start)
            .unit(unit)
    }
    /// A continuous Real output with a unit.
    pub const fn real_output(name: &'static str, vr: u32, unit: &'static str) -> Self {
        Self::real(name, vr).output().continuous().unit(unit)
    }
    pub const fn causality(mut self, c: Causality) -> Self {
        self.causality = c;
        self
    }
    pub const fn parameter(self) -> Self {
        self.causality(Causality::Parameter)
    }
    pub const fn calculated_parameter(self) -> Self {
        self.causality(Causality::CalculatedParameter)
    }
    pub const fn input(self) -> Self {
        self.causality(Causality::Input)
    }
    pub const fn output(self) -> Self {
        self.causality(Causality::Output)
    }
    pub const fn local(self) -> Self {
        self.causality(Causality::Local)
    }
    /// The independent variable (time). Its value is maintained by the layer.
    pub const fn independent(self) -> Self {
        self.causality(Causality::Independent)
    }
    pub const fn variability(mut self, v: Variability) -> Self {
        self.variability = v;
        self
    }
    pub const fn constant(self) -> Self {
        self.variability(Variability::Constant)
    }
    pub const fn fixed(self) -> Self {
        self.variability(Variability::Fixed)
    }
    pub const fn tunable(self) -> Self {
        self.variability(Variability::Tunable)
    }
    pub const fn discrete(self) -> Self {
        self.variability(Variability::Discrete)
    }
    pub const fn continuous(self) -> Self {
        self.variability(Variability::Continuous)
    }
    pub const fn initial(mut self, i: Initial) -> Self {
        self.initial = Some(i);
        self
    }
    pub const fn start(mut self, s: Start) -> Self {
        self.start = Some(s);
        self
    }
    pub const fn start_real(self, v: f64) -> Self {
        self.start(Start::Real(v))
    }
    pub const fn start_integer(self, v: i32) -> Self {
        self.start(Start::Integer(v))
    }
    pub const fn start_boolean(self, v: bool) -> Self {
        self.start(Start::Boolean(v))
    }
    pub const fn start_string(self, v: &'static str) -> Self {
        self.start(Start::String(v))
    }
    pub const fn unit(mut self, u: &'static str) -> Self {
        self.unit = Some(u);
        self
    }
    pub const fn describe(mut self, d: &'static str) -> Self {
        self.description = d;
        self
    }
    pub const fn min(mut self, m: f64) -> Self {
        self.min = Some(m);
        self
    }
    pub const fn max(mut self, m: f64) -> Self {
        self.max = Some(m);
        self
    }
    /// Inclusive bounds `[lo, hi]` (see [`Variable::min`]).
    pub const fn range(self, lo: f64, hi: f64) -> Self {
        self.min(lo).max(hi)
    }
    /// The `declaredType` (a [`TypeDef`] name of the model).
    pub const fn declared_type(mut self, t: &'static str) -> Self {
        self.declared_type = Some(t);
        self
    }
    /// The knowns (parameters and inputs, by value reference) this variable
    /// depends on in Initialization Mode.
    pub const fn initial_deps(mut self, vrs: &'static [u32]) -> Self {
        self.initial_dependencies = Some(vrs);
        self
    }
    /// The inputs (by value reference) this output depends on directly at a
    /// communication point (`&[]`: none, the output changes only in `fmi2DoStep`).
    pub const fn output_deps(mut self, vrs: &'static [u32]) -> Self {
        self.output_dependencies = Some(vrs);
        self
    }
    /// Model Exchange: this variable is the time derivative of the continuous state `vr`
    /// (which makes `vr` a continuous state). Its `output_deps` are then the states and inputs
    /// the derivative depends on (`<Derivatives>` in `ModelStructure`).
    pub const fn derivative_of(mut self, vr: u32) -> Self {
        self.derivative_of = Some(vr);
        self
    }
    /// Model Exchange: this variable is an event indicator (its sign change is a state event).
    pub const fn event_indicator(mut self) -> Self {
        self.event_indicator = true;
        self
    }
    /// The `nominal` magnitude of a Real (a continuous state's, for the master's error control).
    pub const fn nominal(mut self, x: f64) -> Self {
        self.nominal = Some(x);
        self
    }
    /// Both dependency lists at once (an output whose value at a
    /// communication point is a function of the same knowns as initially).
    pub const fn deps(self, vrs: &'static [u32]) -> Self {
        self.initial_deps(vrs).output_deps(vrs)
    }

    /// The `initial` in force: the explicit one or the FMI 2.0 default.
    /// `None` for inputs and the independent variable (no `initial` allowed).
    pub fn effective_initial(&self) -> Option<Initial> {
        self.initial
            .or_else(|| default_initial(self.causality, self.variability))
    }

    /// May `fmi2Set*` write this variable before `fmi2ExitInitializationMode`?
    pub fn settable_before_init(&self) -> bool {
        self.variability != Variability::Constant
            && (self.causality == Causality::Input
                || matches!(
                    self.effective_initial(),
                    Some(Initial::Exact) | Some(Initial::Approx)
                ))
            && self.causality != Causality::Independent
    }

    /// May `fmi2Set*` write this variable during simulation (step mode)?
    pub fn settable_after_init(&self) -> bool {
        self.causality == Causality::Input
            || (self.causality == Causality::Parameter && self.variability == Variability::Tunable)
    }
}

/// FMI 2.0 default `initial` (spec table 2.2.7, letters A..H).
fn default_initial(c: Causality, v: Variability) -> Option<Initial> {
    use Causality as C;
    use Variability as V;
    match (c, v) {
        (C::Input, _) | (C::Independent, _) => None,
        (_, V::Constant) => Some(Initial::Exact),
        (C::Parameter, _) => Some(Initial::Exact),
        _ => Some(Initial::Calculated),
    }
}

/// Exponents of SI base units (FMI 2.0 `BaseUnit`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BaseUnit {
    pub kg: i32,
    pub m: i32,
    pub s: i32,
    pub a: i32,
    pub k: i32,
    pub mol: i32,
    pub cd: i32,
    pub rad: i32,
    pub factor: f64,
    pub offset: f64,
}

impl BaseUnit {
    /// Dimensionless, factor 1, offset 0. Use with struct update syntax:
    /// `BaseUnit { m: 1, s: -1, ..BaseUnit::ONE }`.
    pub const ONE: BaseUnit = BaseUnit {
        kg: 0,
        m: 0,
        s: 0,
        a: 0,
        k: 0,
        mol: 0,
        cd: 0,
        rad: 0,
        factor: 1.0,
        offset: 0.0,
    };
}

/// One `DisplayUnit` of a unit: `display = factor * value + offset`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DisplayUnit {
    pub name: &'static str,
    pub factor: f64,
    pub offset: f64,
}

impl DisplayUnit {
    pub const fn new(name: &'static str, factor: f64, offset: f64) -> Self {
        DisplayUnit {
            name,
            factor,
            offset,
        }
    }
}

/// Degrees for an angle in rad.
pub const DEG: DisplayUnit = DisplayUnit::new("deg", 180.0 / std::f64::consts::PI, 0.0);
/// Kilometres for a length in m.
pub const KM: DisplayUnit = DisplayUnit::new("km", 1e-3, 0.0);
/// Millimetres for a length in m.
pub const MM: DisplayUnit = DisplayUnit::new("mm", 1e3, 0.0);
/// Micrometres for a length in m.
pub const UM: DisplayUnit = DisplayUnit::new("um", 1e6, 0.0);
/// Degrees Celsius for a temperature in K.
pub const DEG_C: DisplayUnit = DisplayUnit::new("degC", 1.0, -273.15);

/// One `UnitDefinitions/Unit`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitDef {
    pub name: &'static str,
    pub base: Option<BaseUnit>,
    pub display: &'static [DisplayUnit],
}

impl UnitDef {
    pub const fn new(name: &'static str, base: BaseUnit) -> Self {
        UnitDef {
            name,
            base: Some(base),
            display: &[],
        }
    }
    /// The unit's display units (tools show values in these).
    pub const fn display(mut self, d: &'static [DisplayUnit]) -> Self {
        self.display = d;
        self
    }
}

/// One `TypeDefinitions/SimpleType` of type Real: a quantity with its unit
/// and the display unit tools use by default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TypeDef {
    pub name: &'static str,
    pub quantity: &'static str,
    pub unit: &'static str,
    pub display_unit: Option<&'static str>,
}

impl TypeDef {
    pub const fn new(
        name: &'static str,
        quantity: &'static str,
        unit: &'static str,
        display_unit: Option<&'static str>,
    ) -> Self {
        TypeDef {
            name,
            quantity,
            unit,
            display_unit,
        }
    }
}

/// Shared type definitions (use the ones a model needs in [`ModelInfo::types`]).
pub mod types {
    use super::TypeDef;
    /// An angle in rad, shown in degrees.
    pub const ANGLE: TypeDef = TypeDef::new("Angle", "Angle", "rad", Some("deg"));
    /// An altitude or distance in m, shown in km.
    pub const ALTITUDE: TypeDef = TypeDef::new("Altitude", "Length", "m", Some("km"));
    /// A small length (a side, a radius) in m, shown in mm.
    pub const LENGTH: TypeDef = TypeDef::new("Length", "Length", "m", Some("mm"));
    /// A thickness in m, shown in um.
    pub const THICKNESS: TypeDef = TypeDef::new("Thickness", "Length", "m", Some("um"));
    /// A thermodynamic temperature in K, shown in degC.
    pub const TEMPERATURE: TypeDef =
        TypeDef::new("Temperature", "ThermodynamicTemperature", "K", Some("degC"));
}

/// The value references of `a` then `b`, for building dependency lists from shared parts in
/// `const` context: `const KN: [u32; 5] = join(ATM, [SHAPE, SIDE_LENGTH])` (`C` must be
/// `A + B`; checked at compile time).
pub const fn join<const A: usize, const B: usize, const C: usize>(
    a: [u32; A],
    b: [u32; B],
) -> [u32; C] {
    assert!(
        A + B == C,
        "join: the result's length must be the sum of the parts'"
    );
    let mut out = [0u32; C];
    let mut i = 0;
    while i < A {
        out[i] = a[i];
        i += 1;
    }
    while i < C {
        out[i] = b[i - A];
        i += 1;
    }
    out
}

/// Co-Simulation capabilities beyond the ones every AEM FMU has.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Capabilities {
    /// `canInterpolateInputs`: `fmi2SetRealInputDerivatives` (order 1) on
    /// continuous Real inputs; the model reads them with [`crate::Values::real_derivative`].
    pub can_interpolate_inputs: bool,
    /// `maxOutputDerivativeOrder`: `fmi2GetRealOutputDerivatives` up to this
    /// order ([`crate::Model::output_derivatives`]).
    pub max_output_derivative_order: u32,
}

impl Capabilities {
    pub const NONE: Capabilities = Capabilities {
        can_interpolate_inputs: false,
        max_output_derivative_order: 0,
    };
}

/// `DefaultExperiment` of the model description.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// Everything static about an FMU: identity, units and the variable table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelInfo {
    pub model_name: &'static str,
    /// Also the shared library name inside the FMU (`binaries/linux64/<id>.so`).
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub author: &'static str,
    pub version: &'static str,
    pub copyright: &'static str,
    pub license: &'static str,
    pub units: &'static [UnitDef],
    pub types: &'static [TypeDef],
    pub capabilities: Capabilities,
    pub variables: &'static [Variable],
    pub default_experiment: Option<DefaultExperiment>,
}

/// A problem in a [`ModelInfo`] table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TableError(pub Vec<String>);

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid FMU variable table:")?;
        for e in &self.0 {
            write!(f, "\n  - {e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for TableError {}

/// Largest accepted value reference (the store uses a dense index by vr).
pub const MAX_VR: u32 = 1 << 20;

impl ModelInfo {
    /// Look a variable up by name.
    pub fn variable(&self, name: &str) -> Option<&'static Variable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// The derivative variables, in table order (Model Exchange; empty for a Co-Simulation-only
    /// model).
    pub fn derivatives(&self) -> Vec<&'static Variable> {
        self.variables
            .iter()
            .filter(|v| v.derivative_of.is_some())
            .collect()
    }

    /// The continuous states: for each derivative variable (in table order) the variable it
    /// is the derivative of. `None` in place of a state that is not in the table (an invalid
    /// table, see [`ModelInfo::validate`]).
    pub fn states(&self) -> Vec<Option<&'static Variable>> {
        self.derivatives()
            .iter()
            .map(|d| {
                self.variables
                    .iter()
                    .find(|v| Some(v.vr) == d.derivative_of)
            })
            .collect()
    }

    /// The event indicator variables, in table order.
    pub fn event_indicators(&self) -> Vec<&'static Variable> {
        self.variables
            .iter()
            .filter(|v| v.event_indicator)
            .collect()
    }

    /// Does the model declare Model Exchange (at least one continuous state)? Then the
    /// description has a `<ModelExchange>` element beside `<CoSimulation>` and
    /// `fmi2Instantiate` accepts `fmi2ModelExchange`.
    pub fn is_model_exchange(&self) -> bool {
        self.variables.iter().any(|v| v.derivative_of.is_some())
    }

    /// Check the table against the FMI 2.0 rules. Called by the XML writer,
    /// `fmi2Instantiate` and should be called by each model crate's tests.
    pub fn validate(&self) -> Result<(), TableError> {
        let errs = crate::validate::errors(self);
        if errs.is_empty() {
            Ok(())
        } else {
            Err(TableError(errs))
        }
    }
}
