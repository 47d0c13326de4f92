//! The native module `neurotrack._native` of the Python package `neurotrack`.
//!
//! This file converts between Python and Rust and maps errors to the package's exceptions; every
//! call into the library goes through [`bridge`]. The public Python API (docstrings, result
//! classes, exceptions) is `python/neurotrack/__init__.py`, which wraps this module.

pub mod bridge;

use bridge::{AnyLoop, DesignSource, RunRequest};
use neurotrack::design::GainSource;
use neurotrack::{Error, Progress};
use neurotrack_core::reference::RefSample;
use neurotrack_core::Pose;
use neurotrack_core::{LoopConfig, LoopError, MeasurementHold};
use numpy::PyArray1;
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use std::io::{Read, Write};
use std::os::fd::{AsRawFd, FromRawFd};
use std::os::unix::net::UnixStream;
use std::panic::AssertUnwindSafe;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

/// The exception class `name` of `neurotrack._errors`.
fn exc<'py>(py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
    py.import("neurotrack._errors")?.getattr(name)
}

/// Each message through Python's `warnings.warn` with the category
/// `neurotrack.NeurotrackWarning` (a filter that turns warnings into errors raises here).
fn warn_all(py: Python<'_>, messages: &[String]) -> PyResult<()> {
    if messages.is_empty() {
        return Ok(());
    }
    let category = exc(py, "NeurotrackWarning")?;
    for m in messages {
        let m = std::ffi::CString::new(m.replace('\0', " ")).unwrap_or_default();
        PyErr::warn(py, &category, &m, 2)?;
    }
    Ok(())
}

/// A library error as the package's exception, with its fields as attributes; the error's
/// sources are joined into the message as the CLI prints them (`e.to_string()` already does).
fn lib_err(py: Python<'_>, e: Error) -> PyErr {
    // In Python's terms: the CLI's flag is the functions' keyword argument.
    let msg = e.to_string().replace("pass --force", "pass force=True");
    let made =
        match &e {
            Error::Config { field, rule } => {
                exc(py, "ConfigError").and_then(|c| c.call1((msg, field.as_str(), rule.as_str())))
            }
            Error::Parse { what, source } => exc(py, "ParseError")
                .and_then(|c| c.call1((msg, what.as_str(), source.to_string()))),
            Error::Json { what, source } => exc(py, "ParseError")
                .and_then(|c| c.call1((msg, what.as_str(), source.to_string()))),
            Error::Io { path, source } => exc(py, "OutputError")
                .and_then(|c| c.call1((msg, path.clone(), source.to_string()))),
            Error::Csv { path, source } => exc(py, "OutputError")
                .and_then(|c| c.call1((msg, path.clone(), source.to_string()))),
            Error::DesignInfeasible { .. } | Error::Design { .. } => {
                exc(py, "DesignInfeasible").and_then(|c| c.call1((msg,)))
            }
            Error::Cancelled => return pyo3::exceptions::PyKeyboardInterrupt::new_err(msg),
            _ => exc(py, "NeurotrackError").and_then(|c| c.call1((msg,))),
        };
    match made {
        Ok(obj) => PyErr::from_value(obj),
        Err(e) => e,
    }
}

/// The library's [`Progress`] for work started from Python's main thread: `cancelled()` reads,
/// without the GIL and without blocking, the socket that Python's C-level signal handler writes
/// each signal's number to (`signal.set_wakeup_fd`); a SIGINT (Ctrl-C) cancels the work. The
/// library polls it every 4096 simulation steps and before every sweep run, from any thread.
struct SignalWatch {
    /// The read end of the wakeup socket (non-blocking).
    read: UnixStream,
    /// A SIGINT was seen.
    interrupted: AtomicBool,
    /// Every signal number read, to hand on to the wakeup fd that was installed before.
    seen: Mutex<Vec<u8>>,
}

impl Progress for SignalWatch {
    fn cancelled(&self) -> bool {
        if self.interrupted.load(Ordering::Relaxed) {
            return true;
        }
        let mut buf = [0u8; 64];
        // Non-blocking: `Err(WouldBlock)` when no signal arrived (one syscall, ~1 us).
        while let Ok(n @ 1..) = (&self.read).read(&mut buf) {
            if buf[..n].contains(&SIGINT) {
                self.interrupted.store(true, Ordering::Relaxed);
            }
            if let Ok(mut seen) = self.seen.lock() {
                seen.extend_from_slice(&buf[..n]);
            }
        }
        self.interrupted.load(Ordering::Relaxed)
    }
}

/// SIGINT's number (2 on every Unix), as the wakeup fd receives it.
const SIGINT: u8 = 2;

/// Never cancels: work started from a thread other than Python's main thread (signals are
/// delivered to the main thread only; Ctrl-C there interrupts whatever it is doing).
struct NoCancel;

impl Progress for NoCancel {}

