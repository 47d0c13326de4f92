//! Your controller in every command: a [`UserController`] runs in [`run_user`](crate::run_user)
//! and [`compare_all`](crate::compare_all) next to the built-in kinds, under a label of your
//! choice ([`ControllerId::User`]) in every output.

use super::{ControllerKind, Reporting};
use crate::error::{BoxError, Error, Result};
use crate::scenario::Scenario;
use neurotrack_core::controllers::{Context, Controller, Fault};
use neurotrack_core::reference::RefSample;
use neurotrack_core::{Input, Pose};
use serde::Serialize;

/// The longest label of a user controller, bytes.
pub const MAX_LABEL_BYTES: usize = 64;

/// A tracking controller of your own: a reset from the scenario, then an update from the time,
/// the measured pose and the reference sample to a command, sampled as the built-in laws are
/// (every step, or every control period of the scenario's `[robot]`), its command held in
/// between.
pub trait UserController: Send {
    /// Called once before a run with its scenario (validated); an error refuses the run.
    fn reset(&mut self, scn: &Scenario) -> std::result::Result<(), BoxError> {
        let _ = scn;
        Ok(())
    }
    /// The command at `t` for the measured `pose` and the reference sample `r`.
    fn update(&mut self, t: f64, pose: Pose, r: &RefSample) -> Input;
    /// A report of its own, written into the run's metrics.json under `report`.
    fn report(&self) -> Option<serde_json::Value> {
        None
    }
}

/// A controller lent to a run: the caller keeps it (and what it recorded) afterwards.
impl<U: UserController + ?Sized> UserController for &mut U {
    fn reset(&mut self, scn: &Scenario) -> std::result::Result<(), BoxError> {
        (**self).reset(scn)
    }
    fn update(&mut self, t: f64, pose: Pose, r: &RefSample) -> Input {
        (**self).update(t, pose, r)
    }
    fn report(&self) -> Option<serde_json::Value> {
        (**self).report()
    }
}

impl<U: UserController + ?Sized> UserController for Box<U> {
    fn reset(&mut self, scn: &Scenario) -> std::result::Result<(), BoxError> {
        (**self).reset(scn)
    }
    fn update(&mut self, t: f64, pose: Pose, r: &RefSample) -> Input {
        (**self).update(t, pose, r)
    }
    fn report(&self) -> Option<serde_json::Value> {
        (**self).report()
    }
}

/// A run's controller: a built-in kind, or a user controller by its label.
#[derive(Clone, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ControllerId {
    /// A built-in controller.
    Builtin(ControllerKind),
    /// A user controller, by its label.
    User(String),
}

impl ControllerId {
    /// A user controller's label, checked: 1 to [`MAX_LABEL_BYTES`] bytes of ASCII letters,
    /// digits, `-`, `_` and `.`, and not a built-in controller's name.
    pub fn user(label: &str) -> Result<Self> {
        let ok = !label.is_empty()
            && label.len() <= MAX_LABEL_BYTES
            && label
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b"-_.".contains(&b));
        if !ok {
            return Err(Error::config(
                "label",
                format!("a user controller's label is 1 to {MAX_LABEL_BYTES} ASCII letters, digits, '-', '_' or '.'"),
            ));
        }
        if label.parse::<ControllerKind>().is_ok() {
            return Err(Error::config(
                "label",
                format!("`{label}` is a built-in controller's name: give your controller another"),
            ));
        }
        Ok(ControllerId::User(label.to_string()))
    }

    /// The built-in kind, if it is one.
    pub fn kind(&self) -> Option<ControllerKind> {
        match self {
            ControllerId::Builtin(k) => Some(*k),
            ControllerId::User(_) => None,
        }
    }

    /// The name written in outputs: the kind's name or the label.
    pub fn as_str(&self) -> &str {
        match self {
            ControllerId::Builtin(k) => k.as_str(),
            ControllerId::User(l) => l,
        }
    }
}

impl From<ControllerKind> for ControllerId {
    fn from(k: ControllerKind) -> Self {
        ControllerId::Builtin(k)
    }
}

impl PartialEq<ControllerKind> for ControllerId {
    fn eq(&self, k: &ControllerKind) -> bool {
        self.kind() == Some(*k)
    }
}

impl std::fmt::Display for ControllerId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl ControllerId {
    /// The id of a name read back (runs.csv, sweep.json): a built-in kind's name is that kind,
    /// any other must be a valid user label.
    pub fn parse(name: &str) -> Result<Self> {
        match name.parse::<ControllerKind>() {
            Ok(k) => Ok(ControllerId::Builtin(k)),
            Err(_) => ControllerId::user(name),
        }
    }
}

impl<'de> serde::Deserialize<'de> for ControllerId {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        ControllerId::parse(&s).map_err(serde::de::Error::custom)
    }
}

impl Serialize for ControllerId {
    fn serialize<S: serde::Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        s.serialize_str(self.as_str())
    }
}

/// A [`UserController`] as the core's [`Controller`] (no internal state, nothing held): the
/// simulator samples it as any stateless law; a non-finite command stops the run (`diverged`,
/// naming the input).
pub struct UserLaw<U>(pub U);

impl<U: UserController> Controller for UserLaw<U> {
    type State = ();
    type Hold = ();

    fn init(&mut self, _: &Context) -> std::result::Result<(), Fault> {
        Ok(())
    }

    fn sample(&mut self, ctx: &Context, _: &()) -> std::result::Result<(Input, ()), Fault> {
        let u = self.0.update(ctx.t, ctx.pose, &ctx.r);
        if u.v.is_finite() && u.omega.is_finite() {
            Ok((u, ()))
        } else {
            Err(Fault::NonFinite)
        }
    }

    fn rate(&self, _: &Context, _: &(), _: &(), _: &Input) -> std::result::Result<(), Fault> {
        Ok(())
    }
}

impl<U: UserController> Reporting for UserLaw<U> {
    fn user_report(&self) -> Option<serde_json::Value> {
        self.0.report()
    }
}
