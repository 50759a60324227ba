//! The parameters as the ChipSatEntry FMU reads them: the defaults are the library's cases,
//! custom planets, keywords and the simulation key.

mod common;
use aem_chipsat_entry::{config_from_values, vr, SimKey, INFO};
use aem_fmu::Values;
use aem_model::{Advance, EntryConfig, EntrySim, Planet, Vehicle};
use common::MARS_CSV;

#[test]
fn default_parameters_give_the_library_venus_case() {
    let s = Values::new(&INFO);
    let cfg = config_from_values(&s, 0.0, s.real(vr::RTOL)).unwrap();
    let lib = EntryConfig::chipsat_venus();
    assert_eq!(cfg.vehicle, lib.vehicle);
    assert_eq!(cfg.planet, lib.planet);
    assert_eq!(
        (cfg.h0_m, cfg.v0_m_s, cfg.gamma0_rad, cfg.rtol),
        (lib.h0_m, lib.v0_m_s, lib.gamma0_rad, lib.rtol)
    );
    assert_eq!(
        (cfg.band_low_m, cfg.band_high_m),
        (lib.band_low_m, lib.band_high_m)
    );
    assert_eq!(cfg.cd_continuum, lib.cd_continuum);
    assert_eq!(cfg.transitional, lib.transitional);
    assert_eq!(cfg.event_altitudes_m, lib.event_altitudes_m);
    assert_eq!(cfg.atmosphere.name(), lib.atmosphere.name());
}

#[test]
fn ard_defaults_match_the_library_ard_case() {
    let s = Values::new(&INFO);
    let ard = EntryConfig::ard_earth();
    assert_eq!(
        ard.vehicle,
        Vehicle::FixedCoefficients {
            mass_kg: s.real(vr::MASS),
            reference_area_m2: s.real(vr::REFERENCE_AREA),
            cd: s.real(vr::CD),
            cl: s.real(vr::CL),
        }
    );
}

fn custom(radius: f64, g0: f64, file: &str) -> Values {
    let mut s = Values::new(&INFO);
    s.set_string(vr::PLANET, "custom");
    s.set_real(vr::PLANET_RADIUS, radius);
    s.set_real(vr::SURFACE_GRAVITY, g0);
    s.set_string(vr::ATMOSPHERE_FILE, file);
    s
}