/// Run `work` with the GIL released, on the calling thread (no thread is started, so a run from
/// Python costs what the library's run costs). On Python's main thread, the work watches
/// Python's signal wakeup fd: Ctrl-C cancels it within one poll of the library (4096 steps, a
/// few ms) and the KeyboardInterrupt of Python's handler is raised; other signals' Python
/// handlers run when the work returns. The wakeup fd installed before (asyncio's, say) is
/// restored and receives the signal numbers seen meanwhile.
fn detach_cancellable<T, F>(py: Python<'_>, work: F) -> PyResult<T>
where
    T: Send,
    F: FnOnce(&dyn Progress) -> Result<T, Error> + Send,
{
    let threading = py.import("threading")?;
    let main_thread = threading
        .call_method0("current_thread")?
        .is(&threading.call_method0("main_thread")?);
    if !main_thread {
        return py.detach(|| work(&NoCancel)).map_err(|e| lib_err(py, e));
    }
    let io = |e: std::io::Error| PyOSError::new_err(format!("the signal wakeup socket: {e}"));
    let (read, write) = UnixStream::pair().map_err(io)?;
    read.set_nonblocking(true).map_err(io)?;
    write.set_nonblocking(true).map_err(io)?;
    let signal = py.import("signal")?;
    // Not available (a ValueError, e.g. in a sub-interpreter): run without Ctrl-C rather than
    // fail. Any other exception (a KeyboardInterrupt raised by a signal handler that ran just
    // now) is the caller's, and is raised.
    let old = match signal
        .call_method1("set_wakeup_fd", (write.as_raw_fd(),))
        .and_then(|o| o.extract::<i64>())
    {
        Ok(old) => old,
        Err(e) if e.is_instance_of::<PyValueError>(py) => {
            return py.detach(|| work(&NoCancel)).map_err(|e| lib_err(py, e));
        }
        Err(e) => return Err(e),
    };
    // A signal that arrived before the wakeup fd was ours went to the previous one (or nowhere):
    // run its Python handler now (Ctrl-C: KeyboardInterrupt, before any work is done).
    if let Err(e) = py.check_signals() {
        restore_wakeup_fd(&signal, old, write)?;
        return Err(e);
    }
    let watch = SignalWatch {
        read,
        interrupted: AtomicBool::new(false),
        seen: Mutex::new(Vec::new()),
    };
    // A panic of the work (caught by PyO3 as a PanicException) must not skip the restore below.
    let out = std::panic::catch_unwind(AssertUnwindSafe(|| py.detach(|| work(&watch))));
    let restored = restore_wakeup_fd(&signal, old, write);
    let out = out.unwrap_or_else(|panic| std::panic::resume_unwind(panic));
    restored?;
    // Signals that arrived after the last poll are still in the socket.
    watch.cancelled();
    let seen = watch.seen.into_inner().unwrap_or_default();
    if old >= 0 && !seen.is_empty() {
        // SAFETY: `old` is the descriptor that `set_wakeup_fd` returned as installed and that
        // Python's own C handler writes to after the restore above; it is borrowed, never
        // closed (ManuallyDrop). If its owner has closed it meanwhile, the write fails (EBADF)
        // or reaches the descriptor that reuses the number, as Python's handler itself would.
        let mut prev = std::mem::ManuallyDrop::new(unsafe { UnixStream::from_raw_fd(old as i32) });
        let _ = prev.write(&seen);
    }
    // Run the Python handlers of the signals received (Ctrl-C: KeyboardInterrupt).
    py.check_signals()?;
    out.map_err(|e| lib_err(py, e))
}

/// Give Python back the wakeup fd `old` it had before [`detach_cancellable`] installed `write`.
/// If that fails, `write` (still Python's wakeup fd) is leaked, not closed: Python's C signal
/// handler must never write to a closed descriptor, or to whatever later reuses its number.
fn restore_wakeup_fd(signal: &Bound<'_, PyModule>, old: i64, write: UnixStream) -> PyResult<()> {
    match signal.call_method1("set_wakeup_fd", (old,)) {
        Ok(_) => Ok(()),
        Err(e) => {
            std::mem::forget(write);
            Err(e)
        }
    }
}

/// A Python value as a TOML value (bool, int, float, str, list/tuple, dict), for the dotted
/// path `field`. Bounded: at most [`bridge::MAX_VALUE_DEPTH`] lists/dicts deep (so a value that
/// contains itself is refused, not followed) and [`bridge::MAX_VALUE_UNITS`] units in all,
/// counted in `budget` (shared by the edits of one `update`) before anything is copied.
/// A bound exceeded, or an int outside the 64-bit range, is a ConfigError naming `field`.
fn to_toml(v: &Bound<'_, PyAny>, field: &str, budget: &mut usize) -> PyResult<toml::Value> {
    let mut at = String::new();
    to_toml_at(v, field, &mut at, 0, budget)
}

/// [`to_toml`] of the item at `at` (e.g. `[2].amp`) inside the value of `field`, `depth` lists
/// and dicts down.
fn to_toml_at(
    v: &Bound<'_, PyAny>,
    field: &str,
    at: &mut String,
    depth: usize,
    budget: &mut usize,
) -> PyResult<toml::Value> {
    let py = v.py();
    let refuse = |at: &str, rule: String| -> PyErr {
        let place = if at.is_empty() {
            String::new()
        } else {
            format!("the item {at} of the value: ")
        };
        lib_err(py, Error::config(field, format!("{place}{rule}")))
    };
    let spend = |budget: &mut usize, units: usize, at: &str| -> PyResult<()> {
        match budget.checked_sub(units) {
            Some(left) => {
                *budget = left;
                Ok(())
            }
            None => Err(refuse(
                at,
                format!(
                    "the value is larger than a scenario file may be: more than {} units (one per number, list, dict and character)",
                    bridge::MAX_VALUE_UNITS
                ),
            )),
        }
    };
    spend(budget, 1, at)?;
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return match v.extract::<i64>() {
            Ok(i) => Ok(toml::Value::Integer(i)),
            Err(_) => Err(refuse(
                at,
                format!(
                    "{} is outside the range of a 64-bit integer ({} to {}); give a float for a larger magnitude",
                    int_text(v),
                    i64::MIN,
                    i64::MAX
                ),
            )),
        };
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        // Counted by its characters before it is copied.
        spend(budget, v.len()?, at)?;
        return Ok(toml::Value::String(v.extract()?));
    }
    // numpy arrays and scalars of bools, integers and floats: their Python values (`tolist()`:
    // a bool, an int or a float, or nested lists), refused by their size before they are copied.
    if v.hasattr("dtype")? && v.hasattr("tolist")? && v.hasattr("size")? {
        let kind: String = v.getattr("dtype")?.getattr("kind")?.extract()?;
        if matches!(kind.as_str(), "b" | "i" | "u" | "f") {
            let size: usize = v.getattr("size")?.extract()?;
            spend(budget, size, at)?;
            let plain = v.call_method0("tolist")?;
            return to_toml_at(&plain, field, at, depth, budget);
        }
    }
    let container = v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>();
    if container || v.is_instance_of::<PyDict>() {
        if depth >= bridge::MAX_VALUE_DEPTH {
            return Err(refuse(
                at,
                format!(
                    "the value nests lists and dicts more than {} deep (a list or dict that contains itself never ends)",
                    bridge::MAX_VALUE_DEPTH
                ),
            ));
        }
        // Refused by its length before any item is read.
        spend(budget, v.len()?, at)?;
    }
    if container {
        let mut items = Vec::with_capacity(v.len()?);
        for (i, x) in v.try_iter()?.enumerate() {
            let len = at.len();
            at.push_str(&format!("[{i}]"));
            items.push(to_toml_at(&x?, field, at, depth + 1, budget)?);
            at.truncate(len);
        }
        return Ok(toml::Value::Array(items));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        // A copy of the items: a value's `__float__` may change the dict while it is read.
        for item in d.items().iter() {
            let (k, x): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item.extract()?;
            let k: String = k.extract().map_err(|_| {
                PyTypeError::new_err(format!(
                    "{field}: the keys of a dict in a scenario value must be str"
                ))
            })?;
            spend(budget, k.len(), at)?;
            let len = at.len();
            at.push('.');
            at.push_str(&k);
            let value = to_toml_at(&x, field, at, depth + 1, budget)?;
            at.truncate(len);
            t.insert(k, value);
        }
        return Ok(toml::Value::Table(t));
    }
    // numpy scalars and other numbers: anything with __float__.
    if let Ok(x) = v.extract::<f64>() {
        return Ok(toml::Value::Float(x));
    }
    Err(PyTypeError::new_err(format!(
        "a scenario value must be a bool, int, float, str, list or dict, not {}",
        v.get_type().name()?
    )))
}

/// An int for a message: its decimal digits, shortened to 40 characters (Python refuses to
/// print ints of more than 4300 digits: then its size in bits).
fn int_text(v: &Bound<'_, PyAny>) -> String {
    match v.str() {
        Ok(s) => {
            let s = s.to_string_lossy().into_owned();
            if s.len() > 40 {
                format!("{}... ({} digits)", &s[..20], s.len())
            } else {
                s
            }
        }
        Err(_) => {
            let bits = v
                .call_method0("bit_length")
                .and_then(|b| b.extract::<u64>())
                .unwrap_or(0);
            format!("an int of {bits} bits")
        }
    }
}

/// A complete scenario: reference, disturbances, initial pose, horizon and controllers.
///
/// Build it with `Scenario.preset(name)`, `Scenario.from_toml(text)` or
/// `Scenario.from_file(path)`; change fields with `set(path, value)`. Pickles as its TOML text.
#[pyclass(name = "Scenario", module = "neurotrack._native")]
#[derive(Clone)]
struct PyScenario {
    inner: neurotrack::Scenario,
}

#[pymethods]
impl PyScenario {
    /// An embedded preset (see `neurotrack.presets()`); ConfigError for an unknown name.
    #[staticmethod]
    fn preset(py: Python<'_>, name: &str) -> PyResult<Self> {
        bridge::preset(name)
            .map(|inner| Self { inner })
            .map_err(|e| lib_err(py, e))
    }

    /// A scenario from TOML text, read as `--config` reads a file (`base = "preset"` resolved,
    /// unknown keys and wrong types rejected: ParseError; more than the 1 MiB of a file:
    /// ConfigError).
    #[staticmethod]
    fn from_toml(py: Python<'_>, text: &str) -> PyResult<Self> {
        py.detach(|| bridge::from_toml(text))
            .map(|inner| Self { inner })
            .map_err(|e| lib_err(py, e))
    }

