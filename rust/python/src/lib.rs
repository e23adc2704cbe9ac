//! The thin pyo3 layer over the `sos-soccer` core: module `sos_soccer_env._core`.
//!
//! Everything of substance lives in the core crate. This file only converts:
//! numpy buffers in and out (no copies: the simulator writes straight into
//! arrays the caller allocated), core errors into `ValueError`, and a Rust
//! panic, should one ever happen, into a `RuntimeError` instead of an abort.

use std::panic::{catch_unwind, AssertUnwindSafe};

mod evolve;
mod executor;
mod media;
mod teams;

use numpy::{
    IntoPyArray, PyArrayDyn, PyReadonlyArrayDyn, PyReadwriteArrayDyn, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use sos_soccer::batch::BatchError;
use sos_soccer::{
    units, Autoreset, AutoresetBuffers, BatchSnapshot, MatchBatch, MatchConfig, UnitsError,
    ACTION_NAMES, ACTION_SIZE, OBS_NAMES, OBS_SIZE,
};

pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A batch that does not fit in memory is a MemoryError (nothing was kept), a bad config a ValueError.
fn batch_error(e: BatchError) -> PyErr {
    match e {
        BatchError::OutOfMemory { .. } => PyMemoryError::new_err(e.to_string()),
        BatchError::Config(e) => value_error(e),
    }
}

/// Runs `f`, turning a panic into a Python RuntimeError.
pub(crate) fn guarded<T>(what: &str, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(panic) => {
            let msg = panic
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| panic.downcast_ref::<&str>().copied())
                .unwrap_or("unknown panic");
            Err(PyRuntimeError::new_err(format!(
                "internal error in {what}: {msg} (please report this)"
            )))
        }
    }
}

fn contiguous<'a>(
    name: &str,
    slice: Result<&'a [f32], numpy::NotContiguousError>,
) -> PyResult<&'a [f32]> {
    slice.map_err(|_| {
        PyValueError::new_err(format!("`{name}` must be a C-contiguous float32 array"))
    })
}

fn writable<'a, T>(
    name: &str,
    slice: Result<&'a mut [T], numpy::NotContiguousError>,
) -> PyResult<&'a mut [T]> {
    slice.map_err(|_| {
        PyValueError::new_err(format!(
            "`{name}` must be a C-contiguous array of the right dtype"
        ))
    })
}

/// A batch of matches of one config, stepped together (one match for the
/// ParallelEnv, many for vector envs). Buffers are (matches, players, ...).
#[pyclass(module = "sos_soccer_env._core")]
pub(crate) struct Batch {
    pub(crate) inner: MatchBatch,
}

#[pymethods]
impl Batch {
    /// `config_json`: a JSON object of MatchConfig fields (missing ones take defaults).
    /// Raises MemoryError when the matches do not fit in memory.
    #[new]
    fn new(config_json: &str, seeds: Vec<u64>) -> PyResult<Self> {
        guarded("Batch()", || {
            let config = MatchConfig::from_json(config_json).map_err(value_error)?;
            Ok(Self {
                inner: MatchBatch::new(config, &seeds).map_err(batch_error)?,
            })
        })
    }

    /// The batch rebuilt from `Batch.snapshot_json()`: it plays on exactly as the
    /// original would (pickling: the match state is plain data).
    #[staticmethod]
    fn from_snapshot_json(snapshot_json: &str) -> PyResult<Self> {
        guarded("Batch.from_snapshot_json", || {
            let snapshot: BatchSnapshot = serde_json::from_str(snapshot_json)
                .map_err(|e| value_error(format!("not a batch snapshot: {e}")))?;
            Ok(Self {
                inner: MatchBatch::from_snapshot(snapshot).map_err(batch_error)?,
            })
        })
    }

