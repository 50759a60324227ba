//! Transport properties of the ambient gas: Venus CO2 (VIRA Table 1-3), Earth air
//! (Sutherland's law) and a custom gas given by its constants ([`CustomGas`]: Sutherland
//! viscosity, Eucken conductivity, c_p from the molar mass and the ratio of specific heats).

use serde::{Deserialize, Serialize};

/// The VIRA gas-property table (Seiff et al. 1985, Table 1-3), compiled into the crate.
pub const VIRA_TABLE_1_3_CSV: &str = include_str!("../data/vira_seiff1985_table1-3.csv");

/// Which planet's gas the chip flies through.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Gas {
    /// Venus, CO2 (Sutton-Graves k = 1.896e-4 kg^0.5/m, VIRA transport properties).
    #[default]
    Venus,
    /// Earth, air (Sutton-Graves k = 1.7415e-4 kg^0.5/m, Sutherland transport properties).
    Earth,
    /// A gas given by parameters (another planet's): [`CustomGas`] and its Sutton-Graves k,
    /// from the `gas_*` and `sutton_graves_k` fields of `ThermalConfig`.
    Custom,
}

impl Gas {
    /// Parses "venus", "earth" or "custom" (case-insensitive).
    pub fn from_name(name: &str) -> Option<Gas> {
        match name.trim().to_ascii_lowercase().as_str() {
            "venus" | "co2" => Some(Gas::Venus),
            "earth" | "air" => Some(Gas::Earth),
            "custom" => Some(Gas::Custom),
            _ => None,
        }
    }

    /// The keyword of the gas: "venus", "earth" or "custom".
    pub fn name(self) -> &'static str {
        match self {
            Gas::Venus => "venus",
            Gas::Earth => "earth",
            Gas::Custom => "custom",
        }
    }

    /// Sutton-Graves constant of a built-in gas, kg^0.5/m (`None` for [`Gas::Custom`]: a
    /// parameter).
    pub fn sutton_graves_k(self) -> Option<f64> {
        match self {
            Gas::Venus => Some(1.896e-4),
            Gas::Earth => Some(1.7415e-4),
            Gas::Custom => None,
        }
    }
}

/// A keyword that is not one of the allowed ones.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("must be {allowed}")]
pub struct UnknownKeyword {
    pub allowed: &'static str,
}

impl std::str::FromStr for Gas {
    type Err = UnknownKeyword;
    /// [`Gas::from_name`]; the error says what is allowed.
    fn from_str(s: &str) -> Result<Gas, UnknownKeyword> {
        Gas::from_name(s).ok_or(UnknownKeyword {
            allowed: r#""venus", "earth" or "custom""#,
        })
    }
}

impl std::fmt::Display for Gas {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Molar gas constant R*, J/(mol K) (CODATA 2018, exact).
pub const MOLAR_GAS_CONSTANT: f64 = 8.314_462_618;

/// A dilute gas given by five constants, with properties from kinetic theory:
///
/// - viscosity, Sutherland's law: mu = mu_ref (T/T_ref)^1.5 (T_ref + S) / (T + S);
/// - specific heat at constant pressure from the ratio of specific heats (held constant):
///   c_p = gamma/(gamma - 1) R, R = R*/M;
/// - conductivity, Eucken's relation: k = mu (c_p + 5/4 R), so Pr = 4 gamma / (9 gamma - 5)
///   (0.78 at gamma = 1.29; 0.74 at 1.4, about 3 % above air's 0.71).
///
/// CO2 (for Mars): M = 0.04401 kg/mol, gamma = 1.29 near 300 K (1.33 near 210 K, Seiff et al.
/// 1985 Table 1-3), mu_ref = 1.370e-5 Pa s at T_ref = 273 K, S = 222 K (White, *Viscous Fluid
/// Flow*, Table 1-2). At 300 K this gives mu = 1.497e-5 Pa s, c_p = 840 J/(kg K), k = 0.0161
/// W/(m K) against 1.49e-5, 851 and 0.01655 tabulated (Incropera, Table A.4): within 1 %, 1.3 %
/// and 3 %.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(non_snake_case)]
pub struct CustomGas {
    /// Molar mass M, kg/mol.
    pub molar_mass_kg_mol: f64,
    /// Ratio of specific heats gamma = c_p/c_v, -.
    pub heat_capacity_ratio: f64,
    /// Sutherland reference viscosity mu_ref, Pa s.
    pub viscosity_ref_Pa_s: f64,
    /// Temperature of mu_ref, K.
    pub viscosity_ref_temperature_K: f64,
    /// Sutherland constant S, K.
    pub sutherland_constant_K: f64,
}

impl CustomGas {
    /// Specific gas constant R = R*/M, J/(kg K).
    pub fn gas_constant_J_kgK(&self) -> f64 {
        MOLAR_GAS_CONSTANT / self.molar_mass_kg_mol
    }

