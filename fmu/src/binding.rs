//! Each FMU variable declared once: [`bind!`](crate::bind) binds the fields of a model's
//! physics structs (its `Config`, `Inputs` and `Outputs`) to FMU variables.
//!
//! One binding line per field gives the variable's name, its pinned value reference, the
//! codec of its value and the rest of its description (unit, range, description, dependencies)
//! as [`Variable`] builder calls. Causality and variability come from the group (parameters,
//! inputs, outputs, calculated parameters or locals: `locals` holds, say, Model Exchange
//! derivatives and event indicators), the FMI type from the field's Rust type ([`FmuValue`]) and the start
//! value from the group's default value (the physics `Default`). Generated from it:
//!
//! - `vr::NAME` value-reference constants (the upper-cased variable name);
//! - `variables()`, the variable table (the XML, the value store, the GUID);
//! - per group a module with `read` (the struct from the store, every field, errors naming the
//!   variable), `write` (the struct into the store) and for inputs `rates` (the input
//!   derivatives a master gave);
//! - `NAMES`, (Rust field, FMU variable) pairs of the parameters and inputs, for physics error messages
//!   ([`named_error`]).
//!
//! Reading builds the struct with a struct literal and writing destructures it: a field of
//! the physics struct without a binding line is a compile error, not a silent default.

use std::fmt::Display;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::model::ModelError;
use crate::store::Values;
use crate::variable::{Causality, Start, VarType, Variability, Variable};

/// A Rust value that one FMU variable carries (its FMI type, start value, store access).
pub trait FmuValue: Sized {
    /// The FMI type of the variable.
    const TYPE: VarType;
    /// The start value declared for `self`.
    fn start(&self) -> Start;
    /// The value in the store; `Err` says what is wrong (`must be ..., got ...`).
    fn read(store: &Values, vr: u32) -> Result<Self, String>;
    /// Writes `self` into the store.
    fn write(&self, store: &mut Values, vr: u32);
    /// The value as a Real, if it is one.
    #[inline]
    fn as_real(&self) -> Option<f64> {
        None
    }
}

impl FmuValue for f64 {
    const TYPE: VarType = VarType::Real;
    #[inline]
    fn start(&self) -> Start {
        Start::Real(*self)
    }
    #[inline]
    fn read(store: &Values, vr: u32) -> Result<Self, String> {
        Ok(store.real(vr))
    }
    #[inline]
    fn write(&self, store: &mut Values, vr: u32) {
        store.set_real(vr, *self);
    }
    #[inline]
    fn as_real(&self) -> Option<f64> {
        Some(*self)
    }
}

impl FmuValue for bool {
    const TYPE: VarType = VarType::Boolean;
    #[inline]
    fn start(&self) -> Start {
        Start::Boolean(*self)
    }
    #[inline]
    fn read(store: &Values, vr: u32) -> Result<Self, String> {
        Ok(store.boolean(vr))
    }
    #[inline]
    fn write(&self, store: &mut Values, vr: u32) {
        store.set_boolean(vr, *self);
    }
}

impl FmuValue for i32 {
    const TYPE: VarType = VarType::Integer;
    #[inline]
    fn start(&self) -> Start {
        Start::Integer(*self)
    }
    #[inline]
    fn read(store: &Values, vr: u32) -> Result<Self, String> {
        Ok(store.integer(vr))
    }
    #[inline]
    fn write(&self, store: &mut Values, vr: u32) {
        store.set_integer(vr, *self);
    }
}

/// A count: an Integer variable that must be >= 0; written saturated at `i32::MAX`.
macro_rules! count_value {
    ($($t:ty),*) => {$(
        impl FmuValue for $t {
            const TYPE: VarType = VarType::Integer;
            #[inline]
            fn start(&self) -> Start {
                Start::Integer(i32::try_from(*self).unwrap_or(i32::MAX))
            }
            #[inline]
            fn read(store: &Values, vr: u32) -> Result<Self, String> {
                let n = store.integer(vr);
                <$t>::try_from(n).map_err(|_| format!("must be >= 0, got {n}"))
            }
            #[inline]
            fn write(&self, store: &mut Values, vr: u32) {
                store.set_integer(vr, i32::try_from(*self).unwrap_or(i32::MAX));
            }
        }
    )*};
}
count_value!(usize, u32, u64);

