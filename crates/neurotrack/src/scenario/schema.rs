//! The schema of a scenario file: every table but the DNN + ISM section.

use super::rules::one;
use crate::controllers::dnn_ism::DnnIsmCfg;
use crate::controllers::{param_error, ControllerKind, Section};
use crate::error::Result;
use neurotrack_core::controllers::{ApproxLin, Fosm, Kanayama, Maghenem, RppParams, SuperTwisting};
use neurotrack_core::InvalidParam;
use serde::{Deserialize, Serialize};

/// Parameters of the LMI design: inequality (15) and Theorem 2.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DesignCfg {
    /// `W1^+` (bound of `||W1*||_F^2`).
    pub w1_bound: f64,
    /// `W2^+`.
    pub w2_bound: f64,
    /// `q = sigma1^+ + L_sigma2` of (15); computed from the sigmoids when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub q: Option<f64>,
    /// `Q_e = qe I` (Theorem 2).
    pub qe: f64,
    /// `Q_Phi = q_phi I` (Theorem 2).
    pub q_phi: f64,
    /// Decay rate `mu` (Theorem 2).
    pub mu: f64,
    /// Bound on `||K||_2`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_max: Option<f64>,
    /// Which dynamics Theorem 2 is applied to.
    #[serde(default)]
    pub model: DesignModel,
}

impl Default for DesignCfg {
    fn default() -> Self {
        Self {
            w1_bound: 9.0,
            w2_bound: 4.0,
            q: None,
            qe: 0.1,
            q_phi: 1.0,
            mu: 1.0,
            k_max: Some(100.0),
            model: DesignModel::Sliding,
        }
    }
}

/// The dynamics Theorem 2 is applied to.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "kebab-case")]
pub enum DesignModel {
    /// The sliding-surface dynamics of the working reading: rows 1-2 `A0`, row 3 the true
    /// `e3' = v_d e1 - (1 + d1) omega e2`, as a polytope over the reference's `v_d`, `omega_d`.
    #[default]
    Sliding,
    /// `A0` as printed in Theorem 2.
    A0,
}

fn is_one(x: &f64) -> bool {
    *x == 1.0
}

/// Initial pose.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PoseCfg {
    /// `x(0)`, m.
    pub x: f64,
    /// `y(0)`, m.
    pub y: f64,
    /// `theta(0)`, rad.
    pub theta: f64,
}

/// The reference trajectory, eq. (3).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ReferenceCfg {
    /// `x = c_x + a_x cos(w0 t)`, `y = c_y + a_y sin(2 w0 t)` (the paper's, with `a = 1`).
    Lissajous {
        /// `w0`, rad/s.
        w0: f64,
        /// `a_x`, m.
        #[serde(default = "one")]
        a_x: f64,
        /// `a_y`, m.
        #[serde(default = "one")]
        a_y: f64,
        /// Centre, m.
        #[serde(default)]
        center: [f64; 2],
        /// The reference slowed down: it takes `time_scale` times as long, `v_d` and `omega_d`
        /// divided by it, the same path (default 1).
        #[serde(default = "one", skip_serializing_if = "is_one")]
        time_scale: f64,
    },
    /// A circle.
    Circle {
        /// Radius, m.
        radius: f64,
        /// Angular rate along the circle, rad/s.
        rate: f64,
        /// Initial phase, rad.
        #[serde(default)]
        phase: f64,
        /// Centre, m.
        #[serde(default)]
        center: [f64; 2],
        /// The reference slowed down: it takes `time_scale` times as long, `v_d` and `omega_d`
        /// divided by it, the same path (default 1).
        #[serde(default = "one", skip_serializing_if = "is_one")]
        time_scale: f64,
    },
    /// A straight line.
    Line {
        /// Start point, m.
        #[serde(default)]
        start: [f64; 2],
        /// Speed, m/s.
        speed: f64,
        /// Heading, rad.
        #[serde(default)]
        heading: f64,
        /// The reference slowed down: it takes `time_scale` times as long, `v_d` and `omega_d`
        /// divided by it, the same path (default 1).
        #[serde(default = "one", skip_serializing_if = "is_one")]
        time_scale: f64,
    },
    /// A natural cubic spline (C2) through waypoints, travelled at `speed`.
    Waypoints {
        /// The waypoints `[x, y]`, m (at least 3).
        points: Vec<[f64; 2]>,
        /// Speed along the chord-length parameter, m/s.
        speed: f64,
        /// The reference slowed down: it takes `time_scale` times as long, `v_d` and `omega_d`
        /// divided by it, the same path (default 1).
        #[serde(default = "one", skip_serializing_if = "is_one")]
        time_scale: f64,
    },
    /// `y = A sin(k x)` travelled at `x' = speed_x`.
    Sine {
        /// Amplitude `A`, m.
        amplitude: f64,
        /// Wave number `k`, rad/m.
        wavenumber: f64,
        /// Forward speed, m/s.
        speed_x: f64,
        /// Start point, m.
        #[serde(default)]
        start: [f64; 2],
        /// The reference slowed down: it takes `time_scale` times as long, `v_d` and `omega_d`
        /// divided by it, the same path (default 1).
        #[serde(default = "one", skip_serializing_if = "is_one")]
        time_scale: f64,
    },
}

