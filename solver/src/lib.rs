//! # aem-solver: the integrators of the Atmospheric Entry Model (AEM)
//!
//! - [`rosenbrock`]: the one-step, third-order, L-stable Rosenbrock method `Ros3` of the thermal
//!   and power models (aem-thermal, aem-power), with its Hermite dense output. Pure safe Rust.
//! - [`budget`]: the work budget of one driver call (at most N internal steps per
//!   communication step), shared by every driver. Pure safe Rust.
//! - [`extrapolate`]: the bounded first-order extrapolation of a co-simulation input over a
//!   communication step (geometric for positive quantities, linear for signed ones), used by
//!   the same models. Pure safe Rust.
//! - `cvode` (feature `cvode`, enabled by aem-model only): the safe RAII wrapper around SUNDIALS
//!   CVODE that integrates the entry dynamics. It is the only module with `unsafe` code; without
//!   the feature the crate forbids `unsafe` and does not build SUNDIALS.
//!
//! Besides the FMI export layer (aem-fmu), this is the only crate of the workspace with
//! `unsafe` code: aem-model, aem-thermal and aem-power carry `#![forbid(unsafe_code)]`.
#![cfg_attr(not(feature = "cvode"), forbid(unsafe_code))]

pub mod budget;
#[cfg(feature = "cvode")]
pub mod cvode;
pub mod extrapolate;
pub mod rosenbrock;