impl FmuValue for String {
    const TYPE: VarType = VarType::String;
    #[inline]
    fn start(&self) -> Start {
        Start::String(leak(self))
    }
    #[inline]
    fn read(store: &Values, vr: u32) -> Result<Self, String> {
        Ok(store.string(vr).to_owned())
    }
    #[inline]
    fn write(&self, store: &mut Values, vr: u32) {
        store.set_string(vr, self);
    }
}

/// A start string lives as long as the variable table (built once per process).
fn leak(s: &str) -> &'static str {
    Box::leak(s.to_owned().into_boxed_str())
}

/// The codec of a field whose Rust type is an [`FmuValue`].
pub struct Plain;

impl Plain {
    #[inline]
    pub fn var_type<T: FmuValue>(_: &T) -> VarType {
        T::TYPE
    }
    #[inline]
    pub fn type_of<S, T: FmuValue>(_field: for<'a> fn(&'a S) -> &'a T) -> VarType {
        T::TYPE
    }
    #[inline]
    pub fn start<T: FmuValue>(v: &T) -> Start {
        v.start()
    }
    #[inline]
    pub fn read<T: FmuValue>(store: &Values, vr: u32) -> Result<T, String> {
        T::read(store, vr)
    }
    #[inline]
    pub fn write<T: FmuValue>(v: &T, store: &mut Values, vr: u32) {
        v.write(store, vr)
    }
    #[inline]
    pub fn real<T: FmuValue>(v: &T) -> Option<f64> {
        v.as_real()
    }
}

/// The codec of a keyword: a physics enum carried by a String variable, parsed with its
/// [`FromStr`] (whose error says what is allowed, e.g. `must be "ambient" or "fixed"`) and
/// written with its [`Display`].
pub struct Keyword;

impl Keyword {
    #[inline]
    pub fn var_type<T>(_: &T) -> VarType {
        VarType::String
    }
    #[inline]
    pub fn type_of<S, T>(_field: for<'a> fn(&'a S) -> &'a T) -> VarType {
        VarType::String
    }
    #[inline]
    pub fn start<T: Display>(v: &T) -> Start {
        Start::String(leak(&v.to_string()))
    }
    #[inline]
    pub fn read<T>(store: &Values, vr: u32) -> Result<T, String>
    where
        T: FromStr,
        T::Err: Display,
    {
        let text = store.string(vr);
        text.parse().map_err(|e| format!("{e}, got {text:?}"))
    }
    #[inline]
    pub fn write<T: Display>(v: &T, store: &mut Values, vr: u32) {
        store.set_string(vr, &v.to_string())
    }
    #[inline]
    pub fn real<T>(_: &T) -> Option<f64> {
        None
    }
}

/// The codec of an output enum carried by an Integer variable: its integer code
/// (`Into<i32>`, e.g. a flow regime 0, 1, 2).
pub struct Code;

impl Code {
    #[inline]
    pub fn type_of<S, T>(_field: for<'a> fn(&'a S) -> &'a T) -> VarType {
        VarType::Integer
    }
    #[inline]
    pub fn write<T: Copy + Into<i32>>(v: &T, store: &mut Values, vr: u32) {
        store.set_integer(vr, (*v).into())
    }
    #[inline]
    pub fn real<T>(_: &T) -> Option<f64> {
        None
    }
}