    /// A scenario file, as `--config` reads it (OutputError if it cannot be read or is not a
    /// regular file). Read without the GIL.
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        py.detach(|| bridge::from_file(&path))
            .map(|inner| Self { inner })
            .map_err(|e| lib_err(py, e))
    }

    /// The complete scenario as TOML text. `comments=True` puts a `# path: unit; rule` line
    /// before every documented field (as `neurotrack presets --show` prints it); the text parses
    /// back to the same scenario either way.
    #[pyo3(signature = (comments=false))]
    fn to_toml(&self, comments: bool) -> String {
        if comments {
            self.inner.to_toml_documented()
        } else {
            bridge::to_toml(&self.inner)
        }
    }

    /// One field by its dotted path (as `get` takes it): `{"path", "value", "doc"}`, with `doc`
    /// the field's unit and rule as the CLI documents them (`neurotrack presets --show`), or None
    /// for a field without a documentation line. ConfigError for an unknown path.
    fn describe<'py>(&self, py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyDict>> {
        let value = self.get(py, path)?;
        let d = PyDict::new(py);
        d.set_item("path", path)?;
        d.set_item("value", value)?;
        d.set_item("doc", neurotrack::scenario::field_doc(path))?;
        Ok(d)
    }

    /// An HTML table of the scenario's top-level fields and their documentation (Jupyter).
    fn _repr_html_(&self) -> String {
        bridge::scenario_html(&self.inner)
    }

    /// The value of one field by its dotted path (as `set` takes it; numeric components index
    /// arrays), as Python data (float, int, bool, str, list, dict) of the complete scenario;
    /// ConfigError for an unknown path, naming the keys known where it stops.
    fn get<'py>(&self, py: Python<'py>, path: &str) -> PyResult<Bound<'py, PyAny>> {
        let text = bridge::get_json(&self.inner, path).map_err(|e| lib_err(py, e))?;
        py.import("json")?.call_method1("loads", (text,))
    }

    /// The complete scenario as a dict (the table `to_toml` prints; `from_dict` reads it back).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.get(py, "")
    }

    /// A scenario from a dict of its fields (complete, as `to_dict` gives it, or partial with
    /// `base`), read as `from_toml` reads a file (unknown keys and wrong types: ParseError;
    /// `check()` validates the rules).
    #[staticmethod]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyAny>) -> PyResult<Self> {
        let text: String = py.import("json")?.call_method1("dumps", (d,))?.extract()?;
        py.detach(|| bridge::from_json(&text))
            .map(|inner| Self { inner })
            .map_err(|e| lib_err(py, e))
    }

    /// Set one field by its dotted path (e.g. `"disturbance.d2.offset"`; numeric components
    /// index arrays: `"disturbance.d1.sines.0.amp"`), then validate the whole scenario as the CLI
    /// does. On error (ConfigError with `.field` and `.rule`) the scenario is unchanged.
    fn set(&mut self, py: Python<'_>, path: String, value: &Bound<'_, PyAny>) -> PyResult<()> {
        bridge::check_path(&path).map_err(|e| lib_err(py, e))?;
        let mut budget = bridge::MAX_VALUE_UNITS;
        let v = to_toml(value, &path, &mut budget)?;
        bridge::set_paths(&mut self.inner, vec![(path, v)]).map_err(|e| lib_err(py, e))
    }

    /// Use a design (a dict as `design()` returns it, or its JSON text): everything it implies,
    /// the gain `K` of Theorem 2 and `nominal_sign = 1` (`u0 = +K e`), as `run(design=...)` does.
    /// Raises ConfigError if the design has no solved `K`; the scenario is then unchanged.
    fn apply_design(&mut self, py: Python<'_>, design: &Bound<'_, PyAny>) -> PyResult<()> {
        let text: String = match design.extract::<String>() {
            Ok(t) => t,
            Err(_) => py
                .import("json")?
                .call_method1("dumps", (design,))?
                .extract()?,
        };
        let k = neurotrack::design::k_from_json(&text, "design").map_err(|e| lib_err(py, e))?;
        let mut scn = self.inner.clone();
        neurotrack::design::apply_k(&mut scn, &k);
        scn.check().map_err(|e| lib_err(py, e))?;
        self.inner = scn;
        Ok(())
    }

    /// Set several dotted paths (a dict or (path, value) pairs), validated once at the end.
    fn update(&mut self, py: Python<'_>, edits: &Bound<'_, PyAny>) -> PyResult<()> {
        let edits: Vec<(String, Bound<'_, PyAny>)> = if edits.is_instance_of::<PyDict>() {
            edits
                .call_method0("items")?
                .try_iter()?
                .map(|i| i?.extract())
                .collect::<PyResult<_>>()?
        } else {
            edits.extract()?
        };
        if edits.len() > bridge::MAX_VALUE_UNITS {
            return Err(lib_err(
                py,
                Error::config(
                    "edits",
                    format!(
                        "{} edits are more than the {} a scenario file may hold",
                        edits.len(),
                        bridge::MAX_VALUE_UNITS
                    ),
                ),
            ));
        }
        let mut budget = bridge::MAX_VALUE_UNITS;
        let mut converted = Vec::with_capacity(edits.len());
        for (p, v) in edits {
            bridge::check_path(&p).map_err(|e| lib_err(py, e))?;
            let v = to_toml(&v, &p, &mut budget)?;
            converted.push((p, v));
        }
        let edits = converted;
        bridge::set_paths(&mut self.inner, edits).map_err(|e| lib_err(py, e))
    }

    /// Validate as `neurotrack run` does before simulating (ConfigError).
    fn check(&self, py: Python<'_>) -> PyResult<()> {
        bridge::check(&self.inner)
            .map(|_| ())
            .map_err(|e| lib_err(py, e))
    }

    /// An independent copy.
    fn copy(&self) -> Self {
        self.clone()
    }

    /// The reference sample `(x_d, y_d, theta_d, v_d, omega_d)` at `t`, for
    /// `ControlLoop.update`; `theta_d` defaults to the continuous heading of eq. (3) that the
    /// simulator integrates (the tangent angle followed from t = 0, not wrapped). The loop takes
    /// any representative modulo 2 pi (the one nearest its previous update's).
    #[pyo3(signature = (t, theta_d=None))]
    fn reference(
        &self,
        py: Python<'_>,
        t: f64,
        theta_d: Option<f64>,
    ) -> PyResult<(f64, f64, f64, f64, f64)> {
        let r = bridge::reference_sample(&self.inner, t, theta_d).map_err(|e| lib_err(py, e))?;
        Ok((r.x_d, r.y_d, r.theta_d, r.v_d, r.omega_d))
    }

    /// The reference's heading at t = 0 (the simulator's initial theta_d).
    fn theta_d0(&self, py: Python<'_>) -> PyResult<f64> {
        bridge::theta_d0(&self.inner).map_err(|e| lib_err(py, e))
    }

    /// The scenario's name (reported in every output).
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }
    /// Its one-line description.
    #[getter]
    fn description(&self) -> String {
        self.inner.description.clone()
    }
    /// The horizon T, s.
    #[getter]
    fn duration(&self) -> f64 {
        self.inner.duration
    }
    /// The integration step and control period, s.
    #[getter]
    fn dt(&self) -> f64 {
        self.inner.dt
    }
    /// The start of the metrics window [t_w, T], s.
    #[getter]
    fn window_start(&self) -> f64 {
        self.inner.window_start
    }
    /// The controller run when none is named.
    #[getter]
    fn controller(&self) -> String {
        self.inner.controller.as_str().to_string()
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let f = py.import("neurotrack")?.getattr("_scenario_from_toml")?;
        Ok((f, (self.inner.to_toml(),)))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .extract::<PyRef<'_, PyScenario>>()
            .is_ok_and(|o| o.inner == self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario(name={:?}, controller={:?}, duration={}, dt={})",
            self.inner.name,
            self.inner.controller.as_str(),
            self.inner.duration,
            self.inner.dt
        )
    }
}

