//! Evolution works, with fixed seeds: after population 20 x 30 generations of
//! Swiss ranking, the evolved population (generation 30) beats the population
//! it evolved from (generation 0) in a clear majority of games, and the
//! champion beats the generation-0 champion. A control drawn from the same
//! random-genome distribution as generation 0, never evolved, plays the same
//! games and does neither.
//!
//! Both populations are read back from the run's files: generation 0 from the
//! checkpoint written before it was ranked (kept as `checkpoint.prev.json`),
//! generation 30 from the final `checkpoint.json`.
//!
//! Training and test games use seeded start jitter (2 m) and rcssserver noise,
//! so every seeded game is a different game and no team can win by
//! exploiting one fixed trajectory. (With the paper's noiseless game a seed
//! changes nothing but the sides.)

use rand::SeedableRng;
use sos_evolve::study::accuracy::load_population;
use sos_evolve::train::{self, RunOptions, CHECKPOINT_FILE, PREV_CHECKPOINT_FILE};
use sos_evolve::{Executor, GaConfig, GameSpec, Genome, LocalExecutor, TrainConfig};
use sos_soccer::MatchConfig;

const SEEDS: [u64; 3] = [2, 5, 7];
const POPULATION: usize = 20;
const GENERATIONS: u64 = 30;

fn noisy_game() -> MatchConfig {
    MatchConfig {
        start_jitter: 2.0,
        noise: true,
        ..Default::default()
    }
}

/// Games won by `teams` in one game of each team against each opponent
/// (seeded, sides alternating), and the games played. A draw is not a win.
fn wins(teams: &[Genome], opponents: &[Genome], games_per_pair: u64) -> (u32, u32) {
    let executor = LocalExecutor::new(noisy_game(), 0).unwrap();
    let mut all = teams.to_vec();
    all.extend_from_slice(opponents);
    let mut specs = Vec::new();
    for i in 0..teams.len() {
        for j in 0..opponents.len() {
            for k in 0..games_per_pair {
                // The seed's top bit puts the team away in every other game.
                let away = (i as u64 + j as u64 + k) % 2;
                let seed = (10_000 + 10_000 * i as u64 + 100 * j as u64 + k) | (away << 63);
                specs.push(GameSpec::new(i, teams.len() + j, seed));
            }
        }
    }
    let results = executor.play_round(&all, &specs).unwrap();
    let won = specs
        .iter()
        .zip(&results)
        .filter(|(s, r)| r.winner() == Some(s.side_of_a()))
        .count();
    (won as u32, specs.len() as u32)
}

/// What one run showed, for the evolved teams and the unevolved control.
#[derive(Debug)]
struct Run {
    /// Wins of the generation-30 population against generation 0 (of 400).
    evolved_population: u32,
    /// Wins of 20 unevolved random genomes in the same games (of 400).
    control_population: u32,
    /// Wins of the champion against the generation-0 champion (of 20).
    champion: u32,
    /// Wins of one unevolved random genome against the generation-0 champion (of 20).
    control_champion: u32,
}

fn run(seed: u64) -> Run {
    let dir =
        std::env::temp_dir().join(format!("sos-evolution-works-{}-{seed}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let config = TrainConfig {
        population: POPULATION,
        generations: GENERATIONS,
        seed,
        out_dir: dir.clone(),
        // Checkpoints before generation 0 and at the end only, so the one
        // kept as checkpoint.prev.json holds the generation-0 population.
        checkpoint_interval: GENERATIONS,
        game: noisy_game(),
        ..Default::default()
    };
    let out = train::train(config, RunOptions::default()).unwrap();
    let first = load_population(&dir.join(PREV_CHECKPOINT_FILE)).unwrap();
    let last = load_population(&dir.join(CHECKPOINT_FILE)).unwrap();
    assert_eq!((first.generation, last.generation), (0, GENERATIONS));
    assert_eq!(first.population.len(), POPULATION);
    assert_eq!(last.population.len(), POPULATION);
    let champion_0 = Genome::load(&dir.join("hall_of_fame/gen-000000.json")).unwrap();
    assert_eq!(champion_0.provenance.generation, Some(0));
    assert_eq!(out.champion.provenance.generation, Some(GENERATIONS - 1));
    std::fs::remove_dir_all(&dir).unwrap();

    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed + 2024);
    let unevolved: Vec<Genome> = (0..POPULATION)
        .map(|_| GaConfig::default().random_genome(champion_0.shape, &mut rng))
        .collect();
    let (evolved_population, n) = wins(&last.population, &first.population, 1);
    assert_eq!(n, 400);
    let (control_population, _) = wins(&unevolved, &first.population, 1);
    let one = std::slice::from_ref(&champion_0);
    let (champion, n) = wins(std::slice::from_ref(&out.champion), one, 20);
    assert_eq!(n, 20);
    let (control_champion, _) = wins(&unevolved[..1], one, 20);
    let r = Run {
        evolved_population,
        control_population,
        champion,
        control_champion,
    };
    eprintln!("seed {seed}: {r:?}");
    r
}

/// Pooled over the three seeds (1200 games each way), the evolved
/// populations win at least 60% against generation 0 and the control less
/// than 55% (an unevolved population is generation 0's kind: about half).
/// The champion beats the generation-0 champion in at least 16 of 20 games in
/// two of the three runs (one short run can stall), a random genome in none.
#[test]
fn evolved_teams_beat_generation_0_and_unevolved_ones_do_not() {
    let runs: Vec<Run> = SEEDS.into_iter().map(run).collect();
    let games = 400 * runs.len() as u32;
    let evolved: u32 = runs.iter().map(|r| r.evolved_population).sum();
    let control: u32 = runs.iter().map(|r| r.control_population).sum();
    assert!(
        evolved * 100 >= 60 * games,
        "evolved populations won {evolved} of {games}: {runs:?}"
    );
    assert!(
        control * 100 < 55 * games,
        "the control won {control} of {games}: the bar proves nothing: {runs:?}"
    );
    let champions = runs.iter().filter(|r| r.champion >= 16).count();
    assert!(
        champions >= 2,
        "champions beat the generation-0 champion in {champions} of 3 runs: {runs:?}"
    );
    assert!(
        runs.iter().all(|r| r.control_champion < 16),
        "a random genome beat the generation-0 champion: {runs:?}"
    );
}
