//! The trainer in Python: the `sos-evolve` CLI and evolved teams as policies.

use std::path::Path;

use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sos_evolve::network::TeamController;
use sos_evolve::Genome;
use sos_soccer::{ACTION_SIZE, OBS_SIZE};

use crate::{guarded, value_error};

/// Runs the `sos-evolve` command line (argv[0] is the program name) and returns
/// its exit code. Releases the GIL for the whole run.
#[pyfunction]
fn evolve_cli(py: Python<'_>, argv: Vec<String>) -> PyResult<i32> {
    py.allow_threads(|| guarded("sos-evolve", || Ok(sos_evolve::run_cli(argv))))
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
            let genome = Genome::load(Path::new(path)).map_err(value_error)?;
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
    Ok(())
}