/// Run a scenario: `(metrics.json text, series columns)`.
/// A Python object with `update(t, pose, ref) -> (v, omega)` (and maybe `reset(scenario)`) as
/// a [`neurotrack::UserController`]: each sample calls it with the GIL held; the first
/// exception (or a result that is not two floats) is kept with its time and stops the run (a
/// NaN command), and `run` raises it afterwards.
struct PyController {
    obj: Py<PyAny>,
    error: Option<(f64, PyErr)>,
    /// Where a sweep's controllers put their first exception (with the label).
    shared: Option<(SharedError, String)>,
}

/// The first exception of a sweep's Python controllers: `(label, t, exception)`.
type SharedError = std::sync::Arc<Mutex<Option<(String, f64, PyErr)>>>;

impl PyController {
    /// Keep the exception raised at `t`: in the sweep's slot (the first one only), else here.
    fn keep(&mut self, t: f64, e: PyErr) {
        match &self.shared {
            Some((slot, label)) => {
                let mut slot = slot.lock().unwrap_or_else(|p| p.into_inner());
                if slot.is_none() {
                    *slot = Some((label.clone(), t, e));
                }
                drop(slot);
                self.error = Some((t, PyValueError::new_err("kept in the sweep's slot")));
            }
            None => self.error = Some((t, e)),
        }
    }
}

/// A sweep's Python controller whose factory raised: its runs are refused at their reset.
struct FactoryRaised(String);

impl neurotrack::UserController for FactoryRaised {
    fn reset(&mut self, _: &neurotrack::Scenario) -> Result<(), neurotrack::BoxError> {
        Err(self.0.clone().into())
    }
    fn update(&mut self, _: f64, _: Pose, _: &RefSample) -> neurotrack_core::Input {
        neurotrack_core::Input {
            v: f64::NAN,
            omega: f64::NAN,
        }
    }
}

impl neurotrack::UserController for PyController {
    fn reset(&mut self, scn: &neurotrack::Scenario) -> Result<(), neurotrack::BoxError> {
        Python::attach(|py| {
            let obj = self.obj.bind(py);
            if obj.hasattr("reset")? {
                let s = Py::new(py, PyScenario { inner: scn.clone() })?;
                obj.call_method1("reset", (s,))?;
            }
            Ok::<(), PyErr>(())
        })
        .map_err(|e| {
            let msg = e.to_string();
            self.keep(0.0, e);
            msg.into()
        })
    }

    fn update(&mut self, t: f64, pose: Pose, r: &RefSample) -> neurotrack_core::Input {
        if self.error.is_some() {
            return neurotrack_core::Input {
                v: f64::NAN,
                omega: f64::NAN,
            };
        }
        let got = Python::attach(|py| {
            self.obj
                .bind(py)
                .call_method1(
                    "update",
                    (
                        t,
                        (pose.x, pose.y, pose.theta),
                        (r.x_d, r.y_d, r.theta_d, r.v_d, r.omega_d),
                    ),
                )?
                .extract::<(f64, f64)>()
        });
        match got {
            Ok((v, omega)) => neurotrack_core::Input { v, omega },
            Err(e) => {
                self.keep(t, e);
                neurotrack_core::Input {
                    v: f64::NAN,
                    omega: f64::NAN,
                }
            }
        }
    }
}

/// The label of a Python controller: `label`, or its class's name with every character
/// outside `[A-Za-z0-9._-]` replaced by `-` (at most 64 bytes), prefixed `py-` when it is a
/// built-in controller's name.
fn python_label(obj: &Bound<'_, PyAny>, label: Option<String>) -> PyResult<String> {
    if let Some(l) = label {
        return Ok(l);
    }
    let name: String = obj.get_type().name()?.extract()?;
    let mut l: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._-".contains(c) {
                c
            } else {
                '-'
            }
        })
        .take(neurotrack::controllers::MAX_LABEL_BYTES - 3)
        .collect();
    if l.is_empty() || l.parse::<neurotrack::ControllerKind>().is_ok() {
        l = format!("py-{l}");
    }
    Ok(l)
}

/// Run a Python controller object: [`PyController`] on this thread (the GIL held between its
/// calls), then its kept exception raised with the time it was raised at.
fn run_python<'py>(
    py: Python<'py>,
    scn: &neurotrack::Scenario,
    obj: &Bound<'py, PyAny>,
    label: Option<String>,
    duration: Option<f64>,
    dt: Option<f64>,
    series: bool,
) -> PyResult<(String, Vec<Bound<'py, PyArray1<f64>>>)> {
    if !obj.hasattr("update")? {
        return Err(PyTypeError::new_err(
            "controller must be a name of controllers() or an object with update(t, pose, ref) -> (v, omega)",
        ));
    }
    let label = python_label(obj, label)?;
    let mut ctl = PyController {
        obj: obj.clone().unbind(),
        error: None,
        shared: None,
    };
    let out = bridge::run_user(scn, &label, &mut ctl, series, duration, dt);
    if let Some((t, e)) = ctl.error.take() {
        let note = format!("raised by the controller `{label}` at t = {t} s");
        let _ = e.value(py).call_method1("add_note", (note,));
        return Err(e);
    }
    let (r, cols) = out.map_err(|e| lib_err(py, e))?;
    let arrays = cols
        .0
        .into_iter()
        .map(|c| PyArray1::from_vec(py, c))
        .collect();
    Ok((bridge::metrics_json(&r), arrays))
}

#[pyfunction]
#[pyo3(signature = (scenario, controller=None, duration=None, dt=None, design=None, series=true, label=None))]
#[allow(clippy::too_many_arguments)]
fn run<'py>(
    py: Python<'py>,
    scenario: PyRef<'py, PyScenario>,
    controller: Option<&Bound<'py, PyAny>>,
    duration: Option<f64>,
    dt: Option<f64>,
    design: Option<&Bound<'py, PyAny>>,
    series: bool,
    label: Option<String>,
) -> PyResult<(String, Vec<Bound<'py, PyArray1<f64>>>)> {
    let controller = match controller {
        None => None,
        Some(c) if c.is_instance_of::<PyString>() => Some(c.extract::<String>()?),
        Some(obj) => {
            if design.is_some() {
                return Err(PyTypeError::new_err(
                    "design applies to the built-in controllers only",
                ));
            }
            let scn = scenario.inner.clone();
            drop(scenario);
            return run_python(py, &scn, obj, label, duration, dt, series);
        }
    };
    enum Src {
        Auto,
        Text(String),
        File(PathBuf),
    }
    let src = match design {
        None => None,
        Some(d) if d.is_instance_of::<PyDict>() => {
            let text: String = py.import("json")?.call_method1("dumps", (d,))?.extract()?;
            Some(Src::Text(text))
        }
        Some(d) if d.extract::<String>().is_ok_and(|s| s == "auto") => Some(Src::Auto),
        Some(d) => Some(Src::File(d.extract::<PathBuf>().map_err(|_| {
            PyTypeError::new_err("design must be None, \"auto\", a design dict or a file path")
        })?)),
    };
    let scn = scenario.inner.clone();
    drop(scenario);
    let (json, cols) = detach_cancellable(py, |progress| {
        let req = RunRequest {
            keep_series: series,
            controller,
            duration,
            dt,
            design: src.as_ref().map(|s| match s {
                Src::Auto => DesignSource::Gain(GainSource::Auto),
                Src::Text(text) => DesignSource::Json {
                    text,
                    what: "design",
                },
                Src::File(p) => DesignSource::Gain(GainSource::File(p.clone())),
            }),
        };
        bridge::run(&scn, req, progress).map(|(r, cols)| (bridge::metrics_json(&r), cols))
    })?;
    // NumPy takes each Vec as it is (no copy): O(columns) work with the GIL held.
    let arrays = cols
        .0
        .into_iter()
        .map(|c| PyArray1::from_vec(py, c))
        .collect();
    Ok((json, arrays))
}

