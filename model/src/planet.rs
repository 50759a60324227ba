//! Planet constants and built-in atmospheres.

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::atmosphere::{Atmosphere, BuiltinAtmosphere};

/// A planet's reference radius and surface gravity (g(h) = g0 R0² / (R0 + h)²).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Planet {
    pub name: String,
    pub radius_m: f64,
    pub g0_m_s2: f64,
}

impl Planet {
    /// Venus: R0 = 6051.8 km, g0 = 8.87 m/s² (the paper's Fig. 14 value).
    pub fn venus() -> Planet {
        Planet {
            name: "venus".into(),
            radius_m: 6_051_800.0,
            g0_m_s2: 8.87,
        }
    }

    /// Earth: R0 = 6371.0 km, g0 = 9.80665 m/s².
    pub fn earth() -> Planet {
        Planet {
            name: "earth".into(),
            radius_m: 6_371_000.0,
            g0_m_s2: 9.80665,
        }
    }

    /// A planet given by its constants, e.g. Mars: `Planet::custom("mars", 3_389_500.0, 3.71)`
    /// (mean radius and surface gravity, NASA Mars Fact Sheet). It has no built-in atmosphere
    /// ([`Planet::default_atmosphere`] is `None`): give it a table. Not validated here
    /// ([`crate::EntryConfig::validate`] checks that both constants are finite and > 0).
    pub fn custom(name: &str, radius_m: f64, g0_m_s2: f64) -> Planet {
        Planet {
            name: name.to_string(),
            radius_m,
            g0_m_s2,
        }
    }

    /// A built-in planet by name ("venus" or "earth", case-insensitive).
    pub fn by_name(name: &str) -> Option<Planet> {
        match name.to_ascii_lowercase().as_str() {
            "venus" => Some(Planet::venus()),
            "earth" => Some(Planet::earth()),
            _ => None,
        }
    }

    /// The default built-in atmosphere of this planet, if it has one: USSA 1976 for Earth,
    /// VIRA (day-side upper atmosphere) for Venus.
    pub fn default_atmosphere(&self) -> Option<Arc<Atmosphere>> {
        match self.name.as_str() {
            "venus" => Some(BuiltinAtmosphere::VenusViraDay.load()),
            "earth" => Some(BuiltinAtmosphere::EarthUssa1976.load()),
            _ => None,
        }
    }

    /// Gravity at altitude h [m/s²].
    #[inline]
    pub fn gravity_m_s2(&self, altitude_m: f64) -> f64 {
        let r = self.radius_m + altitude_m;
        self.g0_m_s2 * self.radius_m * self.radius_m / (r * r)
    }
}
