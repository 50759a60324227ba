//! Tabulated planetary atmospheres: altitude → temperature, pressure, density, mean free path,
//! specific gas constant and speed of sound.
//!
//! # Table format (built-in and user CSV files)
//! Plain CSV. Lines starting with `#` are comments; the first other line is the header. Columns
//! are found by name (order is free, unknown columns are ignored):
//!
//! | column | unit | required |
//! |---|---|---|
//! | `altitude_km` or `altitude_m` | km or m | yes, strictly increasing, first value ≥ 0 |
//! | `temperature_K` | K | yes, > 0 |
//! | `pressure_Pa` | Pa | yes, > 0 |
//! | `density_kg_m3` | kg/m³ | yes, > 0 |
//! | `mean_free_path_m` | m | yes, > 0 where given; may be blank on some rows |
//! | `gas_constant_J_kgK` | J/(kg K) | no; blank or missing → p/(ρT) |
//! | `sound_speed_m_s` | m/s | no; blank or missing rows are filled (below) |
//!
//! Every value must be a finite number; the table needs at least two rows and one mean free
//! path. Each row must also be physically possible, which catches wrong units: the gas
//! constant (tabulated, else p/(ρT)) must mean a mean molar mass R*/R of 1–1000 g/mol, a
//! tabulated sound speed a ratio of specific heats a²/(RT) in (1, 1.7], and a tabulated mean
//! free path an effective molecular diameter √(m/(√2 π λ ρ)) of 0.05–5 nm (m = M/N_A). A
//! violation is an [`AtmosphereError::Malformed`] naming the file, the line and the column.
//!
//! # Filling levels the source does not tabulate
//! - **Mean free path.** λ = 1/(√2 π d² n) and n ∝ ρ, so the product λρ depends only on the
//!   composition and the collision cross-section. Blank levels get λ = (λρ)/ρ with λρ interpolated
//!   linearly in altitude between the tabulated levels (held constant beyond the first/last).
//! - **Speed of sound.** At tabulated levels the ratio of specific heats is γ = a²/(R T). Blank
//!   levels get a = √(γ R T) with γ interpolated linearly in altitude (held constant beyond).
//!   Without any tabulated sound speed, γ = 1.4 is used (documented fallback for user tables).
//!   For VIRA this reproduces Seiff's cp/cv (1.268 at 50 km gives 292 m/s, the table's value).
//!
//! # Interpolation
//! - Density, pressure and mean free path: log-linear in altitude (exponential between nodes).
//! - Temperature, gas constant and sound speed: linear in altitude.
//! - Above the top of the table: density, pressure and mean free path continue exponentially
//!   with the scale heights of the topmost interval (H = Δh / Δ ln ρ, and likewise for p and λ);
//!   temperature, gas constant and sound speed stay at their top values (isothermal extension).
//! - Below 0 m: an error ([`AtmosphereError::BelowSurface`]), never a silent clamp.

use std::fmt;
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// The local state of the atmosphere at one altitude.
#[derive(Debug, Clone, Copy, PartialEq)]
#[allow(non_snake_case)]
pub struct AtmState {
    pub temperature_K: f64,
    pub pressure_Pa: f64,
    pub density_kg_m3: f64,
    pub mean_free_path_m: f64,
    pub gas_constant_J_kgK: f64,
    pub sound_speed_m_s: f64,
}

/// Errors from reading or evaluating an atmosphere.
#[derive(Debug, Clone, PartialEq)]
pub enum AtmosphereError {
    /// The altitude is below the surface (0 m) or not a number.
    BelowSurface { altitude_m: f64 },
    /// The table file is malformed.
    Malformed {
        file: String,
        line: usize,
        column: String,
        reason: String,
    },
    /// The table file could not be read.
    Io { file: String, reason: String },
}

impl fmt::Display for AtmosphereError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AtmosphereError::BelowSurface { altitude_m } => {
                write!(
                    f,
                    "altitude {altitude_m} m is below the surface of the atmosphere table (0 m)"
                )
            }
            AtmosphereError::Malformed {
                file,
                line,
                column,
                reason,
            } => {
                write!(f, "{file}:{line}: column '{column}': {reason}")
            }
            AtmosphereError::Io { file, reason } => write!(f, "{file}: {reason}"),
        }
    }
}

impl std::error::Error for AtmosphereError {}

/// Values at and slopes after one table node.
#[derive(Debug, Clone, Copy)]
struct Node {
    h: f64,
    ln_rho: f64,
    ln_p: f64,
    ln_lam: f64,
    t: f64,
    r: f64,
    a: f64,
    // Slopes (per metre) towards the next node; for the last node, the extrapolation slopes.
    d_ln_rho: f64,
    d_ln_p: f64,
    d_ln_lam: f64,
    d_t: f64,
    d_r: f64,
    d_a: f64,
}

/// A tabulated atmosphere, ready for fast evaluation.
#[derive(Debug, Clone)]
pub struct Atmosphere {
    name: String,
    nodes: Vec<Node>,
    /// Altitudes of the nodes (kept separately for a cache-friendly binary search).
    alt_m: Vec<f64>,
}

/// Raw columns of a parsed table (SI units).
#[derive(Debug, Clone, Default)]
#[allow(non_snake_case)]
struct RawTable {
    altitude_m: Vec<f64>,
    temperature_K: Vec<f64>,
    pressure_Pa: Vec<f64>,
    density_kg_m3: Vec<f64>,
    mean_free_path_m: Vec<Option<f64>>,
    gas_constant: Vec<Option<f64>>,
    sound_speed: Vec<Option<f64>>,
}

/// Which built-in atmosphere.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BuiltinAtmosphere {
    /// U.S. Standard Atmosphere 1976, 0–1000 km.
    EarthUssa1976,
    /// VIRA: Seiff et al. 1985 below 100 km, Keating et al. 1985 day side 100–150 km.
    VenusViraDay,
    /// VIRA with the Keating et al. 1985 night-side upper atmosphere.
    VenusViraNight,
}

