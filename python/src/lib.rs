/*!
The Python module `capsule_lbm` (its native part, `capsule_lbm._native`): a thin shell over
[`capsule_lbm::Simulation`], with no solver code of its own.

* Every call that steps or builds a simulation releases the GIL ([`Python::detach`]), so
  Python threads can run several simulations at once. The `Simulation` sits in a [`Mutex`]
  (pyo3 classes must be `Sync`; the solver is only `Send`); no thread waits for the mutex
  while it holds the GIL, so a getter on a simulation that another thread is stepping waits
  with the GIL released, and a stepping call may take the GIL to check signals.
* Errors become Python exceptions: `ValueError` (invalid scene or input, the Rust message with
  the key and its range), `capsule_lbm.UnstableError` (a `RuntimeError`, the watchdog's
  reason), `OSError` (trace I/O), `MemoryError` (an allocation failed), `RuntimeError` (wrong
  state, internal error).
* `step` and `run_steps` check Python's signals between lattice steps (every
  `capsule_lbm::sim::POLL_INTERVAL`, through [`Python::attach`]): Ctrl-C stops the call at a
  step boundary and raises `KeyboardInterrupt` (or whatever the signal handler raises), with
  the simulation consistent (its time is that of the steps done).
* A Rust panic is caught here and becomes a `RuntimeError` naming it as an internal error; the
  simulation it happened in is then refused for every later call (its state may be torn).
* Arrays are copies (numpy owns them); field arrays include the wall nodes.
*/

use capsule_lbm::host::Poison;
use capsule_lbm::interface::{BODY_OUTPUTS, OUTPUTS, Output, OutputKind};
use capsule_lbm::{Error, ErrorKind, Simulation, trace};
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{
    PyAttributeError, PyKeyboardInterrupt, PyMemoryError, PyOSError, PyRuntimeError, PyTypeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList, PyString, PyTuple};
use std::path::PathBuf;
use std::sync::Mutex;

pyo3::create_exception!(
    capsule_lbm,
    UnstableError,
    PyRuntimeError,
    "The simulation blew up or left the method's range (the message is the watchdog's reason: \
     the quantity, the step and a remedy). The simulation refuses every later step; its \
     observables keep the last good values."
);

/// Maps a core error to its Python exception.
fn to_py(e: Error) -> PyErr {
    let msg = e.message().to_string();
    match e.kind() {
        ErrorKind::InvalidInput => PyValueError::new_err(msg),
        ErrorKind::Unstable => UnstableError::new_err(msg),
        ErrorKind::Io => PyOSError::new_err(msg),
        ErrorKind::WrongState => PyRuntimeError::new_err(msg),
        ErrorKind::Internal => PyRuntimeError::new_err(format!("internal error (a bug in capsule_lbm): {msg}")),
        ErrorKind::OutOfMemory => PyMemoryError::new_err(msg),
        ErrorKind::Cancelled => PyKeyboardInterrupt::new_err(msg),
        _ => PyRuntimeError::new_err(msg),
    }
}

/// A scene argument as JSON text: None → embedded default, str as is, a mapping through
/// Python's `json.dumps`.
fn scene_json(scene: Option<&Bound<'_, PyAny>>) -> PyResult<Option<String>> {
    let Some(obj) = scene else { return Ok(None) };
    if obj.is_none() {
        return Ok(None);
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Some(s.extract::<String>()?));
    }
    if obj.cast::<PyDict>().is_ok() || obj.hasattr("keys")? {
        let obj = &plain(obj)?;
        check_finite(obj, "")?;
        let json = obj.py().import("json")?;
        let text = json
            .call_method1("dumps", (obj,))
            .map_err(|e| PyValueError::new_err(format!("scene: the dict cannot be written as JSON: {e}")))?;
        return Ok(Some(text.extract()?));
    }
    Err(PyTypeError::new_err(format!(
        "scene must be a dict, a JSON string or None (the embedded default), not {}",
        obj.get_type().name()?
    )))
}