impl ReferenceCfg {
    /// `time_scale` (1: as written).
    pub fn time_scale(&self) -> f64 {
        match self {
            ReferenceCfg::Lissajous { time_scale, .. }
            | ReferenceCfg::Circle { time_scale, .. }
            | ReferenceCfg::Line { time_scale, .. }
            | ReferenceCfg::Waypoints { time_scale, .. }
            | ReferenceCfg::Sine { time_scale, .. } => *time_scale,
        }
    }

    /// The `time_scale` of whichever variant, to set it.
    pub fn time_scale_mut(&mut self) -> &mut f64 {
        match self {
            ReferenceCfg::Lissajous { time_scale, .. }
            | ReferenceCfg::Circle { time_scale, .. }
            | ReferenceCfg::Line { time_scale, .. }
            | ReferenceCfg::Waypoints { time_scale, .. }
            | ReferenceCfg::Sine { time_scale, .. } => time_scale,
        }
    }
}

/// One sinusoid of a disturbance.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SineCfg {
    /// Amplitude.
    pub amp: f64,
    /// Angular frequency, rad/s.
    pub freq: f64,
    /// Phase, rad.
    #[serde(default)]
    pub phase: f64,
}

/// A bounded random piecewise-constant component.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NoiseComponentCfg {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// Hold interval, s.
    pub hold: f64,
    /// Seed.
    #[serde(default)]
    pub seed: u64,
}

/// Slip bursts.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BurstsCfg {
    /// First burst start, s.
    #[serde(default)]
    pub start: f64,
    /// Period, s.
    pub period: f64,
    /// Duration of each burst, s.
    pub duration: f64,
    /// Loss of effectiveness during a burst.
    pub depth: f64,
}

/// One disturbance channel: offset + sinusoids + optional noise + optional bursts.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct ChannelCfg {
    /// Constant offset.
    #[serde(default)]
    pub offset: f64,
    /// Sinusoids (at most 8).
    #[serde(default)]
    pub sines: Vec<SineCfg>,
    /// Random piecewise-constant component.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseComponentCfg>,
    /// Slip bursts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bursts: Option<BurstsCfg>,
    /// Band-limited noise: expanded into random sinusoids added to `sines`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band_limited: Option<BandLimitedCfg>,
}

/// Band-limited random noise: `n` sinusoids of amplitude `amplitude / n` with frequencies
/// uniform in `(0, max_freq]` and phases uniform in `[0, 2 pi)`, drawn from `seed`. Its bound is
/// `amplitude`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BandLimitedCfg {
    /// Bound of the noise.
    pub amplitude: f64,
    /// Highest angular frequency, rad/s.
    pub max_freq: f64,
    /// Number of sinusoids (together with `sines`, at most 8).
    #[serde(default = "default_band_n")]
    pub n: usize,
    /// Seed.
    #[serde(default)]
    pub seed: u64,
}

fn default_band_n() -> usize {
    4
}

/// The two disturbance channels.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceCfg {
    /// `d_max` of Assumption 1 (eq. (2)); if absent, the upper bound of each channel must be < 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub d_max: Option<f64>,
    /// `d1`, on `omega`.
    #[serde(default)]
    pub d1: ChannelCfg,
    /// `d2`, on `v`.
    #[serde(default)]
    pub d2: ChannelCfg,
}

/// Input saturation.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SaturationCfg {
    /// `|v| <= v_max`, m/s.
    pub v_max: f64,
    /// `|omega| <= omega_max`, rad/s.
    pub omega_max: f64,
}

