//! The trainer in Python: the `sos-evolve` CLI and evolved teams as policies.
//!
//! The command line is parsed in Rust (`sos_evolve::cli`); what it leaves to
//! its host, the plots and the Ray executor, is done here in Python by
//! [`PyHooks`]: `sos_soccer_env.media.plots.main(argv)` and
//! `sos_soccer_env.cluster.ray_executor.RayExecutor`.

use std::path::Path;

use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sos_evolve::genome::GenomeError;
use sos_evolve::network::TeamController;
use sos_evolve::{CliHooks, ExecutorChoice, ExecutorFactory, Genome};
use sos_soccer::{ACTION_SIZE, OBS_SIZE};

use crate::executor::backend_factory;
use crate::{guarded, value_error};

/// The module that draws the training plots.
const PLOTS_MODULE: &str = "sos_soccer_env.media.plots";
/// The module of the Ray executor.
const RAY_MODULE: &str = "sos_soccer_env.cluster.ray_executor";

/// The message of a Python exception (its traceback printed first when
/// `traceback` is set: what a user needs to fix a failing plot or cluster).
fn python_error(py: Python<'_>, e: &PyErr, traceback: bool) -> String {
    if traceback {
        e.display(py);
    }
    e.value(py).to_string()
}

/// The hooks of the pip-installed `sos-evolve`: plots and the Ray executor in Python.
struct PyHooks;

impl CliHooks for PyHooks {
    fn plot(&self, run_dir: &Path, out: Option<&Path>) -> Result<i32, String> {
        let mut argv = vec![run_dir.display().to_string()];
        if let Some(out) = out {
            argv.extend(["--out".to_string(), out.display().to_string()]);
        }
        Python::with_gil(|py| {
            let plots = py.import(PLOTS_MODULE).map_err(|e| {
                format!(
                    "cannot load {PLOTS_MODULE}: {}",
                    python_error(py, &e, false)
                )
            })?;
            let code = plots
                .call_method1("main", (argv,))
                .map_err(|e| format!("the plots failed: {}", python_error(py, &e, true)))?;
            code.extract::<i32>()
                .map_err(|_| format!("{PLOTS_MODULE}.main returned {code}, not an exit code"))
        })
    }

    fn check_plot(&self) -> Result<(), String> {
        Python::with_gil(|py| {
            py.import(PLOTS_MODULE).map(|_| ()).map_err(|e| {
                format!(
                    "cannot load {PLOTS_MODULE}: {}",
                    python_error(py, &e, false)
                )
            })
        })
    }

    fn executor(
        &self,
        choice: &ExecutorChoice,
    ) -> Result<Option<Box<ExecutorFactory<'static>>>, String> {
        let ExecutorChoice::Ray {
            address,
            games_per_task,
        } = choice
        else {
            return Ok(None);
        };
        let backend = Python::with_gil(|py| -> Result<Py<PyAny>, String> {
            let ray = py.import(RAY_MODULE).map_err(|e| {
                format!("cannot load {RAY_MODULE}: {}", python_error(py, &e, false))
            })?;
            // Says how to install Ray when it is missing.
            ray.call_method0("require_ray")
                .map_err(|e| python_error(py, &e, false))?;
            let kwargs = PyDict::new(py);
            kwargs
                .set_item("games_per_task", *games_per_task)
                .map_err(|e| python_error(py, &e, false))?;
            let executor = ray
                .getattr("RayExecutor")
                .and_then(|c| c.call((address.as_deref(),), Some(&kwargs)))
                // A cluster that cannot be reached: say so, no traceback.
                .map_err(|e| {
                    format!(
                        "cannot start the Ray executor: {}",
                        python_error(py, &e, false)
                    )
                })?;
            Ok(executor.unbind())
        })?;
        Ok(Some(backend_factory(backend)))
    }
}

/// The hooks of `train_cli`: every `train` round on the backend it was given.
struct BackendHooks {
    backend: Py<PyAny>,
}

impl CliHooks for BackendHooks {
    fn plot(&self, run_dir: &Path, out: Option<&Path>) -> Result<i32, String> {
        PyHooks.plot(run_dir, out)
    }

    fn check_plot(&self) -> Result<(), String> {
        PyHooks.check_plot()
    }

    fn executor(
        &self,
        choice: &ExecutorChoice,
    ) -> Result<Option<Box<ExecutorFactory<'static>>>, String> {
        match choice {
            ExecutorChoice::Local => Ok(Some(backend_factory(Python::with_gil(|py| {
                self.backend.clone_ref(py)
            })))),
            ExecutorChoice::Ray { .. } => Err(
                "train_cli plays every round on the backend it is given: leave out --executor"
                    .into(),
            ),
        }
    }
}

/// Runs the `sos-evolve` command line (argv[0] is the program name) and returns
/// its exit code. Releases the GIL for the whole run (the plots and the Ray
/// executor take it when they run).
#[pyfunction]
fn evolve_cli(py: Python<'_>, argv: Vec<String>) -> PyResult<i32> {
    py.allow_threads(|| {
        guarded("sos-evolve", || {
            Ok(sos_evolve::run_cli_with(argv, &PyHooks))
        })
    })
}