/// `obj` with numpy scalars and arrays (anything with `tolist()` that is not a dict, list,
/// tuple or str) replaced by Python numbers and lists, and mappings by dicts, recursively.
fn plain<'py>(obj: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let py = obj.py();
    if obj.cast::<PyString>().is_ok() {
        return Ok(obj.clone());
    }
    if obj.cast::<PyDict>().is_ok() || obj.hasattr("keys")? {
        let d = PyDict::new(py);
        for item in obj.call_method0("items")?.try_iter()? {
            let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item?.extract()?;
            d.set_item(k, plain(&v)?)?;
        }
        return Ok(d.into_any());
    }
    if obj.cast::<pyo3::types::PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        let items = obj.try_iter()?.map(|v| plain(&v?)).collect::<PyResult<Vec<_>>>()?;
        return Ok(pyo3::types::PyList::new(py, items)?.into_any());
    }
    if obj.hasattr("tolist")? {
        return plain(&obj.call_method0("tolist")?);
    }
    Ok(obj.clone())
}

/// Refuses NaN and infinite floats anywhere in a scene mapping, naming the key (JSON has no
/// NaN, so the scene parser would only see a syntax error).
fn check_finite(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<()> {
    if let Ok(x) = obj.cast::<pyo3::types::PyFloat>() {
        let v = x.value();
        if !v.is_finite() {
            return Err(to_py(Error::out_of_range(path, v, "a finite number")));
        }
    } else if let Ok(d) = obj.cast::<PyDict>() {
        for (k, v) in d.iter() {
            let key = k.str()?.extract::<String>()?;
            let sub = if path.is_empty() { key } else { format!("{path}.{key}") };
            check_finite(&v, &sub)?;
        }
    } else if obj.cast::<pyo3::types::PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        for (i, v) in obj.try_iter()?.enumerate() {
            check_finite(&v?, &format!("{path}[{i}]"))?;
        }
    } else if !path.is_empty() || obj.cast::<PyDict>().is_ok() {
        // Scalars other than floats: the scene parser checks them.
    } else {
        // A mapping that is not a dict: check its items.
        for item in obj.call_method0("items")?.try_iter()? {
            let (k, v): (Bound<'_, PyAny>, Bound<'_, PyAny>) = item?.extract()?;
            check_finite(&v, &k.str()?.extract::<String>()?)?;
        }
    }
    Ok(())
}

/// A lattice-Boltzmann simulation of a capsule in shear or pipe flow (the same solver as the
/// CLI, the C ABI and the FMU).
///
/// `scene` is a dict (numpy scalars and arrays allowed; written to JSON with Python's `json`
/// module), a JSON string, or None for the embedded default scene. The keys (all optional)
/// are those of `capsule_lbm.SCENE_KEYS` and `docs/scenes.md`. Unknown keys and values out
/// of range raise ValueError naming the key and its range.
///
/// Construction builds the body, equilibrates at rest for `equilibration_steps`, and starts
/// the nominal drive at t* = 0 (shear: wall_velocity ratio 1; pipe: pressure_drop ratio 1).
/// The GIL is released while it builds and while it steps, so threads can run several
/// simulations at once. One simulation is used by one thread at a time (calls from several
/// threads on the same object are serialised).
///
/// Errors: ValueError (invalid scene or input), capsule_lbm.UnstableError (blow-up, a
/// RuntimeError), OSError (trace I/O), RuntimeError (internal error).
#[pyclass(name = "Simulation", module = "capsule_lbm")]
struct PySimulation {
    inner: Mutex<Simulation>,
    /// Set by a panic in a call; every later call is refused (the state may be torn).
    poison: Poison,
}

impl PySimulation {
    fn wrap(sim: Simulation) -> Self {
        PySimulation { inner: Mutex::new(sim), poison: Poison::default() }
    }

