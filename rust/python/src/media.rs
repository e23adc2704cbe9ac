//! Frames, replays and the web viewer for Python: thin wrappers over
//! `sos_soccer::{render, replay, viewer}`. Errors become `ValueError` (bad
//! input, damaged files) or `OSError` (files that cannot be read or written);
//! a panic becomes a `RuntimeError`, never an abort.

use std::collections::BTreeMap;

use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray2, PyArray3, PyReadonlyArrayDyn};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use sos_soccer::render::{self, DEFAULT_HEIGHT, DEFAULT_WIDTH};
use sos_soccer::replay::{Recorder, Replay, ReplayError};
use sos_soccer::{viewer, MatchConfig, MatchState, ACTION_SIZE};

use crate::{guarded, Batch};

fn replay_error(e: ReplayError) -> PyErr {
    match e {
        ReplayError::Io { .. } => PyOSError::new_err(e.to_string()),
        other => PyValueError::new_err(other.to_string()),
    }
}

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

fn frame<'py>(
    py: Python<'py>,
    config: &MatchConfig,
    state: &MatchState,
    width: usize,
    height: usize,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    let buf = render::render_rgb_vec(config, state, width, height).map_err(value_error)?;
    let arr = Array3::from_shape_vec((height, width, 3), buf).map_err(value_error)?;
    Ok(arr.into_pyarray(py))
}

/// Draws match `index` of `batch` as an RGB frame: uint8 array (height, width, 3).
#[pyfunction]
#[pyo3(signature = (batch, index=0, width=DEFAULT_WIDTH, height=DEFAULT_HEIGHT))]
fn render_rgb<'py>(
    py: Python<'py>,
    batch: &Batch,
    index: usize,
    width: usize,
    height: usize,
) -> PyResult<Bound<'py, PyArray3<u8>>> {
    guarded("render_rgb", || {
        let m = batch.match_at(index)?;
        frame(py, m.config(), m.state(), width, height)
    })
}

/// Records the game of match `index` of a batch, cycle by cycle, into a replay.
/// Create it right after the match is reset; call `record` after each step.
#[pyclass(module = "sos_soccer_env._core")]
struct ReplayRecorder {
    inner: Recorder,
}

#[pymethods]
impl ReplayRecorder {
    #[new]
    #[pyo3(signature = (batch, index=0, meta=None))]
    fn new(batch: &Batch, index: usize, meta: Option<BTreeMap<String, String>>) -> PyResult<Self> {
        guarded("ReplayRecorder()", || {
            let mut inner = Recorder::new(batch.match_at(index)?).map_err(replay_error)?;
            for (k, v) in meta.unwrap_or_default() {
                inner.set_meta(&k, &v);
            }
            Ok(Self { inner })
        })
    }

    /// Records the step match `index` just played with `actions` (float32, players x 4 values).
    fn record(
        &mut self,
        batch: &Batch,
        index: usize,
        actions: PyReadonlyArrayDyn<'_, f32>,
    ) -> PyResult<()> {
        guarded("ReplayRecorder.record", || {
            let actions = actions.as_slice().map_err(|_| {
                PyValueError::new_err("`actions` must be a C-contiguous float32 array")
            })?;
            self.inner
                .record(actions, batch.match_at(index)?)
                .map_err(replay_error)
        })
    }

    fn set_meta(&mut self, key: &str, value: &str) {
        self.inner.set_meta(key, value);
    }

    /// Cycles recorded so far.
    #[getter]
    fn cycles(&self) -> u32 {
        self.inner.cycles()
    }

    /// The replay so far, as a ReplayFile (the recorder can go on).
    fn replay(&self) -> ReplayFile {
        ReplayFile {
            inner: self.inner.replay().clone(),
        }
    }
}

/// A loaded, checked replay.
#[pyclass(module = "sos_soccer_env._core")]
struct ReplayFile {
    inner: Replay,
}

#[pymethods]
impl ReplayFile {
    /// Reads and checks a replay file (JSON or gzip-compressed JSON), bounded
    /// in size by its own config. With `verify=True` it also re-simulates the
    /// game and raises ValueError when any field does not reproduce, so a
    /// viewer never shows a replay that fails verification.
    #[staticmethod]
    #[pyo3(signature = (path, verify=false))]
    fn load(py: Python<'_>, path: std::path::PathBuf, verify: bool) -> PyResult<Self> {
        py.allow_threads(|| {
            guarded("ReplayFile.load", || {
                let inner = if verify {
                    Replay::load_verified(&path).map_err(replay_error)?.0
                } else {
                    Replay::load(&path).map_err(replay_error)?
                };
                Ok(Self { inner })
            })
        })
    }

    /// Reads and checks a replay from file contents (`verify` as in `load`).
    #[staticmethod]
    #[pyo3(signature = (data, verify=false))]
    fn from_bytes(data: &[u8], verify: bool) -> PyResult<Self> {
        guarded("ReplayFile.from_bytes", || {
            let inner = Replay::from_bytes(data).map_err(replay_error)?;
            if verify {
                inner.verify().map_err(replay_error)?;
            }
            Ok(Self { inner })
        })
    }