    /// Properties at temperature `t` K.
    pub fn properties(&self, t: f64) -> GasProperties {
        let r = self.gas_constant_J_kgK();
        let gamma = self.heat_capacity_ratio;
        let (t_ref, s) = (self.viscosity_ref_temperature_K, self.sutherland_constant_K);
        let mu = self.viscosity_ref_Pa_s * (t / t_ref).powf(1.5) * (t_ref + s) / (t + s);
        let cp = gamma / (gamma - 1.0) * r;
        GasProperties {
            conductivity_W_mK: mu * (cp + 1.25 * r),
            viscosity_Pa_s: mu,
            specific_heat_J_kgK: cp,
        }
    }
}

/// Gas transport properties at one temperature.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(non_snake_case)]
pub struct GasProperties {
    pub conductivity_W_mK: f64,
    pub viscosity_Pa_s: f64,
    pub specific_heat_J_kgK: f64,
}

impl GasProperties {
    /// Prandtl number mu cp / k.
    pub fn prandtl(&self) -> f64 {
        self.viscosity_Pa_s * self.specific_heat_J_kgK / self.conductivity_W_mK
    }
}

/// A gas-property model: tables for Venus, closed forms for Earth and a custom gas.
#[derive(Debug, Clone, PartialEq)]
pub enum GasModel {
    Venus(VenusTable),
    Earth,
    Custom(CustomGas),
}

/// Venus gas properties vs temperature, from VIRA Table 1-3 (sorted by temperature).
#[derive(Debug, Clone, PartialEq)]
#[allow(non_snake_case)]
pub struct VenusTable {
    /// (temperature_K, conductivity_W_mK) pairs.
    pub conductivity: Vec<(f64, f64)>,
    /// (temperature_K, viscosity_Pa_s) pairs, without the 5 and 10 km digitization outliers.
    pub viscosity: Vec<(f64, f64)>,
    /// (temperature_K, cp_J_kgK) pairs.
    pub specific_heat: Vec<(f64, f64)>,
}

impl VenusTable {
    /// Parses the compiled-in table.
    pub fn parse() -> VenusTable {
        let mut k = Vec::new();
        let mut mu = Vec::new();
        let mut cp = Vec::new();
        let mut header_seen = false;
        for line in VIRA_TABLE_1_3_CSV.lines() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if !header_seen {
                header_seen = true;
                continue;
            }
            let f: Vec<f64> = line
                .split(',')
                .map(|s| s.trim().parse::<f64>().expect("VIRA table 1-3: bad number"))
                .collect();
            let (alt, t) = (f[0], f[1]);
            cp.push((t, f[6]));
            k.push((t, f[11]));
            // The 5 and 10 km viscosities are out of trend as digitized (see the data header).
            if alt != 5.0 && alt != 10.0 {
                mu.push((t, f[9]));
            }
        }
        for v in [&mut k, &mut mu, &mut cp] {
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
        }
        VenusTable {
            conductivity: k,
            viscosity: mu,
            specific_heat: cp,
        }
    }
}

/// Piecewise power-law (log-log linear) interpolation, extrapolated with the end segments'
/// exponents.
pub fn interp_loglog(table: &[(f64, f64)], x: f64) -> f64 {
    let n = table.len();
    let i = match table.iter().position(|p| p.0 > x) {
        Some(0) => 0,
        Some(i) => i - 1,
        None => n - 2,
    }
    .min(n - 2);
    let (x0, y0) = table[i];
    let (x1, y1) = table[i + 1];
    let p = (y1 / y0).ln() / (x1 / x0).ln();
    y0 * (x / x0).powf(p)
}

impl GasModel {
    /// The model of a built-in gas.
    ///
    /// # Panics
    /// For [`Gas::Custom`], whose properties are parameters: build `GasModel::Custom` (or use
    /// `ThermalConfig::gas_model`).
    pub fn new(gas: Gas) -> GasModel {
        match gas {
            Gas::Venus => GasModel::Venus(VenusTable::parse()),
            Gas::Earth => GasModel::Earth,
            Gas::Custom => {
                panic!("GasModel::new: a custom gas needs its constants (GasModel::Custom)")
            }
        }
    }

