//! Controllers from shared libraries: the plugin interface of
//! `crates/neurotrack-capi/include/neurotrack_plugin.h` (version [`PLUGIN_ABI_VERSION`]), loaded
//! with `libloading`, run as a [`UserController`] under the plugin's name.
//!
//! A plugin runs inside this process: a plugin that crashes ends the process, and one that
//! never returns hangs it. What neurotrack checks: the exported symbol, the ABI version, the
//! name (a valid label), and that `create` returns an instance; a non-zero `update` stops the
//! run (a non-finite command: status `diverged`) and is counted in the run's `report`.

use crate::controllers::{ControllerId, UserController};
use crate::error::{BoxError, Error, Result};
use crate::scenario::Scenario;
use neurotrack_core::reference::RefSample;
use neurotrack_core::{Input, Pose};
use std::ffi::{c_char, c_int, c_void, CStr};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The plugin interface's version this build loads.
pub const PLUGIN_ABI_VERSION: u32 = 1;
/// The symbol a plugin exports.
pub const PLUGIN_SYMBOL: &str = "neurotrack_plugin_v1";

/// `nt_plugin_v1` of `neurotrack_plugin.h`.
#[repr(C)]
struct PluginV1 {
    abi_version: u32,
    name: *const c_char,
    create: Option<unsafe extern "C" fn(*const c_char, usize) -> *mut c_void>,
    update:
        Option<unsafe extern "C" fn(*mut c_void, f64, *const f64, *const f64, *mut f64) -> c_int>,
    destroy: Option<unsafe extern "C" fn(*mut c_void)>,
}

/// A loaded plugin: its library (kept loaded while any of its controllers lives), its table
/// and its name.
#[derive(Clone)]
pub struct Plugin {
    /// Keeps the library loaded while the table and any instance live.
    _lib: Arc<libloading::Library>,
    table: *const PluginV1,
    name: String,
    path: PathBuf,
}

// The table is static data of the library, which `lib` keeps loaded; the header requires
// instances to be independent of each other (see the module's documentation).
unsafe impl Send for Plugin {}
unsafe impl Sync for Plugin {}

impl Plugin {
    /// Load the plugin at `path` and check its interface: the symbol, the ABI version, the
    /// name (a valid label, not a built-in controller's), the three functions.
    pub fn load(path: &Path) -> Result<Self> {
        let bad = |rule: String| Error::config("plugin", format!("{}: {rule}", path.display()));
        // SAFETY: loading runs the library's initialisers: a plugin is trusted code (the
        // module's documentation says what a faulty one does).
        let lib = unsafe { libloading::Library::new(path) }
            .map_err(|e| bad(format!("cannot be loaded: {e}")))?;
        let table = {
            // SAFETY: the symbol's type is the header's `const nt_plugin_v1 *(*)(void)`.
            let get: libloading::Symbol<unsafe extern "C" fn() -> *const PluginV1> =
                unsafe { lib.get(PLUGIN_SYMBOL.as_bytes()) }.map_err(|_| {
                    bad(format!(
                        "does not export `{PLUGIN_SYMBOL}` (see neurotrack_plugin.h)"
                    ))
                })?;
            unsafe { get() }
        };
        if table.is_null() {
            return Err(bad(format!("`{PLUGIN_SYMBOL}()` returned NULL")));
        }
        // SAFETY: non-NULL, and the header makes it a static `nt_plugin_v1`.
        let t = unsafe { &*table };
        if t.abi_version != PLUGIN_ABI_VERSION {
            return Err(bad(format!(
                "its plugin ABI version is {}, this neurotrack loads version {PLUGIN_ABI_VERSION}: rebuild it against this neurotrack_plugin.h",
                t.abi_version
            )));
        }
        if t.create.is_none() || t.update.is_none() || t.destroy.is_none() || t.name.is_null() {
            return Err(bad("a NULL name, create, update or destroy".into()));
        }
        // SAFETY: a NUL-terminated static string by the header; read at most 65 bytes.
        let name = unsafe { bounded_str(t.name, crate::controllers::MAX_LABEL_BYTES + 1) }
            .ok_or_else(|| bad("its name is not a short UTF-8 string".into()))?;
        ControllerId::user(&name).map_err(|e| bad(format!("its name: {e}")))?;
        Ok(Self {
            _lib: Arc::new(lib),
            table,
            name,
            path: path.to_path_buf(),
        })
    }