/// Runs the `sos-evolve` command line with `train` playing every round
/// through `backend.play_round(config_json, hidden, genes, games)` (see
/// `sos_soccer_env.cluster.ray_executor`). Returns the exit code; the GIL is
/// released except inside the backend's calls.
#[pyfunction]
fn train_cli(py: Python<'_>, argv: Vec<String>, backend: Py<PyAny>) -> PyResult<i32> {
    if !backend.bind(py).hasattr("play_round")? {
        return Err(PyValueError::new_err(
            "backend must have a play_round(config_json, hidden, genes, games) method",
        ));
    }
    let hooks = BackendHooks { backend };
    py.allow_threads(|| guarded("sos-evolve", || Ok(sos_evolve::run_cli_with(argv, &hooks))))
}

/// An evolved team: the genome's recurrent network with one state per player.
///
/// `act` maps (players, 13) raw observations to (players, 4) raw actions,
/// exactly as `sos-evolve` plays; `reset` zeroes every player's state (call it
/// at the start of each game).
#[pyclass(module = "sos_soccer_env._core")]
pub(crate) struct EvolvedNetwork {
    genome: Genome,
    controller: TeamController,
}

#[pymethods]
impl EvolvedNetwork {
    /// Loads a genome file; `players` is the team size it will control.
    #[staticmethod]
    #[pyo3(signature = (path, players = 11))]
    fn load(path: &str, players: usize) -> PyResult<Self> {
        guarded("EvolvedNetwork.load", || {
            let genome = Genome::load(Path::new(path)).map_err(|e| match &e {
                // A missing file is Python's FileNotFoundError, as open() would raise.
                GenomeError::Read { source, .. }
                    if source.kind() == std::io::ErrorKind::NotFound =>
                {
                    PyFileNotFoundError::new_err(format!(
                        "genome file {path} does not exist (a genome is a champion.json or \
                         hall_of_fame/gen-*.json that sos-evolve train wrote)"
                    ))
                }
                _ => value_error(e),
            })?;
            Self::build(genome, players)
        })
    }

    /// Builds a team from a genome's JSON text.
    #[staticmethod]
    #[pyo3(signature = (text, players = 11))]
    fn from_json(text: &str, players: usize) -> PyResult<Self> {
        guarded("EvolvedNetwork.from_json", || {
            let genome = Genome::from_json(text, Path::new("<json>")).map_err(value_error)?;
            Self::build(genome, players)
        })
    }

    #[getter]
    fn players(&self) -> usize {
        self.controller.players()
    }

    #[getter]
    fn hidden(&self) -> usize {
        self.genome.shape.hidden
    }

    #[getter]
    fn num_genes(&self) -> usize {
        self.genome.genes.len()
    }

    /// The genome file's JSON (shape, weights, biases, provenance).
    fn to_json(&self) -> String {
        self.genome.to_json()
    }

    fn reset(&mut self) {
        self.controller.reset();
    }

    /// The team of `from_json(text, players)` with the recurrent state `state`
    /// (`state()`): it acts as the original would, mid-game too.
    #[staticmethod]
    fn restore(text: &str, players: usize, state: Vec<f32>) -> PyResult<Self> {
        let mut team = Self::from_json(text, players)?;
        team.controller.set_state(&state).map_err(value_error)?;
        Ok(team)
    }

    /// The recurrent state the team carries from cycle to cycle.
    fn state(&self) -> Vec<f32> {
        self.controller.state().to_vec()
    }

    /// Pickles (and deep-copies) as the genome, the team size and the state.
    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (String, usize, Vec<f32>))> {
        let rebuild = slf.get_type().getattr("restore")?;
        let team = slf.borrow();
        Ok((
            rebuild,
            (
                team.to_json(),
                team.players(),
                team.controller.state().to_vec(),
            ),
        ))
    }

    /// (players, 13) float32 raw observations -> (players, 4) float32 raw actions.
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        observations: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let p = self.controller.players();
        let shape = observations.shape();
        if shape != [p, OBS_SIZE] {
            return Err(PyValueError::new_err(format!(
                "observations have shape {shape:?}, expected ({p}, {OBS_SIZE}): one row per player"
            )));
        }
        let obs = observations.as_slice().map_err(|_| {
            PyValueError::new_err("observations must be a C-contiguous float32 array")
        })?;
        let out = PyArray2::<f32>::zeros(py, [p, ACTION_SIZE], false);
        {
            let mut rw = out.readwrite();
            let actions = rw.as_slice_mut().expect("a new array is contiguous");
            self.controller.act(obs, actions);
        }
        Ok(out)
    }
}

impl EvolvedNetwork {
    pub(crate) fn controller_mut(&mut self) -> &mut TeamController {
        &mut self.controller
    }

    /// The same network with its own zero state.
    pub(crate) fn fresh_controller(&self) -> TeamController {
        let mut c = self.controller.clone();
        c.reset();
        c
    }

    fn build(genome: Genome, players: usize) -> PyResult<Self> {
        if !(1..=sos_soccer::config::MAX_PLAYERS_PER_TEAM).contains(&players) {
            return Err(PyValueError::new_err(format!(
                "players = {players}: expected 1..=30"
            )));
        }
        let controller = genome.controller(players).map_err(value_error)?;
        Ok(Self { genome, controller })
    }
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<EvolvedNetwork>()?;
    m.add_function(wrap_pyfunction!(evolve_cli, m)?)?;
    m.add_function(wrap_pyfunction!(train_cli, m)?)?;
    Ok(())
}