/// `design --json` of a scenario: `(JSON text, failure or None)`.
#[pyfunction]
fn design(py: Python<'_>, scenario: PyRef<'_, PyScenario>) -> PyResult<(String, Option<String>)> {
    let scn = scenario.inner.clone();
    drop(scenario);
    py.detach(|| bridge::design(&scn))
        .map(|(text, failure)| (text, failure.map(|e| e.to_string())))
        .map_err(|e| lib_err(py, e))
}

/// A grid or Monte-Carlo sweep, as `neurotrack sweep --config` reads it; run it with
/// `neurotrack.sweep(spec)`. Pickles as its TOML text and folder, the folder made absolute when
/// the spec is built (so an unpickled spec reads the same scenario file in any directory).
#[pyclass(name = "SweepSpec", module = "neurotrack._native")]
struct PySweepSpec {
    inner: neurotrack::sweep::SweepSpec,
    text: String,
    base_dir: PathBuf,
}

#[pymethods]
impl PySweepSpec {
    /// A sweep from TOML text, checked as `neurotrack sweep --config` checks a file; a relative
    /// `scenario` path is resolved against `base_dir` (default: the current directory).
    #[staticmethod]
    #[pyo3(signature = (text, base_dir=None))]
    fn from_toml(py: Python<'_>, text: String, base_dir: Option<PathBuf>) -> PyResult<Self> {
        let base_dir = absolute_dir(py, base_dir.unwrap_or_default())?;
        let inner = py
            .detach(|| bridge::sweep_from_toml(&text, &base_dir))
            .map_err(|e| lib_err(py, e))?;
        Ok(Self {
            inner,
            text,
            base_dir,
        })
    }

    /// A sweep file, as `neurotrack sweep --config` reads it (its `scenario` relative to it).
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let (inner, text) = py
            .detach(|| bridge::sweep_from_file(&path))
            .map_err(|e| lib_err(py, e))?;
        let base_dir = absolute_dir(py, path.parent().map(PathBuf::from).unwrap_or_default())?;
        Ok(Self {
            inner,
            text,
            base_dir,
        })
    }

    /// A grid sweep of `scenario`: `params` maps dotted paths to lists of values (the cartesian
    /// product is run), as a sweep file's `[grid]`. `controllers` default to the scenario's own;
    /// `name` (default "grid") names the outputs; `duration` overrides the horizon;
    /// `requirements` replaces the scenario's `[requirements]`. Checked as a sweep file is (the
    /// same rules and messages, before any run); the spec holds the scenario (`text` is a
    /// complete sweep file with a `[base_scenario]` table), so it pickles and can be saved.
    #[staticmethod]
    #[pyo3(signature = (scenario, params, controllers=None, name=None, duration=None, requirements=None))]
    fn grid(
        py: Python<'_>,
        scenario: PyRef<'_, PyScenario>,
        params: &Bound<'_, PyAny>,
        controllers: Option<Vec<String>>,
        name: Option<String>,
        duration: Option<f64>,
        requirements: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut budget = bridge::MAX_VALUE_UNITS;
        let grid = to_toml(params, "grid", &mut budget)?;
        check_table_of(py, &grid, "grid", "a list of values", |v| v.is_array())?;
        let file = SpecParts {
            scenario: &scenario.inner,
            controllers,
            name: name.unwrap_or_else(|| "grid".into()),
            duration,
            requirements,
        };
        Self::from_parts(py, file, "grid", grid, &mut budget)
    }

    /// A Monte-Carlo sweep of `scenario`: `samples` draws (seeded by `seed`) of `params`, which
    /// maps dotted paths to distributions (`{"uniform": [lo, hi]}`, `{"normal": [mean, std]}`,
    /// `{"choice": [v, ...]}`), as a sweep file's `[monte_carlo]`. The other arguments as in
    /// `grid` (`name` default "monte-carlo").
    #[staticmethod]
    #[pyo3(signature = (scenario, params, samples, seed=0, controllers=None, name=None, duration=None, requirements=None))]
    #[allow(clippy::too_many_arguments)]
    fn monte_carlo(
        py: Python<'_>,
        scenario: PyRef<'_, PyScenario>,
        params: &Bound<'_, PyAny>,
        samples: u64,
        seed: u64,
        controllers: Option<Vec<String>>,
        name: Option<String>,
        duration: Option<f64>,
        requirements: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let mut budget = bridge::MAX_VALUE_UNITS;
        let params = to_toml(params, "monte_carlo.params", &mut budget)?;
        check_table_of(
            py,
            &params,
            "monte_carlo.params",
            "a distribution: {\"uniform\": [lo, hi]}, {\"normal\": [mean, std]} or {\"choice\": [v, ...]}",
            |v| v.is_table(),
        )?;
        let samples = i64::try_from(samples).map_err(|_| {
            lib_err(
                py,
                Error::config("monte_carlo.samples", "must fit in 63 bits"),
            )
        })?;
        let seed = i64::try_from(seed)
            .map_err(|_| lib_err(py, Error::config("monte_carlo.seed", "must fit in 63 bits")))?;
        let mut mc = toml::Table::new();
        mc.insert("samples".into(), toml::Value::Integer(samples));
        mc.insert("seed".into(), toml::Value::Integer(seed));
        mc.insert("params".into(), params);
        let file = SpecParts {
            scenario: &scenario.inner,
            controllers,
            name: name.unwrap_or_else(|| "monte-carlo".into()),
            duration,
            requirements,
        };
        Self::from_parts(py, file, "monte_carlo", toml::Value::Table(mc), &mut budget)
    }

    /// The sweep's name (the outputs' folder name under out/).
    #[getter]
    fn name(&self) -> String {
        self.inner.name().to_string()
    }
    /// `"grid"` or `"monte_carlo"`.
    #[getter]
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }
    /// The controllers run on every sample, in output order.
    #[getter]
    fn controllers(&self) -> Vec<String> {
        self.inner
            .controllers()
            .iter()
            .map(|k| k.as_str().to_string())
            .collect()
    }
    /// The parameter paths, sorted (the runs.csv columns).
    #[getter]
    fn params(&self) -> Vec<String> {
        self.inner.params.clone()
    }
    /// The number of samples (runs per controller).
    #[getter]
    fn n_samples(&self) -> usize {
        self.inner.n_samples()
    }
    /// The sweep file's TOML text (complete: it pickles as this text).
    #[getter]
    fn text(&self) -> String {
        self.text.clone()
    }
    /// The folder against which a relative `scenario` path is resolved.
    #[getter]
    fn base_dir(&self) -> PathBuf {
        self.base_dir.clone()
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String, PathBuf))> {
        let f = py.import("neurotrack")?.getattr("_spec_from_toml")?;
        Ok((f, (self.text.clone(), self.base_dir.clone())))
    }

    fn __repr__(&self) -> String {
        format!(
            "SweepSpec(name={:?}, kind={:?}, samples={}, controllers={:?})",
            self.inner.name(),
            self.inner.kind(),
            self.inner.n_samples(),
            self.inner
                .controllers()
                .iter()
                .map(|k| k.as_str())
                .collect::<Vec<_>>()
        )
    }
}

/// `value` is a table (a dict of dotted paths) whose every value passes `ok`, else a
/// ConfigError naming `section` (or the path) and `what` each value must be.
fn check_table_of(
    py: Python<'_>,
    value: &toml::Value,
    section: &str,
    what: &str,
    ok: impl Fn(&toml::Value) -> bool,
) -> PyResult<()> {
    let Some(t) = value.as_table() else {
        return Err(lib_err(
            py,
            Error::config(section, format!("must be a dict {{path: {what}}}")),
        ));
    };
    match t.iter().find(|(_, v)| !ok(v)) {
        Some((k, _)) => Err(lib_err(
            py,
            Error::config(format!("{section}.\"{k}\""), format!("must be {what}")),
        )),
        None => Ok(()),
    }
}

