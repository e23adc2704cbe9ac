//! Teams in Python: the scripted bots of the simulator, and the one game loop
//! (`sos_soccer::play`) driving any Python policy.

use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sos_evolve::network::TeamController;
use sos_soccer::{
    Bot, BotKind, Match, MatchConfig, PolicyError, RngState, TeamPolicy, ACTION_SIZE, OBS_SIZE,
};

use crate::evolve::EvolvedNetwork;
use crate::{guarded, value_error};

/// A scripted team of the bot ladder (`still`, `random`, `chase`,
/// `positional`, `passing`): (players, 13) raw observations to (players, 4)
/// raw actions, exactly the bot the trainer plays against.
#[pyclass(module = "sos_soccer_env._core")]
pub(crate) struct ScriptedTeam {
    bot: Bot,
    players: usize,
    /// The config it was built for, kept for pickling.
    config_json: Option<String>,
}

#[pymethods]
impl ScriptedTeam {
    /// `config_json`: the MatchConfig of the games it plays (field, physics, team size).
    #[new]
    #[pyo3(signature = (name, config_json = None))]
    fn new(name: &str, config_json: Option<&str>) -> PyResult<Self> {
        guarded("ScriptedTeam", || {
            let kind = BotKind::from_name(name).map_err(value_error)?;
            let config = match config_json {
                Some(text) => MatchConfig::from_json(text).map_err(value_error)?,
                None => MatchConfig::default(),
            };
            Ok(Self {
                bot: Bot::new(kind, &config),
                players: config.players_per_team,
                config_json: config_json.map(str::to_string),
            })
        })
    }

    /// The team of `ScriptedTeam(name, config_json)` with its random stream at
    /// `rng_json` (`rng_state_json()`): it acts as the original would.
    #[staticmethod]
    #[pyo3(signature = (name, config_json, rng_json))]
    fn restore(name: &str, config_json: Option<&str>, rng_json: &str) -> PyResult<Self> {
        let mut team = Self::new(name, config_json)?;
        let state: RngState = serde_json::from_str(rng_json)
            .map_err(|e| value_error(format!("not a random stream state: {e}")))?;
        team.bot.set_rng_state(&state);
        Ok(team)
    }

    /// Where the bot's random stream stands, as JSON.
    fn rng_state_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.bot.rng_state()).map_err(value_error)
    }

    #[allow(clippy::type_complexity)]
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (&'static str, Option<String>, String))> {
        let rebuild = slf.get_type().getattr("restore")?;
        let team = slf.borrow();
        Ok((
            rebuild,
            (
                team.name(),
                team.config_json.clone(),
                team.rng_state_json()?,
            ),
        ))
    }

    #[getter]
    fn name(&self) -> &'static str {
        self.bot.kind().name()
    }

    #[getter]
    fn players(&self) -> usize {
        self.players
    }

    /// Seeds the bot's random stream (only `random` has one).
    fn reset(&mut self, seed: u64) {
        self.bot.reset(seed);
    }

    /// (players, 13) float32 raw observations -> (players, 4) float32 raw actions.
    fn act<'py>(
        &mut self,
        py: Python<'py>,
        observations: PyReadonlyArray2<'py, f32>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let shape = observations.shape();
        if shape[1] != OBS_SIZE || shape[0] == 0 {
            return Err(PyValueError::new_err(format!(
                "observations have shape {shape:?}, expected (players, {OBS_SIZE})"
            )));
        }
        let obs = observations.as_slice().map_err(|_| {
            PyValueError::new_err("observations must be a C-contiguous float32 array")
        })?;
        let out = PyArray2::<f32>::zeros(py, [shape[0], ACTION_SIZE], false);
        {
            let mut rw = out.readwrite();
            let actions = rw.as_slice_mut().expect("a new array is contiguous");
            self.bot.act(obs, actions).map_err(value_error)?;
        }
        Ok(out)
    }
}

/// A Python policy (`reset(seed=...)`, `act(observations) -> actions`) as a
/// team of the Rust game loop. The first Python error is kept and re-raised.
struct PyPolicy<'py> {
    policy: Bound<'py, PyAny>,
    players: usize,
    error: Option<PyErr>,
}

impl TeamPolicy for PyPolicy<'_> {
    fn reset(&mut self, seed: u64) {
        let call = self.policy.hasattr("reset").and_then(|has| {
            if !has {
                return Ok(());
            }
            let kwargs = pyo3::types::PyDict::new(self.policy.py());
            kwargs.set_item("seed", seed)?;
            self.policy
                .call_method("reset", (), Some(&kwargs))
                .map(|_| ())
        });
        if let Err(e) = call {
            self.error.get_or_insert(e);
        }
    }

    fn act(&mut self, observations: &[f32], actions: &mut [f32]) -> Result<(), PolicyError> {
        let py = self.policy.py();
        let fail = |e: PyErr, slot: &mut Option<PyErr>| {
            let message = e.to_string();
            slot.get_or_insert(e);
            PolicyError(message)
        };
        if let Some(e) = &self.error {
            return Err(PolicyError(e.to_string()));
        }
        let obs = numpy::PyArray1::from_slice(py, observations)
            .reshape([self.players, OBS_SIZE])
            .map_err(|e| fail(e, &mut self.error))?;
        let out = self
            .policy
            .call_method1("act", (obs,))
            .map_err(|e| fail(e, &mut self.error))?;
        let np = py.import("numpy").map_err(|e| fail(e, &mut self.error))?;
        let out = np
            .call_method1("asarray", (out, "float32"))
            .map_err(|e| fail(e, &mut self.error))?;
        let shape: Vec<usize> = out
            .getattr("shape")
            .and_then(|s| s.extract())
            .map_err(|e| fail(e, &mut self.error))?;
        if shape != [self.players, ACTION_SIZE] {
            let e = PyValueError::new_err(format!(
                "act() returned shape {shape:?}, expected ({}, {ACTION_SIZE}): one row per player",
                self.players
            ));
            return Err(fail(e, &mut self.error));
        }
        let flat = np
            .call_method1("ascontiguousarray", (out,))
            .and_then(|a| a.call_method0("ravel"))
            .and_then(|a| a.extract::<Vec<f32>>())
            .map_err(|e| fail(e, &mut self.error))?;
        actions.copy_from_slice(&flat);
        Ok(())
    }
}

