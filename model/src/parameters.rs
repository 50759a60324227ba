//! An entry case as flat named parameters: what a user sets (the ChipSatEntry FMU's
//! parameters), turned into an [`EntryConfig`] by [`EntryParameters::config`].
//!
//! The keyword parameters are enums with [`FromStr`] (whose error says what is allowed) and
//! [`Display`] (the keyword).

use std::fmt::{self, Display};
use std::path::Path;
use std::str::FromStr;
use std::sync::Arc;

use crate::aero::{AeroOptions, Reemission, TransitionalModel};
use crate::atmosphere::{Atmosphere, BuiltinAtmosphere};
use crate::attitude::Attitude;
use crate::continuum::ContinuumDrag;
use crate::entry::{EntryConfig, ModelError, Vehicle};
use crate::planet::Planet;
use crate::wind::{TurbulenceConfig, WindConfig, WindModel};

/// A keyword enum: its keywords, parsed case-insensitively (surrounding blanks ignored).
macro_rules! keywords {
    ($(#[$m:meta])* $t:ident { $($(#[$vm:meta])* $v:ident = $k:literal),+ $(,)? }) => {
        $(#[$m])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
        pub enum $t { #[default] $($(#[$vm])* $v),+ }

        impl $t {
            /// Every keyword, in order.
            pub const KEYWORDS: &'static [&'static str] = &[$($k),+];
            /// The keyword of this value.
            pub fn keyword(self) -> &'static str {
                match self { $($t::$v => $k),+ }
            }
        }

        impl FromStr for $t {
            type Err = UnknownKeyword;
            fn from_str(s: &str) -> Result<Self, UnknownKeyword> {
                match s.trim().to_ascii_lowercase().as_str() {
                    $($k => Ok($t::$v),)+
                    _ => Err(UnknownKeyword { allowed: $t::KEYWORDS }),
                }
            }
        }

        impl Display for $t {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.keyword())
            }
        }
    };
}

/// A keyword that is not one of the allowed ones.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("must be one of {}", quoted(.allowed))]
pub struct UnknownKeyword {
    pub allowed: &'static [&'static str],
}

