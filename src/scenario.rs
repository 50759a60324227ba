//! Scenario files for `aem simulate`: TOML with named sections. Unknown or misspelt keys
//! (the message lists the valid keys of that table) and wrong types (the message names the
//! expected type in words) are rejected at the key's own line and column; physically invalid
//! values are rejected by [`aem_model::EntryConfig::validate`], which names the parameter,
//! and reported at the key's line in the key's unit (`_deg` keys in degrees: "must be in
//! (0, 90] deg, got 120 deg").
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
//! [aero]                        # optional; the defaults are the paper's model
//! cd_continuum = 1.28
//! transitional = "linear_altitude"   # or "sine_squared_bridge"
//! attitude = "broadside"        # or "tumbling" (orientation-averaged coefficients)
//! continuum_drag = "constant"   # or "disc" (Clift et al. in Re, modified Newtonian)
//! reemission_temperature = "gas"     # or "wall" (at wall_temperature_K)
//! wall_temperature_K = 300.0    # used only with reemission_temperature = "wall"
//!
//! [initial]
//! altitude_m = 150e3
//! velocity_m_s = 7237.0
//! flight_path_angle_deg = 0.0
//! ```
//!
//! An optional `[wind]` table (none by default, the paper's still atmosphere; see
//! `aem_model::wind`):
//!
//! ```toml
//! [wind]
//! model = "venus_zonal_mean"    # "none" | "venus_zonal_mean" (Venus-GRAM's mean zonal wind)
//! latitude_deg = 0.0            # its latitude factor 1 - (latitude/90)^4
//! azimuth_deg = 0.0             # flight direction vs the westward flow: along-track |u| cos
//! horizontal_m_s = 0.0          # a constant wind along the flight direction, added
//! vertical_m_s = 0.3            # a constant vertical wind (up), added
//! turbulence_sigma_m_s = 1.0    # Ornstein-Uhlenbeck vertical wind (0: none) ...
//! turbulence_time_s = 1000.0    # ... its correlation time,
//! turbulence_low_m = 48e3       # ... its layer
//! turbulence_high_m = 55e3
//! seed = 1                      # ... and its seed
//! ```
//!
//! A planet other than Venus and Earth (`name = "mars"`, `"titan"`, ...) has no built-in
//! constants or atmosphere: `radius_m`, `g0_m_s2` and `atmosphere` are all required (a missing
//! one is an error naming the key), e.g. `examples/chipsat_mars.toml`.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use aem_model::{
    AeroOptions, Atmosphere, AtmosphereError, Attitude, BuiltinAtmosphere, ContinuumDrag,
    EntryConfig, Planet, Reemission, TransitionalModel, TurbulenceConfig, Vehicle, WindConfig,
    WindModel,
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
    #[serde(default)]
    pub wind: WindSection,
}

/// The `[wind]` table (every key optional; the defaults are no wind).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindSection {
    #[serde(default)]
    pub model: WindModel,
    #[serde(default)]
    pub latitude_deg: f64,
    #[serde(default)]
    pub azimuth_deg: f64,
    #[serde(default)]
    pub horizontal_m_s: f64,
    #[serde(default)]
    pub vertical_m_s: f64,
    #[serde(default)]
    pub turbulence_sigma_m_s: f64,
    #[serde(default = "turbulence_time")]
    pub turbulence_time_s: f64,
    #[serde(default = "turbulence_low")]
    pub turbulence_low_m: f64,
    #[serde(default = "turbulence_high")]
    pub turbulence_high_m: f64,
    #[serde(default = "seed")]
    pub seed: u32,
}

fn turbulence_time() -> f64 {
    TurbulenceConfig::default().time_s
}
fn turbulence_low() -> f64 {
    TurbulenceConfig::default().low_m
}
fn turbulence_high() -> f64 {
    TurbulenceConfig::default().high_m
}
fn seed() -> u32 {
    TurbulenceConfig::default().seed as u32
}