/// The Rust side of a Python team: a built-in team runs in Rust directly.
enum Side<'py> {
    Evolved(PyRefMut<'py, EvolvedNetwork>),
    Scripted(PyRefMut<'py, ScriptedTeam>),
    /// A copy, when one built-in team object plays both sides.
    OwnedEvolved(Box<TeamController>),
    OwnedScripted(Box<Bot>),
    Python(PyPolicy<'py>),
}

impl<'py> Side<'py> {
    /// The side playing team `team` (0 home, 1 away) of a game of `config`.
    fn of(
        policy: &Bound<'py, PyAny>,
        other: Option<&Side<'_>>,
        config: &MatchConfig,
        team: usize,
    ) -> Self {
        let players = config.team_sizes()[team];
        if let Ok(net) = policy.downcast::<EvolvedNetwork>() {
            return match (net.try_borrow_mut(), other) {
                (Ok(net), _) => Side::Evolved(net),
                (Err(_), Some(Side::Evolved(first))) => {
                    Side::OwnedEvolved(Box::new(first.fresh_controller()))
                }
                (Err(_), _) => Side::OwnedEvolved(Box::new(net.borrow().fresh_controller())),
            };
        }
        if let Ok(scripted) = policy.downcast::<ScriptedTeam>() {
            if scripted.borrow().players != players {
                // Built for another team size (the sides differ): the same bot for this side.
                let kind = scripted.borrow().bot.kind();
                return Side::OwnedScripted(Box::new(Bot::for_team(kind, config, team)));
            }
            let team = scripted;
            return match (team.try_borrow_mut(), other) {
                (Ok(team), _) => Side::Scripted(team),
                (Err(_), Some(Side::Scripted(first))) => {
                    Side::OwnedScripted(Box::new(first.bot.clone()))
                }
                (Err(_), _) => Side::OwnedScripted(Box::new(team.borrow().bot.clone())),
            };
        }
        Side::Python(PyPolicy {
            policy: policy.clone(),
            players,
            error: None,
        })
    }

    fn policy(&mut self) -> &mut dyn TeamPolicy {
        match self {
            Side::Evolved(net) => net.controller_mut(),
            Side::Scripted(team) => &mut team.bot,
            Side::OwnedEvolved(c) => c.as_mut(),
            Side::OwnedScripted(b) => b.as_mut(),
            Side::Python(p) => p,
        }
    }

    fn take_error(&mut self) -> Option<PyErr> {
        match self {
            Side::Python(p) => p.error.take(),
            _ => None,
        }
    }
}

/// Plays one whole game through the simulator's one game loop and returns
/// its result as JSON. `home` and `away` are policies (`act(observations)`
/// on (players, 13) arrays in the match's units, optional `reset(seed=...)`,
/// reset with `policy_seeds(seed)`); `_core.EvolvedNetwork` and
/// `_core.ScriptedTeam` run in Rust without a Python call per cycle.
#[pyfunction]
fn play_game(
    home: &Bound<'_, PyAny>,
    away: &Bound<'_, PyAny>,
    seed: u64,
    config_json: &str,
) -> PyResult<String> {
    guarded("play_game", || {
        let config = MatchConfig::from_json(config_json).map_err(value_error)?;
        let mut game = Match::new(config.clone(), seed).map_err(value_error)?;
        let mut h = Side::of(home, None, &config, 0);
        let mut a = Side::of(away, Some(&h), &config, 1);
        let result = sos_soccer::play(&mut game, h.policy(), a.policy(), seed);
        if let Some(e) = h.take_error().or_else(|| a.take_error()) {
            return Err(e);
        }
        let result = result.map_err(value_error)?;
        Ok(serde_json::to_string(&result).expect("a result always serializes"))
    })
}

/// The seeds `play_game` resets the (home, away) policies with for a game seed.
#[pyfunction]
fn policy_seeds(seed: u64) -> (u64, u64) {
    let [h, a] = sos_soccer::policy_seeds(seed);
    (h, a)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<ScriptedTeam>()?;
    m.add_function(wrap_pyfunction!(play_game, m)?)?;
    m.add_function(wrap_pyfunction!(policy_seeds, m)?)?;
    m.add(
        "BOT_NAMES",
        BotKind::ALL.iter().map(|k| k.name()).collect::<Vec<_>>(),
    )?;
    Ok(())
}