impl BuiltinAtmosphere {
    fn source(self) -> (&'static str, &'static str) {
        match self {
            BuiltinAtmosphere::EarthUssa1976 => (
                "ussa1976_earth.csv",
                include_str!("../data/ussa1976_earth.csv"),
            ),
            BuiltinAtmosphere::VenusViraDay => {
                ("vira_venus.csv", include_str!("../data/vira_venus.csv"))
            }
            BuiltinAtmosphere::VenusViraNight => (
                "vira_venus_night.csv",
                include_str!("../data/vira_venus_night.csv"),
            ),
        }
    }

    /// The parsed table, built once per process and shared.
    pub fn load(self) -> Arc<Atmosphere> {
        static EARTH: OnceLock<Arc<Atmosphere>> = OnceLock::new();
        static DAY: OnceLock<Arc<Atmosphere>> = OnceLock::new();
        static NIGHT: OnceLock<Arc<Atmosphere>> = OnceLock::new();
        let cell = match self {
            BuiltinAtmosphere::EarthUssa1976 => &EARTH,
            BuiltinAtmosphere::VenusViraDay => &DAY,
            BuiltinAtmosphere::VenusViraNight => &NIGHT,
        };
        cell.get_or_init(|| {
            let (name, text) = self.source();
            Arc::new(
                Atmosphere::from_csv_str(name, text).expect("built-in atmosphere tables are valid"),
            )
        })
        .clone()
    }
}

fn malformed(file: &str, line: usize, column: &str, reason: impl Into<String>) -> AtmosphereError {
    AtmosphereError::Malformed {
        file: file.to_string(),
        line,
        column: column.to_string(),
        reason: reason.into(),
    }
}

/// The largest atmosphere table file read, bytes (64 MiB: the built-in tables are a few kB).
pub const MAX_TABLE_FILE_BYTES: u64 = 64 << 20;

/// What a file that is not a regular file is, for the message.
fn file_kind(t: std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a directory"
    } else {
        "not a file"
    }
}

/// A byte count as "1.0 GB", "65.0 MB" or "512 bytes".
fn format_size(bytes: u64) -> String {
    let b = bytes as f64;
    if b >= 1e9 {
        format!("{:.1} GB", b / 1e9)
    } else if b >= 1e6 {
        format!("{:.1} MB", b / 1e6)
    } else {
        format!("{bytes} bytes")
    }
}