/// The robot between the controller and the plant (`[robot]`; `neurotrack_core::Robot` documents
/// the rules): a control period and a delay (whole multiples of `dt`), limits on the command in
/// the way ros2_controllers' diff_drive_controller states them, wheel geometry and limits, and a
/// quantised pose. Every limit is optional (absent: none).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct RobotCfg {
    /// A robot preset whose limits this table starts from (its own fields win); see
    /// [`ROBOTS`](super::robots::ROBOTS).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preset: Option<String>,
    /// The controller's period, s (default: `dt`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub control_period: Option<f64>,
    /// The command delay, s (default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay: Option<f64>,
    /// `|v| <= v_max`, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v_max: Option<f64>,
    /// `|omega| <= omega_max`, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega_max: Option<f64>,
    /// `|dv/dt| <= a_max`, m/s^2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub a_max: Option<f64>,
    /// `|d omega/dt| <= alpha_max`, rad/s^2.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub alpha_max: Option<f64>,
    /// Wheel radius, m (with `track_width`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel_radius: Option<f64>,
    /// Distance between the wheels, m (with `wheel_radius`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub track_width: Option<f64>,
    /// Largest wheel speed, rad/s (needs the wheel geometry).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel_speed_max: Option<f64>,
    /// Largest wheel acceleration, rad/s^2 (needs the wheel geometry).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wheel_accel_max: Option<f64>,
    /// Quanta `(x, y, theta)` of the pose the controller sees, m, m, rad (0: not rounded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pose_quantum: Option<[f64; 3]>,
    /// Which command drives the controller's internal states: the one on the wheels
    /// (`applied`, the default) or the one computed (`computed`).
    #[serde(default)]
    pub states: StatesCfg,
    /// Integrate the controller's internal states on the measurement of its last sample
    /// (`true`), instead of the measurement at every integration stage (`false`, the default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub held_measurement: Option<bool>,
}

/// `[requirements]`: what a run must hold, each with a robustness margin
/// ([`neurotrack_core::Requirements`] states the semantics). Every field is optional.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct RequirementsCfg {
    /// `|e| <= bound` for every `t >= t`, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_after: Option<BoundAfterCfg>,
    /// `|lateral error| <= bound` for every `t >= t`, m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lateral_after: Option<BoundAfterCfg>,
    /// The commanded `|v| <= v_max`, m/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub v_max: Option<f64>,
    /// The commanded `|omega| <= omega_max`, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega_max: Option<f64>,
    /// `Delta^T P Delta < Delta^+` throughout (DNN runs; other controllers have no barrier).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub barrier: bool,
    /// `|e|` stays within the divergence bound throughout.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub no_divergence: bool,
}

impl RequirementsCfg {
    /// Whether nothing is required.
    pub fn is_empty(&self) -> bool {
        self.to_core().is_empty()
    }

    /// The core's requirements.
    pub fn to_core(&self) -> neurotrack_core::Requirements {
        let after = |a: Option<BoundAfterCfg>| {
            a.map(|a| neurotrack_core::BoundAfter {
                t: a.t,
                bound: a.bound,
            })
        };
        neurotrack_core::Requirements {
            error_after: after(self.error_after),
            lateral_after: after(self.lateral_after),
            v_max: self.v_max,
            omega_max: self.omega_max,
            barrier: self.barrier,
            no_divergence: self.no_divergence,
        }
    }
}

/// `{ t = ..., bound = ... }`: a bound that holds from `t` on.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoundAfterCfg {
    /// The window's start, s.
    pub t: f64,
    /// The bound, m.
    pub bound: f64,
}

/// `robot`: a preset's name, or a table.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(untagged)]
pub enum RobotSpec {
    /// `robot = "NAME"`: a robot preset.
    Preset(String),
    /// `[robot]`.
    Table(RobotCfg),
}

/// `robot.states`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "snake_case")]
pub enum StatesCfg {
    /// The command on the wheels (after the delay and the limits).
    #[default]
    Applied,
    /// The command the controller computed.
    Computed,
}

/// Gaussian measurement noise.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NoiseCfg {
    /// Standard deviations of `(x, y, theta)`.
    pub std: [f64; 3],
    /// Seed.
    #[serde(default)]
    pub seed: u64,
}

/// Parameters of all controllers: one section per parameter set (the core's own types where the
/// TOML shape is the law's parameters).
///
/// Every section is read over its defaults (container level): the keys a file (or a sweep path)
/// gives replace the default's, the others keep their defaults, so `[controllers.kanayama]
/// kx = 5.0` alone is a complete section. A nested table merges key by key too, except one
/// naming other keys only, which replaces it (`approx_lin.gains.constant` instead of the
/// default `approx_lin.gains.scheduled`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControllersCfg {
    /// Controller (30).
    #[serde(default = "Maghenem::paper", deserialize_with = "c30_over_paper")]
    pub c30: Maghenem,
    /// The DNN + ISM controller (and its variants `ism`, `dnn-ism-bl`).
    #[serde(default)]
    pub dnn_ism: DnnIsmCfg,
    /// Kanayama's law.
    #[serde(default, deserialize_with = "over_default")]
    pub kanayama: Kanayama,
    /// Super-twisting.
    #[serde(default, deserialize_with = "over_default")]
    pub super_twisting: SuperTwisting,
    /// First-order sliding mode (validated when built: its rule depends on `dt`).
    #[serde(default, deserialize_with = "over_default")]
    pub fosm: Fosm,
    /// Approximate linearisation (validated when built: its rule depends on the reference).
    #[serde(default, deserialize_with = "over_default")]
    pub approx_lin: ApproxLin,
    /// Regulated Pure Pursuit (Nav2's parameters).
    #[serde(default, deserialize_with = "over_default")]
    pub rpp: RppParams,
    /// MPC: horizon, period, weights.
    #[serde(default, deserialize_with = "over_default")]
    pub mpc: crate::controllers::MpcParams,
}

