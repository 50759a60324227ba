//! # aem-model: the entry physics of the Atmospheric Entry Model (AEM)
//!
//! Pure physics, no FMI: tabulated atmospheres ([`atmosphere`]), rarefied-flow aerodynamics
//! ([`aero`]; beyond the paper, as options: a tumbling attitude, [`attitude`], and a continuum
//! drag that depends on the Reynolds and Mach numbers, [`continuum`]), planet constants
//! ([`planet`]), planar point-mass entry dynamics with events and
//! mission metrics ([`entry`]), all integrated by SUNDIALS CVODE through the safe wrapper
//! [`aem_solver::cvode`] (the solver crate holds the `unsafe` code; this one forbids it).
//!
//! The model follows Vivenzio, Fries and Welch, "Feasibility Analysis and Preliminary Design of
//! ChipSat Entry for In-situ Investigation of the Atmosphere of Venus" (IAC 2019), Sections 2–4.
#![forbid(unsafe_code)]

pub mod aero;
pub mod atmosphere;
pub mod attitude;
pub mod continuum;
pub mod entry;
pub mod parameters;
pub mod planet;

pub use aero::{AeroOptions, Reemission, Regime, TransitionalModel};
pub use atmosphere::{AtmState, Atmosphere, AtmosphereError, BuiltinAtmosphere};
pub use attitude::Attitude;
pub use continuum::ContinuumDrag;
pub use entry::{
    simulate, Advance, EntryConfig, EntryOutputs, EntrySim, EntrySnapshot, Escape, Extrapolation,
    Metrics, ModelError, Outcome, Vehicle, ESCAPE_CEILING_RADII, EXTRAPOLATION_LIMIT_SCALE_HEIGHTS,
};
pub use parameters::EntryParameters;
pub use planet::Planet;