/// What `SweepSpec.grid` and `SweepSpec.monte_carlo` share.
struct SpecParts<'a, 'py> {
    scenario: &'a neurotrack::Scenario,
    controllers: Option<Vec<String>>,
    name: String,
    duration: Option<f64>,
    requirements: Option<&'a Bound<'py, PyAny>>,
}

impl PySweepSpec {
    /// The sweep file of `parts` with the design table `key = design`, loaded as `from_toml`
    /// loads a text (relative to the current directory, which nothing in it refers to).
    fn from_parts(
        py: Python<'_>,
        parts: SpecParts<'_, '_>,
        key: &str,
        design: toml::Value,
        budget: &mut usize,
    ) -> PyResult<Self> {
        let mut file = toml::Table::new();
        file.insert("name".into(), toml::Value::String(parts.name));
        let controllers = parts
            .controllers
            .unwrap_or_else(|| vec![parts.scenario.controller.as_str().to_string()]);
        file.insert(
            "controllers".into(),
            toml::Value::Array(controllers.into_iter().map(toml::Value::String).collect()),
        );
        if let Some(d) = parts.duration {
            file.insert("duration".into(), toml::Value::Float(d));
        }
        if let Some(r) = parts.requirements {
            file.insert("requirements".into(), to_toml(r, "requirements", budget)?);
        }
        let base: toml::Table = toml::from_str(&parts.scenario.to_toml())
            .map_err(|e| lib_err(py, Error::parse("scenario", e)))?;
        file.insert("base_scenario".into(), toml::Value::Table(base));
        file.insert(key.into(), design);
        let text = toml::to_string(&file).map_err(|e| {
            lib_err(
                py,
                Error::config(key, format!("cannot be written as TOML: {e}")),
            )
        })?;
        Self::from_toml(py, text, None)
    }
}

/// `dir` made absolute against the current directory (the empty path is the current directory);
/// not resolved further (symbolic links are kept).
fn absolute_dir(py: Python<'_>, dir: PathBuf) -> PyResult<PathBuf> {
    let dir = if dir.as_os_str().is_empty() {
        PathBuf::from(".")
    } else {
        dir
    };
    std::path::absolute(&dir).map_err(|e| lib_err(py, Error::io(&dir, e)))
}

/// The columns of a sweep's runs and its summaries.
/// A sweep's progress reported to a Python callable `callback(done, total)` (runs of the
/// sweep): called at the start, at most every 100 ms from whichever worker thread finishes runs
/// (with the GIL), and once at the end. Cancellation is the inner progress's (Ctrl-C), or the
/// callback's first exception, which stops the sweep and is raised by `sweep`.
struct CallbackProgress<'a> {
    inner: &'a dyn Progress,
    callback: &'a Py<PyAny>,
    error: &'a Mutex<Option<PyErr>>,
    total: std::sync::atomic::AtomicU64,
    done: std::sync::atomic::AtomicU64,
    started: AtomicBool,
    failed: AtomicBool,
    last: Mutex<Option<std::time::Instant>>,
}

impl<'a> CallbackProgress<'a> {
    fn new(
        inner: &'a dyn Progress,
        callback: &'a Py<PyAny>,
        error: &'a Mutex<Option<PyErr>>,
    ) -> Self {
        Self {
            inner,
            callback,
            error,
            total: Default::default(),
            done: Default::default(),
            started: AtomicBool::new(false),
            failed: AtomicBool::new(false),
            last: Mutex::new(None),
        }
    }

    /// Call the callback with the counts now (unless it has raised before).
    fn call(&self) {
        if self.failed.load(Ordering::Relaxed) {
            return;
        }
        let (done, total) = (
            self.done.load(Ordering::Relaxed),
            self.total.load(Ordering::Relaxed),
        );
        let raised = Python::attach(|py| self.callback.bind(py).call1((done, total)).err());
        if let Some(e) = raised {
            self.failed.store(true, Ordering::Relaxed);
            let mut g = self.error.lock().unwrap_or_else(|p| p.into_inner());
            g.get_or_insert(e);
        }
    }
}

impl Progress for CallbackProgress<'_> {
    fn start(&self, total: u64, _label: &str) {
        // The sweep's own start; a run inside it would not count its steps here.
        if !self.started.swap(true, Ordering::Relaxed) {
            self.total.store(total, Ordering::Relaxed);
            self.call();
        }
    }
    fn inc(&self, n: u64) {
        self.done.fetch_add(n, Ordering::Relaxed);
        let due = {
            let mut last = self.last.lock().unwrap_or_else(|p| p.into_inner());
            let now = std::time::Instant::now();
            let due = last.is_none_or(|t| now.duration_since(t).as_millis() >= 100);
            if due {
                *last = Some(now);
            }
            due
        };
        if due {
            self.call();
        }
    }
    fn finish(&self) {
        self.call();
    }
    fn cancelled(&self) -> bool {
        self.failed.load(Ordering::Relaxed) || self.inner.cancelled()
    }
}

