//! Rounds of games for a cluster: `play_games` plays a batch of games (what a
//! Ray task runs, with the GIL released), and [`backend_factory`] hands every
//! round of a run to a Python backend (`sos_soccer_env.cluster.ray_executor`).
//!
//! Everything crosses as numpy arrays, so nothing is rounded on the way: the
//! teams as float32 genes (teams, genes), the games as uint64 rows
//! (a, b, seed), and the results as uint64 rows of [`RESULT_COLUMNS`] with
//! each fitness as its f64 bit pattern. A round played remotely is therefore
//! bit for bit the round [`LocalExecutor`] plays.

use numpy::{PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use sos_evolve::evaluate::check_games;
use sos_evolve::{
    EvalError, Executor, ExecutorFactory, GameSpec, Genome, LocalExecutor, Shape, TrainConfig,
};
use sos_soccer::{BotKind, GameResult, GuidelineCounts, MatchConfig};

use crate::{guarded, value_error};

/// The columns of a result row (uint64; `fitness_*` hold f64 bits).
pub(crate) const RESULT_COLUMNS: [&str; 21] = [
    "score_home",
    "score_away",
    "fitness_home",
    "fitness_away",
    "coverage_home",
    "near_ball_home",
    "kicks_home",
    "counted_kicks_home",
    "counted_out_kicks_home",
    "out_kicks_home",
    "ball_towards_goal_home",
    "goals_home",
    "coverage_away",
    "near_ball_away",
    "kicks_away",
    "counted_kicks_away",
    "counted_out_kicks_away",
    "out_kicks_away",
    "ball_towards_goal_away",
    "goals_away",
    "cycles",
];
const COLS: usize = RESULT_COLUMNS.len();

fn counts_row(c: &GuidelineCounts) -> [u32; 8] {
    [
        c.coverage,
        c.near_ball,
        c.kicks,
        c.counted_kicks,
        c.counted_out_kicks,
        c.out_kicks,
        c.ball_towards_goal,
        c.goals,
    ]
}

fn counts_from(v: &[u32]) -> GuidelineCounts {
    GuidelineCounts {
        coverage: v[0],
        near_ball: v[1],
        kicks: v[2],
        counted_kicks: v[3],
        counted_out_kicks: v[4],
        out_kicks: v[5],
        ball_towards_goal: v[6],
        goals: v[7],
    }
}

fn encode(r: &GameResult, row: &mut [u64]) {
    row[0] = r.score[0].into();
    row[1] = r.score[1].into();
    row[2] = r.fitness[0].to_bits();
    row[3] = r.fitness[1].to_bits();
    for (side, start) in [(0, 4), (1, 12)] {
        for (k, v) in counts_row(&r.counts[side]).into_iter().enumerate() {
            row[start + k] = v.into();
        }
    }
    row[20] = r.cycles.into();
}

fn decode(row: &[u64]) -> Result<GameResult, String> {
    let mut small = [0u32; COLS];
    for (k, &v) in row.iter().enumerate() {
        if k != 2 && k != 3 {
            small[k] = u32::try_from(v)
                .map_err(|_| format!("column {} = {v} does not fit a u32", RESULT_COLUMNS[k]))?;
        }
    }
    Ok(GameResult {
        score: [small[0], small[1]],
        fitness: [f64::from_bits(row[2]), f64::from_bits(row[3])],
        counts: [counts_from(&small[4..12]), counts_from(&small[12..20])],
        cycles: small[20],
    })
}

/// Genomes of one shape from a (teams, genes) float32 array.
fn genomes(hidden: usize, genes: &PyReadonlyArray2<'_, f32>) -> PyResult<Vec<Genome>> {
    let shape = Shape::new(hidden).map_err(value_error)?;
    let [teams, n] = [genes.shape()[0], genes.shape()[1]];
    if n != shape.genes() {
        return Err(PyValueError::new_err(format!(
            "genes have {n} columns; a network of {hidden} hidden neurons has {} genes",
            shape.genes()
        )));
    }
    let flat = genes
        .as_slice()
        .map_err(|_| PyValueError::new_err("genes must be a C-contiguous float32 array"))?;
    (0..teams)
        .map(|t| {
            Genome::from_genes(shape, flat[t * n..(t + 1) * n].to_vec())
                .map_err(|e| PyValueError::new_err(format!("team {t}: {e}")))
        })
        .collect()
}

/// Game specs from a (games, 3) uint64 array of (a, b, seed).
fn specs(games: &PyReadonlyArray2<'_, u64>) -> PyResult<Vec<GameSpec>> {
    if games.shape()[1] != 3 {
        return Err(PyValueError::new_err(format!(
            "games have shape {:?}, expected (games, 3): one (a, b, seed) row per game",
            games.shape()
        )));
    }
    let flat = games
        .as_slice()
        .map_err(|_| PyValueError::new_err("games must be a C-contiguous uint64 array"))?;
    Ok(flat
        .chunks_exact(3)
        .map(|g| GameSpec::new(g[0] as usize, g[1] as usize, g[2]))
        .collect())
}

/// What a round's `config_json` carries: the match config and, when the round
/// has scripted opponents, their names. A backend passes the string through
/// untouched, so bots reach the cluster without a change to its code.
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct RoundConfig {
    #[serde(rename = "match")]
    game: MatchConfig,
    bots: Vec<BotKind>,
}

/// The match config and bots of a round: a plain MatchConfig JSON (no bots) or a RoundConfig.
fn round_config(json: &str) -> PyResult<(MatchConfig, Vec<BotKind>)> {
    if let Ok(round) = serde_json::from_str::<RoundConfig>(json) {
        round.game.validate().map_err(value_error)?;
        return Ok((round.game, round.bots));
    }
    Ok((MatchConfig::from_json(json).map_err(value_error)?, vec![]))
}

/// Plays a batch of games and returns one result row per game, in order
/// (columns: `GAME_RESULT_COLUMNS`). `genes`: (teams, genes) float32 of
/// networks with `hidden` hidden neurons; `games`: (games, 3) uint64 rows of
/// (team a, team b, seed), sides as in `sos-evolve` (the seed's top bit);
/// `config_json`: the MatchConfig, or `{"match": MatchConfig, "bots": [names]}`
/// where team index `teams + k` is bot k. Plays on `threads` threads (0 = one
/// per core) with the GIL released; any thread count gives the same bits.
#[pyfunction]
#[pyo3(signature = (hidden, genes, games, config_json, threads = 1))]
fn play_games<'py>(
    py: Python<'py>,
    hidden: usize,
    genes: PyReadonlyArray2<'py, f32>,
    games: PyReadonlyArray2<'py, u64>,
    config_json: &str,
    threads: usize,
) -> PyResult<Bound<'py, PyArray2<u64>>> {
    guarded("play_games", || {
        let teams = genomes(hidden, &genes)?;
        let games = specs(&games)?;
        let (config, bots) = round_config(config_json)?;
        let results = py.allow_threads(|| {
            LocalExecutor::new(config, threads).and_then(|ex| ex.play_games(&teams, &bots, &games))
        });
        let results = results.map_err(value_error)?;
        let out = PyArray2::<u64>::zeros(py, [results.len(), COLS], false);
        {
            let mut rw = out.readwrite();
            let rows = rw.as_slice_mut().expect("a new array is contiguous");
            for (r, row) in results.iter().zip(rows.chunks_exact_mut(COLS)) {
                encode(r, row);
            }
        }
        Ok(out)
    })
}