impl Default for WindSection {
    fn default() -> Self {
        WindSection {
            model: WindModel::None,
            latitude_deg: 0.0,
            azimuth_deg: 0.0,
            horizontal_m_s: 0.0,
            vertical_m_s: 0.0,
            turbulence_sigma_m_s: 0.0,
            turbulence_time_s: turbulence_time(),
            turbulence_low_m: turbulence_low(),
            turbulence_high_m: turbulence_high(),
            seed: seed(),
        }
    }
}

impl WindSection {
    /// The model's wind (angles converted to rad).
    fn config(&self) -> WindConfig {
        WindConfig {
            model: self.model,
            latitude_rad: self.latitude_deg.to_radians(),
            azimuth_rad: self.azimuth_deg.to_radians(),
            horizontal_m_s: self.horizontal_m_s,
            vertical_m_s: self.vertical_m_s,
            turbulence: TurbulenceConfig {
                sigma_m_s: self.turbulence_sigma_m_s,
                time_s: self.turbulence_time_s,
                low_m: self.turbulence_low_m,
                high_m: self.turbulence_high_m,
                seed: u64::from(self.seed),
            },
        }
    }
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

/// The `[vehicle]` table: `shape` says which keys apply (a plain table rather than a tagged
/// enum, so that a wrong type is reported at its key's line).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSection {
    /// "flat_plate" or "fixed_coefficients".
    pub shape: String,
    pub side_length_m: Option<f64>,
    pub thickness_m: Option<f64>,
    pub material_density_kg_m3: Option<f64>,
    pub angle_of_attack_deg: Option<f64>,
    pub eta_n: Option<f64>,
    pub eta_t: Option<f64>,
    /// Areal mass of a heat shield on the face, kg/m² (aerogel density × thickness; 0 bare).
    pub shield_areal_mass_kg_m2: Option<f64>,
    pub mass_kg: Option<f64>,
    pub reference_area_m2: Option<f64>,
    pub cd: Option<f64>,
    pub cl: Option<f64>,
}

/// The keys of each vehicle shape: (required, optional).
const FLAT_PLATE_KEYS: (&[&str], &[&str]) = (
    &["side_length_m", "thickness_m", "material_density_kg_m3"],
    &[
        "angle_of_attack_deg",
        "eta_n",
        "eta_t",
        "shield_areal_mass_kg_m2",
    ],
);
const FIXED_COEFFICIENTS_KEYS: (&[&str], &[&str]) =
    (&["mass_kg", "reference_area_m2", "cd"], &["cl"]);

