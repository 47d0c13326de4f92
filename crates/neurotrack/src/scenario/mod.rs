//! Scenario files (TOML): the schema (`schema`), the embedded presets and `base` inheritance
//! (`presets`), validation against the paper's assumptions (`validate`) and construction of
//! the core objects (`build`). The DNN + ISM section lives with its controller in
//! `controllers/dnn_ism.rs` and is re-exported here ([`DnnIsmCfg`]).
//!
//! A scenario may start with `base = "PRESET"`: the preset is loaded first and the file's tables
//! are merged over it (deep merge), so a variation states only what changes.

mod build;
mod dnn;
mod field_docs;
pub(crate) mod paths;
pub(crate) mod presets;
mod robots;
pub(crate) mod rules;
pub(crate) mod schema;
pub(crate) mod validate;

pub use crate::controllers::dnn_ism::{
    CMappingCfg, DnnCfg, DnnIsmCfg, EHat0Cfg, EHat0Named, ReadingCfg, SigmoidCfg, SwitchCfg,
    WeightsCfg,
};
pub use field_docs::field_doc;
pub use paths::{MAX_PATH_BYTES, MAX_PATH_COMPONENTS};
pub use presets::{preset_text, PRESETS};
pub use robots::{robot_preset, RobotPreset, ROBOTS};
pub use rules::{Checked, ScalarOrMatrix};
pub use schema::*;
pub(crate) use validate::ScanCache;
pub use validate::{BOUNDS_HORIZON, MAX_DURATION};

use crate::controllers::kind::ControllerKind;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// A complete scenario: reference, disturbances, initial pose, horizon and controllers.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Scenario name (reported in outputs).
    pub name: String,
    /// One-line description.
    #[serde(default)]
    pub description: String,
    /// Horizon `T`, s.
    pub duration: f64,
    /// Integration step and control period, s.
    pub dt: f64,
    /// Start `t_w` of the metrics window `[t_w, T]`, s.
    #[serde(default = "default_window_start")]
    pub window_start: f64,
    /// The controller run when none is named on the command line.
    #[serde(default)]
    pub controller: ControllerKind,
    /// Initial pose of the robot.
    pub initial_pose: PoseCfg,
    /// The reference trajectory.
    pub reference: ReferenceCfg,
    /// The disturbances `d1`, `d2` of eq. (1).
    #[serde(default)]
    pub disturbance: DisturbanceCfg,
    /// Optional input saturation.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub saturation: Option<SaturationCfg>,
    /// Optional measurement noise on the pose.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub noise: Option<NoiseCfg>,
    /// Optional robot between the controller and the plant (control period, delay, limits).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<RobotSpec>,
    /// What a run must hold, with robustness margins (none by default).
    #[serde(default, skip_serializing_if = "RequirementsCfg::is_empty")]
    pub requirements: RequirementsCfg,
    /// Parameters of every controller.
    #[serde(default)]
    pub controllers: ControllersCfg,
    /// LMI design parameters (`neurotrack design`).
    #[serde(default)]
    pub design: DesignCfg,
}

fn default_window_start() -> f64 {
    10.0
}

impl Scenario {
    /// Parse a scenario from TOML text (`what` names the source in messages), resolving `base`.
    pub fn from_toml_str(text: &str, what: &str) -> Result<Self> {
        Self::from_table(Self::resolved_table(text, what)?, what)
    }

    /// Parse TOML text into a table with `base` resolved (presets merged in), not yet checked.
    /// Sweeps edit this table before turning it into a scenario with [`Self::from_table`].
    pub fn resolved_table(text: &str, what: &str) -> Result<toml::Table> {
        presets::resolve(presets::parse_table(text, what)?, 0)
    }

    /// A scenario from a resolved TOML table (no `base` key).
    pub fn from_table(table: toml::Table, what: &str) -> Result<Self> {
        // The controller is checked first so that a misspelt name is a configuration error
        // naming the field, with a suggestion, rather than a parse error.
        if let Some(name) = table.get("controller").and_then(toml::Value::as_str) {
            name.parse::<ControllerKind>()?;
        }
        let value = toml::Value::Table(table);
        presets::check_finite(&value, "")?;
        value
            .try_into()
            .map_err(|e: toml::de::Error| Error::parse(what, e))
    }

    /// Load an embedded preset.
    pub fn preset(name: &str) -> Result<Self> {
        Self::from_toml_str(preset_text(name)?, name)
    }

    /// Load a scenario file (refused before parsing above
    /// [`MAX_CONFIG_BYTES`](crate::limits::MAX_CONFIG_BYTES)).
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let text = crate::limits::read_input_text(
            path,
            crate::limits::MAX_CONFIG_BYTES,
            "a scenario file",
        )?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The scenario as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# cannot serialise: {e}\n"))
    }

    /// The scenario as TOML text with a comment line per field giving its unit and rule
    /// (`scenario/field_docs.rs`); it parses back to the same scenario.
    pub fn to_toml_documented(&self) -> String {
        field_docs::annotate(&self.to_toml())
    }
}