/// The text of a table file: only a regular file of at most [`MAX_TABLE_FILE_BYTES`] (a FIFO
/// would block the reader, /dev/zero never ends). The type and size are checked before the
/// file is opened and again on the open file; at most the limit is read. The error names the
/// rule that was broken.
fn read_table_file(path: &Path) -> Result<String, String> {
    use std::io::Read;
    let check = |meta: std::fs::Metadata| {
        if !meta.file_type().is_file() {
            return Err(format!(
                "is not a regular file ({})",
                file_kind(meta.file_type())
            ));
        }
        if meta.len() > MAX_TABLE_FILE_BYTES {
            return Err(format!(
                "is {}, more than the 64 MiB limit",
                format_size(meta.len())
            ));
        }
        Ok(())
    };
    check(std::fs::metadata(path).map_err(|e| e.to_string())?)?;
    let f = std::fs::File::open(path).map_err(|e| e.to_string())?;
    check(f.metadata().map_err(|e| e.to_string())?)?;
    let mut bytes = Vec::new();
    f.take(MAX_TABLE_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > MAX_TABLE_FILE_BYTES {
        return Err("grew past the 64 MiB limit while it was read".into());
    }
    String::from_utf8(bytes).map_err(|e| format!("is not UTF-8 text: {e}"))
}

impl Atmosphere {
    /// Reads a user table from a CSV file (format in the module documentation).
    pub fn from_csv_file(path: &Path) -> Result<Atmosphere, AtmosphereError> {
        let file = path.display().to_string();
        let text = read_table_file(path).map_err(|reason| AtmosphereError::Io {
            file: file.clone(),
            reason,
        })?;
        Atmosphere::from_csv_str(&file, &text)
    }

    /// Parses a table from CSV text; `file` names it in error messages.
    pub fn from_csv_str(file: &str, text: &str) -> Result<Atmosphere, AtmosphereError> {
        let raw = parse_csv(file, text)?;
        Ok(Atmosphere::from_raw(file, raw))
    }

    fn from_raw(name: &str, raw: RawTable) -> Atmosphere {
        let n = raw.altitude_m.len();
        let r: Vec<f64> = (0..n)
            .map(|i| {
                raw.gas_constant[i]
                    .unwrap_or(raw.pressure_Pa[i] / (raw.density_kg_m3[i] * raw.temperature_K[i]))
            })
            .collect();
        // Mean free path: fill blanks from λρ interpolated linearly in altitude.
        let lam_rho: Vec<Option<f64>> = (0..n)
            .map(|i| raw.mean_free_path_m[i].map(|l| l * raw.density_kg_m3[i]))
            .collect();
        let lam_rho = fill_linear(&raw.altitude_m, &lam_rho, f64::NAN);
        let lam: Vec<f64> = (0..n)
            .map(|i| raw.mean_free_path_m[i].unwrap_or(lam_rho[i] / raw.density_kg_m3[i]))
            .collect();
        // Sound speed: fill blanks from γ = a²/(R T) interpolated linearly in altitude.
        let gamma: Vec<Option<f64>> = (0..n)
            .map(|i| raw.sound_speed[i].map(|a| a * a / (r[i] * raw.temperature_K[i])))
            .collect();
        let gamma = fill_linear(&raw.altitude_m, &gamma, 1.4);
        let a: Vec<f64> = (0..n)
            .map(|i| raw.sound_speed[i].unwrap_or((gamma[i] * r[i] * raw.temperature_K[i]).sqrt()))
            .collect();

        let mut nodes: Vec<Node> = (0..n)
            .map(|i| Node {
                h: raw.altitude_m[i],
                ln_rho: raw.density_kg_m3[i].ln(),
                ln_p: raw.pressure_Pa[i].ln(),
                ln_lam: lam[i].ln(),
                t: raw.temperature_K[i],
                r: r[i],
                a: a[i],
                d_ln_rho: 0.0,
                d_ln_p: 0.0,
                d_ln_lam: 0.0,
                d_t: 0.0,
                d_r: 0.0,
                d_a: 0.0,
            })
            .collect();
        for i in 0..n.saturating_sub(1) {
            let (a0, a1) = (nodes[i], nodes[i + 1]);
            let dh = a1.h - a0.h;
            let node = &mut nodes[i];
            node.d_ln_rho = (a1.ln_rho - a0.ln_rho) / dh;
            node.d_ln_p = (a1.ln_p - a0.ln_p) / dh;
            node.d_ln_lam = (a1.ln_lam - a0.ln_lam) / dh;
            node.d_t = (a1.t - a0.t) / dh;
            node.d_r = (a1.r - a0.r) / dh;
            node.d_a = (a1.a - a0.a) / dh;
        }
        // Above the top: exponential with the top interval's scale heights, isothermal.
        if n >= 2 {
            let prev = nodes[n - 2];
            let last = &mut nodes[n - 1];
            last.d_ln_rho = prev.d_ln_rho;
            last.d_ln_p = prev.d_ln_p;
            last.d_ln_lam = prev.d_ln_lam;
        }
        let alt_m = nodes.iter().map(|n| n.h).collect();
        Atmosphere {
            name: name.to_string(),
            nodes,
            alt_m,
        }
    }

    /// The table's name (file name for user tables).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Altitude of the highest table node [m].
    pub fn top_m(&self) -> f64 {
        *self.alt_m.last().expect("a table has at least two rows")
    }

    /// The density scale height of the extrapolation above the top, H = Δh / Δ ln ρ of the
    /// topmost interval [m] (+∞ if the density does not fall there).
    pub fn top_scale_height_m(&self) -> f64 {
        let d = self
            .nodes
            .last()
            .expect("a table has at least two rows")
            .d_ln_rho;
        if d < 0.0 {
            -1.0 / d
        } else {
            f64::INFINITY
        }
    }

    /// Altitudes of the table nodes [m].
    pub fn node_altitudes_m(&self) -> &[f64] {
        &self.alt_m
    }

    /// Index of the node at or below `h` (h ≥ 0 assumed).
    #[inline]
    fn segment(&self, h: f64) -> usize {
        let i = self.alt_m.partition_point(|&x| x <= h);
        i.saturating_sub(1)
    }

    /// The atmosphere at altitude `altitude_m`.
    #[inline]
    pub fn at(&self, altitude_m: f64) -> Result<AtmState, AtmosphereError> {
        if altitude_m.is_nan() || altitude_m < 0.0 {
            return Err(AtmosphereError::BelowSurface { altitude_m });
        }
        let l = self.local(altitude_m);
        Ok(AtmState {
            temperature_K: l.temperature_K(),
            pressure_Pa: l.pressure_Pa(),
            density_kg_m3: l.density_kg_m3(),
            mean_free_path_m: l.mean_free_path_m(),
            gas_constant_J_kgK: l.gas_constant_J_kgK(),
            sound_speed_m_s: l.sound_speed_m_s(),
        })
    }

    /// A lazily evaluated view of the atmosphere at `altitude_m`: the table interval is found
    /// once and each quantity costs at most one exponential, so hot paths (the right-hand side,
    /// root functions) compute only what they use. `altitude_m` must be ≥ 0 (not checked).
    #[inline]
    pub fn local(&self, altitude_m: f64) -> Local<'_> {
        let nd = &self.nodes[self.segment(altitude_m)];
        let above_top = nd.h == self.top_m();
        Local {
            nd,
            dh: altitude_m - nd.h,
            linear: if above_top { 0.0 } else { 1.0 },
        }
    }

    /// ln of the mean free path at `altitude_m` (cheap: no exponential).
    #[inline]
    pub fn ln_mean_free_path(&self, altitude_m: f64) -> Result<f64, AtmosphereError> {
        if altitude_m.is_nan() || altitude_m < 0.0 {
            return Err(AtmosphereError::BelowSurface { altitude_m });
        }
        let nd = &self.nodes[self.segment(altitude_m)];
        Ok(nd.ln_lam + nd.d_ln_lam * (altitude_m - nd.h))
    }

    /// The highest altitude at which ln λ(h) equals `ln_lambda` while descending from the top of
    /// the table (λ falls with depth). Returns `None` if λ never reaches the value inside the
    /// table or its upward extrapolation up to `max_altitude_m`.
    pub fn altitude_of_ln_mean_free_path(
        &self,
        ln_lambda: f64,
        max_altitude_m: f64,
    ) -> Option<f64> {
        let f = |h: f64| {
            self.ln_mean_free_path(h)
                .map(|l| l - ln_lambda)
                .unwrap_or(f64::NAN)
        };
        // Above the top: the extrapolation is linear in h.
        let top = self.top_m();
        if max_altitude_m > top && f(top) < 0.0 && f(max_altitude_m) >= 0.0 {
            let nd = self.nodes.last().unwrap();
            if nd.d_ln_lam != 0.0 {
                return Some(top + (ln_lambda - nd.ln_lam) / nd.d_ln_lam);
            }
        }
        if f(top.min(max_altitude_m)) < 0.0 {
            return None;
        }
        // Walk down the nodes: the first interval where f changes sign (linear inside it).
        for i in (0..self.nodes.len() - 1).rev() {
            let (lo, hi) = (&self.nodes[i], &self.nodes[i + 1]);
            if hi.h > max_altitude_m {
                continue;
            }
            let f_lo = lo.ln_lam - ln_lambda;
            let f_hi = hi.ln_lam - ln_lambda;
            if f_hi >= 0.0 && f_lo < 0.0 {
                return Some(lo.h + (ln_lambda - lo.ln_lam) / lo.d_ln_lam);
            }
        }
        None
    }
}

