//! Seed derivation: every random stream of a run (initial population, each
//! generation's GA, each game) is seeded from the run seed and its position,
//! so a run needs no RNG state in its checkpoints and does not depend on the
//! order or thread in which games are played.

/// The random streams of a run.
pub mod stream {
    pub const INITIAL_POPULATION: u64 = 1;
    pub const GA: u64 = 2;
    pub const GAME: u64 = 3;
    pub const TOURNAMENT: u64 = 4;
    pub const RANDOM_PAIRING: u64 = 5;
    /// Seeds of the experiment's analysis tournaments (accuracy, cross-tournament).
    pub const EXPERIMENT: u64 = 6;
    /// Which hall-of-fame entries a generation plays against.
    pub const OPPONENTS: u64 = 7;
    /// Seeds of the games against opponents.
    pub const OPPONENT_GAME: u64 = 8;
    /// The samples of an evolution strategy (CMA-ES, OpenAI-ES), per generation.
    pub const STRATEGY: u64 = 9;
    /// Seeds of the games that judge the islands (`ga.recolonize_interval`).
    pub const ISLAND_GAME: u64 = 10;
    /// The fresh population of a restart (`ga.restart_after`), per generation.
    pub const RESTART: u64 = 11;
    /// Seeds of the playoff's games at the end of a run (`playoff_games`).
    pub const PLAYOFF: u64 = 12;
    /// Seeds of the curriculum's check after each generation of a stage.
    pub const CURRICULUM: u64 = 13;
}

/// SplitMix64's finalizer: a bijective mix of 64 bits.
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A seed from the run seed and a path of integers (stream, generation, round, game, ...).
pub fn derive(run_seed: u64, path: &[u64]) -> u64 {
    path.iter()
        .fold(splitmix(run_seed), |h, &p| splitmix(h ^ splitmix(p)))
}

/// The seed of one game: run seed, generation, round and game index.
pub fn game_seed(run_seed: u64, generation: u64, round: u64, game: u64) -> u64 {
    derive(run_seed, &[stream::GAME, generation, round, game])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_differ_by_position_and_are_stable() {
        let a = game_seed(1, 0, 0, 0);
        assert_ne!(a, game_seed(1, 0, 0, 1));
        assert_ne!(a, game_seed(1, 0, 1, 0));
        assert_ne!(a, game_seed(1, 1, 0, 0));
        assert_ne!(a, game_seed(2, 0, 0, 0));
        assert_ne!(derive(1, &[1, 2]), derive(1, &[2, 1]));
        assert_eq!(a, game_seed(1, 0, 0, 0));
    }
}
