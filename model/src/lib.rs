//! # aem-model: the entry physics of the Atmospheric Entry Model (AEM)
//!
//! Pure physics, no FMI: tabulated atmospheres ([`atmosphere`]), rarefied-flow aerodynamics
//! ([`aero`]; beyond the paper, as options: a tumbling attitude, [`attitude`], and a continuum
//! drag that depends on the Reynolds and Mach numbers, [`continuum`]), planet constants
//! ([`planet`]), planar point-mass entry dynamics with events and
//! mission metrics ([`entry`]), winds and turbulence ([`wind`]), all integrated by SUNDIALS
//! CVODE through the safe wrapper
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
pub mod wind;

pub use aero::{AeroOptions, Reemission, Regime, TransitionalModel};
pub use atmosphere::{AtmState, Atmosphere, AtmosphereError, BuiltinAtmosphere};
pub use attitude::Attitude;
pub use continuum::ContinuumDrag;
pub use entry::{
    check_density_scale, simulate, Advance, EntryConfig, EntryOutputs, EntrySim, EntrySnapshot,
    Escape, Extrapolation, MeEvent, Metrics, ModelError, Outcome, Vehicle, DENSITY_SCALE_RANGE,
    ESCAPE_CEILING_RADII, EXTRAPOLATION_LIMIT_SCALE_HEIGHTS, MAX_PLANET_RADIUS_M,
    MAX_SURFACE_GRAVITY_M_S2, ME_MIN_ALTITUDE_M, ME_STATES,
};
pub use parameters::EntryParameters;
pub use planet::Planet;
pub use wind::{TurbulenceConfig, WindConfig, WindModel};