    /// The plugin's name (its controller's label).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// A controller of the plugin (its instance is made by `create` at the run's reset).
    pub fn controller(&self) -> PluginController {
        PluginController {
            plugin: self.clone(),
            instance: std::ptr::null_mut(),
            failed_updates: 0,
            last_code: 0,
        }
    }
}

impl std::fmt::Debug for Plugin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Plugin")
            .field("name", &self.name)
            .field("path", &self.path)
            .finish()
    }
}

/// `p` as UTF-8 when it has a NUL within `max` bytes.
///
/// # Safety
/// `p` points to readable memory up to its NUL or `max` bytes.
unsafe fn bounded_str(p: *const c_char, max: usize) -> Option<String> {
    let bytes = p.cast::<u8>();
    let len = (0..max).find(|&i| unsafe { *bytes.add(i) } == 0)?;
    let s = unsafe { CStr::from_bytes_with_nul(std::slice::from_raw_parts(bytes, len + 1)) };
    s.ok()?.to_str().ok().map(str::to_string)
}

/// One instance of a plugin's controller.
pub struct PluginController {
    plugin: Plugin,
    instance: *mut c_void,
    failed_updates: u64,
    last_code: c_int,
}

// One thread at a time uses an instance (the header's rule); its library stays loaded.
unsafe impl Send for PluginController {}

impl PluginController {
    fn table(&self) -> &PluginV1 {
        // SAFETY: checked by `Plugin::load`; the library is kept loaded by `plugin.lib`.
        unsafe { &*self.plugin.table }
    }

    fn destroy(&mut self) {
        if !self.instance.is_null() {
            if let Some(d) = self.table().destroy {
                // SAFETY: an instance from this plugin's `create`, destroyed once.
                unsafe { d(self.instance) };
            }
            self.instance = std::ptr::null_mut();
        }
    }
}

impl UserController for PluginController {
    fn reset(&mut self, scn: &Scenario) -> std::result::Result<(), BoxError> {
        self.destroy();
        let toml = scn.to_toml();
        let Some(create) = self.table().create else {
            return Err("the plugin has no create".into());
        };
        // SAFETY: the text is valid for the call; the header says it is not NUL-terminated.
        self.instance = unsafe { create(toml.as_ptr().cast(), toml.len()) };
        (self.failed_updates, self.last_code) = (0, 0);
        if self.instance.is_null() {
            return Err(format!(
                "plugin `{}` refused the scenario (create returned NULL)",
                self.plugin.name
            )
            .into());
        }
        Ok(())
    }

    fn update(&mut self, t: f64, pose: Pose, r: &RefSample) -> Input {
        let nan = Input {
            v: f64::NAN,
            omega: f64::NAN,
        };
        if self.instance.is_null() {
            return nan;
        }
        let p = [pose.x, pose.y, pose.theta];
        let rf = [r.x_d, r.y_d, r.theta_d, r.v_d, r.omega_d];
        let mut cmd = [f64::NAN; 2];
        let Some(update) = self.table().update else {
            return nan;
        };
        // SAFETY: the instance is live; the arrays have the header's sizes.
        let code = unsafe { update(self.instance, t, p.as_ptr(), rf.as_ptr(), cmd.as_mut_ptr()) };
        if code != 0 {
            self.failed_updates += 1;
            self.last_code = code;
            return nan;
        }
        Input {
            v: cmd[0],
            omega: cmd[1],
        }
    }

    fn report(&self) -> Option<serde_json::Value> {
        Some(serde_json::json!({
            "plugin": self.plugin.path.display().to_string(),
            "failed_updates": self.failed_updates,
            "last_code": self.last_code,
        }))
    }
}

impl Drop for PluginController {
    fn drop(&mut self) {
        self.destroy();
    }
}