/// See [`Atmosphere::local`].
#[derive(Debug, Clone, Copy)]
pub struct Local<'a> {
    nd: &'a Node,
    dh: f64,
    /// 1 inside the table, 0 above the top (T, R and a stay at their top values).
    linear: f64,
}

#[allow(non_snake_case)]
impl Local<'_> {
    #[inline]
    pub fn density_kg_m3(&self) -> f64 {
        (self.nd.ln_rho + self.nd.d_ln_rho * self.dh).exp()
    }
    #[inline]
    pub fn pressure_Pa(&self) -> f64 {
        (self.nd.ln_p + self.nd.d_ln_p * self.dh).exp()
    }
    #[inline]
    pub fn ln_mean_free_path(&self) -> f64 {
        self.nd.ln_lam + self.nd.d_ln_lam * self.dh
    }
    #[inline]
    pub fn mean_free_path_m(&self) -> f64 {
        self.ln_mean_free_path().exp()
    }
    #[inline]
    pub fn temperature_K(&self) -> f64 {
        self.nd.t + self.nd.d_t * self.dh * self.linear
    }
    #[inline]
    pub fn gas_constant_J_kgK(&self) -> f64 {
        self.nd.r + self.nd.d_r * self.dh * self.linear
    }
    #[inline]
    pub fn sound_speed_m_s(&self) -> f64 {
        self.nd.a + self.nd.d_a * self.dh * self.linear
    }
}

/// Interpolates `Some` values linearly in `x` to fill the `None`s; constant beyond the ends.
/// With no `Some` at all, every entry is `default`.
fn fill_linear(x: &[f64], v: &[Option<f64>], default: f64) -> Vec<f64> {
    let known: Vec<(f64, f64)> = x
        .iter()
        .zip(v)
        .filter_map(|(&x, v)| v.map(|v| (x, v)))
        .collect();
    if known.is_empty() {
        return vec![default; x.len()];
    }
    x.iter()
        .zip(v)
        .map(|(&xi, vi)| {
            if let Some(v) = vi {
                return *v;
            }
            let j = known.partition_point(|&(xk, _)| xk <= xi);
            if j == 0 {
                known[0].1
            } else if j == known.len() {
                known[j - 1].1
            } else {
                let (x0, v0) = known[j - 1];
                let (x1, v1) = known[j];
                v0 + (v1 - v0) * (xi - x0) / (x1 - x0)
            }
        })
        .collect()
}

/// Molar gas constant R* [J/(mol K)] (CODATA 2018, exact).
const MOLAR_GAS_CONSTANT: f64 = 8.314_462_618;
/// Avogadro constant [1/mol] (CODATA 2018, exact).
const AVOGADRO: f64 = 6.022_140_76e23;
/// Mean molar masses a gas can have [kg/mol]: from atomic hydrogen (1.008 g/mol) up to a
/// generous 1 kg/mol (heavy vapours are below 0.4). Outside: wrong units in p, ρ or T.
const MOLAR_MASS_RANGE_KG_MOL: (f64, f64) = (1e-3, 1.0);
/// Ratios of specific heats an ideal gas can have: 1 < γ ≤ 5/3 (monatomic), with room for
/// rounding of a tabulated sound speed (the built-in tables span 1.19–1.41).
const GAMMA_RANGE: (f64, f64) = (1.0, 1.7);
/// Effective hard-sphere diameters d = √(m / (√2 π λ ρ)) a mean free path may imply [m]:
/// 0.05–5 nm (H about 0.25, CO2 0.39–0.56, the built-in tables 0.23–0.40 nm). Outside: λ is
/// in the wrong unit (cm, µm) or inconsistent with the density.
const DIAMETER_RANGE_M: (f64, f64) = (5e-11, 5e-9);

/// Physical consistency of the row just parsed (the last of `raw`): the gas constant (given or
/// p/(ρT)) must mean a possible molar mass, a tabulated sound speed a possible γ = a²/(RT), a
/// tabulated mean free path a possible molecular diameter. These catch unit mistakes (mbar or
/// kPa for Pa, g/cm³ for kg/m³, km/s for m/s, cm for m) that the sign checks cannot.
fn check_row_physics(file: &str, line: usize, raw: &RawTable) -> Result<(), AtmosphereError> {
    let i = raw.altitude_m.len() - 1;
    let (t, p, rho) = (
        raw.temperature_K[i],
        raw.pressure_Pa[i],
        raw.density_kg_m3[i],
    );
    // A tabulated gas constant is checked as given; without one, p/(ρT) (named by pressure_Pa,
    // the column whose unit is most often wrong).
    let (r, r_col, what) = match raw.gas_constant[i] {
        Some(r) => (
            r,
            "gas_constant_J_kgK",
            format!("gas constant {r} J/(kg K)"),
        ),
        None => {
            let r = p / (rho * t);
            (
                r,
                "pressure_Pa",
                format!("p/(rho T) = {r:.4e} J/(kg K) (pressure_Pa, density_kg_m3, temperature_K)"),
            )
        }
    };
    let molar_mass = MOLAR_GAS_CONSTANT / r;
    let (m_lo, m_hi) = MOLAR_MASS_RANGE_KG_MOL;
    if !(m_lo..=m_hi).contains(&molar_mass) {
        return Err(malformed(
            file,
            line,
            r_col,
            format!(
                "{what} means a mean molar mass of {:.4e} g/mol, outside {}..{} g/mol (check the units: Pa, kg/m3, K)",
                molar_mass * 1e3,
                m_lo * 1e3,
                m_hi * 1e3
            ),
        ));
    }
    if let Some(a) = raw.sound_speed[i] {
        let gamma = a * a / (r * t);
        let (g_lo, g_hi) = GAMMA_RANGE;
        if !(gamma > g_lo && gamma <= g_hi) {
            return Err(malformed(
                file,
                line,
                "sound_speed_m_s",
                format!(
                    "{a} m/s means a ratio of specific heats a^2/(R T) = {gamma:.4}, outside ({g_lo}, {g_hi}] (check the unit: m/s)"
                ),
            ));
        }
    }
    if let Some(lam) = raw.mean_free_path_m[i] {
        let mass = molar_mass / AVOGADRO;
        let d = (mass / (std::f64::consts::SQRT_2 * std::f64::consts::PI * lam * rho)).sqrt();
        let (d_lo, d_hi) = DIAMETER_RANGE_M;
        if !(d_lo..=d_hi).contains(&d) {
            return Err(malformed(
                file,
                line,
                "mean_free_path_m",
                format!(
                    "{lam} m at {rho} kg/m3 means a molecular diameter of {d:.3e} m, outside {d_lo:e}..{d_hi:e} m (check the unit: m)"
                ),
            ));
        }
    }
    Ok(())
}

