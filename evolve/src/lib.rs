//! sos-evolve: neuroevolution of sos-soccer teams as in "Evolutionary Methods
//! in Self-organizing System Design": the paper's recurrent networks
//! ([`network`]), genomes and their files ([`genome`]), the genetic algorithm
//! ([`ga`]), the Swiss-system, round-robin and random-pairing rankings
//! ([`swiss`], [`round_robin`], [`random_pairing`]), parallel game
//! evaluation ([`evaluate`]), the generation loop ([`trainer`]), the
//! Swiss-claim experiment and ranking accuracy ([`experiment`],
//! [`accuracy`]) and the `sos-evolve` command ([`cli`]).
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

pub mod accuracy;
pub mod benchmark;
pub mod cli;
pub mod cost;
pub mod evaluate;
pub mod experiment;
pub mod files;
pub mod ga;
pub mod genome;
pub mod network;
pub mod opponents;
pub mod random_pairing;
pub mod round_robin;
pub mod seeds;
pub mod swiss;
pub mod trainer;

pub use cli::run_cli;
pub use evaluate::{play_game, EvalError, Executor, GameSpec, LocalExecutor, Player};
pub use ga::{Counts, GaConfig};
pub use genome::{Genome, GenomeError, Provenance};
pub use network::{Shape, ShapeError, TeamController};
pub use trainer::{Ranking, TrainConfig, TrainError, TrainOutcome};