    /// Every match's running state (positions, score, fitness counts, random
    /// stream) and the config, as JSON.
    fn snapshot_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner.snapshot()).map_err(value_error)
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let rebuild = slf.get_type().getattr("from_snapshot_json")?;
        Ok((rebuild, (slf.borrow().snapshot_json()?,)))
    }

    fn __copy__(&self) -> Self {
        Self {
            inner: self.inner.clone(),
        }
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.__copy__()
    }

    #[getter]
    fn num_matches(&self) -> usize {
        self.inner.len()
    }

    /// Players per match, both teams.
    #[getter]
    fn num_players(&self) -> usize {
        self.inner.players()
    }

    /// The validated config, as JSON with every field.
    #[getter]
    fn config_json(&self) -> String {
        self.inner.config().to_json()
    }

    fn reset(&mut self, seeds: Vec<u64>) -> PyResult<()> {
        guarded("Batch.reset", || {
            self.inner.reset(&seeds).map_err(value_error)
        })
    }

    fn reset_one(&mut self, index: usize, seed: u64) -> PyResult<()> {
        guarded("Batch.reset_one", || {
            self.inner.reset_one(index, seed).map_err(value_error)
        })
    }

    /// Steps every match. Writes observations (float32, matches x players x 13),
    /// rewards (float32, matches x players) and over (bool, matches) in place.
    /// Releases the GIL while the matches play. A rejected step changes nothing.
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArrayDyn<'_, f32>,
        mut observations: PyReadwriteArrayDyn<'_, f32>,
        mut rewards: PyReadwriteArrayDyn<'_, f32>,
        mut over: PyReadwriteArrayDyn<'_, bool>,
    ) -> PyResult<()> {
        let actions = contiguous("actions", actions.as_slice())?;
        let obs = observations.as_slice_mut().map_err(|_| {
            PyValueError::new_err("`observations` must be a C-contiguous float32 array")
        })?;
        let rew = rewards
            .as_slice_mut()
            .map_err(|_| PyValueError::new_err("`rewards` must be a C-contiguous float32 array"))?;
        let over = over
            .as_slice_mut()
            .map_err(|_| PyValueError::new_err("`over` must be a C-contiguous bool array"))?;
        let inner = &mut self.inner;
        py.allow_threads(|| {
            guarded("Batch.step", || {
                inner
                    .step_into(actions, obs, rew, over)
                    .map_err(value_error)
            })
        })
    }

    /// Steps every match with Gymnasium 1.x autoreset (`mode`: "next_step" or "same_step"),
    /// writing observations, rewards, terminated, reset flags and (same_step) final
    /// observations in place. Releases the GIL. A rejected step changes nothing.
    #[allow(clippy::too_many_arguments)]
    fn step_autoreset(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArrayDyn<'_, f32>,
        mode: &str,
        mut observations: PyReadwriteArrayDyn<'_, f32>,
        mut rewards: PyReadwriteArrayDyn<'_, f32>,
        mut terminated: PyReadwriteArrayDyn<'_, bool>,
        mut reset: PyReadwriteArrayDyn<'_, bool>,
        mut final_observations: PyReadwriteArrayDyn<'_, f32>,
    ) -> PyResult<()> {
        let mode = match mode {
            "next_step" => Autoreset::NextStep,
            "same_step" => Autoreset::SameStep,
            other => {
                return Err(PyValueError::new_err(format!(
                "autoreset mode {other:?} is not supported; allowed: \"next_step\", \"same_step\""
            )))
            }
        };
        let actions = contiguous("actions", actions.as_slice())?;
        let out = AutoresetBuffers {
            observations: writable("observations", observations.as_slice_mut())?,
            rewards: writable("rewards", rewards.as_slice_mut())?,
            terminated: writable("terminated", terminated.as_slice_mut())?,
            reset: writable("reset", reset.as_slice_mut())?,
            final_observations: writable("final_observations", final_observations.as_slice_mut())?,
        };
        let inner = &mut self.inner;
        py.allow_threads(|| {
            guarded("Batch.step_autoreset", || {
                inner
                    .step_autoreset_into(actions, mode, out)
                    .map_err(value_error)
            })
        })
    }

    /// Copies the current observations of every match into `out` (matches x players x 13).
    fn observations_into(&self, mut out: PyReadwriteArrayDyn<'_, f32>) -> PyResult<()> {
        let out = out
            .as_slice_mut()
            .map_err(|_| PyValueError::new_err("`out` must be a C-contiguous float32 array"))?;
        let per = self.inner.players() * OBS_SIZE;
        if out.len() != per * self.inner.len() {
            return Err(PyValueError::new_err(format!(
                "`out` has {} values, expected {}",
                out.len(),
                per * self.inner.len()
            )));
        }
        for (m, chunk) in self.inner.matches().iter().zip(out.chunks_exact_mut(per)) {
            chunk.copy_from_slice(m.observations());
        }
        Ok(())
    }

    /// The game result so far of match `index` as JSON: score, fitness, guideline counts, cycles.
    fn result_json(&self, index: usize) -> PyResult<String> {
        let m = self.match_at(index)?;
        serde_json::to_string(&m.result()).map_err(value_error)
    }

    /// The scoreboard of match `index` so far, without a JSON round trip (the envs' infos
    /// of every step): `(home goals, away goals, home fitness, away fitness, cycles)`.
    fn scoreboard(&self, index: usize) -> PyResult<(u32, u32, f64, f64, u32)> {
        let r = self.match_at(index)?.result();
        Ok((r.score[0], r.score[1], r.fitness[0], r.fitness[1], r.cycles))
    }

    /// The result of match `index`'s most recently finished game under autoreset, as JSON.
    fn last_result_json(&self, index: usize) -> PyResult<String> {
        self.match_at(index)?;
        let r = self.inner.last_result(index).ok_or_else(|| {
            PyValueError::new_err(format!(
                "match {index} has not finished a game under autoreset yet"
            ))
        })?;
        serde_json::to_string(r).map_err(value_error)
    }

    /// The physical state of match `index` as JSON: players (pos, vel, dir), ball, cycle, score.
    fn state_json(&self, index: usize) -> PyResult<String> {
        let m = self.match_at(index)?;
        serde_json::to_string(m.state()).map_err(value_error)
    }

    /// Writes match `index`'s state as floats: players x 5 (x, y, vx, vy, dir) then ball (x, y, vx, vy).
    fn state_into(&self, index: usize, mut out: PyReadwriteArrayDyn<'_, f32>) -> PyResult<()> {
        let m = self.match_at(index)?;
        let out = out
            .as_slice_mut()
            .map_err(|_| PyValueError::new_err("`out` must be a C-contiguous float32 array"))?;
        let expected = state_floats(m.state());
        if out.len() != expected {
            return Err(PyValueError::new_err(format!(
                "`out` has {} values, expected {expected}",
                out.len()
            )));
        }
        write_state(m.state(), out);
        Ok(())
    }

    /// Every match's state as `state_into` writes one, into `out` (matches x (players x 5 + 4)),
    /// in one call (a centralized critic reads it every step).
    fn states_into(&self, mut out: PyReadwriteArrayDyn<'_, f32>) -> PyResult<()> {
        let out = out
            .as_slice_mut()
            .map_err(|_| PyValueError::new_err("`out` must be a C-contiguous float32 array"))?;
        let per = self
            .inner
            .matches()
            .first()
            .map_or(0, |m| state_floats(m.state()));
        if out.len() != per * self.inner.len() {
            return Err(PyValueError::new_err(format!(
                "`out` has {} values, expected {} ({} matches x {per})",
                out.len(),
                per * self.inner.len(),
                self.inner.len()
            )));
        }
        for (m, chunk) in self.inner.matches().iter().zip(out.chunks_exact_mut(per)) {
            write_state(m.state(), chunk);
        }
        Ok(())
    }

    /// Events (kicks, goals, outs) of match `index`'s last step, as JSON.
    fn events_json(&self, index: usize) -> PyResult<String> {
        let m = self.match_at(index)?;
        serde_json::to_string(m.events()).map_err(value_error)
    }

    /// Cycles played in match `index`.
    fn cycle(&self, index: usize) -> PyResult<u32> {
        Ok(self.match_at(index)?.cycle())
    }

    /// Why match `index`'s game ended before the whistle: "goal", "out", "lost",
    /// or None (it did not, or goes on).
    fn early_end(&self, index: usize) -> PyResult<Option<&'static str>> {
        Ok(self.match_at(index)?.early_end().map(|e| e.name()))
    }
}