/// A section read over `default`: see [`ControllersCfg`].
fn over<'de, D, T>(d: D, default: T) -> std::result::Result<T, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Serialize + serde::de::DeserializeOwned,
{
    use serde::de::Error as _;
    let given = toml::Value::deserialize(d)?;
    let mut full = toml::Value::try_from(default).map_err(D::Error::custom)?;
    match (&mut full, given) {
        (toml::Value::Table(base), toml::Value::Table(over)) => merge_section(base, over),
        (_, other) => full = other,
    }
    full.try_into().map_err(D::Error::custom)
}

/// Merge `over` into `base` key by key; a nested table sharing no key with the base's replaces
/// it (another variant of an enum), others merge.
fn merge_section(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o))
                if o.is_empty() || o.keys().any(|key| b.contains_key(key)) =>
            {
                merge_section(b, o)
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

fn over_default<'de, D, T>(d: D) -> std::result::Result<T, D::Error>
where
    D: serde::Deserializer<'de>,
    T: Default + Serialize + serde::de::DeserializeOwned,
{
    over(d, T::default())
}

fn c30_over_paper<'de, D>(d: D) -> std::result::Result<Maghenem, D::Error>
where
    D: serde::Deserializer<'de>,
{
    over(d, Maghenem::paper())
}

impl Default for ControllersCfg {
    fn default() -> Self {
        Self {
            c30: Maghenem::paper(),
            dnn_ism: DnnIsmCfg::default(),
            kanayama: Kanayama::default(),
            super_twisting: SuperTwisting::default(),
            fosm: Fosm::default(),
            approx_lin: ApproxLin::default(),
            rpp: RppParams::default(),
            mpc: Default::default(),
        }
    }
}

impl ControllersCfg {
    /// Replace the section `kind` uses by its defaults.
    pub fn reset(&mut self, kind: ControllerKind) {
        self.reset_section(kind.section());
    }

    /// Replace section `section` by its defaults.
    pub fn reset_section(&mut self, section: Section) {
        match section {
            Section::DnnIsm => self.dnn_ism = Default::default(),
            Section::C30 => self.c30 = Maghenem::paper(),
            Section::Kanayama => self.kanayama = Default::default(),
            Section::SuperTwisting => self.super_twisting = Default::default(),
            Section::Fosm => self.fosm = Default::default(),
            Section::ApproxLin => self.approx_lin = Default::default(),
            Section::Rpp => self.rpp = Default::default(),
            Section::Mpc => self.mpc = Default::default(),
        }
    }

    /// Validate every section's rules that depend on nothing else ([`Self::validate_section`]).
    pub fn validate(&self) -> Result<()> {
        Section::ALL
            .into_iter()
            .try_for_each(|s| self.validate_section(s))
    }

    /// Validate section `section` when its controller carries a core `validate()` depending on
    /// nothing else (`c30`, `kanayama`, `super_twisting`, `rpp`, `mpc`), with the meaningful
    /// range of its gains ([`crate::controllers::MIN_GAIN`], [`crate::controllers::MAX_GAIN`]);
    /// the error names `controllers.<section>.<field>`. (The DNN + ISM, `fosm` and `approx_lin`
    /// sections are validated when their controller is built: their rules depend on the
    /// scenario's `dt` and reference.)
    pub fn validate_section(&self, section: Section) -> Result<()> {
        let r: std::result::Result<(), InvalidParam> = match section {
            Section::C30 => self.c30.validate(),
            Section::Kanayama => self.kanayama.validate(),
            Section::SuperTwisting => self.super_twisting.validate(),
            Section::Rpp => self.rpp.validate(),
            Section::Mpc => self.mpc.validate(),
            Section::DnnIsm | Section::Fosm | Section::ApproxLin => Ok(()),
        };
        r.map_err(|e| param_error(section, e))?;
        crate::controllers::check_gain_range(self, section)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The sections' names are the keys of the `controllers` table (a misspelt name in either
    // place fails here), and every kind's section is one of them.
    #[test]
    fn section_names_are_the_controllers_tables_keys() {
        let t = toml::Value::try_from(ControllersCfg::default()).unwrap();
        let mut keys: Vec<&str> = t.as_table().unwrap().keys().map(String::as_str).collect();
        keys.sort_unstable();
        let mut names: Vec<&str> = Section::ALL.iter().map(|s| s.as_str()).collect();
        names.sort_unstable();
        assert_eq!(keys, names);
        for k in ControllerKind::ALL {
            assert!(Section::ALL.contains(&k.section()), "{k}");
        }
    }
}