/// One parameter's value in a [`ParameterKey`] (a Real by its bits).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub enum KeyValue {
    Real(u64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// The values of every parameter (causality `parameter`) in the store: what identifies the
/// simulation they build, e.g. to tell whether a restored FMU state belongs to the
/// simulation an instance runs. Derived from the variable table, so it covers every
/// parameter there is.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ParameterKey(pub Vec<KeyValue>);

impl ParameterKey {
    pub fn of(store: &Values) -> ParameterKey {
        let key = store
            .info()
            .variables
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
            .map(|v| match v.ty {
                VarType::Real => KeyValue::Real(store.real(v.vr).to_bits()),
                VarType::Integer => KeyValue::Integer(store.integer(v.vr)),
                VarType::Boolean => KeyValue::Boolean(store.boolean(v.vr)),
                VarType::String => KeyValue::String(store.string(v.vr).to_owned()),
            })
            .collect();
        ParameterKey(key)
    }
}

/// The first time derivative of an input that the master gave for the next step
/// (`fmi2SetRealInputDerivatives`; 0 where it gave none, and for non-Real inputs).
pub trait InputRate: Sized {
    fn rate(store: &Values, vr: u32) -> Self;
}

impl InputRate for f64 {
    #[inline]
    fn rate(store: &Values, vr: u32) -> Self {
        store.real_derivative(vr)
    }
}

impl InputRate for bool {
    #[inline]
    fn rate(_: &Values, _: u32) -> Self {
        false
    }
}

impl InputRate for i32 {
    #[inline]
    fn rate(_: &Values, _: u32) -> Self {
        0
    }
}

/// The blank variable of a group, completed by the binding line's builder calls.
pub const fn blank(kind: Causality, name: &'static str, vr: u32) -> Variable {
    let v = Variable::real(name, vr).causality(kind);
    match kind {
        Causality::Parameter | Causality::CalculatedParameter => v.fixed(),
        _ => v,
    }
}

/// The binding's variable with the field's FMI type and, unless the builder gave one, the
/// start value of its default (parameters and inputs). A non-Real variable that is not
/// fixed or tunable is discrete (FMI 2.0 allows continuous only for Real).
pub fn typed(mut v: Variable, ty: VarType, start: Option<Start>) -> Variable {
    v.ty = ty;
    if ty != VarType::Real && v.variability == Variability::Continuous {
        v.variability = Variability::Discrete;
    }
    if v.start.is_none() {
        v.start = start;
    }
    v
}

/// `what 'variable' message` for a value the codec refused.
pub fn refused(kind: Causality, name: &str, why: String) -> ModelError {
    let what = match kind {
        Causality::Input => "input",
        Causality::Output => "output",
        _ => "parameter",
    };
    ModelError::error(format!("{what} '{name}' {why}"))
}

/// A physics error as an FMU error: the message with every physics field renamed to its
/// FMU variable (through a binding's `NAMES`), the same way in every FMU.
pub fn named_error(message: &str, names: &[(&str, &str)]) -> ModelError {
    ModelError::error(crate::names::rename_fields(message, names))
}

/// Bind the fields of a model's physics structs to FMU variables (see [`crate::binding`]).
///
/// ```ignore
/// aem_fmu::bind! {
///     parameters config: ThermalConfig = { ThermalConfig::default() } {
///         chip_thickness_m => chip_thickness = 16: .unit("m").min(0.0).describe("Chip thickness"),
///         sink_mode => sink_mode = 25 as keyword: .describe("\"ambient\" or \"fixed\""),
///     }
///     inputs inputs: ThermalInputs = { ThermalInputs::default() } { /* ... */ }
///     outputs outputs: ThermalOutputs { /* ... */ }
/// }
/// ```
///
/// The variable `time` (value reference 0) comes first. Value references are pinned in the
/// binding lines and checked for uniqueness by the table validation.
#[macro_export]
macro_rules! bind {
    (
        $(
            $kind:ident $group:ident : $ty:ident $(= $default:block)? {
                $(.. $($skip:ident),+ ;)?
                $( $field:ident => $name:ident = $vr:literal $(as $codec:ident)?
                    : $( . $m:ident ( $($a:expr),* $(,)? ) )* ),* $(,)?
            }
        )*
    ) => {
        $crate::__paste::paste! {
            /// Pinned value references (the FMU's public contract): never renumber or reuse one.
            pub mod vr {
                /// `time`, the independent variable.
                pub const TIME: u32 = 0;
                $( $( pub const [<$name:upper>]: u32 = $vr; )* )*
            }
        }

        /// (physics field, FMU variable) of every parameter and input: for error messages.
        pub static NAMES: ::std::sync::LazyLock<::std::vec::Vec<(&'static str, &'static str)>> =
            ::std::sync::LazyLock::new(|| [$( $group::NAMES ),*].concat());

        /// The variable table, in declaration order, `time` first.
        pub fn variables() -> ::std::vec::Vec<$crate::Variable> {
            let mut table = ::std::vec![$crate::Variable::real("time", 0)
                .independent()
                .unit("s")
                .describe("Simulation time")];
            $( table.extend($group::variables()); )*
            table
        }

        $(
            $crate::bind!(@group $kind $group : $ty $(= $default)? {
                skip $($($skip),+)? ;
                $( $field => $name = $vr $(as $codec)? : $( . $m ( $($a),* ) )* ),*
            });
        )*
    };

    (@codec) => { $crate::binding::Plain };
    (@codec keyword) => { $crate::binding::Keyword };
    (@codec code) => { $crate::binding::Code };
    (@causality parameters) => { $crate::Causality::Parameter };
    (@causality inputs) => { $crate::Causality::Input };
    (@causality outputs) => { $crate::Causality::Output };
    (@causality calculated) => { $crate::Causality::CalculatedParameter };
    (@causality locals) => { $crate::Causality::Local };

    // Parameters and inputs: starts from the default, `read` (and `rates` for inputs).
    (@group $kind:ident $group:ident : $ty:ident = $default:block {
        skip ;
        $( $field:ident => $name:ident = $vr:literal $(as $codec:ident)? : $( . $m:ident ( $($a:expr),* ) )* ),*
    }) => {
        #[doc = concat!("The `", stringify!($kind), "` bound to `", stringify!($ty), "`.")]
        pub mod $group {
            #[allow(unused_imports)]
            use super::*;
            const KIND: $crate::Causality = $crate::bind!(@causality $kind);

            /// (physics field, FMU variable) of the group's binding lines.
            pub const NAMES: &[(&str, &str)] = &[$( (stringify!($field), stringify!($name)) ),*];

            /// The group's default value: the start values.
            pub fn default_value() -> $ty $default

            /// The group's variables (start values from [`default_value`]).
            pub fn variables() -> ::std::vec::Vec<$crate::Variable> {
                let d = default_value();
                ::std::vec![$(
                    $crate::binding::typed(
                        $crate::binding::blank(KIND, stringify!($name), $vr) $( . $m ( $($a),* ) )*,
                        <$crate::bind!(@codec $($codec)?)>::var_type(&d.$field),
                        Some(<$crate::bind!(@codec $($codec)?)>::start(&d.$field)),
                    )
                ),*]
            }

            /// The struct from the store (every field; a value the codec refuses is an
            /// error naming the variable).
            pub fn read(store: &$crate::Values) -> ::std::result::Result<$ty, $crate::ModelError> {
                Ok($ty { $(
                    $field: <$crate::bind!(@codec $($codec)?)>::read(store, $vr)
                        .map_err(|why| $crate::binding::refused(KIND, stringify!($name), why))?,
                )* })
            }

            /// The struct into the store.
            #[allow(dead_code)]
            pub fn write(value: &$ty, store: &mut $crate::Values) {
                let $ty { $($field),* } = value;
                $( <$crate::bind!(@codec $($codec)?)>::write($field, store, $vr); )*
            }

            $crate::bind!(@rates $kind $ty { $($field = $vr),* });
        }
    };

    // Inputs: the time derivatives a master gave; parameters have none.
    (@rates inputs $ty:ident { $($field:ident = $vr:literal),* }) => {
        /// The time derivatives of the inputs a master gave for the next step (0 where it
        /// gave none).
        pub fn rates(store: &$crate::Values) -> $ty {
            $ty { $( $field: $crate::binding::InputRate::rate(store, $vr), )* }
        }
    };
    (@rates $kind:ident $ty:ident { $($field:ident = $vr:literal),* }) => {};

    // Outputs: no start values, `write`.
    (@group $kind:ident $group:ident : $ty:ident {
        skip $($skip:ident),* ;
        $( $field:ident => $name:ident = $vr:literal $(as $codec:ident)? : $( . $m:ident ( $($a:expr),* ) )* ),*
    }) => {
        #[doc = concat!("The `", stringify!($kind), "` bound to `", stringify!($ty), "`.")]
        pub mod $group {
            #[allow(unused_imports)]
            use super::*;
            const KIND: $crate::Causality = $crate::bind!(@causality $kind);

            /// Outputs are not named in the physics' errors: no renaming (a field name such
            /// as `pressure_Pa` may also be, say, a table column a message quotes).
            pub const NAMES: &[(&str, &str)] = &[];

            /// The group's variables.
            pub fn variables() -> ::std::vec::Vec<$crate::Variable> {
                ::std::vec![$(
                    $crate::binding::typed(
                        $crate::binding::blank(KIND, stringify!($name), $vr) $( . $m ( $($a),* ) )*,
                        <$crate::bind!(@codec $($codec)?)>::type_of(|v: &$ty| &v.$field),
                        None,
                    )
                ),*]
            }

            /// The struct into the store (the fields after `skip` are not outputs).
            pub fn write(value: &$ty, store: &mut $crate::Values) {
                let $ty { $($field,)* $($skip: _,)* } = value;
                $( <$crate::bind!(@codec $($codec)?)>::write($field, store, $vr); )*
            }

            /// The value of the Real field bound to `vr`, if there is one.
            #[allow(dead_code)]
            pub fn real(value: &$ty, vr: u32) -> Option<f64> {
                match vr {
                    $( $vr => <$crate::bind!(@codec $($codec)?)>::real(&value.$field), )*
                    _ => None,
                }
            }
        }
    };
}