impl Batch {
    pub(crate) fn match_at(&self, index: usize) -> PyResult<&sos_soccer::Match> {
        self.inner.matches().get(index).ok_or_else(|| {
            PyValueError::new_err(format!(
                "match index {index} out of range: the batch has {}",
                self.inner.len()
            ))
        })
    }
}

/// The academy's scenario names, easiest first (`sos_soccer::scenario`).
#[pyfunction]
fn scenario_names() -> Vec<&'static str> {
    sos_soccer::scenario::NAMES.to_vec()
}

/// A scenario as JSON: name, summary, opponent and its full MatchConfig.
#[pyfunction]
fn scenario_json(name: &str) -> PyResult<String> {
    let s = sos_soccer::scenario::scenario(name).map_err(value_error)?;
    serde_json::to_string(&s).map_err(value_error)
}

/// The default MatchConfig as JSON: the single source of every default.
#[pyfunction]
fn default_config_json() -> String {
    MatchConfig::default().to_json()
}

/// Validates a config JSON and returns it with every field filled in.
#[pyfunction]
fn validate_config_json(config_json: &str) -> PyResult<String> {
    MatchConfig::from_json(config_json)
        .map(|c| c.to_json())
        .map_err(value_error)
}

/// Observation bounds (low, high) per input, raw or normalized, for a given D_MAX.
#[pyfunction]
fn observation_bounds(normalize: bool, max_distance: f32) -> Vec<(f32, f32)> {
    if normalize {
        units::normalized_bounds().to_vec()
    } else {
        units::raw_bounds(max_distance).to_vec()
    }
}