/// Hands every round to `backend.play_round(config_json, hidden, genes,
/// games) -> results`, taking the GIL only for that call.
struct PyExecutor {
    backend: Py<PyAny>,
    config: MatchConfig,
    hidden: usize,
}

impl Executor for PyExecutor {
    fn play_games(
        &self,
        teams: &[Genome],
        bots: &[BotKind],
        games: &[GameSpec],
    ) -> Result<Vec<GameResult>, EvalError> {
        let config_json = if bots.is_empty() {
            self.config.to_json()
        } else {
            serde_json::to_string(&RoundConfig {
                game: self.config.clone(),
                bots: bots.to_vec(),
            })
            .expect("a round config always serializes")
        };
        let n = Shape::new(self.hidden).map_err(EvalError::Shape)?.genes();
        let mut genes = Vec::with_capacity(teams.len() * n);
        for (t, g) in teams.iter().enumerate() {
            if g.genes.len() != n {
                return Err(EvalError::Executor(format!(
                    "team {t} has {} genes, the run's networks {n}",
                    g.genes.len()
                )));
            }
            genes.extend_from_slice(&g.genes);
        }
        check_games(games, teams.len() + bots.len())?;
        let specs: Vec<u64> = games
            .iter()
            .flat_map(|g| [g.a as u64, g.b as u64, g.seed])
            .collect();
        Python::with_gil(|py| {
            let failed = |e: PyErr| {
                // The traceback is what a user needs to fix a cluster problem.
                e.display(py);
                EvalError::Executor(e.to_string())
            };
            let genes = numpy::PyArray1::from_vec(py, genes)
                .reshape([teams.len(), n])
                .map_err(failed)?;
            let specs = numpy::PyArray1::from_vec(py, specs)
                .reshape([games.len(), 3])
                .map_err(failed)?;
            let rows = self
                .backend
                .call_method1(
                    py,
                    "play_round",
                    (config_json.as_str(), self.hidden, genes, specs),
                )
                .map_err(failed)?;
            let rows: PyReadonlyArray2<'_, u64> = rows.extract(py).map_err(|_| {
                EvalError::Executor("play_round must return a (games, 21) uint64 array".into())
            })?;
            if rows.shape() != [games.len(), COLS] {
                return Err(EvalError::Executor(format!(
                    "play_round returned shape {:?} for {} games, expected ({}, {COLS})",
                    rows.shape(),
                    games.len(),
                    games.len()
                )));
            }
            let flat = rows
                .as_slice()
                .map_err(|_| EvalError::Executor("play_round results are not contiguous".into()))?;
            flat.chunks_exact(COLS)
                .map(decode)
                .collect::<Result<_, _>>()
                .map_err(|e| EvalError::Executor(format!("play_round results: {e}")))
        })
    }
}

/// The executor factory of a run whose every round goes to
/// `backend.play_round(config_json, hidden, genes, games)`.
pub(crate) fn backend_factory(backend: Py<PyAny>) -> Box<ExecutorFactory<'static>> {
    Box::new(
        move |config: &TrainConfig| -> Result<Box<dyn Executor>, EvalError> {
            Ok(Box::new(PyExecutor {
                backend: Python::with_gil(|py| backend.clone_ref(py)),
                config: config.game.clone(),
                hidden: config.hidden,
            }))
        },
    )
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(play_games, m)?)?;
    m.add("GAME_RESULT_COLUMNS", RESULT_COLUMNS.to_vec())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_round_trip_bit_for_bit() {
        let r = GameResult {
            score: [3, 1],
            fitness: [0.1 + 0.2, -1.0e-300],
            counts: [counts_from(&[1, 2, 3, 4, 5, 6, 7, 8]), counts_from(&[9; 8])],
            cycles: 300,
        };
        let mut row = [0u64; COLS];
        encode(&r, &mut row);
        assert_eq!(decode(&row).unwrap(), r);
        row[0] = u64::MAX;
        assert!(decode(&row).unwrap_err().contains("score_home"));
    }
}