#[pyfunction]
#[pyo3(signature = (spec, jobs=None, shard=None, lanes=4, lane_math="exact", controllers=None, progress=None))]
#[allow(clippy::too_many_arguments)]
fn sweep<'py>(
    py: Python<'py>,
    spec: PyRef<'py, PySweepSpec>,
    jobs: Option<usize>,
    shard: Option<&Bound<'py, PyAny>>,
    lanes: u64,
    lane_math: &str,
    controllers: Option<&Bound<'py, PyDict>>,
    progress: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    if let Some(cb) = progress {
        if !cb.is_callable() {
            return Err(PyTypeError::new_err(
                "progress must be a callable(done, total), or None",
            ));
        }
    }
    let callback = progress.map(|cb| cb.clone().unbind());
    // Python controllers: label -> factory(scenario) -> object, one per run; their first
    // exception is raised after the sweep; they run serially (the GIL).
    let shared: SharedError = Default::default();
    let mut users = Vec::new();
    for (label, factory) in controllers.into_iter().flat_map(|d| d.iter()) {
        let label: String = label.extract()?;
        if !factory.is_callable() {
            return Err(PyTypeError::new_err(format!(
                "controllers[{label:?}] must be a factory: a callable(scenario) -> controller"
            )));
        }
        let factory = factory.unbind();
        let slot = shared.clone();
        let name = label.clone();
        users.push(neurotrack::sweep::SweepUser {
            label,
            factory: Box::new(move |scn: &neurotrack::Scenario| {
                let made = Python::attach(|py| {
                    let s = Py::new(py, PyScenario { inner: scn.clone() })?;
                    factory.bind(py).call1((s,)).map(|o| o.unbind())
                });
                match made {
                    Ok(obj) => Box::new(PyController {
                        obj,
                        error: None,
                        shared: Some((slot.clone(), name.clone())),
                    }) as Box<dyn neurotrack::UserController>,
                    Err(e) => {
                        let msg = format!("the factory of `{name}` raised: {e}");
                        let mut g = slot.lock().unwrap_or_else(|p| p.into_inner());
                        if g.is_none() {
                            *g = Some((name.clone(), 0.0, e));
                        }
                        Box::new(FactoryRaised(msg))
                    }
                }
            }),
        });
    }
    let shard = match shard {
        None => None,
        Some(s) if s.is_instance_of::<PyString>() => {
            Some(bridge::parse_shard(&s.extract::<String>()?).map_err(|e| lib_err(py, e))?)
        }
        Some(s) => Some(
            s.extract::<(usize, usize)>()
                .map_err(|_| PyTypeError::new_err("shard must be \"i/N\" or a tuple (i, N)"))?,
        ),
    };
    let spec_ref = &spec.inner;
    // The same cap as the CLI's --jobs: the runs of the shard, and JOBS_PER_CORE x the cores.
    let cap = bridge::jobs_cap(bridge::shard_runs(spec_ref, shard));
    // (An invalid shard is refused by the sweep itself, without a warning first.)
    let valid_shard = shard.is_none_or(|(i, n)| i < n);
    let jobs = match jobs {
        Some(n) if valid_shard && n > cap => {
            let msg = format!(
                "jobs = {n} lowered to {cap} (at most one thread per run and {} per available core)",
                bridge::JOBS_PER_CORE
            );
            let category = py.get_type::<pyo3::exceptions::PyRuntimeWarning>();
            let msg = std::ffi::CString::new(msg).unwrap_or_default();
            PyErr::warn(py, &category, &msg, 2)?;
            Some(cap)
        }
        other => other,
    };
    let jobs = if users.is_empty() { jobs } else { Some(1) };
    let callback_error: Mutex<Option<PyErr>> = Mutex::new(None);
    let outcome = detach_cancellable(py, |progress| match &callback {
        None => bridge::sweep(spec_ref, jobs, shard, lanes, lane_math, &users, progress),
        Some(cb) => {
            let report = CallbackProgress::new(progress, cb, &callback_error);
            bridge::sweep(spec_ref, jobs, shard, lanes, lane_math, &users, &report)
        }
    });
    if let Some(e) = callback_error
        .into_inner()
        .unwrap_or_else(|p| p.into_inner())
    {
        let _ = e
            .value(py)
            .call_method1("add_note", ("raised by the sweep's progress callback",));
        return Err(e);
    }
    let kept = shared.lock().unwrap_or_else(|p| p.into_inner()).take();
    if let Some((label, t, e)) = kept {
        let note = format!("raised by the controller `{label}` at t = {t} s (in a sweep)");
        let _ = e.value(py).call_method1("add_note", (note,));
        return Err(e);
    }
    let outcome = outcome?;
    let rows = &outcome.rows;
    let d = PyDict::new(py);
    let samples: Vec<i64> = rows.iter().map(|r| r.sample as i64).collect();
    d.set_item("sample", PyArray1::from_vec(py, samples))?;
    d.set_item(
        "controller",
        rows.iter()
            .map(|r| r.controller.as_str())
            .collect::<Vec<_>>(),
    )?;
    d.set_item(
        "status",
        rows.iter().map(|r| r.status.as_str()).collect::<Vec<_>>(),
    )?;
    d.set_item(
        "message",
        rows.iter()
            .map(|r| r.message.as_deref())
            .collect::<Vec<_>>(),
    )?;
    let params = PyDict::new(py);
    for (k, name) in outcome.meta.params.iter().enumerate() {
        let col: Vec<f64> = rows.iter().map(|r| r.params[k].as_f64()).collect();
        params.set_item(name, PyArray1::from_vec(py, col))?;
    }
    d.set_item("params", params)?;
    let metrics = PyDict::new(py);
    for (k, name) in bridge::sweep_metrics().iter().enumerate() {
        let col: Vec<f64> = rows
            .iter()
            .map(|r| r.metrics[k].unwrap_or(f64::NAN))
            .collect();
        metrics.set_item(*name, PyArray1::from_vec(py, col))?;
    }
    d.set_item("metrics", metrics)?;
    d.set_item("summary_json", bridge::summary_json(&outcome))?;
    d.set_item("summary_md", bridge::summary_md(&outcome))?;
    d.set_item("shard", outcome.shard)?;
    Ok(d)
}

/// The runs of `paper` as `(label, metrics.json text)`, and its findings.
type PaperRuns = (Vec<(String, String)>, Vec<String>);

/// `neurotrack paper`: `(runs as (label, metrics JSON), findings)`.
#[pyfunction]
#[pyo3(signature = (out_dir, force=false, duration=None, robot=None))]
fn paper(
    py: Python<'_>,
    out_dir: PathBuf,
    force: bool,
    duration: Option<f64>,
    robot: Option<String>,
) -> PyResult<PaperRuns> {
    let outcome = detach_cancellable(py, |progress| {
        bridge::paper(&out_dir, duration, force, robot.clone(), progress)
    })?;
    let runs = outcome
        .runs
        .iter()
        .map(|r| (r.label.clone(), bridge::metrics_json(&r.run)))
        .collect();
    Ok((runs, outcome.findings))
}

/// `neurotrack robot-check`: verdicts.json's text.
#[pyfunction]
#[pyo3(signature = (scenario, out_dir, controllers=None, force=false))]
fn robot_check(
    py: Python<'_>,
    scenario: PyRef<'_, PyScenario>,
    out_dir: PathBuf,
    controllers: Option<Vec<String>>,
    force: bool,
) -> PyResult<String> {
    let scn = scenario.inner.clone();
    drop(scenario);
    detach_cancellable(py, |progress| {
        bridge::robot_check(&scn, &out_dir, controllers.clone(), force, progress)
    })
}

/// `neurotrack compare`: metrics.json's text. Each item of `controllers` is a built-in
/// controller's name, a Python controller object (its label: the class's name, as in `run`) or
/// a `(label, object)` pair; `None`: the CLI's default set.
#[pyfunction]
#[pyo3(signature = (scenario, out_dir, controllers=None, force=false, duration=None))]
fn compare(
    py: Python<'_>,
    scenario: PyRef<'_, PyScenario>,
    out_dir: PathBuf,
    controllers: Option<Vec<Bound<'_, PyAny>>>,
    force: bool,
    duration: Option<f64>,
) -> PyResult<String> {
    let mut scn = scenario.inner.clone();
    drop(scenario);
    if let Some(d) = duration {
        scn.duration = d;
    }
    let shared: SharedError = Default::default();
    let mut entries = Vec::new();
    match controllers {
        None => entries.extend(
            neurotrack::default_controllers()
                .into_iter()
                .map(neurotrack::CompareEntry::Builtin),
        ),
        Some(items) => {
            for item in items {
                if let Ok(name) = item.extract::<String>() {
                    let kind = name.parse().map_err(|e| lib_err(py, e))?;
                    entries.push(neurotrack::CompareEntry::Builtin(kind));
                    continue;
                }
                let (label, obj) = match item.extract::<(String, Bound<'_, PyAny>)>() {
                    Ok((l, o)) => (Some(l), o),
                    Err(_) => (None, item),
                };
                if !obj.hasattr("update")? {
                    return Err(PyTypeError::new_err(
                        "each controller must be a name of controllers(), an object with update(t, pose, ref) -> (v, omega), or a (label, object) pair",
                    ));
                }
                let label = python_label(&obj, label)?;
                let ctl = PyController {
                    obj: obj.unbind(),
                    error: None,
                    shared: Some((shared.clone(), label.clone())),
                };
                entries.push(neurotrack::CompareEntry::User(label, Box::new(ctl)));
            }
        }
    }
    let out = out_dir.clone();
    let done = detach_cancellable(py, move |_progress| {
        neurotrack::compare_all(&scn, entries, &out, force, None)?;
        let p = out.join("metrics.json");
        std::fs::read_to_string(&p).map_err(|e| neurotrack::Error::io(&p, e))
    });
    let kept = shared.lock().unwrap_or_else(|p| p.into_inner()).take();
    if let Some((label, t, e)) = kept {
        let note = format!("raised by the controller `{label}` at t = {t} s (in compare)");
        let _ = e.value(py).call_method1("add_note", (note,));
        return Err(e);
    }
    done
}

