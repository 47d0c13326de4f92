//! [`ControllerKind`]: the built-in controllers by their public names, and the suggestion for a
//! misspelt one.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// A controller, by its public name (`dnn-ism`, `c30`, ...).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The paper's DNN identifier + integral sliding mode, eqs. (13)-(21) (the default).
    #[default]
    DnnIsm,
    /// `dnn-ism` with a boundary layer `s/(|s| + eps)` instead of `s/|s|`.
    DnnIsmBl,
    /// The integral sliding mode without the DNN (the `W = 0` ablation of `dnn-ism`).
    Ism,
    /// Maghenem, Loria and Panteley, eq. (30) of the paper.
    C30,
    /// Kanayama et al. 1990.
    Kanayama,
    /// Super-twisting sliding mode after Rochel et al. 2022.
    SuperTwisting,
    /// First-order sliding mode of Mera, Rios and Martinez 2020 (extension, not in the paper).
    Fosm,
    /// Approximate linearisation with the textbook gain schedule (extension, not in the paper).
    ApproxLin,
    /// Regulated Pure Pursuit as in Nav2 (a practitioners' baseline, not in the paper).
    Rpp,
    /// Linear time-varying MPC on the tracking-error model, the robot's limits as constraints
    /// (a practitioners' baseline, not in the paper).
    Mpc,
}

impl ControllerKind {
    /// Every controller, in the order `presets` lists them and `compare` runs them by default.
    pub const ALL: [ControllerKind; 10] = [
        ControllerKind::DnnIsm,
        ControllerKind::DnnIsmBl,
        ControllerKind::Ism,
        ControllerKind::C30,
        ControllerKind::Kanayama,
        ControllerKind::SuperTwisting,
        ControllerKind::Fosm,
        ControllerKind::ApproxLin,
        ControllerKind::Rpp,
        ControllerKind::Mpc,
    ];

    /// The public name (CLI, TOML, outputs).
    pub const fn as_str(self) -> &'static str {
        match self {
            ControllerKind::DnnIsm => "dnn-ism",
            ControllerKind::DnnIsmBl => "dnn-ism-bl",
            ControllerKind::Ism => "ism",
            ControllerKind::C30 => "c30",
            ControllerKind::Kanayama => "kanayama",
            ControllerKind::SuperTwisting => "super-twisting",
            ControllerKind::Fosm => "fosm",
            ControllerKind::ApproxLin => "approx-lin",
            ControllerKind::Rpp => "rpp",
            ControllerKind::Mpc => "mpc",
        }
    }

    /// One line saying what the controller is.
    pub const fn description(self) -> &'static str {
        match self {
            ControllerKind::DnnIsm => {
                "the paper's DNN identifier + integral sliding mode (eqs. (13)-(21))"
            }
            ControllerKind::DnnIsmBl => {
                "dnn-ism with a boundary layer s/(|s|+eps) instead of s/|s|"
            }
            ControllerKind::Ism => {
                "the integral sliding mode without DNN (W = 0 ablation of dnn-ism)"
            }
            ControllerKind::C30 => "Maghenem-Loria-Panteley, eq. (30) of the paper",
            ControllerKind::Kanayama => "Kanayama et al. 1990",
            ControllerKind::SuperTwisting => "super-twisting sliding mode after Rochel et al. 2022",
            ControllerKind::Fosm => {
                "first-order sliding mode of Mera, Rios and Martinez 2020 (extension)"
            }
            ControllerKind::ApproxLin => {
                "approximate linearisation, textbook gain schedule (extension)"
            }
            ControllerKind::Rpp => {
                "Regulated Pure Pursuit as in Nav2, Macenski et al. 2023 (baseline)"
            }
            ControllerKind::Mpc => {
                "LTV MPC on the tracking-error model, robot limits as constraints (baseline)"
            }
        }
    }

    /// The `controllers.<section>` table of a scenario holding its parameters.
    pub const fn section(self) -> Section {
        match self {
            ControllerKind::DnnIsm | ControllerKind::DnnIsmBl | ControllerKind::Ism => {
                Section::DnnIsm
            }
            ControllerKind::C30 => Section::C30,
            ControllerKind::Kanayama => Section::Kanayama,
            ControllerKind::SuperTwisting => Section::SuperTwisting,
            ControllerKind::Fosm => Section::Fosm,
            ControllerKind::ApproxLin => Section::ApproxLin,
            ControllerKind::Rpp => Section::Rpp,
            ControllerKind::Mpc => Section::Mpc,
        }
    }

    /// A run label: the name, or `name-suffix` (e.g. `dnn-ism-as-printed`).
    pub fn label(self, suffix: Option<&str>) -> String {
        match suffix {
            None => self.as_str().to_string(),
            Some(s) => format!("{}-{s}", self.as_str()),
        }
    }

    /// The known names, comma separated.
    pub fn known() -> String {
        let names: Vec<&str> = Self::ALL.iter().map(|k| k.as_str()).collect();
        names.join(", ")
    }
}