#[test]
fn a_custom_planet_names_what_it_is_missing() {
    for (radius, g0, file, missing, present) in [
        (
            0.0,
            0.0,
            "",
            &["'planet_radius'", "'surface_gravity'", "'atmosphere_file'"][..],
            &[][..],
        ),
        (
            3389.5e3,
            0.0,
            MARS_CSV,
            &["'surface_gravity'"][..],
            &["'planet_radius'", "'atmosphere_file'"][..],
        ),
        (
            0.0,
            3.71,
            MARS_CSV,
            &["'planet_radius'"][..],
            &["'surface_gravity'", "'atmosphere_file'"][..],
        ),
        (
            3389.5e3,
            3.71,
            "",
            &["'atmosphere_file'"][..],
            &["'planet_radius'", "'surface_gravity'"][..],
        ),
    ] {
        let e = config_from_values(&custom(radius, g0, file), 0.0, 1e-8)
            .err()
            .unwrap();
        let m = &e.message;
        assert!(m.contains("\"custom\""), "{m}");
        for n in missing {
            assert!(m.contains(n), "{n}: {m}");
        }
        for n in present {
            assert!(!m.contains(n), "{n}: {m}");
        }
    }
    // a nonphysical table names its file, line and column
    let dir = std::env::temp_dir().join(format!("aem-entry-custom-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("mars_hpa.csv");
    // pressure in hPa instead of Pa on the second row
    std::fs::write(
        &bad,
        "altitude_km,temperature_K,pressure_Pa,density_kg_m3,mean_free_path_m\n0,210,805.7,0.020,5.2e-6\n5,210,5.135,0.0127,8.2e-6\n",
    )
    .unwrap();
    let e = config_from_values(&custom(3389.5e3, 3.71, bad.to_str().unwrap()), 0.0, 1e-8)
        .err()
        .unwrap();
    assert!(
        e.message.contains("'atmosphere_file'")
            && e.message.contains("mars_hpa.csv:3: column 'pressure_Pa'")
            && e.message.contains("molar mass"),
        "{}",
        e.message
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_custom_planet_flies_its_own_constants() {
    let s = custom(3389.5e3, 3.71, MARS_CSV);
    let cfg = config_from_values(&s, 0.0, 1e-8).unwrap();
    assert_eq!(cfg.planet, Planet::custom("custom", 3389.5e3, 3.71));
    assert_eq!(cfg.atmosphere.name(), MARS_CSV);
    // The same table on the default planet (the old behaviour: Venus's R0 and g0) lands
    // sooner: terminal speed ∝ √g.
    let mut venus = s.clone();
    venus.set_string(vr::PLANET, "venus");
    venus.set_real(vr::PLANET_RADIUS, 0.0);
    venus.set_real(vr::SURFACE_GRAVITY, 0.0);
    let land = |s: &Values| {
        let mut cfg = config_from_values(s, 0.0, 1e-8).unwrap();
        cfg.v0_m_s = 3470.0;
        let mut sim = EntrySim::new(&cfg).unwrap();
        assert!(matches!(sim.advance_to(1e6).unwrap(), Advance::Impact(_)));
        (sim.metrics().time_to_ground_s.unwrap(), sim.outputs())
    };
    let (t_mars, o_mars) = land(&s);
    let (t_venus, o_venus) = land(&venus);
    assert!(t_venus < 0.7 * t_mars, "{t_venus} vs {t_mars}");
    let ratio = o_venus.velocity_m_s / o_mars.velocity_m_s;
    assert!(
        ((ratio - (8.87f64 / 3.71).sqrt()) / ratio).abs() < 2e-3,
        "{ratio}"
    );
    // acceleration_load is in units of the custom g0
    let cfg = config_from_values(&s, 0.0, 1e-8).unwrap();
    let o = EntrySim::new(&cfg).unwrap().outputs();
    let mass = cfg.vehicle.mass_kg();
    let load = o.dynamic_pressure_Pa
        * cfg.vehicle.reference_area_m2()
        * o.drag_coefficient.hypot(o.lift_coefficient)
        / (mass * 3.71);
    assert!(((o.acceleration_load - load) / load).abs() < 1e-12);
}

#[test]
fn planet_constants_override_a_built_in_planet_and_enter_the_key() {
    let mut s = Values::new(&INFO);
    s.set_string(vr::PLANET, "earth");
    s.set_real(vr::PLANET_RADIUS, 6_357_000.0);
    let cfg = config_from_values(&s, 0.0, 1e-8).unwrap();
    assert_eq!(cfg.planet, Planet::custom("earth", 6_357_000.0, 9.80665));
    assert_eq!(cfg.atmosphere.name(), "ussa1976_earth.csv");
    let k0 = SimKey::of(&s, 0.0, 1e-8);
    for v in [vr::PLANET_RADIUS, vr::SURFACE_GRAVITY] {
        let mut t = s.clone();
        t.set_real(v, 1.5 * t.real(v) + 1.0);
        assert_ne!(SimKey::of(&t, 0.0, 1e-8), k0, "vr {v}");
    }
}

#[test]
fn unknown_keywords_name_the_parameter() {
    for (v, name) in [
        (vr::PLANET, "planet"),
        (vr::SHAPE, "shape"),
        (vr::TRANSITIONAL_MODEL, "transitional_model"),
        (vr::UPPER_ATMOSPHERE, "upper_atmosphere"),
    ] {
        let mut s = Values::new(&INFO);
        s.set_string(v, "mars");
        let e = config_from_values(&s, 0.0, 1e-8).err().unwrap();
        assert!(e.message.contains(&format!("'{name}'")), "{}", e.message);
    }
}