/// `neurotrack falsify`: falsify.json's text. `path` (a falsify TOML file) or `json` (its
/// content as JSON, with `base_dir` for relative paths).
#[pyfunction]
#[pyo3(signature = (out_dir, path=None, json=None, base_dir=None, force=false))]
fn falsify(
    py: Python<'_>,
    out_dir: PathBuf,
    path: Option<PathBuf>,
    json: Option<String>,
    base_dir: Option<PathBuf>,
    force: bool,
) -> PyResult<String> {
    let source = match (path, json) {
        (Some(p), None) => bridge::FalsifySource::File(p),
        (None, Some(text)) => bridge::FalsifySource::Json {
            text,
            base_dir: base_dir.unwrap_or_else(|| PathBuf::from(".")),
        },
        _ => {
            return Err(PyValueError::new_err(
                "give exactly one of a falsify file's path or its content",
            ))
        }
    };
    detach_cancellable(py, move |progress| {
        bridge::falsify(source, &out_dir, force, progress)
    })
}

/// A controller built from a scenario, stepped by a robot program (e.g. an rclpy node).
///
/// `ControlLoop(scenario, controller=None, dt=None, max_dt=None, max_substep=None,
/// saturation=None, hold="linear")`: the Rust `ControlLoop` with `LoopConfig::new(dt)` (dt
/// defaults to the scenario's; max_dt = 5 dt, RK4 sub-steps of at most dt, the scenario's
/// saturation). Contract: `t` strictly increasing; each update integrates the controller's states
/// over [t_prev, t] holding the previous command, then samples it on the new measurement; a
/// refused update raises LoopError and leaves the state unchanged. Any controller of
/// `controllers()`; its parameters are validated as `run` validates them (ConfigError with the
/// CLI's field and rule), the rules on the period (FOSM's) at the loop's dt. The configuration
/// is checked at construction ([`bridge::check_loop_config`]): an update holds the GIL, so its
/// sub-steps are bounded, and a bad saturation never reaches the core.
#[pyclass(name = "ControlLoop", module = "neurotrack._native")]
struct PyControlLoop {
    inner: AnyLoop,
    controller: String,
    warnings: Vec<String>,
}

/// A loop error as `neurotrack.LoopError` with `.kind` and `.t`.
fn loop_err(py: Python<'_>, e: LoopError) -> PyErr {
    let (kind, t) = match e {
        LoopError::InvalidConfig => ("invalid_config", None),
        LoopError::NonMonotonic { t, .. } => ("non_monotonic", Some(t)),
        LoopError::StepTooLarge { t, .. } => ("step_too_large", Some(t)),
        LoopError::NonFinite { t } => ("non_finite", Some(t)),
        LoopError::Controller { t, .. } => ("controller", Some(t)),
        LoopError::Diverged { t } => ("diverged", Some(t)),
    };
    match exc(py, "LoopError").and_then(|c| c.call1((e.to_string(), kind, t))) {
        Ok(obj) => PyErr::from_value(obj),
        Err(e) => e,
    }
}

#[pymethods]
impl PyControlLoop {
    #[new]
    #[pyo3(signature = (scenario, controller=None, dt=None, max_dt=None, max_substep=None, saturation=None, hold="linear"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        scenario: PyRef<'_, PyScenario>,
        controller: Option<String>,
        dt: Option<f64>,
        max_dt: Option<f64>,
        max_substep: Option<f64>,
        saturation: Option<Bound<'_, PyAny>>,
        hold: &str,
    ) -> PyResult<Self> {
        let scn = &scenario.inner;
        let dt = dt.unwrap_or(scn.dt);
        let mut cfg: LoopConfig = bridge::loop_config(scn, dt);
        if let Some(m) = max_dt {
            cfg.max_dt = m;
        }
        if let Some(m) = max_substep {
            cfg.max_substep = m;
        }
        if let Some(s) = saturation {
            let pair: (f64, f64) = s.extract().map_err(|_| {
                let rule = "must be a pair (v_max, omega_max) of two numbers";
                lib_err(py, Error::config("saturation", rule))
            })?;
            cfg.saturation = Some(pair);
        }
        cfg.hold = match hold {
            "linear" => MeasurementHold::Linear,
            "previous" => MeasurementHold::Previous,
            other => {
                return Err(lib_err(
                    py,
                    Error::config("hold", format!("`{other}` must be `linear` or `previous`")),
                ))
            }
        };
        let (inner, kind, warnings) = bridge::control_loop(scn, controller.as_deref(), dt, cfg)
            .map_err(|e| lib_err(py, e))?;
        let controller = kind.as_str().to_string();
        warn_all(py, &warnings)?;
        Ok(Self {
            inner,
            controller,
            warnings,
        })
    }

    /// Advance the controller to `t` on the measured `pose = (x, y, theta)` and the reference
    /// sample `(x_d, y_d, theta_d, v_d, omega_d)`; returns the command `(v, omega)` to apply until
    /// the next update. A refused update raises LoopError (`.kind`, `.t`) and changes nothing.
    fn update(
        &mut self,
        py: Python<'_>,
        t: f64,
        pose: [f64; 3],
        reference: [f64; 5],
    ) -> PyResult<(f64, f64)> {
        let pose = Pose::new(pose[0], pose[1], pose[2]);
        let [x_d, y_d, theta_d, v_d, omega_d] = reference;
        let r = RefSample {
            x_d,
            y_d,
            theta_d,
            v_d,
            omega_d,
        };
        self.inner
            .update(t, pose, r)
            .map(|u| (u.v, u.omega))
            .map_err(|e| loop_err(py, e))
    }

    /// Forget everything: the next update initialises the controller again.
    fn reset(&mut self) {
        self.inner.reset()
    }

    /// Keep the controller's state but continue from `t` without integrating the gap (after a
    /// `step_too_large` refusal, once the robot was stopped).
    fn resume_at(&mut self, t: f64) {
        self.inner.resume_at(t)
    }

    /// The time of the last accepted update, s (None before the first).
    #[getter]
    fn last_time(&self) -> Option<f64> {
        self.inner.last_time()
    }

    /// The last command `(v, omega)` (None before the first update).
    #[getter]
    fn last_input(&self) -> Option<(f64, f64)> {
        self.inner.last_input().map(|u| (u.v, u.omega))
    }

    /// The controller's name.
    #[getter]
    fn controller(&self) -> String {
        self.controller.clone()
    }

    /// The configuration warnings (also raised as NeurotrackWarning at construction).
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    #[getter]
    fn config<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.inner.config();
        let d = PyDict::new(py);
        d.set_item("max_dt", c.max_dt)?;
        d.set_item("max_substep", c.max_substep)?;
        d.set_item("saturation", c.saturation)?;
        d.set_item(
            "hold",
            match c.hold {
                MeasurementHold::Linear => "linear",
                MeasurementHold::Previous => "previous",
            },
        )?;
        Ok(d)
    }

    /// The controller's diagnostics of its last sample (NaN where not applicable).
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let g = self.inner.diagnostics();
        let d = PyDict::new(py);
        d.set_item("e_hat", [g.e_hat[0], g.e_hat[1], g.e_hat[2]])?;
        d.set_item("barrier", g.barrier)?;
        d.set_item("s_norm", g.s_norm)?;
        d.set_item("w1_norm", g.w1_norm)?;
        d.set_item("w2_norm", g.w2_norm)?;
        d.set_item("min_abs_den", g.min_abs_den)?;
        Ok(d)
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", bridge::version())?;
    m.add("PRESETS", bridge::preset_names())?;
    m.add("CONTROLLERS", bridge::controller_table())?;
    m.add("SERIES_COLUMNS", bridge::series_columns().to_vec())?;
    m.add("SWEEP_METRICS", bridge::sweep_metrics().to_vec())?;
    m.add_class::<PyScenario>()?;
    m.add_class::<PySweepSpec>()?;
    m.add_class::<PyControlLoop>()?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(design, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(paper, m)?)?;
    m.add_function(wrap_pyfunction!(robot_check, m)?)?;
    m.add_function(wrap_pyfunction!(falsify, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    Ok(())
}