    /// Runs `f` on the simulation with the GIL released (for steps and other long calls).
    fn detached<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut Simulation) -> Result<T, Error> + Send,
    ) -> PyResult<T> {
        py.detach(|| {
            let mut guard = self.inner.lock().map_err(|_| poisoned())?;
            self.poison.guard(|| f(&mut guard))
        })
        .map_err(to_py)
    }

    /// Runs the short `f` with the GIL held; if another thread is stepping this simulation,
    /// runs it with the GIL released once the simulation is free.
    fn with<T: Send>(&self, py: Python<'_>, f: impl FnOnce(&mut Simulation) -> Result<T, Error> + Send) -> PyResult<T> {
        match self.inner.try_lock() {
            Ok(mut guard) => self.poison.guard(|| f(&mut guard)).map_err(to_py),
            Err(std::sync::TryLockError::WouldBlock) => self.detached(py, f),
            Err(std::sync::TryLockError::Poisoned(_)) => Err(to_py(poisoned())),
        }
    }

    /// Runs the stepping call `f` with the GIL released, giving it a poll that runs Python's
    /// signal handlers; the exception a handler raises (KeyboardInterrupt for Ctrl-C) stops
    /// the call and is raised here.
    fn interruptible(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut Simulation, &mut dyn FnMut() -> bool) -> Result<(), Error> + Send,
    ) -> PyResult<()> {
        let mut raised: Option<PyErr> = None;
        let r = self.detached(py, |s| {
            let mut poll = || match Python::attach(|py| py.check_signals()) {
                Ok(()) => false,
                Err(e) => {
                    raised = Some(e);
                    true
                }
            };
            f(s, &mut poll)
        });
        match raised {
            Some(e) => Err(e),
            None => r,
        }
    }

    /// Reads the observables.
    fn obs<T: Send>(&self, py: Python<'_>, f: impl FnOnce(&capsule_lbm::Observables) -> T + Send) -> PyResult<T> {
        self.with(py, |s| Ok(f(s.observables())))
    }
}

impl PySimulation {
    /// `f` of body `body`'s mesh; empty for body 0 of a fluid-only scene, IndexError past the
    /// last body.
    fn with_mesh<T: Send + Default>(
        &self,
        py: Python<'_>,
        body: usize,
        f: impl FnOnce(&capsule_lbm::membrane::Mesh) -> T + Send,
    ) -> PyResult<T> {
        let r = self.with(py, |s| {
            Ok(match s.body_membrane(body) {
                Some(m) => Ok(f(&m.mesh)),
                None if body == 0 => Ok(T::default()),
                None => Err(s.body_count()),
            })
        })?;
        r.map_err(|n| {
            pyo3::exceptions::PyIndexError::new_err(format!("body = {body} is out of range: 0 <= body < {n}"))
        })
    }
}

fn poisoned() -> Error {
    Error::new(
        ErrorKind::Internal,
        "this simulation is unusable: an earlier call on it failed with an internal error (a panic); \
         create a new one or restore a saved state",
    )
}

/// A float64 numpy array of `shape` from C-order `data` (a copy owned by numpy).
fn array_f64<'py>(py: Python<'py>, data: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, data).reshape(shape.to_vec())?.into_any())
}

fn json_to_py<'py>(py: Python<'py>, value: &impl serde::Serialize) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| PyRuntimeError::new_err(format!("internal error: serialising to JSON: {e}")))?;
    py.import("json")?.call_method1("loads", (text,))
}

#[pymethods]
impl PySimulation {
    #[new]
    #[pyo3(signature = (scene = None))]
    fn new(py: Python<'_>, scene: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let json = scene_json(scene)?;
        let sim = py.detach(|| Poison::default().guard(|| Simulation::from_json(json.as_deref()))).map_err(to_py)?;
        Ok(Self::wrap(sim))
    }