fn quoted(words: &[&str]) -> String {
    words
        .iter()
        .map(|w| format!("\"{w}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

keywords! {
    /// The planet: a built-in one or one given by its constants.
    PlanetChoice { Venus = "venus", Earth = "earth", Custom = "custom" }
}
keywords! {
    /// Venus's upper atmosphere (Keating 1985): day or night side.
    UpperAtmosphere { Day = "day", Night = "night" }
}
keywords! {
    /// The vehicle model.
    Shape { FlatPlate = "flat_plate", FixedCoefficients = "fixed_coefficients" }
}
keywords! {
    /// [`TransitionalModel`] by keyword.
    TransitionalRule { LinearAltitude = "linear_altitude", SineSquaredBridge = "sine_squared_bridge" }
}

keywords! {
    /// [`WindModel`] by keyword: the built-in mean wind profile.
    WindProfile { None = "none", VenusZonalMean = "venus_zonal_mean" }
}

impl From<WindProfile> for WindModel {
    fn from(p: WindProfile) -> WindModel {
        match p {
            WindProfile::None => WindModel::None,
            WindProfile::VenusZonalMean => WindModel::VenusZonalMean,
        }
    }
}

keywords! {
    /// [`Attitude`] by keyword.
    AttitudeChoice { Broadside = "broadside", Tumbling = "tumbling" }
}
keywords! {
    /// [`ContinuumDrag`] by keyword.
    ContinuumDragChoice { Constant = "constant", Disc = "disc" }
}
keywords! {
    /// [`Reemission`] by keyword.
    ReemissionTemperature { Gas = "gas", Wall = "wall" }
}

impl From<AttitudeChoice> for Attitude {
    fn from(a: AttitudeChoice) -> Attitude {
        match a {
            AttitudeChoice::Broadside => Attitude::Broadside,
            AttitudeChoice::Tumbling => Attitude::Tumbling,
        }
    }
}

impl From<ContinuumDragChoice> for ContinuumDrag {
    fn from(c: ContinuumDragChoice) -> ContinuumDrag {
        match c {
            ContinuumDragChoice::Constant => ContinuumDrag::Constant,
            ContinuumDragChoice::Disc => ContinuumDrag::Disc,
        }
    }
}

impl From<ReemissionTemperature> for Reemission {
    fn from(r: ReemissionTemperature) -> Reemission {
        match r {
            ReemissionTemperature::Gas => Reemission::Gas,
            ReemissionTemperature::Wall => Reemission::Wall,
        }
    }
}

impl From<TransitionalRule> for TransitionalModel {
    fn from(r: TransitionalRule) -> TransitionalModel {
        match r {
            TransitionalRule::LinearAltitude => TransitionalModel::LinearAltitude,
            TransitionalRule::SineSquaredBridge => TransitionalModel::SineSquaredBridge,
        }
    }
}

/// An entry case as flat parameters. The default is the paper's Venus case
/// ([`EntryConfig::chipsat_venus`]) with the ARD's coefficients for `fixed_coefficients`.
#[derive(Debug, Clone, PartialEq)]
#[allow(non_snake_case)]
pub struct EntryParameters {
    pub planet: PlanetChoice,
    /// Atmosphere table CSV; empty: the planet's built-in table.
    pub atmosphere_file: String,
    pub upper_atmosphere: UpperAtmosphere,
    pub shape: Shape,
    pub transitional_model: TransitionalRule,
    /// Flat plate: broadside at `angle_of_attack_rad` or tumbling.
    pub attitude: AttitudeChoice,
    /// Flat plate: the constant `cd_continuum` or the disc/Newtonian model.
    pub continuum_drag: ContinuumDragChoice,
    /// Flat plate: the temperature of Storch's diffuse re-emission (the gas's, or the
    /// `wall_temperature` input's).
    pub reemission_temperature: ReemissionTemperature,
    pub side_length_m: f64,
    pub thickness_m: f64,
    pub material_density_kg_m3: f64,
    pub angle_of_attack_rad: f64,
    pub eta_n: f64,
    pub eta_t: f64,
    pub cd_continuum: f64,
    pub shield_thickness_m: f64,
    pub shield_density_kg_m3: f64,
    pub mass_kg: f64,
    pub reference_area_m2: f64,
    pub cd: f64,
    pub cl: f64,
    pub h0_m: f64,
    pub v0_m_s: f64,
    pub gamma0_rad: f64,
    pub band_low_m: f64,
    pub band_high_m: f64,
    pub rtol: f64,
    /// R0; 0: the built-in planet's (required > 0 for a custom planet).
    pub planet_radius_m: f64,
    /// g0; 0: the built-in planet's (required > 0 for a custom planet).
    pub surface_gravity_m_s2: f64,
    /// The built-in mean wind profile ([`crate::wind`]).
    pub wind_model: WindProfile,
    /// Latitude of the profile's latitude factor.
    pub latitude_rad: f64,
    /// Angle between the flight direction and the westward zonal flow.
    pub wind_azimuth_rad: f64,
    /// Vertical turbulence: standard deviation (0: none), correlation time, layer, seed.
    pub turbulence_sigma_m_s: f64,
    pub turbulence_time_s: f64,
    pub turbulence_low_m: f64,
    pub turbulence_high_m: f64,
    pub seed: i32,
}

impl Default for EntryParameters {
    /// The paper's Venus case ([`EntryConfig::chipsat_venus`]), with the ARD's coefficients
    /// ([`EntryConfig::ard_earth`]) for `fixed_coefficients` and a 100 kg/m3 (silica aerogel)
    /// shield density for a shield of thickness 0.
    fn default() -> Self {
        let venus = EntryConfig::chipsat_venus();
        let Vehicle::FlatPlate {
            side_length_m,
            thickness_m,
            material_density_kg_m3,
            angle_of_attack_rad,
            eta_n,
            eta_t,
            shield_areal_mass_kg_m2: _,
        } = venus.vehicle
        else {
            unreachable!("the paper's vehicle is a flat plate")
        };
        let Vehicle::FixedCoefficients {
            mass_kg,
            reference_area_m2,
            cd,
            cl,
        } = EntryConfig::ard_earth().vehicle
        else {
            unreachable!("the ARD has fixed coefficients")
        };
        EntryParameters {
            planet: PlanetChoice::Venus,
            atmosphere_file: String::new(),
            upper_atmosphere: UpperAtmosphere::Day,
            shape: Shape::FlatPlate,
            transitional_model: TransitionalRule::LinearAltitude,
            attitude: AttitudeChoice::Broadside,
            continuum_drag: ContinuumDragChoice::Constant,
            reemission_temperature: ReemissionTemperature::Gas,
            side_length_m,
            thickness_m,
            material_density_kg_m3,
            angle_of_attack_rad,
            eta_n,
            eta_t,
            cd_continuum: venus.cd_continuum,
            shield_thickness_m: 0.0,
            shield_density_kg_m3: 100.0,
            mass_kg,
            reference_area_m2,
            cd,
            cl,
            h0_m: venus.h0_m,
            v0_m_s: venus.v0_m_s,
            gamma0_rad: venus.gamma0_rad,
            band_low_m: venus.band_low_m,
            band_high_m: venus.band_high_m,
            rtol: venus.rtol,
            planet_radius_m: 0.0,
            surface_gravity_m_s2: 0.0,
            wind_model: WindProfile::None,
            latitude_rad: venus.wind.latitude_rad,
            wind_azimuth_rad: venus.wind.azimuth_rad,
            turbulence_sigma_m_s: venus.wind.turbulence.sigma_m_s,
            turbulence_time_s: venus.wind.turbulence.time_s,
            turbulence_low_m: venus.wind.turbulence.low_m,
            turbulence_high_m: venus.wind.turbulence.high_m,
            seed: venus.wind.turbulence.seed as i32,
        }
    }
}

fn invalid(name: &'static str, reason: impl Into<String>) -> ModelError {
    ModelError::InvalidParameter {
        name,
        reason: reason.into(),
    }
}

impl EntryParameters {
    /// The planet: a built-in one with its constants (a `planet_radius_m` or
    /// `surface_gravity_m_s2` > 0 overrides the built-in value), or a custom one, which needs
    /// both constants > 0 and an `atmosphere_file`. The error names every missing one.
    pub fn planet(&self) -> Result<Planet, ModelError> {
        let (radius, g0) = (self.planet_radius_m, self.surface_gravity_m_s2);
        let mut planet = match self.planet {
            PlanetChoice::Custom => {
                let missing: Vec<&str> = [
                    ("'planet_radius_m'", radius > 0.0),
                    ("'surface_gravity_m_s2'", g0 > 0.0),
                    ("'atmosphere_file'", !self.atmosphere_file.is_empty()),
                ]
                .into_iter()
                .filter_map(|(n, set)| (!set).then_some(n))
                .collect();
                if !missing.is_empty() {
                    return Err(invalid(
                        "planet",
                        format!(
                            "= \"custom\" needs planet_radius_m > 0 (m), surface_gravity_m_s2 > 0 (m/s2) and an atmosphere_file; not set: {}",
                            missing.join(", ")
                        ),
                    ));
                }
                return Ok(Planet::custom("custom", radius, g0));
            }
            PlanetChoice::Venus => Planet::venus(),
            PlanetChoice::Earth => Planet::earth(),
        };
        if radius > 0.0 {
            planet.radius_m = radius;
        }
        if g0 > 0.0 {
            planet.g0_m_s2 = g0;
        }
        Ok(planet)
    }

    /// The atmosphere of the case: the table file, else the planet's built-in table.
    fn atmosphere(&self, planet: &Planet) -> Result<Arc<Atmosphere>, ModelError> {
        let night = self.upper_atmosphere == UpperAtmosphere::Night;
        let file = &self.atmosphere_file;
        if !file.is_empty() {
            if night {
                return Err(invalid(
                    "upper_atmosphere",
                    "= \"night\" applies only to the built-in Venus table, not to atmosphere_file",
                ));
            }
            let a = Atmosphere::from_csv_file(Path::new(file))
                .map_err(|e| invalid("atmosphere_file", format!("= \"{file}\": {e}")))?;
            return Ok(Arc::new(a));
        }
        if planet.name == "venus" {
            return Ok(if night {
                BuiltinAtmosphere::VenusViraNight.load()
            } else {
                BuiltinAtmosphere::VenusViraDay.load()
            });
        }
        if night {
            return Err(invalid(
                "upper_atmosphere",
                format!(
                    "= \"night\" applies only to the built-in Venus table, not to planet \"{}\"",
                    planet.name
                ),
            ));
        }
        planet.default_atmosphere().ok_or_else(|| {
            invalid(
                "planet",
                format!(
                    "'{}' has no built-in atmosphere; set atmosphere_file",
                    planet.name
                ),
            )
        })
    }

    /// The vehicle of the case.
    pub fn vehicle(&self) -> Vehicle {
        match self.shape {
            Shape::FlatPlate => Vehicle::FlatPlate {
                side_length_m: self.side_length_m,
                thickness_m: self.thickness_m,
                material_density_kg_m3: self.material_density_kg_m3,
                angle_of_attack_rad: self.angle_of_attack_rad,
                eta_n: self.eta_n,
                eta_t: self.eta_t,
                shield_areal_mass_kg_m2: self.shield_density_kg_m3 * self.shield_thickness_m,
            },
            Shape::FixedCoefficients => Vehicle::FixedCoefficients {
                mass_kg: self.mass_kg,
                reference_area_m2: self.reference_area_m2,
                cd: self.cd,
                cl: self.cl,
            },
        }
    }

    /// The wind of the case, with wind inputs 0 at the start (a caller with inputs sets
    /// [`WindConfig::horizontal_m_s`] and [`WindConfig::vertical_m_s`]). The seed's 32 bits
    /// are the generator's key (a negative seed as its two's complement).
    pub fn wind(&self) -> WindConfig {
        WindConfig {
            model: self.wind_model.into(),
            latitude_rad: self.latitude_rad,
            azimuth_rad: self.wind_azimuth_rad,
            horizontal_m_s: 0.0,
            vertical_m_s: 0.0,
            turbulence: TurbulenceConfig {
                sigma_m_s: self.turbulence_sigma_m_s,
                time_s: self.turbulence_time_s,
                low_m: self.turbulence_low_m,
                high_m: self.turbulence_high_m,
                seed: u64::from(self.seed as u32),
            },
        }
    }

    /// The model configuration, starting at `t0_s` with the relative tolerance `rtol` (which
    /// may be a master's rather than [`EntryParameters::rtol`]) and the density scale factor.
    /// The wall temperature (an input) is the default
    /// ([`crate::aero::DEFAULT_WALL_TEMPERATURE_K`]); set `aero_options.wall_temperature_K`.
    /// Does not validate the physical ranges ([`EntryConfig::validate`] does).
    pub fn config(
        &self,
        t0_s: f64,
        rtol: f64,
        density_scale: f64,
    ) -> Result<EntryConfig, ModelError> {
        let planet = self.planet()?;
        let atmosphere = self.atmosphere(&planet)?;
        Ok(EntryConfig {
            planet,
            atmosphere,
            vehicle: self.vehicle(),
            cd_continuum: self.cd_continuum,
            transitional: self.transitional_model.into(),
            aero_options: AeroOptions {
                attitude: self.attitude.into(),
                continuum_drag: self.continuum_drag.into(),
                reemission: self.reemission_temperature.into(),
                ..AeroOptions::default()
            },
            h0_m: self.h0_m,
            v0_m_s: self.v0_m_s,
            gamma0_rad: self.gamma0_rad,
            t0_s,
            band_low_m: self.band_low_m,
            band_high_m: self.band_high_m,
            density_scale,
            rtol,
            wind: self.wind(),
            ..EntryConfig::chipsat_venus()
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_is_the_papers_venus_case() {
        let want = EntryConfig::chipsat_venus();
        let got = EntryParameters::default().config(0.0, 1e-8, 1.0).unwrap();
        assert_eq!(got.vehicle, want.vehicle);
        assert_eq!(got.planet, want.planet);
        assert_eq!(
            (
                got.h0_m,
                got.v0_m_s,
                got.gamma0_rad,
                got.band_low_m,
                got.band_high_m
            ),
            (150e3, 7237.0, 0.0, 47e3, 51e3)
        );
        assert!(
            Arc::ptr_eq(&got.atmosphere, &want.atmosphere),
            "the built-in VIRA day table"
        );
    }

    #[test]
    fn keywords_parse_and_say_what_is_allowed() {
        assert_eq!(" Flat_Plate ".parse::<Shape>(), Ok(Shape::FlatPlate));
        assert_eq!(
            "sphere".parse::<Shape>().unwrap_err().to_string(),
            "must be one of \"flat_plate\", \"fixed_coefficients\""
        );
        assert_eq!(PlanetChoice::Custom.to_string(), "custom");
    }

    #[test]
    fn a_custom_planet_names_every_missing_constant() {
        let p = EntryParameters {
            planet: PlanetChoice::Custom,
            surface_gravity_m_s2: 3.71,
            ..EntryParameters::default()
        };
        let e = p.planet().unwrap_err().to_string();
        assert!(e.contains("'planet_radius_m', 'atmosphere_file'"), "{e}");
        assert!(!e.contains("'surface_gravity_m_s2'"), "{e}");
    }
}