/// Where the quantities are in a table's rows, from its header.
struct Columns {
    count: usize,
    names: Vec<String>,
    altitude: usize,
    /// m per unit of the altitude column (1000 for km).
    altitude_scale: f64,
    altitude_name: &'static str,
    temperature: usize,
    pressure: usize,
    density: usize,
    mean_free_path: usize,
    gas_constant: Option<usize>,
    sound_speed: Option<usize>,
}

impl Columns {
    fn of(
        file: &str,
        header_no: usize,
        header: &csv::StringRecord,
    ) -> Result<Columns, AtmosphereError> {
        let names: Vec<String> = header.iter().map(str::to_owned).collect();
        let find = |name: &str| names.iter().position(|c| c == name);
        let (altitude, altitude_scale, altitude_name) =
            match (find("altitude_km"), find("altitude_m")) {
                (Some(i), _) => (i, 1000.0, "altitude_km"),
                (None, Some(i)) => (i, 1.0, "altitude_m"),
                _ => {
                    return Err(malformed(
                        file,
                        header_no,
                        "altitude_km",
                        "missing column (need altitude_km or altitude_m)",
                    ))
                }
            };
        let required = |name: &'static str| {
            find(name).ok_or_else(|| malformed(file, header_no, name, "missing column"))
        };
        Ok(Columns {
            count: names.len(),
            altitude,
            altitude_scale,
            altitude_name,
            temperature: required("temperature_K")?,
            pressure: required("pressure_Pa")?,
            density: required("density_kg_m3")?,
            mean_free_path: required("mean_free_path_m")?,
            gas_constant: find("gas_constant_J_kgK"),
            sound_speed: find("sound_speed_m_s"),
            names,
        })
    }
}

/// The fields of one data row, read with the file and line for the messages.
struct Row<'a> {
    file: &'a str,
    line_no: usize,
    fields: &'a csv::StringRecord,
}

impl Row<'_> {
    /// The number in column `col` (`name`); an empty field is `None`, or an error if
    /// `required`.
    fn number(
        &self,
        col: usize,
        name: &str,
        required: bool,
    ) -> Result<Option<f64>, AtmosphereError> {
        let s = &self.fields[col];
        if s.is_empty() {
            return if required {
                Err(malformed(self.file, self.line_no, name, "missing value"))
            } else {
                Ok(None)
            };
        }
        let v: f64 = s.parse().map_err(|_| {
            malformed(
                self.file,
                self.line_no,
                name,
                format!("'{s}' is not a number"),
            )
        })?;
        if !v.is_finite() {
            return Err(malformed(
                self.file,
                self.line_no,
                name,
                format!("{s} is not a finite number"),
            ));
        }
        Ok(Some(v))
    }

    /// [`Row::number`], which must be positive where given.
    fn positive(
        &self,
        col: usize,
        name: &str,
        required: bool,
    ) -> Result<Option<f64>, AtmosphereError> {
        match self.number(col, name, required)? {
            Some(x) if x <= 0.0 => Err(malformed(
                self.file,
                self.line_no,
                name,
                format!("must be positive, got {x}"),
            )),
            other => Ok(other),
        }
    }

    /// The optional positive column `col`, if the table has it.
    fn optional(&self, col: Option<usize>, name: &str) -> Result<Option<f64>, AtmosphereError> {
        col.map_or(Ok(None), |c| self.positive(c, name, false))
    }
}

/// Appends one data row to `raw`, checked.
fn push_row(c: &Columns, row: &Row, raw: &mut RawTable) -> Result<(), AtmosphereError> {
    let (file, line_no) = (row.file, row.line_no);
    if row.fields.len() < c.count {
        return Err(malformed(
            file,
            line_no,
            &c.names[row.fields.len()],
            format!(
                "short row: {} fields, the header has {}",
                row.fields.len(),
                c.count
            ),
        ));
    }
    let (alt_name, alt_scale) = (c.altitude_name, c.altitude_scale);
    let h = row.number(c.altitude, alt_name, true)?.unwrap() * alt_scale;
    if let Some(&prev) = raw.altitude_m.last() {
        if h <= prev {
            return Err(malformed(
                file,
                line_no,
                alt_name,
                format!(
                    "altitude does not increase ({} after {})",
                    h / alt_scale,
                    prev / alt_scale
                ),
            ));
        }
    } else if h < 0.0 {
        return Err(malformed(
            file,
            line_no,
            alt_name,
            "the first altitude must be ≥ 0",
        ));
    }
    raw.altitude_m.push(h);
    raw.temperature_K
        .push(row.positive(c.temperature, "temperature_K", true)?.unwrap());
    raw.pressure_Pa
        .push(row.positive(c.pressure, "pressure_Pa", true)?.unwrap());
    raw.density_kg_m3
        .push(row.positive(c.density, "density_kg_m3", true)?.unwrap());
    raw.mean_free_path_m
        .push(row.positive(c.mean_free_path, "mean_free_path_m", false)?);
    raw.gas_constant
        .push(row.optional(c.gas_constant, "gas_constant_J_kgK")?);
    raw.sound_speed
        .push(row.optional(c.sound_speed, "sound_speed_m_s")?);
    check_row_physics(file, line_no, raw)
}