    /// Properties at temperature `temperature_K` (dilute gas: independent of pressure).
    #[allow(non_snake_case)]
    pub fn properties(&self, temperature_K: f64) -> GasProperties {
        let t = temperature_K;
        match self {
            GasModel::Venus(tab) => GasProperties {
                conductivity_W_mK: interp_loglog(&tab.conductivity, t),
                viscosity_Pa_s: interp_loglog(&tab.viscosity, t),
                specific_heat_J_kgK: interp_loglog(&tab.specific_heat, t),
            },
            GasModel::Earth => GasProperties {
                // Sutherland's law, mu0 = 1.716e-5 Pa s, T0 = 273.15 K, S = 110.4 K; k with
                // k0 = 0.0241 W/(m K), S = 194 K (White, Viscous Fluid Flow, Table 1-3).
                viscosity_Pa_s: 1.716e-5 * (t / 273.15).powf(1.5) * (273.15 + 110.4) / (t + 110.4),
                conductivity_W_mK: 0.0241 * (t / 273.15).powf(1.5) * (273.15 + 194.0) / (t + 194.0),
                specific_heat_J_kgK: 1004.5,
            },
            GasModel::Custom(g) => g.properties(t),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn venus_table_reproduces_tabulated_points() {
        let g = GasModel::new(Gas::Venus);
        let p = g.properties(350.5);
        assert!((p.conductivity_W_mK - 2.43e-2).abs() < 1e-12);
        assert!((p.viscosity_Pa_s - 2.01e-5).abs() < 1e-15);
        let p = g.properties(735.3);
        assert!((p.conductivity_W_mK - 5.88e-2).abs() < 1e-12);
        // Between 45 km (385.4 K) and 50 km (350.5 K).
        let p = g.properties(368.0);
        assert!(p.conductivity_W_mK > 2.43e-2 && p.conductivity_W_mK < 2.64e-2);
        // Prandtl number of CO2 near 0.7-0.8.
        let pr = p.prandtl();
        assert!(pr > 0.6 && pr < 0.9, "Pr = {pr}");
        // Extrapolation stays positive and monotone.
        assert!(g.properties(120.0).conductivity_W_mK < 1.25e-2);
        assert!(g.properties(900.0).viscosity_Pa_s > 3.35e-5);
    }

    #[test]
    fn earth_air_sutherland() {
        let p = GasModel::new(Gas::Earth).properties(300.0);
        assert!(
            (p.viscosity_Pa_s - 1.846e-5).abs() < 0.01e-5,
            "{}",
            p.viscosity_Pa_s
        );
        assert!(
            (p.conductivity_W_mK - 0.0263).abs() < 0.0005,
            "{}",
            p.conductivity_W_mK
        );
        assert!((p.prandtl() - 0.707).abs() < 0.02);
    }

    #[test]
    fn gas_names() {
        assert_eq!(Gas::from_name("Venus"), Some(Gas::Venus));
        assert_eq!(Gas::from_name("earth"), Some(Gas::Earth));
        assert_eq!(Gas::from_name(" Custom"), Some(Gas::Custom));
        assert_eq!(Gas::from_name("mars"), None);
        assert_eq!(Gas::Custom.sutton_graves_k(), None);
    }

    /// CO2 with White's Sutherland constants.
    pub(crate) const CO2: CustomGas = CustomGas {
        molar_mass_kg_mol: 0.04401,
        heat_capacity_ratio: 1.29,
        viscosity_ref_Pa_s: 1.370e-5,
        viscosity_ref_temperature_K: 273.0,
        sutherland_constant_K: 222.0,
    };

    #[test]
    fn custom_co2_matches_tabulated_co2_properties() {
        // Incropera & DeWitt, Table A.4, CO2 at 1 atm, 300 K: mu = 149e-7 N s/m2,
        // k = 16.55e-3 W/(m K), c_p = 851 J/(kg K), Pr = 0.766.
        let p = GasModel::Custom(CO2).properties(300.0);
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        assert!(
            rel(p.viscosity_Pa_s, 1.49e-5) < 0.01,
            "{}",
            p.viscosity_Pa_s
        );
        assert!(
            rel(p.specific_heat_J_kgK, 851.0) < 0.015,
            "{}",
            p.specific_heat_J_kgK
        );
        assert!(
            rel(p.conductivity_W_mK, 16.55e-3) < 0.03,
            "{}",
            p.conductivity_W_mK
        );
        assert!(rel(p.prandtl(), 0.766) < 0.025, "{}", p.prandtl());
        // Eucken: Pr = 4 gamma / (9 gamma - 5) at every temperature
        for t in [150.0, 210.0, 735.0] {
            let pr = GasModel::Custom(CO2).properties(t).prandtl();
            assert!(rel(pr, 4.0 * 1.29 / (9.0 * 1.29 - 5.0)) < 1e-12);
        }
        // Sutherland at the reference temperature
        assert_eq!(CO2.properties(273.0).viscosity_Pa_s, 1.370e-5);
        // Air with White's constants reproduces the built-in Earth viscosity.
        let air = CustomGas {
            molar_mass_kg_mol: 0.028965,
            heat_capacity_ratio: 1.4,
            viscosity_ref_Pa_s: 1.716e-5,
            viscosity_ref_temperature_K: 273.15,
            sutherland_constant_K: 110.4,
        };
        let (a, e) = (
            air.properties(250.0),
            GasModel::new(Gas::Earth).properties(250.0),
        );
        assert!(rel(a.viscosity_Pa_s, e.viscosity_Pa_s) < 1e-12);
        assert!(rel(a.specific_heat_J_kgK, e.specific_heat_J_kgK) < 1e-3);
        assert!(rel(a.conductivity_W_mK, e.conductivity_W_mK) < 0.03);
    }
}
