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
    /// Whole numbers uniform in [low, high], both included.
    UniformInt {
        low: i64,
        high: i64,
    },
    /// A seed of its own for each member: a whole number uniform in [0, 2^31 - 1] (the range
    /// of a non-negative FMI Integer), the top 31 bits of one draw of the member's stream.
    Member,
    /// The same value for every member (draws nothing).
    Fixed(f64),
}

impl Distribution {
    /// Parses `uniform:low:high`, `normal:mean:std`, `lognormal:mu:sigma`,
    /// `uniform_int:low:high`, `member` or `fixed:value`.
    pub fn parse(spec: &str) -> Result<Distribution, CampaignError> {
        let parts: Vec<&str> = spec.split(':').collect();
        let bad = |m: &str| CampaignError::Invalid(format!("distribution '{spec}': {m}"));
        const KINDS: &str = "expected uniform:low:high, normal:mean:std, lognormal:mu:sigma, \
             uniform_int:low:high, member or fixed:value";
        match parts.as_slice() {
            ["member"] => return Ok(Distribution::Member),
            ["fixed", v] => {
                return match v.parse::<f64>() {
                    Ok(x) if x.is_finite() => Ok(Distribution::Fixed(x)),
                    _ => Err(bad("the value is not a finite number")),
                }
            }
            ["uniform_int", a, b] => {
                let (Ok(low), Ok(high)) = (a.parse::<i64>(), b.parse::<i64>()) else {
                    return Err(bad("uniform_int takes two whole numbers"));
                };
                if high < low {
                    return Err(bad("high must be >= low"));
                }
                if low < i32::MIN as i64 || high > i32::MAX as i64 {
                    return Err(bad(
                        "the bounds must lie in the FMI Integer range [-2^31, 2^31 - 1]",
                    ));
                }
                return Ok(Distribution::UniformInt { low, high });
            }
            _ => {}
        }
        if parts.len() != 3 {
            return Err(bad(KINDS));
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
            other => Err(bad(&format!("unknown kind '{other}'; {KINDS}"))),
        }
    }

    /// Whether every value drawn is a whole number (what an Integer variable accepts).
    pub fn is_integer(&self) -> bool {
        match self {
            Distribution::UniformInt { .. } | Distribution::Member => true,
            Distribution::Fixed(x) => x.fract() == 0.0,
            _ => false,
        }
    }

    pub fn draw(&self, rng: &mut SplitMix64) -> f64 {
        match *self {
            Distribution::Uniform { low, high } => low + (high - low) * rng.uniform(),
            Distribution::Normal { mean, std } => mean + std * rng.normal(),
            Distribution::LogNormal { mu, sigma } => (mu + sigma * rng.normal()).exp(),
            Distribution::UniformInt { low, high } => {
                // u < 1, so floor(u n) <= n - 1; min() guards the rounding of u n to n.
                let n = (high - low + 1) as f64;
                (low as f64 + (rng.uniform() * n).floor()).min(high as f64)
            }
            Distribution::Member => (rng.next_u64() >> 33) as f64,
            Distribution::Fixed(x) => x,
        }
    }
}
