//! Parameter values, Monte-Carlo distributions and dotted-path edits of a scenario table.

use super::cfg_err;
use crate::error::Result;
use crate::output::printable;
use serde::Serialize;

/// A parameter value: an integer or a float, as given (draws are floats).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ParamValue {
    /// A TOML integer.
    Int(i64),
    /// A TOML float.
    Float(f64),
}

impl ParamValue {
    pub(super) fn from_toml(v: &toml::Value) -> Option<Self> {
        match v {
            toml::Value::Integer(i) => Some(ParamValue::Int(*i)),
            toml::Value::Float(x) if x.is_finite() => Some(ParamValue::Float(*x)),
            _ => None,
        }
    }

    /// The TOML value.
    pub fn to_toml(self) -> toml::Value {
        match self {
            ParamValue::Int(i) => toml::Value::Integer(i),
            ParamValue::Float(x) => toml::Value::Float(x),
        }
    }

    /// As a float.
    pub fn as_f64(self) -> f64 {
        match self {
            ParamValue::Int(i) => i as f64,
            ParamValue::Float(x) => x,
        }
    }

    /// The `runs.csv` cell: `{}` for integers, `{:?}` (shortest round trip, always with `.` or an
    /// exponent) for floats.
    pub fn cell(self) -> String {
        match self {
            ParamValue::Int(i) => format!("{i}"),
            ParamValue::Float(x) => format!("{x:?}"),
        }
    }

    /// Parse a `runs.csv` cell (inverse of [`Self::cell`]).
    pub fn parse_cell(s: &str) -> Option<Self> {
        if let Ok(i) = s.parse::<i64>() {
            return Some(ParamValue::Int(i));
        }
        s.parse::<f64>().ok().map(ParamValue::Float)
    }
}

impl std::fmt::Display for ParamValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.cell())
    }
}

/// A Monte-Carlo distribution.
#[derive(Clone, Debug, PartialEq)]
pub enum Distribution {
    /// Uniform on `[lo, hi)`.
    Uniform {
        /// Lower bound.
        lo: f64,
        /// Upper bound.
        hi: f64,
    },
    /// Normal (Box-Muller from two uniforms).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (>= 0).
        std: f64,
    },
    /// One of the values, each equally likely.
    Choice(Vec<ParamValue>),
}

/// The distribution kinds a sweep file may name.
pub const DISTRIBUTIONS: &[&str] = &["uniform", "normal", "choice"];

/// The largest `|z|` of a standard normal draw of [`Distribution::draw`]: Box-Muller with
/// `u1 = 1 - u`, `u` a 53-bit uniform in `[0, 1)`, gives `|z| <= sqrt(-2 ln 2^-53) =
/// sqrt(106 ln 2) = 8.5717...`; rounded up.
pub const NORMAL_Z_MAX: f64 = 8.6;

/// A path shortened for a field name: at most 64 characters, then `...`, with control
/// characters escaped.
pub(super) fn short_path(path: &str) -> String {
    match path.char_indices().nth(64) {
        Some((i, _)) => format!("{}...", printable(&path[..i])),
        None => printable(path),
    }
}

impl Distribution {
    pub(super) fn parse(field: &str, v: &toml::Value) -> Result<Self> {
        let known = DISTRIBUTIONS.join(", ");
        let t = v.as_table().filter(|t| t.len() == 1).ok_or_else(|| {
            cfg_err(
                field,
                format!("must be a table with one distribution, e.g. {{ uniform = [0.0, 1.0] }}; known: {known}"),
            )
        })?;
        let (kind, arg) = t.iter().next().expect("one entry");
        let pair = |what: &str| -> Result<(f64, f64)> {
            let a = arg.as_array().filter(|a| a.len() == 2);
            let nums: Option<Vec<f64>> = a.map(|a| {
                a.iter()
                    .filter_map(|x| ParamValue::from_toml(x).map(ParamValue::as_f64))
                    .collect()
            });
            match nums {
                Some(n) if n.len() == 2 => Ok((n[0], n[1])),
                _ => Err(cfg_err(
                    field,
                    format!("{kind} needs [{what}]: two finite numbers"),
                )),
            }
        };
        match kind.as_str() {
            "uniform" => {
                let (lo, hi) = pair("lo, hi")?;
                if !(lo <= hi) {
                    return Err(cfg_err(field, "uniform needs [lo, hi] with lo <= hi"));
                }
                // Every draw lo + (hi - lo) u, u in [0, 1), is then finite, as a configured
                // value must be.
                if !(hi - lo).is_finite() {
                    return Err(cfg_err(
                        field,
                        format!("uniform needs [lo, hi] with a finite width hi - lo (got [{lo:e}, {hi:e}]): a draw would overflow to inf"),
                    ));
                }
                Ok(Distribution::Uniform { lo, hi })
            }
            "normal" => {
                let (mean, std) = pair("mean, std")?;
                if !(std >= 0.0) {
                    return Err(cfg_err(field, "normal needs [mean, std] with std >= 0"));
                }
                // Every draw mean + std z has |z| <= NORMAL_Z_MAX: it is then finite.
                if !(mean.abs() + NORMAL_Z_MAX * std).is_finite() {
                    return Err(cfg_err(
                        field,
                        format!("normal needs [mean, std] with |mean| + {NORMAL_Z_MAX} std finite (got [{mean:e}, {std:e}]): a draw would overflow to inf"),
                    ));
                }
                Ok(Distribution::Normal { mean, std })
            }
            "choice" => {
                let vals: Option<Vec<ParamValue>> = arg
                    .as_array()
                    .map(|a| a.iter().map(ParamValue::from_toml).collect())
                    .unwrap_or(None);
                match vals {
                    Some(v) if !v.is_empty() => Ok(Distribution::Choice(v)),
                    _ => Err(cfg_err(
                        field,
                        "choice needs a non-empty list of finite numbers",
                    )),
                }
            }
            other => Err(cfg_err(
                field,
                format!("unknown distribution `{other}`; known: {known}"),
            )),
        }
    }

    /// Draw one value.
    pub fn draw(&self, rng: &mut rand_chacha::ChaCha8Rng) -> ParamValue {
        use rand::Rng;
        match self {
            Distribution::Uniform { lo, hi } => {
                ParamValue::Float(lo + (hi - lo) * rng.random::<f64>())
            }
            Distribution::Normal { mean, std } => {
                // Box-Muller: u1 in (0, 1] so that ln(u1) is finite.
                let u1 = 1.0 - rng.random::<f64>();
                let u2 = rng.random::<f64>();
                let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                ParamValue::Float(mean + std * z)
            }
            Distribution::Choice(v) => v[rng.random_range(0..v.len())],
        }
    }

    /// Values that exercise the distribution's support, to try a path on the base scenario.
    pub(super) fn probes(&self) -> Vec<ParamValue> {
        match self {
            Distribution::Uniform { lo, hi } => {
                vec![ParamValue::Float(*lo), ParamValue::Float(*hi)]
            }
            Distribution::Normal { mean, .. } => vec![ParamValue::Float(*mean)],
            Distribution::Choice(v) => v.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_round_trip() {
        for v in [
            ParamValue::Float(1.0),
            ParamValue::Float(0.1 + 0.2),
            ParamValue::Float(-1e-300),
            ParamValue::Float(1e300),
            ParamValue::Int(-3),
        ] {
            assert_eq!(ParamValue::parse_cell(&v.cell()), Some(v), "{}", v.cell());
        }
        assert_eq!(ParamValue::Float(1.0).cell(), "1.0");
    }
}