/// A converted copy of `values` (any shape (..., `row`)): the input array is never changed.
fn converted<'py>(
    py: Python<'py>,
    what: &str,
    values: PyReadonlyArrayDyn<'py, f32>,
    row: usize,
    convert: impl FnOnce(&mut [f32]) -> Result<(), UnitsError>,
) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
    let shape = values.shape();
    if shape.last() != Some(&row) {
        let dims: Vec<String> = shape.iter().map(usize::to_string).collect();
        let trailing = if dims.len() == 1 { "," } else { "" };
        return Err(PyValueError::new_err(format!(
            "{what} have shape ({}{trailing}), expected (..., {row}): one row of {row} per player",
            dims.join(", ")
        )));
    }
    // A standard-layout copy, whatever the strides of the input.
    let mut out = values.as_array().as_standard_layout().into_owned();
    let slice = out
        .as_slice_mut()
        .ok_or_else(|| PyRuntimeError::new_err("internal error: a copy is not contiguous"))?;
    convert(slice).map_err(value_error)?;
    Ok(out.into_pyarray(py))
}

/// Raw observations (..., 13) float32 to normalized units (SPEC 2): distances / D_MAX,
/// angles / 180, borders / 2. Returns a new array.
#[pyfunction]
#[pyo3(signature = (observations, max_distance=140.0))]
fn normalize_observation<'py>(
    py: Python<'py>,
    observations: PyReadonlyArrayDyn<'py, f32>,
    max_distance: f32,
) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
    guarded("normalize_observation", || {
        converted(py, "observations", observations, OBS_SIZE, |v| {
            units::normalize_observations(v, max_distance)
        })
    })
}

/// Normalized observations (..., 13) float32 back to raw units. Returns a new array.
#[pyfunction]
#[pyo3(signature = (observations, max_distance=140.0))]
fn denormalize_observation<'py>(
    py: Python<'py>,
    observations: PyReadonlyArrayDyn<'py, f32>,
    max_distance: f32,
) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
    guarded("denormalize_observation", || {
        converted(py, "observations", observations, OBS_SIZE, |v| {
            units::denormalize_observations(v, max_distance)
        })
    })
}

/// Raw actions (..., 4) float32 (dash, turn, kick power, kick direction) to [-1, 1] each,
/// clamped. Returns a new array.
#[pyfunction]
fn normalize_action<'py>(
    py: Python<'py>,
    actions: PyReadonlyArrayDyn<'py, f32>,
) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
    guarded("normalize_action", || {
        converted(
            py,
            "actions",
            actions,
            ACTION_SIZE,
            units::normalize_actions,
        )
    })
}

/// Normalized actions (..., 4) float32, clamped to [-1, 1], to raw units (SPEC 3): dash*100,
/// turn*180, kick power (a+1)*50, kick direction*180. Returns a new array.
#[pyfunction]
fn denormalize_action<'py>(
    py: Python<'py>,
    actions: PyReadonlyArrayDyn<'py, f32>,
) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
    guarded("denormalize_action", || {
        converted(
            py,
            "actions",
            actions,
            ACTION_SIZE,
            units::denormalize_actions,
        )
    })
}

/// Floats of one match's state in `state_into`'s layout.
fn state_floats(s: &sos_soccer::state::MatchState) -> usize {
    s.players.len() * 5 + 4
}

/// One match's state in `state_into`'s layout; `out` has `state_floats(s)` values.
fn write_state(s: &sos_soccer::state::MatchState, out: &mut [f32]) {
    for (b, row) in s.players.iter().zip(out.chunks_exact_mut(5)) {
        row.copy_from_slice(&[b.pos.x, b.pos.y, b.vel.x, b.vel.y, b.dir]);
    }
    let tail = out.len() - 4;
    out[tail..].copy_from_slice(&[s.ball.pos.x, s.ball.pos.y, s.ball.vel.x, s.ball.vel.y]);
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Batch>()?;
    m.add_function(wrap_pyfunction!(default_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_names, m)?)?;
    m.add_function(wrap_pyfunction!(scenario_json, m)?)?;
    m.add_function(wrap_pyfunction!(validate_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(observation_bounds, m)?)?;
    m.add_function(wrap_pyfunction!(normalize_observation, m)?)?;
    m.add_function(wrap_pyfunction!(denormalize_observation, m)?)?;
    m.add_function(wrap_pyfunction!(normalize_action, m)?)?;
    m.add_function(wrap_pyfunction!(denormalize_action, m)?)?;
    m.add("OBS_SIZE", OBS_SIZE)?;
    m.add("ACTION_SIZE", ACTION_SIZE)?;
    m.add("OBS_NAMES", OBS_NAMES.to_vec())?;
    m.add("ACTION_NAMES", ACTION_NAMES.to_vec())?;
    m.add("RAW_ACTION_BOUNDS", sos_soccer::RAW_ACTION_BOUNDS.to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    media::register(m)?;
    evolve::register(m)?;
    executor::register(m)?;
    teams::register(m)?;
    Ok(())
}
