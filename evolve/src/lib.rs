//! sos-evolve: neuroevolution of sos-soccer teams as in "Evolutionary Methods
//! in Self-organizing System Design": the paper's recurrent networks
//! ([`network`]), genomes and their files ([`genome`]), the genetic algorithm
//! ([`ga`]), evolution strategies on the same networks and games
//! ([`strategy`]: CMA-ES, OpenAI-ES), parallel game evaluation ([`evaluate`]), the rankings of a
//! generation behind one interface ([`ranking`]: Swiss system, round robin,
//! random pairing), training runs ([`train`]: config, checkpoint, the
//! generation loop, progress), studies of the method ([`study`]: the
//! Swiss-claim experiment, ranking accuracy), what a run costs in games
//! ([`cost`]) and the `sos-evolve` command ([`cli`]).
//!
//! Modules depend downwards only (docs/architecture.md; `tests/test_layout.py`
//! checks it): `cli` on everything, `study` on `train`, `train` and `cost` on
//! `ranking`, `train` on `opponents` and `benchmark`, those on `evaluate`, and
//! that on `ga`, `genome`, `network`, `seeds` and `files`; `strategy` sits
//! beside `ga`, on `genome` and `network`.
//!
//! Games are played only through the simulator's step API, so an evolved team
//! plays exactly the game an RL agent plays in the Python env.
//!
//! ```
//! use sos_evolve::{GaConfig, Player, Shape};
//! use rand::SeedableRng;
//! let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
//! let ga = GaConfig::default();
//! let a = ga.random_genome(Shape::new(6).unwrap(), &mut rng);
//! let b = ga.random_genome(Shape::new(6).unwrap(), &mut rng);
//! let mut player = Player::new(sos_soccer::MatchConfig::default()).unwrap();
//! let result = player.play(&a, &b, 7).unwrap();
//! assert_eq!(result.cycles, 300);
//! ```

pub mod benchmark;
pub mod cli;
pub mod cost;
pub mod evaluate;
pub mod files;
pub mod ga;
pub mod genome;
pub mod network;
pub mod opponents;
pub mod ranking;
pub mod seeds;
pub mod strategy;
pub mod study;
pub mod train;

pub use cli::{run_cli, run_cli_with, CliHooks, ExecutorChoice, StandaloneHooks};
pub use evaluate::{play_game, EvalError, Executor, GameSpec, LocalExecutor, Outcome, Player};
pub use ga::{Counts, GaConfig};
pub use genome::{Genome, GenomeError, Provenance};
pub use network::{Shape, ShapeError, TeamController};
pub use ranking::{RankedGeneration, Ranking, RankingMethod};
pub use train::{ExecutorFactory, TrainConfig, TrainError, TrainOutcome};