impl VehicleSection {
    /// The given keys, by name.
    fn given(&self) -> [(&'static str, Option<f64>); 11] {
        [
            ("side_length_m", self.side_length_m),
            ("thickness_m", self.thickness_m),
            ("material_density_kg_m3", self.material_density_kg_m3),
            ("angle_of_attack_deg", self.angle_of_attack_deg),
            ("eta_n", self.eta_n),
            ("eta_t", self.eta_t),
            ("shield_areal_mass_kg_m2", self.shield_areal_mass_kg_m2),
            ("mass_kg", self.mass_kg),
            ("reference_area_m2", self.reference_area_m2),
            ("cd", self.cd),
            ("cl", self.cl),
        ]
    }

    /// The model's vehicle; the error names the key (and whether it is missing or belongs to
    /// another shape).
    fn vehicle(&self) -> Result<Vehicle, (String, String)> {
        let (required, optional) = match self.shape.as_str() {
            "flat_plate" => FLAT_PLATE_KEYS,
            "fixed_coefficients" => FIXED_COEFFICIENTS_KEYS,
            other => {
                return Err((
                    "shape".into(),
                    format!("is \"{other}\", expected \"flat_plate\" or \"fixed_coefficients\""),
                ))
            }
        };
        let given = self.given();
        for (key, value) in &given {
            if value.is_some() && !required.contains(key) && !optional.contains(key) {
                return Err((
                    key.to_string(),
                    format!(
                        "is not a key of shape = \"{}\" (its keys: {})",
                        self.shape,
                        required
                            .iter()
                            .chain(optional)
                            .copied()
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
        }
        let value = |key: &str| given.iter().find(|(k, _)| *k == key).and_then(|(_, v)| *v);
        let need = |key: &str| {
            value(key).ok_or_else(|| {
                (
                    key.to_string(),
                    format!("is missing (required for shape = \"{}\")", self.shape),
                )
            })
        };
        Ok(match self.shape.as_str() {
            "flat_plate" => Vehicle::FlatPlate {
                side_length_m: need("side_length_m")?,
                thickness_m: need("thickness_m")?,
                material_density_kg_m3: need("material_density_kg_m3")?,
                angle_of_attack_rad: value("angle_of_attack_deg").unwrap_or(90.0).to_radians(),
                eta_n: value("eta_n").unwrap_or(1.0),
                eta_t: value("eta_t").unwrap_or(1.0),
                shield_areal_mass_kg_m2: value("shield_areal_mass_kg_m2").unwrap_or(0.0),
            },
            _ => Vehicle::FixedCoefficients {
                mass_kg: need("mass_kg")?,
                reference_area_m2: need("reference_area_m2")?,
                cd: need("cd")?,
                cl: value("cl").unwrap_or(0.0),
            },
        })
    }
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct AeroSection {
    #[serde(default = "default_cd_cont")]
    pub cd_continuum: f64,
    #[serde(default)]
    pub transitional: TransitionalModel,
    #[serde(default)]
    pub attitude: Attitude,
    #[serde(default)]
    pub continuum_drag: ContinuumDrag,
    #[serde(default)]
    pub reemission_temperature: Reemission,
    #[serde(default = "default_wall_temperature")]
    pub wall_temperature_K: f64,
}

fn default_wall_temperature() -> f64 {
    aem_model::aero::DEFAULT_WALL_TEMPERATURE_K
}

fn default_cd_cont() -> f64 {
    1.28
}

impl Default for AeroSection {
    fn default() -> Self {
        AeroSection {
            cd_continuum: default_cd_cont(),
            transitional: TransitionalModel::default(),
            attitude: Attitude::default(),
            continuum_drag: ContinuumDrag::default(),
            reemission_temperature: Reemission::default(),
            wall_temperature_K: default_wall_temperature(),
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

/// Why a scenario cannot be loaded: each message starts with the file, and with the line and
/// column of the key where there is one (`file:line:column: ...`).
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("{}: {source}", path.display())]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    /// TOML syntax, an unknown key, a wrong type or a missing key.
    #[error("{}{}: {message}", origin.display(), at(*position))]
    Syntax {
        origin: PathBuf,
        /// (line, column), 1-based.
        position: Option<(usize, usize)>,
        message: String,
    },
    /// A system file (with `[fmus]` / `[experiment]`) given as a scenario.
    #[error("{0}: this is a system file: use `aem cosim {0}` or `aem mission --system {0}`", origin.display())]
    SystemFile { origin: PathBuf },
    #[error("{}: {message}", origin.display())]
    Planet { origin: PathBuf, message: String },
    #[error("{}{}: key 'planet.atmosphere': {source}", origin.display(), at(*position))]
    Atmosphere {
        origin: PathBuf,
        position: Option<(usize, usize)>,
        source: Box<AtmosphereError>,
    },
    #[error("{}{}: key '{key}' {reason}", origin.display(), at(*position))]
    Invalid {
        origin: PathBuf,
        position: Option<(usize, usize)>,
        key: String,
        reason: String,
    },
    #[error("{}: {source}", origin.display())]
    Model {
        origin: PathBuf,
        source: aem_model::ModelError,
    },
}

/// ":line:column" of a position, or nothing.
fn at(position: Option<(usize, usize)>) -> String {
    position
        .map(|(line, column)| format!(":{line}:{column}"))
        .unwrap_or_default()
}

/// The built-in atmospheres by name, as `planet.atmosphere` accepts them ("vira" is an alias
/// of "vira_day").
pub const BUILTIN_ATMOSPHERES: &[(&str, &str)] = &[
    (
        "vira_day",
        "Venus: VIRA, day-side upper atmosphere (0-150 km)",
    ),
    (
        "vira_night",
        "Venus: VIRA, night-side upper atmosphere (0-150 km)",
    ),
    (
        "ussa1976",
        "Earth: U.S. Standard Atmosphere 1976 (0-1000 km)",
    ),
];

/// Resolves an atmosphere name or CSV path. A name that is neither a built-in one nor an
/// existing file is an error listing the built-in names.
pub fn atmosphere_by_name(name: &str, base_dir: &Path) -> Result<Arc<Atmosphere>, AtmosphereError> {
    match name {
        "vira_day" | "vira" => Ok(BuiltinAtmosphere::VenusViraDay.load()),
        "vira_night" => Ok(BuiltinAtmosphere::VenusViraNight.load()),
        "ussa1976" => Ok(BuiltinAtmosphere::EarthUssa1976.load()),
        path => {
            let p = PathBuf::from(path);
            let p = if p.is_absolute() { p } else { base_dir.join(p) };
            if !p.exists() {
                let names: Vec<String> = BUILTIN_ATMOSPHERES
                    .iter()
                    .map(|(n, _)| format!("\"{n}\""))
                    .collect();
                return Err(AtmosphereError::Io {
                    file: p.display().to_string(),
                    reason: format!(
                        "no such file, and not a built-in atmosphere ({})",
                        names.join(", ")
                    ),
                });
            }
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

/// (line, column), 1-based, of byte `offset` of `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    (line, column)
}

/// The table (`[name]` header) in force at byte `offset` (a header's own line included); ""
/// at the top level.
fn table_at(text: &str, offset: usize) -> String {
    let offset = offset.min(text.len());
    let end = text[offset..].find('\n').map_or(text.len(), |i| offset + i);
    let mut table = String::new();
    for line in text[..end].lines() {
        let l = line.trim();
        if l.starts_with('[') && !l.starts_with("[[") {
            if let Some(end) = l.find(']') {
                table = l[1..end].trim().to_string();
            }
        }
    }
    table
}

/// (line, column) of `key` written in table `table` (`table = ""`: the top level), if it is
/// written there as `key = ...`.
fn find_key(text: &str, table: &str, key: &str) -> Option<(usize, usize)> {
    let mut current = String::new();
    for (i, line) in text.lines().enumerate() {
        let l = line.trim_start();
        if l.starts_with('[') {
            if let Some(end) = l.find(']') {
                current = l[1..end].trim().to_string();
            }
            continue;
        }
        if current == table {
            if let Some((k, _)) = l.split_once('=') {
                if k.trim().trim_matches('"') == key {
                    return Some((i + 1, line.len() - l.len() + 1));
                }
            }
        }
    }
    None
}

/// A dotted scenario key's (line, column) in `text`.
fn key_position(text: &str, dotted: &str) -> Option<(usize, usize)> {
    match dotted.rsplit_once('.') {
        Some((table, key)) => find_key(text, table, key),
        None => find_key(text, "", dotted),
    }
}

/// serde's type names in words.
fn in_words(message: &str) -> String {
    let mut m = message.to_string();
    for (serde, words) in [
        ("expected f64", "expected a number"),
        ("expected a sequence", "expected an array of numbers"),
        ("expected struct ", "expected a table "),
        ("expected u32", "expected a whole number"),
        ("expected u64", "expected a whole number"),
        ("expected usize", "expected a whole number"),
    ] {
        m = m.replace(serde, words);
    }
    m
}

/// A TOML or serde error of `text` as a message at its key's line: the key named with its
/// table, the expected type in words, the valid keys of the table for an unknown one.
fn syntax_error(text: &str, origin: &Path, e: &toml::de::Error) -> ScenarioError {
    let span = e.span();
    let message = e.message().trim_end().to_string();
    let table = span
        .as_ref()
        .map(|s| table_at(text, s.start))
        .unwrap_or_default();
    let qualified = |key: &str| {
        if table.is_empty() {
            key.to_string()
        } else {
            format!("{table}.{key}")
        }
    };
    let backquoted = |m: &str| m.split('`').nth(1).map(str::to_string);
    let message = if let Some(rest) = message.strip_prefix("unknown field ") {
        let key = backquoted(rest).unwrap_or_default();
        let valid: Vec<&str> = rest
            .split_once("expected")
            .map(|(_, v)| v.split('`').skip(1).step_by(2).collect())
            .unwrap_or_default();
        let table_name = if table.is_empty() {
            "the top level".to_string()
        } else {
            format!("[{table}]")
        };
        format!(
            "unknown key '{}'; the keys of {table_name} are: {}",
            qualified(&key),
            valid.join(", ")
        )
    } else if let Some(rest) = message.strip_prefix("missing field ") {
        format!(
            "missing key '{}'",
            qualified(&backquoted(rest).unwrap_or_default())
        )
    } else {
        // A wrong value: name the key of the line.
        let key = span.as_ref().and_then(|s| {
            let line_start = text[..s.start].rfind('\n').map_or(0, |i| i + 1);
            let line = &text[line_start..];
            let line = line.split('\n').next().unwrap_or("");
            line.split_once('=')
                .map(|(k, _)| k.trim().trim_matches('"').to_string())
                .filter(|k| !k.is_empty() && !k.starts_with('['))
        });
        match key {
            Some(k) => format!("key '{}': {}", qualified(&k), in_words(&message)),
            None => in_words(&message),
        }
    };
    ScenarioError::Syntax {
        origin: origin.to_path_buf(),
        position: span.map(|s| line_column(text, s.start)),
        message,
    }
}

/// Checks a `_deg` key in degrees, as written.
fn check_degrees(
    text: &str,
    origin: &Path,
    key: &str,
    v: f64,
    ok: bool,
    rule: &str,
) -> Result<(), ScenarioError> {
    if v.is_finite() && ok {
        return Ok(());
    }
    Err(ScenarioError::Invalid {
        origin: origin.to_path_buf(),
        position: key_position(text, key),
        key: key.to_string(),
        reason: format!("must be {rule} deg, got {v} deg"),
    })
}

/// Parses scenario text; `origin` names it in messages and anchors relative paths.
pub fn parse(text: &str, origin: &Path) -> Result<Loaded, ScenarioError> {
    if let Ok(table) = text.parse::<toml::Table>() {
        if table.contains_key("fmus") || table.contains_key("experiment") {
            return Err(ScenarioError::SystemFile {
                origin: origin.to_path_buf(),
            });
        }
    }
    let scenario: Scenario = toml::from_str(text).map_err(|e| syntax_error(text, origin, &e))?;
    let invalid = |key: &str, reason: String| ScenarioError::Invalid {
        origin: origin.to_path_buf(),
        position: key_position(text, key),
        key: key.to_string(),
        reason,
    };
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
                position: key_position(text, "planet.atmosphere"),
                source: Box::new(source),
            })?
        }
        None => planet
            .default_atmosphere()
            .expect("planet_of requires an atmosphere for a planet without a built-in one"),
    };
    let vehicle = scenario
        .vehicle
        .vehicle()
        .map_err(|(key, reason)| invalid(&format!("vehicle.{key}"), reason))?;
    if let Some(aoa) = scenario.vehicle.angle_of_attack_deg {
        check_degrees(
            text,
            origin,
            "vehicle.angle_of_attack_deg",
            aoa,
            aoa > 0.0 && aoa <= 90.0,
            "in (0, 90]",
        )?;
    }
    let fpa = scenario.initial.flight_path_angle_deg;
    check_degrees(
        text,
        origin,
        "initial.flight_path_angle_deg",
        fpa,
        fpa.abs() <= 90.0,
        "in [-90, 90]",
    )?;
    let wind = &scenario.wind;
    check_degrees(
        text,
        origin,
        "wind.latitude_deg",
        wind.latitude_deg,
        wind.latitude_deg.abs() <= 90.0,
        "in [-90, 90]",
    )?;
    check_degrees(
        text,
        origin,
        "wind.azimuth_deg",
        wind.azimuth_deg,
        wind.azimuth_deg.abs() <= 180.0,
        "in [-180, 180]",
    )?;
    let solver = &scenario.solver;
    if !(solver.t_max_s.is_finite() && solver.t_max_s > 0.0) {
        return Err(invalid(
            "solver.t_max_s",
            format!("must be > 0 s, got {} s", solver.t_max_s),
        ));
    }
    if let Some(dt) = solver
        .output_step_s
        .filter(|dt| !(dt.is_finite() && *dt > 0.0))
    {
        return Err(invalid(
            "solver.output_step_s",
            format!("must be > 0 s, got {dt} s"),
        ));
    }
    let config = EntryConfig {
        planet,
        atmosphere,
        vehicle,
        cd_continuum: scenario.aero.cd_continuum,
        transitional: scenario.aero.transitional,
        aero_options: AeroOptions {
            attitude: scenario.aero.attitude,
            continuum_drag: scenario.aero.continuum_drag,
            reemission: scenario.aero.reemission_temperature,
            wall_temperature_K: scenario.aero.wall_temperature_K,
        },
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
        wind: scenario.wind.config(),
    };
    config.validate().map_err(|e| match e {
        aem_model::ModelError::InvalidParameter { name, reason } => {
            invalid(scenario_key(name), reason)
        }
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
        "wall_temperature" => "aero.wall_temperature_K",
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
        "wind_horizontal" => "wind.horizontal_m_s",
        "wind_vertical" => "wind.vertical_m_s",
        "latitude" => "wind.latitude_deg",
        "wind_azimuth" => "wind.azimuth_deg",
        "turbulence_sigma" => "wind.turbulence_sigma_m_s",
        "turbulence_time" => "wind.turbulence_time_s",
        "turbulence_low" => "wind.turbulence_low_m",
        "turbulence_high" => "wind.turbulence_high_m",
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const VENUS: &str = r#"
[planet]
name = "venus"
[vehicle]
shape = "flat_plate"
side_length_m = 0.01
thickness_m = 25e-6
material_density_kg_m3 = 2330.0
[initial]
altitude_m = 150e3
velocity_m_s = 7237.0
"#;

    fn parsed(wind: &str) -> Result<Loaded, ScenarioError> {
        parse(&format!("{VENUS}{wind}"), Path::new("s.toml"))
    }

    fn error(wind: &str) -> String {
        match parsed(wind) {
            Ok(_) => panic!("{wind}: accepted"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn the_wind_table_maps_onto_the_models_wind() {
        // No [wind]: none, the paper's still atmosphere.
        assert_eq!(parsed("").unwrap().config.wind, WindConfig::default());
        let w = parsed(
            "[wind]\nmodel = \"venus_zonal_mean\"\nlatitude_deg = 30.0\nazimuth_deg = -90.0\nvertical_m_s = 0.3\nturbulence_sigma_m_s = 1.0\nturbulence_time_s = 500.0\nseed = 4\n",
        )
        .unwrap()
        .config
        .wind;
        assert_eq!(w.model, WindModel::VenusZonalMean);
        assert_eq!(w.latitude_rad, 30f64.to_radians());
        assert_eq!(w.azimuth_rad, (-90f64).to_radians());
        assert_eq!((w.horizontal_m_s, w.vertical_m_s), (0.0, 0.3));
        let t = w.turbulence;
        assert_eq!(
            (t.sigma_m_s, t.time_s, t.low_m, t.high_m, t.seed),
            (1.0, 500.0, 48e3, 55e3, 4)
        );
    }

    #[test]
    fn bad_wind_keys_are_errors_at_their_line() {
        let line = VENUS.lines().count() + 2;
        let e = error("[wind]\nlatitude_deg = 95.0\n");
        assert_eq!(
            e,
            format!(
                "s.toml:{line}:1: key 'wind.latitude_deg' must be in [-90, 90] deg, got 95 deg"
            )
        );
        let e = error("[wind]\nturbulence_time_s = 1.0\n");
        assert_eq!(
            e,
            format!("s.toml:{line}:1: key 'wind.turbulence_time_s' must be >= 10 s, got 1 s")
        );
        let e = error("[wind]\nmodel = \"jet\"\n");
        assert!(e.contains("none") && e.contains("venus_zonal_mean"), "{e}");
        let e = error("[wind]\nspeed = 1.0\n");
        assert!(e.contains("unknown key 'wind.speed'"), "{e}");
        assert!(e.contains("turbulence_sigma_m_s"), "{e}");
    }
}
