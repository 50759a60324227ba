//! Scenario files for `aem simulate`: TOML with named sections. Unknown or misspelt keys and
//! wrong types are rejected by name; physically invalid values are rejected by
//! [`aem_model::EntryConfig::validate`], which names the parameter.
//!
//! ```toml
//! [planet]
//! name = "venus"                # "venus" | "earth" | any other name (a custom planet, below)
//! atmosphere = "vira_day"       # "vira_day" | "vira_night" | "ussa1976" | path to a CSV table
//! # radius_m = 6051.8e3         # optional for venus/earth: overrides the built-in constants
//! # g0_m_s2 = 8.87
//!
//! [vehicle]
//! shape = "flat_plate"          # or "fixed_coefficients" (mass_kg, reference_area_m2, cd, cl)
//! side_length_m = 0.01
//! thickness_m = 25e-6
//! material_density_kg_m3 = 2330.0
//! angle_of_attack_deg = 90.0
//!
//! [initial]
//! altitude_m = 150e3
//! velocity_m_s = 7237.0
//! flight_path_angle_deg = 0.0
//! ```
//!
//! A planet other than Venus and Earth (`name = "mars"`, `"titan"`, ...) has no built-in
//! constants or atmosphere: `radius_m`, `g0_m_s2` and `atmosphere` are all required (a missing
//! one is an error naming the key), e.g. `examples/chipsat_mars.toml`.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use aem_model::{
    Atmosphere, AtmosphereError, BuiltinAtmosphere, EntryConfig, Planet, TransitionalModel, Vehicle,
};
use serde::Deserialize;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Free text shown in outputs.
    #[serde(default)]
    pub description: String,
    pub planet: PlanetSection,
    pub vehicle: VehicleSection,
    #[serde(default)]
    pub aero: AeroSection,
    pub initial: InitialSection,
    #[serde(default)]
    pub mission: MissionSection,
    #[serde(default)]
    pub solver: SolverSection,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanetSection {
    pub name: String,
    /// Built-in table name or a CSV path (relative to the scenario file). Default: the planet's.
    pub atmosphere: Option<String>,
    pub radius_m: Option<f64>,
    pub g0_m_s2: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum VehicleSection {
    FlatPlate {
        side_length_m: f64,
        thickness_m: f64,
        material_density_kg_m3: f64,
        #[serde(default = "default_aoa")]
        angle_of_attack_deg: f64,
        #[serde(default = "one")]
        eta_n: f64,
        #[serde(default = "one")]
        eta_t: f64,
        /// Areal mass of a heat shield on the face, kg/m² (aerogel density × thickness; 0 bare).
        #[serde(default)]
        shield_areal_mass_kg_m2: f64,
    },
    FixedCoefficients {
        mass_kg: f64,
        reference_area_m2: f64,
        cd: f64,
        #[serde(default)]
        cl: f64,
    },
}

fn default_aoa() -> f64 {
    90.0
}
fn one() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AeroSection {
    #[serde(default = "default_cd_cont")]
    pub cd_continuum: f64,
    #[serde(default)]
    pub transitional: TransitionalModel,
}

fn default_cd_cont() -> f64 {
    1.28
}

impl Default for AeroSection {
    fn default() -> Self {
        AeroSection {
            cd_continuum: default_cd_cont(),
            transitional: TransitionalModel::default(),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InitialSection {
    pub altitude_m: f64,
    pub velocity_m_s: f64,
    #[serde(default)]
    pub flight_path_angle_deg: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionSection {
    #[serde(default = "band_low")]
    pub band_low_m: f64,
    #[serde(default = "band_high")]
    pub band_high_m: f64,
    #[serde(default = "one")]
    pub density_scale: f64,
    /// Altitudes whose first downward crossing (time, speed) is reported.
    #[serde(default)]
    pub event_altitudes_m: Vec<f64>,
    /// Speeds whose first crossing (time, altitude) is reported.
    #[serde(default)]
    pub event_speeds_m_s: Vec<f64>,
}

fn band_low() -> f64 {
    47e3
}
fn band_high() -> f64 {
    51e3
}

impl Default for MissionSection {
    fn default() -> Self {
        MissionSection {
            band_low_m: band_low(),
            band_high_m: band_high(),
            density_scale: 1.0,
            event_altitudes_m: vec![],
            event_speeds_m_s: vec![],
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolverSection {
    #[serde(default = "rtol")]
    pub rtol: f64,
    #[serde(default = "t_max")]
    pub t_max_s: f64,
    /// Output grid step; absent = every integrator step and event.
    pub output_step_s: Option<f64>,
}

fn rtol() -> f64 {
    1e-8
}
fn t_max() -> f64 {
    1e6
}

impl Default for SolverSection {
    fn default() -> Self {
        SolverSection {
            rtol: rtol(),
            t_max_s: t_max(),
            output_step_s: None,
        }
    }
}

/// A scenario turned into a model configuration.
pub struct Loaded {
    pub scenario: Scenario,
    pub config: EntryConfig,
}

/// Why a scenario cannot be loaded: each message starts with the file.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {source}", origin.display())]
    Syntax {
        origin: PathBuf,
        source: toml::de::Error,
    },
    #[error("{}: {message}", origin.display())]
    Planet { origin: PathBuf, message: String },
    #[error("{}: key 'planet.atmosphere': {source}", origin.display())]
    Atmosphere {
        origin: PathBuf,
        source: AtmosphereError,
    },
    #[error("{}: key '{key}' {reason}", origin.display())]
    Invalid {
        origin: PathBuf,
        key: String,
        reason: String,
    },
    #[error("{}: {source}", origin.display())]
    Model {
        origin: PathBuf,
        source: aem_model::ModelError,
    },
}

/// Resolves an atmosphere name or CSV path.
pub fn atmosphere_by_name(name: &str, base_dir: &Path) -> Result<Arc<Atmosphere>, AtmosphereError> {
    match name {
        "vira_day" | "vira" => Ok(BuiltinAtmosphere::VenusViraDay.load()),
        "vira_night" => Ok(BuiltinAtmosphere::VenusViraNight.load()),
        "ussa1976" => Ok(BuiltinAtmosphere::EarthUssa1976.load()),
        path => {
            let p = PathBuf::from(path);
            let p = if p.is_absolute() { p } else { base_dir.join(p) };
            Atmosphere::from_csv_file(&p).map(Arc::new)
        }
    }
}

/// The planet of the `[planet]` section: a built-in one by name, else a custom planet, which
/// needs `radius_m`, `g0_m_s2` and `atmosphere` (the error names every missing key).
fn planet_of(p: &PlanetSection) -> Result<Planet, String> {
    if let Some(builtin) = Planet::by_name(&p.name) {
        return Ok(builtin);
    }
    if p.name.trim().is_empty() {
        return Err(
            "key 'planet.name' is empty (\"venus\", \"earth\" or the name of a custom planet)"
                .into(),
        );
    }
    let missing: Vec<&str> = [
        ("'planet.radius_m'", p.radius_m.is_some()),
        ("'planet.g0_m_s2'", p.g0_m_s2.is_some()),
        ("'planet.atmosphere'", p.atmosphere.is_some()),
    ]
    .into_iter()
    .filter_map(|(key, given)| (!given).then_some(key))
    .collect();
    match (p.radius_m, p.g0_m_s2) {
        (Some(r), Some(g)) if missing.is_empty() => Ok(Planet::custom(&p.name, r, g)),
        _ => Err(format!(
            "missing key{} {}: planet.name = \"{}\" is not a built-in planet (\"venus\", \"earth\"), so it needs planet.radius_m, planet.g0_m_s2 and planet.atmosphere",
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", "),
            p.name
        )),
    }
}

/// Parses scenario text; `origin` names it in messages and anchors relative paths.
pub fn parse(text: &str, origin: &Path) -> Result<Loaded, ScenarioError> {
    let scenario: Scenario = toml::from_str(text).map_err(|source| ScenarioError::Syntax {
        origin: origin.to_path_buf(),
        source,
    })?;
    let base = origin.parent().unwrap_or(Path::new("."));
    let mut planet = planet_of(&scenario.planet).map_err(|message| ScenarioError::Planet {
        origin: origin.to_path_buf(),
        message,
    })?;
    if let Some(r) = scenario.planet.radius_m {
        planet.radius_m = r;
    }
    if let Some(g) = scenario.planet.g0_m_s2 {
        planet.g0_m_s2 = g;
    }
    let atmosphere = match &scenario.planet.atmosphere {
        Some(name) => {
            atmosphere_by_name(name, base).map_err(|source| ScenarioError::Atmosphere {
                origin: origin.to_path_buf(),
                source,
            })?
        }
        None => planet
            .default_atmosphere()
            .expect("planet_of requires an atmosphere for a planet without a built-in one"),
    };
    let vehicle = match &scenario.vehicle {
        VehicleSection::FlatPlate {
            side_length_m,
            thickness_m,
            material_density_kg_m3,
            angle_of_attack_deg,
            eta_n,
            eta_t,
            shield_areal_mass_kg_m2,
        } => Vehicle::FlatPlate {
            side_length_m: *side_length_m,
            thickness_m: *thickness_m,
            material_density_kg_m3: *material_density_kg_m3,
            angle_of_attack_rad: angle_of_attack_deg.to_radians(),
            eta_n: *eta_n,
            eta_t: *eta_t,
            shield_areal_mass_kg_m2: *shield_areal_mass_kg_m2,
        },
        VehicleSection::FixedCoefficients {
            mass_kg,
            reference_area_m2,
            cd,
            cl,
        } => Vehicle::FixedCoefficients {
            mass_kg: *mass_kg,
            reference_area_m2: *reference_area_m2,
            cd: *cd,
            cl: *cl,
        },
    };
    let config = EntryConfig {
        planet,
        atmosphere,
        vehicle,
        cd_continuum: scenario.aero.cd_continuum,
        transitional: scenario.aero.transitional,
        h0_m: scenario.initial.altitude_m,
        v0_m_s: scenario.initial.velocity_m_s,
        gamma0_rad: scenario.initial.flight_path_angle_deg.to_radians(),
        t0_s: 0.0,
        band_low_m: scenario.mission.band_low_m,
        band_high_m: scenario.mission.band_high_m,
        density_scale: scenario.mission.density_scale,
        rtol: scenario.solver.rtol,
        event_altitudes_m: scenario.mission.event_altitudes_m.clone(),
        event_speeds_m_s: scenario.mission.event_speeds_m_s.clone(),
    };
    config.validate().map_err(|e| match e {
        aem_model::ModelError::InvalidParameter { name, reason } => ScenarioError::Invalid {
            origin: origin.to_path_buf(),
            key: scenario_key(name).to_owned(),
            reason,
        },
        source => ScenarioError::Model {
            origin: origin.to_path_buf(),
            source,
        },
    })?;
    Ok(Loaded { scenario, config })
}

/// Reads and parses a scenario file.
pub fn load(path: &Path) -> Result<Loaded, ScenarioError> {
    let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&text, path)
}

/// The scenario key of a model parameter name (as used in model error messages).
pub fn scenario_key(parameter: &str) -> &str {
    match parameter {
        "planet.radius" => "planet.radius_m",
        "planet.g0" => "planet.g0_m_s2",
        "side_length" => "vehicle.side_length_m",
        "thickness" => "vehicle.thickness_m",
        "material_density" => "vehicle.material_density_kg_m3",
        "angle_of_attack" => "vehicle.angle_of_attack_deg",
        "eta_n" => "vehicle.eta_n",
        "eta_t" => "vehicle.eta_t",
        "mass" => "vehicle.mass_kg",
        "reference_area" => "vehicle.reference_area_m2",
        "cd" => "vehicle.cd",
        "cl" => "vehicle.cl",
        "cd_continuum" => "aero.cd_continuum",
        "h0" => "initial.altitude_m",
        "v0" => "initial.velocity_m_s",
        "gamma0" => "initial.flight_path_angle_deg",
        "band_low" => "mission.band_low_m",
        "band_high" => "mission.band_high_m",
        "density_scale" => "mission.density_scale",
        "event_altitudes" => "mission.event_altitudes_m",
        "event_speeds" => "mission.event_speeds_m_s",
        "rtol" => "solver.rtol",
        "t_max" => "solver.t_max_s",
        "output_step" => "solver.output_step_s",
        other => other,
    }
}
