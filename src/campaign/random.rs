//! The campaign's random numbers: SplitMix64 streams per member and the distributions drawn
//! from them (the generator shared with `examples/swarm_dask.py`, see [`super`]).

use super::CampaignError;

/// SplitMix64 (Steele, Lea and Flood 2014; the constants of Vigna's reference code).
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }

    /// The stream of member `i` of a campaign with `seed`.
    pub fn for_member(seed: u64, i: u64) -> Self {
        SplitMix64(seed.wrapping_add(i.wrapping_mul(0x9E37_79B9_7F4A_7C15)))
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Standard normal (Box–Muller, one value per call: two uniforms each).
    pub fn normal(&mut self) -> f64 {
        let u1 = self.uniform();
        let u2 = self.uniform();
        (-2.0 * (1.0 - u1).ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

/// A distribution of one parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Distribution {
    Uniform {
        low: f64,
        high: f64,
    },
    Normal {
        mean: f64,
        std: f64,
    },
    /// exp(N(mu, sigma)): `mu` and `sigma` of the underlying normal.
    LogNormal {
        mu: f64,
        sigma: f64,
    },
}

impl Distribution {
    /// Parses `uniform:low:high`, `normal:mean:std` or `lognormal:mu:sigma`.
    pub fn parse(spec: &str) -> Result<Distribution, CampaignError> {
        let parts: Vec<&str> = spec.split(':').collect();
        let bad = |m: &str| CampaignError::Invalid(format!("distribution '{spec}': {m}"));
        if parts.len() != 3 {
            return Err(bad(
                "expected uniform:low:high, normal:mean:std or lognormal:mu:sigma",
            ));
        }
        let a: f64 = parts[1]
            .parse()
            .map_err(|_| bad("first argument is not a number"))?;
        let b: f64 = parts[2]
            .parse()
            .map_err(|_| bad("second argument is not a number"))?;
        if !(a.is_finite() && b.is_finite()) {
            return Err(bad("arguments must be finite"));
        }
        match parts[0] {
            "uniform" if b > a => Ok(Distribution::Uniform { low: a, high: b }),
            "uniform" => Err(bad("high must be > low")),
            "normal" if b >= 0.0 => Ok(Distribution::Normal { mean: a, std: b }),
            "lognormal" if b >= 0.0 => Ok(Distribution::LogNormal { mu: a, sigma: b }),
            "normal" | "lognormal" => Err(bad("the spread must be >= 0")),
            other => Err(bad(&format!("unknown kind '{other}'"))),
        }
    }

    pub fn draw(&self, rng: &mut SplitMix64) -> f64 {
        match *self {
            Distribution::Uniform { low, high } => low + (high - low) * rng.uniform(),
            Distribution::Normal { mean, std } => mean + std * rng.normal(),
            Distribution::LogNormal { mu, sigma } => (mu + sigma * rng.normal()).exp(),
        }
    }
}
