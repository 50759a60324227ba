//! Every parameter is restored with the FMU state: a serialized state of an instance with one
//! parameter perturbed continues bit-identically in a fresh default instance.

mod common;
use aem_fmu_testkit::interop::{check_state_restore_per_parameter, RestoreCheck, Value};
use common::*;

#[test]
fn the_state_of_every_parameter_is_restored() {
    let string = |s: &str| Value::String(s.into());
    // The vehicle's other half acts only with its shape; the shield's density only with a
    // shield.
    let fixed = [("shape", string("fixed_coefficients"))];
    let shield = [("shield_thickness", Value::Real(1e-3))];
    // The science band (47 to 51 km) is reached after about 21 h: a band from 47 to 200 km is
    // entered in the run, and its edges are moved to where the run crosses them.
    let wide_band = [("band_high", Value::Real(200e3))];
    // The wind profile's latitude and azimuth act only with the profile (at 80-110 km in this
    // run); the turbulence only with sigma > 0 and a layer the run flies through (the run is
    // at 90-150 km): its edges there for the edges' own probes.
    let zonal = [("wind_model", string("venus_zonal_mean"))];
    let turbulent = [
        ("turbulence_sigma", Value::Real(1.0)),
        ("turbulence_low", Value::Real(0.0)),
        ("turbulence_high", Value::Real(200e3)),
    ];
    let layer = |low: f64, high: f64| {
        [
            ("turbulence_sigma", Value::Real(5.0)),
            ("turbulence_low", Value::Real(low)),
            ("turbulence_high", Value::Real(high)),
        ]
    };
    let (low_edge, high_edge) = (layer(100e3, 200e3), layer(0.0, 130e3));
    let layer_only = [
        ("turbulence_low", Value::Real(0.0)),
        ("turbulence_high", Value::Real(200e3)),
    ];
    // The default Venus entry on 10 s steps; the state is taken at 300 s, before the entry
    // pulse (the peak load at 410 s, Kn = 10, Mach 1, Kn = 0.1), and the run continues to
    // 1000 s, through the transitional regime into the continuum.
    check_state_restore_per_parameter(
        &EXPORTS,
        &RestoreCheck {
            base: &[],
            probes: &[
                ("planet", string("earth")),
                ("shape", string("fixed_coefficients")),
                ("transitional_model", string("sine_squared_bridge")),
                ("attitude", string("tumbling")),
                ("continuum_drag", string("disc")),
                ("reemission_temperature", string("wall")),
                ("upper_atmosphere", string("night")),
                // A real table of another planet, flown with Venus's constants.
                ("atmosphere_file", string(MARS_CSV)),
                ("band_low", Value::Real(100e3)),
                ("band_high", Value::Real(120e3)),
                // Near Venus's own (a tiny planet, as a default perturbation of the 0 that
                // means "the built-in planet's" would give, lets the chip escape at once).
                ("planet_radius", Value::Real(6100e3)),
                ("surface_gravity", Value::Real(8.5)),
                ("wind_model", string("venus_zonal_mean")),
                ("turbulence_sigma", Value::Real(1.0)),
            ],
            along: &[
                ("mass", &fixed),
                ("reference_area", &fixed),
                ("cd", &fixed),
                ("cl", &fixed),
                ("shield_density", &shield),
                ("band_low", &wide_band),
                ("latitude", &zonal),
                ("wind_azimuth", &zonal),
                ("turbulence_sigma", &layer_only),
                ("turbulence_time", &turbulent),
                ("seed", &turbulent),
                ("turbulence_low", &low_edge),
                ("turbulence_high", &high_edge),
            ],
            unprobed: &[],
            steps_before: 30,
            steps_after: 70,
            step: 10.0,
            min_effective: 1.0,
        },
    );
}