    /// Simulation.from_state(state: bytes) -> Simulation
    ///
    /// Rebuilds a simulation from `sim.state()` bytes (the same versioned serialisation as the
    /// FMU state). The restored run continues bit for bit. Raises ValueError for bytes that are
    /// not a state of this version.
    #[staticmethod]
    fn from_state(py: Python<'_>, state: &[u8]) -> PyResult<Self> {
        let bytes = state.to_vec();
        let sim = py.detach(|| Poison::default().guard(|| Simulation::restore(&bytes))).map_err(to_py)?;
        Ok(Self::wrap(sim))
    }

    /// state() -> bytes
    ///
    /// The full solver state (versioned, no pointers; the FMU's serialised state), for
    /// checkpoints and roll-back. Restore with `Simulation.from_state`. Pickling uses it too.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = self.detached(py, |s| s.snapshot())?;
        Ok(PyBytes::new(py, &bytes))
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let state = slf.borrow().state(py)?;
        let ctor = slf.get_type().getattr("from_state")?;
        PyTuple::new(py, [ctor, PyTuple::new(py, [state])?.into_any()])
    }

    /// step(dt: float) -> None
    ///
    /// Advances the scene time by `dt` (t*: tΓ in shear, tū/D in the pipe), running whole
    /// lattice steps; the remainder is carried to the next call, so repeated calls never
    /// drift. The GIL is released meanwhile. Raises ValueError for dt that is NaN, infinite or
    /// negative, UnstableError if the run blows up (then and on every later call). Ctrl-C
    /// raises KeyboardInterrupt within a lattice step or so; the simulation keeps the steps
    /// done (its time matches them) and may go on.
    fn step(&self, py: Python<'_>, dt: f64) -> PyResult<()> {
        self.interruptible(py, |s, poll| s.advance_polling(dt, poll))
    }

    /// run_steps(n: int) -> None
    ///
    /// Runs `n` lattice steps (t* advances by n / steps_per_time). The GIL is released
    /// meanwhile. Raises ValueError for n < 0, UnstableError on a blow-up, KeyboardInterrupt
    /// on Ctrl-C (as `step`).
    fn run_steps(&self, py: Python<'_>, n: i64) -> PyResult<()> {
        let n = u64::try_from(n).map_err(|_| to_py(Error::out_of_range("n", n, "n ≥ 0 lattice steps")))?;
        self.interruptible(py, |s, poll| s.run_steps_polling(n, poll))
    }

    /// set_wall_velocity(ratio: float) -> None
    ///
    /// Wall speed as a ratio of the scene's nominal u_w (1 nominal, 0 off, < 0 reversed;
    /// shear only, no effect elsewhere). Raises ValueError for NaN or a ratio beyond the
    /// stable speed (the message gives the range).
    fn set_wall_velocity(&self, py: Python<'_>, ratio: f64) -> PyResult<()> {
        self.with(py, |s| s.set_wall_velocity(ratio))
    }

    /// set_pressure_drop(ratio: float) -> None
    ///
    /// Pressure drop as a ratio of the scene's nominal Δp (pipe and periodic; no effect in
    /// shear). Raises ValueError for NaN or a ratio beyond the stable range.
    fn set_pressure_drop(&self, py: Python<'_>, ratio: f64) -> PyResult<()> {
        self.with(py, |s| s.set_pressure_drop(ratio))
    }

    /// An output of the core's table (`capsule_lbm::interface::OUTPUTS`) by its name:
    /// `D_xz`, `time`, …; a vector's components as one tuple (`centroid`, `marker`); an
    /// absent optional output (`phi_total` without the phase field) as None.
    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let Some(out) = OUTPUTS.iter().find(|o| o.leads() && o.vector_name() == name) else {
            return Err(PyAttributeError::new_err(format!("'Simulation' object has no attribute '{name}'")));
        };
        let o = self.obs(py, |o| *o)?;
        let scalar = |out: &Output| -> PyResult<Bound<'py, PyAny>> {
            let v = (out.value)(&o);
            Ok(match out.kind {
                OutputKind::Count => (v as u64).into_pyobject(py)?.into_any(),
                OutputKind::Optional if v.is_nan() => py.None().into_bound(py),
                _ => v.into_pyobject(py)?.into_any(),
            })
        };
        match out.group {
            Some((g, _)) => {
                let items = capsule_lbm::interface::group(g).map(scalar).collect::<PyResult<Vec<_>>>()?;
                Ok(PyTuple::new(py, items)?.into_any())
            }
            None => scalar(out),
        }
    }

    /// The attributes, with the outputs of [`Self::__getattr__`].
    fn __dir__(slf: &Bound<'_, Self>) -> PyResult<Vec<String>> {
        let mut names: Vec<String> = slf.get_type().dir()?.extract()?;
        names.extend(OUTPUTS.iter().filter(|o| o.leads()).map(|o| o.vector_name().to_string()));
        names.sort();
        names.dedup();
        Ok(names)
    }

    /// The names of the outputs, in table order (`D_xz`, …; vectors by their components).
    #[staticmethod]
    fn output_names() -> Vec<&'static str> {
        OUTPUTS.iter().map(|o| o.name).collect()
    }

    /// Panics inside the host boundary, for tests of it: the call raises RuntimeError and the
    /// simulation refuses every later call.
    fn _panic_for_test(&self, py: Python<'_>) -> PyResult<()> {
        self.with(py, |_| -> Result<(), Error> { panic!("a panic requested by _panic_for_test") })
    }

    /// The resolved scene as a dict: the scene as given (`config`) and every derived number
    /// (grid, nu, wall_velocity, pressure_drop, Re, steps_per_time, body, g, threads, …).
    #[getter]
    fn scene<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let scene = self.with(py, |s| Ok(s.scene().clone()))?;
        json_to_py(py, &scene)
    }

    /// Simulation.resolve(scene) -> dict
    ///
    /// The resolved scene of `scene` (a dict, JSON string or None, as for the constructor)
    /// without building a simulation (no fields allocated, no equilibration): every derived
    /// number, as the `scene` property gives them, with `config` the scene with every key
    /// explicit (defaults filled in, as `capsule-lbm scene` prints it). Scenes that resolve
    /// to the same numbers give the same dict. Raises ValueError for an invalid scene.
    #[staticmethod]
    #[pyo3(signature = (scene = None))]
    fn resolve<'py>(py: Python<'py>, scene: Option<&Bound<'_, PyAny>>) -> PyResult<Bound<'py, PyAny>> {
        let json = scene_json(scene)?;
        let resolved = Poison::default()
            .guard(|| capsule_lbm::Scene::resolve(capsule_lbm::SceneConfig::from_json(json.as_deref())?))
            .map_err(to_py)?;
        let internal =
            |e: serde_json::Error| PyRuntimeError::new_err(format!("internal error: the scene as JSON: {e}"));
        let mut value = serde_json::to_value(&resolved).map_err(internal)?;
        value["config"] = serde_json::to_value(resolved.explicit_config()).map_err(internal)?;
        json_to_py(py, &value)
    }

    /// write_vtk(dir, index) -> list[pathlib.Path]
    ///
    /// Writes frame `index` (0 ≤ index ≤ 999999) for ParaView into `dir` (created if
    /// missing): `fluid_NNNNNN.vti` (p, u and φ where computed, on every real node),
    /// `membrane_NNNNNN.vtp` per body (`membrane_bB_NNNNNN.vtp` with several bodies; area
    /// strain and force per vertex), and `run.pvd` updated with the frame at the current t*.
    /// Returns the paths written (fluid first, then the membranes). Raises ValueError for an
    /// index out of range, OSError naming the path that cannot be written.
    fn write_vtk(&self, py: Python<'_>, dir: PathBuf, index: i64) -> PyResult<Vec<PathBuf>> {
        let index = u32::try_from(index)
            .ok()
            .filter(|i| *i <= capsule_lbm::vtk::MAX_INDEX)
            .ok_or_else(|| to_py(Error::out_of_range("index", index, "0 ≤ index ≤ 999999")))?;
        let frame = self.detached(py, |s| capsule_lbm::vtk::write_frame(s, &dir, index))?;
        Ok(std::iter::once(frame.fluid).chain(frame.membranes).collect())
    }

    /// The current inputs as a dict {"wall_velocity": ratio, "pressure_drop": ratio}.
    #[getter]
    fn inputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let inputs = self.with(py, |s| Ok(s.inputs()))?;
        json_to_py(py, &inputs)
    }

    /// The watchdog's reason if the run has stopped, else None.
    #[getter]
    fn fault(&self, py: Python<'_>) -> PyResult<Option<String>> {
        self.with(py, |s| Ok(s.fault().map(|e| e.message().to_string())))
    }

    /// Node counts (nx, ny, nz) of the arrays from velocity() and phi(), wall nodes included.
    #[getter]
    fn field_shape(&self, py: Python<'_>) -> PyResult<(usize, usize, usize)> {
        self.with(py, |s| {
            let [x, y, z] = s.field_shape();
            Ok((x, y, z))
        })
    }

    /// Seconds of wall-clock time spent per stage of the step so far, and the steps counted:
    /// {"moving", "fluid", "forces", "measuring", "steps"}; and parts of the stages:
    /// "interpolation" (of "moving"), "contact", "membrane" and "spreading" (of "forces").
    fn counters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.with(py, |s| Ok(*s.counters()))?;
        let d = PyDict::new(py);
        d.set_item("moving", c.moving.as_secs_f64())?;
        d.set_item("fluid", c.fluid.as_secs_f64())?;
        d.set_item("forces", c.forces.as_secs_f64())?;
        d.set_item("measuring", c.measuring.as_secs_f64())?;
        d.set_item("interpolation", c.interpolation.as_secs_f64())?;
        d.set_item("contact", c.contact.as_secs_f64())?;
        d.set_item("membrane", c.membrane.as_secs_f64())?;
        d.set_item("spreading", c.spreading.as_secs_f64())?;
        d.set_item("steps", c.steps)?;
        Ok(d)
    }

    /// The number of bodies (0 for a fluid-only scene), in the order of the scene's `bodies`.
    #[getter]
    fn body_count(&self, py: Python<'_>) -> PyResult<usize> {
        self.with(py, |s| Ok(s.body_count()))
    }

    /// bodies() -> list[dict]
    ///
    /// Every body's outputs, one dict per body in scene order, keyed by the names of the core's
    /// per-body table (`D_xz`, `inclination`, `centroid` as a tuple, `area`, `volume`,
    /// `volume_added`); body 0's are also the plain attributes (`sim.D_xz`, ...).
    fn bodies<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let all =
            self.with(py, |s| Ok((0..s.body_count()).filter_map(|b| s.body_observables(b)).collect::<Vec<_>>()))?;
        let list = PyList::empty(py);
        for b in &all {
            let d = PyDict::new(py);
            for out in BODY_OUTPUTS {
                match out.group {
                    Some((g, 0)) => {
                        let parts = BODY_OUTPUTS.iter().filter(|o| o.group.is_some_and(|(h, _)| h == g));
                        d.set_item(g, PyTuple::new(py, parts.map(|o| (o.value)(b)).collect::<Vec<f64>>())?)?;
                    }
                    Some(_) => {}
                    None => d.set_item(out.name, (out.value)(b))?,
                }
            }
            list.append(d)?;
        }
        Ok(list)
    }

    /// vertices(body=0) -> numpy.ndarray
    ///
    /// Body `body`'s current vertex positions, shape (N, 3), float64, lattice coordinates.
    /// A copy: it does not change when the simulation steps. Shape (0, 3) without a body;
    /// IndexError for a body past body_count.
    #[pyo3(signature = (body = 0))]
    fn vertices<'py>(&self, py: Python<'py>, body: usize) -> PyResult<Bound<'py, PyAny>> {
        let flat =
            self.with_mesh(py, body, |m| m.positions.iter().flat_map(|v| [v.x, v.y, v.z]).collect::<Vec<f64>>())?;
        let n = flat.len() / 3;
        array_f64(py, flat, &[n, 3])
    }

    /// moduli(body=0) -> dict
    ///
    /// Body `body`'s small-strain surface moduli (docs/membrane.md): `G_s` (shear), `K_s`
    /// (area dilation, with the area energies), `poisson` (ν_s = (K_s − G_s)/(K_s + G_s)), in
    /// lattice units; for the paper's springs derived from K¹ and the reference mesh, for the
    /// finite-element laws the law's own. IndexError for a body past body_count or without one.
    #[pyo3(signature = (body = 0))]
    fn moduli<'py>(&self, py: Python<'py>, body: usize) -> PyResult<Bound<'py, PyDict>> {
        let m = self.with(py, |s| {
            Ok(s.body_membrane(body).map(capsule_lbm::membrane::effective_moduli).ok_or(s.body_count()))
        })?;
        let m = m.map_err(|n| {
            pyo3::exceptions::PyIndexError::new_err(format!("body = {body} is out of range: 0 <= body < {n}"))
        })?;
        let d = PyDict::new(py);
        d.set_item("G_s", m.shear)?;
        d.set_item("K_s", m.area_dilation)?;
        d.set_item("poisson", m.poisson)?;
        Ok(d)
    }

    /// triangles(body=0) -> numpy.ndarray
    ///
    /// Body `body`'s triangles as vertex indices, shape (M, 3), int64 (a copy), each
    /// counter-clockwise seen from outside (outward normals). Shape (0, 3) without a body;
    /// IndexError for a body past body_count.
    #[pyo3(signature = (body = 0))]
    fn triangles<'py>(&self, py: Python<'py>, body: usize) -> PyResult<Bound<'py, PyAny>> {
        let flat =
            self.with_mesh(py, body, |m| m.triangles.iter().flat_map(|t| t.map(i64::from)).collect::<Vec<i64>>())?;
        let m = flat.len() / 3;
        Ok(PyArray1::from_vec(py, flat).reshape([m, 3])?.into_any())
    }

    /// velocity() -> numpy.ndarray
    ///
    /// The fluid velocity at every real node, shape (nx, ny, nz, 3), float64, lattice units,
    /// C order, index [x, y, z, component]. (nx, ny, nz) = field_shape, which includes the
    /// wall nodes on walled axes. A copy.
    fn velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let (data, [x, y, z]) = self.detached(py, |s| Ok((s.velocity_field()?, s.field_shape())))?;
        array_f64(py, data, &[x, y, z, 3])
    }

    /// pressure() -> numpy.ndarray
    ///
    /// The pressure p at every real node, shape (nx, ny, nz), float64, lattice units, C order,
    /// a copy.
    fn pressure<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let (data, [x, y, z]) = self.detached(py, |s| Ok((s.pressure_field()?, s.field_shape())))?;
        array_f64(py, data, &[x, y, z])
    }

    /// phi() -> numpy.ndarray | None
    ///
    /// The order parameter φ at every real node, shape (nx, ny, nz), float64, a copy; None
    /// when the phase field is not computed (viscosity_ratio 1 and phase_field not "on").
    fn phi<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let (data, [x, y, z]) = self.detached(py, |s| Ok((s.phi_field()?, s.field_shape())))?;
        data.map(|d| array_f64(py, d, &[x, y, z])).transpose()
    }

    /// viscosity() -> numpy.ndarray
    ///
    /// The viscosity μ at every real node, shape (nx, ny, nz), float64, a copy: nu outside the
    /// bodies, viscosity_ratio · nu in their fluid B (marked by `interior_marker`), blended
    /// across the membrane.
    fn viscosity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let (data, [x, y, z]) = self.detached(py, |s| Ok((s.viscosity_field()?, s.field_shape())))?;
        array_f64(py, data, &[x, y, z])
    }

    /// slice_y(j: int) -> tuple[numpy.ndarray, numpy.ndarray | None]
    ///
    /// The plane y = j (real node index, 0 ≤ j < ny): velocity of shape (nx, nz, 3) and φ of
    /// shape (nx, nz) or None, float64 copies. Raises ValueError for j out of range.
    fn slice_y<'py>(&self, py: Python<'py>, j: i64) -> PyResult<(Bound<'py, PyAny>, Option<Bound<'py, PyAny>>)> {
        let ((u, phi), [x, _, z]) = self.with(py, |s| {
            let ny = s.field_shape()[1];
            let jj = usize::try_from(j).map_err(|_| Error::out_of_range("j", j, &format!("0 ≤ j < {ny}")))?;
            Ok((s.slice_y(jj)?, s.field_shape()))
        })?;
        let u = array_f64(py, u, &[x, z, 3])?;
        let phi = phi.map(|p| array_f64(py, p, &[x, z])).transpose()?;
        Ok((u, phi))
    }

    /// sample_velocity(x: float, y: float, z: float) -> tuple[float, float, float]
    ///
    /// Fluid velocity at a point (lattice coordinates) by trilinear interpolation.
    fn sample_velocity(&self, py: Python<'_>, x: f64, y: f64, z: f64) -> PyResult<(f64, f64, f64)> {
        let u = self.with(py, |s| s.sample_velocity([x, y, z]))?;
        Ok((u[0], u[1], u[2]))
    }

    /// trace_open(path, **options) -> None
    ///
    /// Starts recording this simulation to the MCAP file at `path` (str or os.PathLike).
    /// Keyword options become the trace options JSON: mesh_interval (t* between /membrane
    /// messages), slice_interval (t* between /slice messages), flush_interval_s (largest
    /// wall-clock seconds between flushes). Raises ValueError for unknown or invalid options,
    /// OSError if the file cannot be written.
    #[pyo3(signature = (path, **options))]
    fn trace_open(&self, py: Python<'_>, path: PathBuf, options: Option<&Bound<'_, PyDict>>) -> PyResult<()> {
        let json = match options {
            Some(d) if !d.is_empty() => Some(scene_json(Some(d.as_any()))?.unwrap_or_default()),
            _ => None,
        };
        let opts = trace::TraceOptions::from_json(json.as_deref()).map_err(to_py)?;
        self.detached(py, |s| trace::open(s, &path, &opts))
    }

    /// trace_close() -> None
    ///
    /// Stops recording and closes the trace file (no-op if none is open). Raises OSError if
    /// the file cannot be finished. Dropping the simulation closes it too.
    fn trace_close(&self, py: Python<'_>) -> PyResult<()> {
        self.detached(py, trace::close)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        self.with(py, |s| {
            let o = s.observables();
            Ok(format!(
                "<capsule_lbm.Simulation {:?} grid {:?} t*={} steps={} D_xz={:.6}{}>",
                s.scene().kind,
                s.field_shape(),
                o.time,
                o.steps,
                o.d_xz,
                if s.fault().is_some() { " (stopped: unstable)" } else { "" }
            ))
        })
    }
}

/// The native part of `capsule_lbm`; import `capsule_lbm` instead.
#[pymodule]
#[pyo3(name = "_native")]
fn native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulation>()?;
    m.add("UnstableError", m.py().get_type::<UnstableError>())?;
    m.add("EMBEDDED_DEFAULT_SCENE", capsule_lbm::config::EMBEDDED_DEFAULT)?;
    m.add("SNAPSHOT_VERSION", capsule_lbm::sim::SNAPSHOT_VERSION)?;
    let keys: Vec<&str> = capsule_lbm::interface::SCENE_KEYS.iter().map(|k| k.name).collect();
    m.add("SCENE_KEYS", keys)?;
    m.add("OUTPUTS", Vec::from_iter(OUTPUTS.iter().map(|o| o.name)))?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