/// A `controllers.<section>` table of a scenario: the parameters of one or more controllers
/// (`dnn-ism`, `dnn-ism-bl` and `ism` share `dnn_ism`). Its name is the key of
/// [`ControllersCfg`](crate::scenario::ControllersCfg)'s field (a test ties the two).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Section {
    /// `controllers.dnn_ism`.
    DnnIsm,
    /// `controllers.c30`.
    C30,
    /// `controllers.kanayama`.
    Kanayama,
    /// `controllers.super_twisting`.
    SuperTwisting,
    /// `controllers.fosm`.
    Fosm,
    /// `controllers.approx_lin`.
    ApproxLin,
    /// `controllers.rpp`.
    Rpp,
    /// `controllers.mpc`.
    Mpc,
}

impl Section {
    /// Every section, in the order of [`ControllerKind::ALL`].
    pub const ALL: [Section; 8] = [
        Section::DnnIsm,
        Section::C30,
        Section::Kanayama,
        Section::SuperTwisting,
        Section::Fosm,
        Section::ApproxLin,
        Section::Rpp,
        Section::Mpc,
    ];

    /// The table's key under `controllers` (`dnn_ism`, `c30`, ...).
    pub const fn as_str(self) -> &'static str {
        match self {
            Section::DnnIsm => "dnn_ism",
            Section::C30 => "c30",
            Section::Kanayama => "kanayama",
            Section::SuperTwisting => "super_twisting",
            Section::Fosm => "fosm",
            Section::ApproxLin => "approx_lin",
            Section::Rpp => "rpp",
            Section::Mpc => "mpc",
        }
    }
}

impl std::fmt::Display for Section {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Levenshtein distance between two names, case-insensitive (the suggestions for controller,
/// preset and `--design` names).
pub(crate) fn edit_distance(a: &str, b: &str) -> usize {
    strsim::levenshtein(&a.to_lowercase(), &b.to_lowercase())
}

/// The closest known name to a misspelt one, when it is close enough to be a typo.
pub(super) fn suggestion(name: &str) -> Option<ControllerKind> {
    let normalised: String = name
        .to_lowercase()
        .chars()
        .map(|c| if c == '_' || c == ' ' { '-' } else { c })
        .collect();
    ControllerKind::ALL
        .iter()
        .map(|k| {
            let d = edit_distance(&normalised, k.as_str());
            // `supertwisting` for `super-twisting`: also compare without separators.
            let bare = edit_distance(&normalised.replace('-', ""), &k.as_str().replace('-', ""));
            (d.min(bare), *k)
        })
        .filter(|(d, k)| *d <= (k.as_str().len() / 3).max(1))
        .min_by_key(|(d, _)| *d)
        .map(|(_, k)| k)
}

/// The error for an unknown controller name: field `controller`, with a suggestion and the list.
pub fn unknown_controller(name: &str) -> Error {
    let hint = suggestion(name).map_or(String::new(), |k| format!(" (did you mean `{k}`?)"));
    Error::config(
        "controller",
        format!(
            "unknown controller `{name}`{hint}; known: {}",
            ControllerKind::known()
        ),
    )
}

impl std::str::FromStr for ControllerKind {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .iter()
            .copied()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| unknown_controller(s))
    }
}