fn parse_csv(file: &str, text: &str) -> Result<RawTable, AtmosphereError> {
    let line_at = |p: Option<&csv::Position>| p.map_or(0, |p| p.line() as usize);
    let mut lines = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes())
        .into_records()
        .map(|r| {
            let r = r.map_err(|e| {
                malformed(file, line_at(e.position()), "(row)", e.to_string())
            })?;
            Ok((line_at(r.position()), r))
        })
        // Blank lines and comments (a line starting with `#`) are skipped.
        .filter(|r| !matches!(r, Ok((_, r)) if (r.len() == 1 && r[0].is_empty()) || r[0].starts_with('#')));
    let (header_no, header) = lines
        .next()
        .transpose()?
        .ok_or_else(|| malformed(file, 1, "(header)", "no header line"))?;
    let columns = Columns::of(file, header_no, &header)?;
    let mut raw = RawTable::default();
    for row in lines {
        let (line_no, fields) = row?;
        let row = Row {
            file,
            line_no,
            fields: &fields,
        };
        push_row(&columns, &row, &mut raw)?;
    }
    if raw.altitude_m.len() < 2 {
        return Err(malformed(
            file,
            header_no,
            columns.altitude_name,
            "the table needs at least two rows",
        ));
    }
    if raw.mean_free_path_m.iter().all(|v| v.is_none()) {
        return Err(malformed(
            file,
            header_no,
            "mean_free_path_m",
            "no row gives a value",
        ));
    }
    Ok(raw)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rel(a: f64, b: f64) -> f64 {
        ((a - b) / b).abs()
    }

    #[test]
    fn exact_values_at_nodes() {
        let atm = BuiltinAtmosphere::VenusViraDay.load();
        let s = atm.at(50_000.0).unwrap();
        assert!(rel(s.temperature_K, 350.5) < 1e-12);
        assert!(rel(s.density_kg_m3, 1.594) < 1e-12);
        assert!(rel(s.pressure_Pa, 1.066e5) < 1e-12);
        assert!(rel(s.mean_free_path_m, 6.54e-8) < 1e-12);
        assert!(rel(s.sound_speed_m_s, 292.0) < 1e-12);
        let s = atm.at(150_000.0).unwrap();
        assert!(rel(s.density_kg_m3, 9.94e-10) < 1e-12);
        assert!(rel(s.gas_constant_J_kgK, 243.113) < 1e-12);
    }

    #[test]
    fn interpolation_rules_between_nodes() {
        let atm = BuiltinAtmosphere::VenusViraDay.load();
        // 120–125 km (Keating day): log-linear density, linear temperature.
        let s = atm.at(122_500.0).unwrap();
        assert!(rel(s.density_kg_m3, (5.08e-7f64 * 1.54e-7).sqrt()) < 1e-12);
        assert!(rel(s.pressure_Pa, (0.0188f64 * 0.00599).sqrt()) < 1e-12);
        assert!(rel(s.mean_free_path_m, (0.288f64 * 0.948).sqrt()) < 1e-12);
        assert!(rel(s.temperature_K, 0.5 * (189.0 + 198.0)) < 1e-12);
        assert!(rel(s.sound_speed_m_s, 0.5 * (228.0 + 234.0)) < 1e-12);
    }

    #[test]
    fn filled_sound_speed_follows_seiff_cp_cv() {
        let atm = BuiltinAtmosphere::VenusViraDay.load();
        // 47 km: between the 45 km (a = 304) and 50 km (a = 292) levels; Seiff's cp/cv there is
        // about 1.262, so a = sqrt(1.262 * 191.4 * 373.4).
        let s = atm.at(47_000.0).unwrap();
        let expected = (1.262f64 * 191.4 * 373.4).sqrt();
        assert!(
            rel(s.sound_speed_m_s, expected) < 2e-3,
            "{} vs {}",
            s.sound_speed_m_s,
            expected
        );
    }

    #[test]
    fn filled_mean_free_path_is_consistent_with_density() {
        let atm = BuiltinAtmosphere::VenusViraDay.load();
        // At 48 km, between tabulated 45 and 50 km: λρ interpolated linearly.
        let lr45 = 3.87e-8 * 2.693;
        let lr50 = 6.54e-8 * 1.594;
        let lr48 = lr45 + 0.6 * (lr50 - lr45);
        let rho48 = atm.at(48_000.0).unwrap().density_kg_m3;
        // At a node (48 km is a node) the filled value is exactly λρ/ρ.
        assert!(rel(atm.at(48_000.0).unwrap().mean_free_path_m, lr48 / rho48) < 1e-12);
    }

    #[test]
    fn extrapolation_above_the_top_uses_the_top_scale_height() {
        let atm = BuiltinAtmosphere::VenusViraDay.load();
        let h_scale = 5000.0 / (2.37e-9f64 / 9.94e-10).ln();
        let s = atm.at(160_000.0).unwrap();
        assert!(rel(s.density_kg_m3, 9.94e-10 * (-10_000.0 / h_scale).exp()) < 1e-12);
        assert!(rel(s.temperature_K, 246.5) < 1e-15);
    }

    #[test]
    fn below_surface_is_an_error() {
        let atm = BuiltinAtmosphere::EarthUssa1976.load();
        assert!(matches!(
            atm.at(-1.0),
            Err(AtmosphereError::BelowSurface { .. })
        ));
        assert!(matches!(
            atm.at(f64::NAN),
            Err(AtmosphereError::BelowSurface { .. })
        ));
    }

    /// USSA 1976 checkpoints from the standard's own tables (NOAA-S/T 76-1562, Table I,
    /// geometric altitude): T, p, ρ and, where given, the mean free path.
    #[test]
    fn ussa1976_checkpoints() {
        let atm = BuiltinAtmosphere::EarthUssa1976.load();
        let check = |h_m: f64, t: f64, p: f64, rho: f64, lam: Option<f64>, tol: f64| {
            let s = atm.at(h_m).unwrap();
            assert!(
                rel(s.temperature_K, t) < tol,
                "T at {h_m}: {}",
                s.temperature_K
            );
            assert!(rel(s.pressure_Pa, p) < tol, "p at {h_m}: {}", s.pressure_Pa);
            assert!(
                rel(s.density_kg_m3, rho) < tol,
                "rho at {h_m}: {}",
                s.density_kg_m3
            );
            if let Some(l) = lam {
                assert!(
                    rel(s.mean_free_path_m, l) < tol,
                    "lambda at {h_m}: {}",
                    s.mean_free_path_m
                );
            }
        };
        check(0.0, 288.15, 1.01325e5, 1.2250, Some(6.6328e-8), 1e-3);
        check(11_000.0, 216.77, 2.2700e4, 3.6480e-1, None, 1e-3);
        check(20_000.0, 216.65, 5.5293e3, 8.8910e-2, None, 1e-3);
        check(86_000.0, 186.87, 3.7338e-1, 6.958e-6, None, 1e-3);
        // Above 86 km, the printed levels (the data file is scaled onto them: the `ussa1976`
        // package it was computed with drifts to +6.7 % at 500 km; scripts/ussa1976_table1.py).
        check(100_000.0, 195.08, 3.2011e-2, 5.604e-7, None, 1e-4);
        check(120_000.0, 360.00, 2.5382e-3, 2.222e-8, None, 1e-4);
        check(150_000.0, 634.39, 4.5422e-4, 2.076e-9, None, 1e-4);
        check(200_000.0, 854.56, 8.4736e-5, 2.541e-10, None, 1e-4);
        check(300_000.0, 976.01, 8.7704e-6, 1.916e-11, None, 1e-4);
        check(500_000.0, 999.24, 3.0236e-7, 5.215e-13, None, 1e-4);
        check(1_000_000.0, 1000.0, 7.5138e-9, 3.561e-15, None, 1e-4);
        assert!(rel(atm.at(500_000.0).unwrap().temperature_K, 999.24) < 1e-5);
        // The mean molecular weight M = R* / (p / (rho T)), tabulated by the standard apart
        // from p and rho (R* = 8314.32 J/(kmol K)): a check of the scaled pair's consistency.
        for (h_km, m) in [
            (150.0, 24.10),
            (200.0, 21.30),
            (300.0, 17.73),
            (500.0, 14.33),
            (1000.0, 3.94),
        ] {
            let s = atm.at(h_km * 1e3).unwrap();
            let m_file = 8314.32 * s.density_kg_m3 * s.temperature_K / s.pressure_Pa;
            assert!(
                (m_file - m).abs() < 1e-3 * m,
                "M at {h_km} km: {m_file}, table {m}"
            );
        }
        assert!(rel(atm.at(0.0).unwrap().sound_speed_m_s, 340.294) < 1e-6);
    }

    #[test]
    fn earth_sound_speed_above_86_km_uses_gamma_1_4() {
        let atm = BuiltinAtmosphere::EarthUssa1976.load();
        let s = atm.at(120_000.0).unwrap();
        let gamma = 274.096f64.powi(2) / (287.0528 * 186.9459);
        assert!(
            rel(
                s.sound_speed_m_s,
                (gamma * s.gas_constant_J_kgK * s.temperature_K).sqrt()
            ) < 1e-9
        );
        assert!((gamma - 1.4).abs() < 1e-3);
    }

    #[test]
    fn short_rows_name_the_file_line_and_first_missing_column() {
        let e = err_of(&format!("{HEADER}0,300,1e5,1.2,1e-7\n1,290,9e4\n"));
        assert_eq!(
            e.to_string(),
            "user.csv:3: column 'density_kg_m3': short row: 3 fields, the header has 5"
        );
    }

    fn err_of(text: &str) -> AtmosphereError {
        Atmosphere::from_csv_str("user.csv", text).unwrap_err()
    }

    const HEADER: &str = "altitude_km,temperature_K,pressure_Pa,density_kg_m3,mean_free_path_m\n";

    #[test]
    fn malformed_user_tables_name_file_line_and_column() {
        let e = err_of("# c\naltitude_km,temperature_K,pressure_Pa,density_kg_m3\n0,300,1e5,1.2\n1,290,9e4,1.1\n");
        assert_eq!(
            e,
            malformed("user.csv", 2, "mean_free_path_m", "missing column")
        );
        assert!(
            e.to_string()
                .starts_with("user.csv:2: column 'mean_free_path_m'"),
            "{e}"
        );

        let e = err_of(&format!(
            "{HEADER}0,300,1e5,1.2,1e-7\n2,290,9e4,1.1,1e-7\n1,280,8e4,1.0,1e-7\n"
        ));
        assert!(
            matches!(&e, AtmosphereError::Malformed { line: 4, column, .. } if column == "altitude_km"),
            "{e}"
        );

        let e = err_of(&format!("{HEADER}0,300,1e5,1.2,1e-7\n1,290,9e4,0,1e-7\n"));
        assert!(
            matches!(&e, AtmosphereError::Malformed { line: 3, column, .. } if column == "density_kg_m3"),
            "{e}"
        );

        let e = err_of(&format!("{HEADER}0,300,1e5,1.2,1e-7\n1,NaN,9e4,1.1,1e-7\n"));
        assert!(
            matches!(&e, AtmosphereError::Malformed { line: 3, column, .. } if column == "temperature_K"),
            "{e}"
        );

        let e = err_of(&format!("{HEADER}0,300,1e5,1.2,1e-7\n1,290,,1.1,1e-7\n"));
        assert!(
            matches!(&e, AtmosphereError::Malformed { line: 3, column, .. } if column == "pressure_Pa"),
            "{e}"
        );
    }

    /// (text, line, column) of one bad table each: the error names that line and column.
    fn assert_names(cases: &[(String, usize, &str)]) {
        for (text, line, column) in cases {
            let e = err_of(text);
            match &e {
                AtmosphereError::Malformed {
                    file,
                    line: l,
                    column: c,
                    ..
                } => assert!(
                    file == "user.csv" && l == line && c == column,
                    "want line {line} column {column}, got {e}\n{text}"
                ),
                other => panic!("{other}"),
            }
            assert!(
                e.to_string()
                    .starts_with(&format!("user.csv:{line}: column '{column}'")),
                "{e}"
            );
        }
    }

    #[test]
    fn nonphysical_values_name_the_line_and_column() {
        let ok = "0,300,1e5,1.2,1e-7\n";
        assert_names(&[
            // negative and zero values
            (format!("{HEADER}{ok}1,-290,9e4,1.1,1e-7\n"), 3, "temperature_K"),
            (format!("{HEADER}{ok}1,290,-9e4,1.1,1e-7\n"), 3, "pressure_Pa"),
            (format!("{HEADER}{ok}1,290,0,1.1,1e-7\n"), 3, "pressure_Pa"),
            (format!("{HEADER}{ok}1,290,9e4,-1.1,1e-7\n"), 3, "density_kg_m3"),
            (format!("{HEADER}{ok}1,290,9e4,1.1,-1e-7\n"), 3, "mean_free_path_m"),
            (format!("{HEADER}{ok}1,0,9e4,1.1,1e-7\n"), 3, "temperature_K"),
            // not finite, not a number
            (format!("{HEADER}{ok}1,290,inf,1.1,1e-7\n"), 3, "pressure_Pa"),
            (format!("{HEADER}{ok}1,290,9e4,-inf,1e-7\n"), 3, "density_kg_m3"),
            (format!("{HEADER}{ok}1,290,9e4,1.1,NaN\n"), 3, "mean_free_path_m"),
            (format!("{HEADER}{ok}x,290,9e4,1.1,1e-7\n"), 3, "altitude_km"),
            // altitudes: not increasing (equal), below 0, too few rows
            (format!("{HEADER}{ok}0,290,9e4,1.1,1e-7\n"), 3, "altitude_km"),
            (format!("{HEADER}-1,300,1e5,1.2,1e-7\n0,290,9e4,1.1,1e-7\n"), 2, "altitude_km"),
            (format!("# one row\n{HEADER}{ok}"), 2, "altitude_km"),
            (HEADER.to_string(), 1, "altitude_km"),
            // no mean free path anywhere
            (format!("{HEADER}0,300,1e5,1.2,\n1,290,9e4,1.1,\n"), 1, "mean_free_path_m"),
            // wrong units: pressure in hPa (R = 2.9 J/(kg K)), density in g/cm3, a gas
            // constant in kJ/(kg K), a sound speed in km/s, a mean free path in cm
            (format!("{HEADER}{ok}1,290,900,1.1,1e-7\n"), 3, "pressure_Pa"),
            (format!("{HEADER}{ok}1,290,9e4,1.1e-3,1e-4\n"), 3, "pressure_Pa"),
            (
                "altitude_km,temperature_K,pressure_Pa,density_kg_m3,gas_constant_J_kgK,mean_free_path_m\n0,300,1e5,1.2,287,1e-7\n1,290,9e4,1.1,0.287,1e-7\n".to_string(),
                3,
                "gas_constant_J_kgK",
            ),
            (
                "altitude_km,temperature_K,pressure_Pa,density_kg_m3,mean_free_path_m,sound_speed_m_s\n0,300,1e5,1.2,1e-7,347\n1,290,9e4,1.1,1e-7,0.341\n".to_string(),
                3,
                "sound_speed_m_s",
            ),
            (format!("{HEADER}{ok}1,290,9e4,1.1,1e-5\n"), 3, "mean_free_path_m"),
        ]);
        // The built-in tables pass these checks (they are parsed by the same code).
        for t in [
            BuiltinAtmosphere::EarthUssa1976,
            BuiltinAtmosphere::VenusViraDay,
            BuiltinAtmosphere::VenusViraNight,
        ] {
            let (name, text) = t.source();
            Atmosphere::from_csv_str(name, text).unwrap();
        }
    }

    #[test]
    fn user_table_in_metres_with_derived_gas_constant() {
        let atm = Atmosphere::from_csv_str(
            "u.csv",
            "altitude_m,temperature_K,pressure_Pa,density_kg_m3,mean_free_path_m\n0,300,1e5,1.0,1e-7\n1000,300,5e4,0.5,\n",
        )
        .unwrap();
        let s = atm.at(1000.0).unwrap();
        assert!(rel(s.gas_constant_J_kgK, 1e5 / 300.0) < 1e-12);
        assert!(rel(s.mean_free_path_m, 2e-7) < 1e-12);
        assert!(rel(s.sound_speed_m_s, (1.4 * 1e5 / 300.0 * 300.0f64).sqrt()) < 1e-12);
    }

    #[test]
    fn knudsen_altitudes_of_the_1cm_plate_match_the_data_notes() {
        // data/PROVENANCE.md: Kn = λ/0.01 m gives Kn = 10 at 98.05 km and Kn = 0.1 at 70.14 km
        // (USSA 1976), and Kn = 0.1 at 98.0 km on Venus.
        let earth = BuiltinAtmosphere::EarthUssa1976.load();
        let h10 = earth
            .altitude_of_ln_mean_free_path((0.1f64).ln(), 1e6)
            .unwrap();
        let h01 = earth
            .altitude_of_ln_mean_free_path((0.001f64).ln(), 1e6)
            .unwrap();
        assert!((h10 - 98_050.0).abs() < 30.0, "{h10}");
        assert!((h01 - 70_140.0).abs() < 30.0, "{h01}");
        let venus = BuiltinAtmosphere::VenusViraDay.load();
        let h01 = venus
            .altitude_of_ln_mean_free_path((0.001f64).ln(), 1e6)
            .unwrap();
        assert!((h01 - 98_000.0).abs() < 100.0, "{h01}");
    }
}