    /// Writes the file (gzip when the name ends in .gz), replacing it atomically.
    fn save(&self, path: std::path::PathBuf) -> PyResult<()> {
        guarded("ReplayFile.save", || {
            self.inner.save(&path).map_err(replay_error)
        })
    }

    /// Re-simulates the game from (config, seed, actions) and checks every
    /// cycle bit for bit. Returns a JSON report; raises ValueError naming the
    /// first cycle that differs.
    fn verify(&self, py: Python<'_>) -> PyResult<String> {
        let inner = &self.inner;
        py.allow_threads(|| {
            guarded("ReplayFile.verify", || {
                let report = inner.verify().map_err(replay_error)?;
                serde_json::to_string(&report).map_err(value_error)
            })
        })
    }

    /// Frame `cycle` (0..=cycles) drawn as an RGB uint8 array (height, width, 3).
    #[pyo3(signature = (cycle, width=DEFAULT_WIDTH, height=DEFAULT_HEIGHT))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        cycle: usize,
        width: usize,
        height: usize,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        guarded("ReplayFile.render", || {
            let state = self.inner.state_at(cycle).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "cycle {cycle} is out of range: the replay has frames 0..={}",
                    self.inner.cycles
                ))
            })?;
            frame(py, &self.inner.config, &state, width, height)
        })
    }

    /// The self-contained HTML viewer page of this replay.
    fn html(&self) -> String {
        viewer::html_string(&self.inner)
    }

    /// Writes the self-contained HTML viewer page to `path`.
    fn write_html(&self, path: std::path::PathBuf) -> PyResult<()> {
        guarded("ReplayFile.write_html", || {
            viewer::write_html(&self.inner, &path).map_err(replay_error)
        })
    }

    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    #[getter]
    fn cycles(&self) -> u32 {
        self.inner.cycles
    }

    #[getter]
    fn seed(&self) -> u64 {
        self.inner.seed
    }

    #[getter]
    fn version(&self) -> u32 {
        self.inner.version
    }

    #[getter]
    fn config_json(&self) -> String {
        self.inner.config.to_json()
    }

    #[getter]
    fn meta(&self) -> BTreeMap<String, String> {
        self.inner.meta.clone()
    }

    #[getter]
    fn events_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner.events).map_err(value_error)
    }

    #[getter]
    fn result_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.inner.result).map_err(value_error)
    }

    /// Positions as stored: (players (frames, P, 3) float32 x, y, heading;
    /// ball (frames, 2) float32; score (frames, 2) int64).
    #[allow(clippy::type_complexity)]
    fn frames<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyArray3<f32>>,
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray2<i64>>,
    )> {
        let f = &self.inner.frames;
        let (t, p) = (f.players.len(), self.inner.config.num_players());
        let mut players = Vec::with_capacity(t * p * 3);
        for row in &f.players {
            for q in row.chunks_exact(3) {
                players.extend_from_slice(&[
                    q[0] as f32 / f.pos_scale,
                    q[1] as f32 / f.pos_scale,
                    q[2] as f32 / f.dir_scale,
                ]);
            }
        }
        let ball: Vec<f32> = f
            .ball
            .iter()
            .flat_map(|b| [b[0] as f32 / f.pos_scale, b[1] as f32 / f.pos_scale])
            .collect();
        let score: Vec<i64> = f
            .score
            .iter()
            .flat_map(|s| [s[0] as i64, s[1] as i64])
            .collect();
        Ok((
            Array3::from_shape_vec((t, p, 3), players)
                .map_err(value_error)?
                .into_pyarray(py),
            Array2::from_shape_vec((t, 2), ball)
                .map_err(value_error)?
                .into_pyarray(py),
            Array2::from_shape_vec((t, 2), score)
                .map_err(value_error)?
                .into_pyarray(py),
        ))
    }

    /// The recorded actions, float32 (cycles, P, 4), exactly as they were stepped.
    fn actions<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let p = self.inner.config.num_players();
        let flat: Vec<f32> = self.inner.actions.iter().flatten().copied().collect();
        Ok(
            Array3::from_shape_vec((self.inner.actions.len(), p, ACTION_SIZE), flat)
                .map_err(value_error)?
                .into_pyarray(py),
        )
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(render_rgb, m)?)?;
    m.add_class::<ReplayRecorder>()?;
    m.add_class::<ReplayFile>()?;
    m.add("REPLAY_FORMAT", sos_soccer::replay::FORMAT)?;
    m.add("REPLAY_VERSION", sos_soccer::replay::VERSION)?;
    m.add("RENDER_SIZE", (DEFAULT_WIDTH, DEFAULT_HEIGHT))?;
    Ok(())
}
