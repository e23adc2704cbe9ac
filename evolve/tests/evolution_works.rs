//! Evolution works (issue item 6), with fixed seeds: after population 20 x 30
//! generations of Swiss ranking, the champion beats the generation-0 champion
//! in at least 80% of 20 seeded games, and its guideline counts show the
//! first achievements (covering the field, reaching the ball, and with them
//! the ball in the opponent half). A fresh random team fails the same check.
//!
//! Training and test games use seeded start jitter (2 m) and rcssserver noise,
//! so the 20 seeded games are 20 different games and the champion cannot
//! win by exploiting one fixed trajectory. (With the paper's noiseless game a
//! seed changes nothing but the sides.)

use rand::SeedableRng;
use sos_evolve::train::{self, RunOptions};
use sos_evolve::{GaConfig, Genome, Player, TrainConfig};
use sos_soccer::{GuidelineCounts, MatchConfig};

fn noisy_game() -> MatchConfig {
    MatchConfig {
        start_jitter: 2.0,
        noise: true,
        ..Default::default()
    }
}

/// Mean counts of both teams over 20 seeded games, sides alternating.
struct Check {
    wins: u32,
    team: [f64; 4],
    opponent: [f64; 4],
}

fn means(c: &GuidelineCounts) -> [f64; 4] {
    [
        c.coverage as f64,
        c.near_ball as f64,
        c.counted_kicks as f64,
        c.ball_towards_goal as f64,
    ]
}

fn check(team: &Genome, opponent: &Genome) -> Check {
    let mut player = Player::new(noisy_game()).unwrap();
    let mut out = Check {
        wins: 0,
        team: [0.0; 4],
        opponent: [0.0; 4],
    };
    for k in 0..20u64 {
        let home = k % 2 == 0;
        let (h, a) = if home {
            (team, opponent)
        } else {
            (opponent, team)
        };
        let r = player.play(h, a, 10_000 + k).unwrap();
        let side = usize::from(!home);
        if r.winner() == Some(side) {
            out.wins += 1;
        }
        for (x, v) in out.team.iter_mut().zip(means(&r.counts[side])) {
            *x += v / 20.0;
        }
        for (x, v) in out.opponent.iter_mut().zip(means(&r.counts[1 - side])) {
            *x += v / 20.0;
        }
    }
    out
}

/// The check of item 6: at least 16 of 20 wins, and the first achievements
/// appear in the team's counts: it holds field checkpoints (coverage) and
/// wins near-the-ball samples. (Which higher guideline decides its wins, kicks
/// or the ball in the opponent half, varies from run to run.)
fn passes(c: &Check) -> bool {
    c.wins >= 16 && c.team[0] > 0.0 && c.team[1] > 0.0
}

/// One fixed-seed run: (champion passes, random team passes).
fn run(seed: u64) -> (bool, bool) {
    let dir =
        std::env::temp_dir().join(format!("sos-evolution-works-{}-{seed}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let config = TrainConfig {
        population: 20,
        generations: 30,
        seed,
        out_dir: dir.clone(),
        game: noisy_game(),
        ..Default::default()
    };
    let out = train::train(config, RunOptions::default()).unwrap();
    let gen0 = Genome::load(&dir.join("hall_of_fame/gen-000000.json")).unwrap();
    assert_eq!(gen0.provenance.generation, Some(0));

    let champ = check(&out.champion, &gen0);
    eprintln!(
        "seed {seed}: champion vs generation-0 champion: {}/20 wins; coverage, near ball, counted kicks, ball to goal per game: {:.1?} vs {:.1?}",
        champ.wins, champ.team, champ.opponent
    );
    let random = GaConfig::default().random_genome(
        gen0.shape,
        &mut rand_chacha::ChaCha8Rng::seed_from_u64(seed + 2024),
    );
    let rand = check(&random, &gen0);
    eprintln!(
        "seed {seed}: random team vs generation-0 champion: {}/20 wins; {:.1?} vs {:.1?}",
        rand.wins, rand.team, rand.opponent
    );

    // The log shows the first achievements too: in each of the last five
    // generations the champion held checkpoints and won near-ball samples in
    // its ranking games.
    let log = std::fs::read_to_string(dir.join("log.jsonl")).unwrap();
    let lines: Vec<train::LogLine> = log
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 30);
    let per_game = |l: &train::LogLine| {
        let g = l.champion.games.max(1) as f64;
        (
            l.champion.counts.coverage as f64 / g,
            l.champion.counts.near_ball as f64 / g,
        )
    };
    let grew = lines[25..]
        .iter()
        .all(|l| per_game(l).0 > 0.0 && per_game(l).1 > 0.0);
    std::fs::remove_dir_all(&dir).unwrap();
    (passes(&champ) && grew, passes(&rand))
}

/// Three fixed seeds; the champion must pass in at least two of them (one
/// short run can stall in a local optimum), a random team in none.
#[test]
fn champion_beats_generation_0_and_a_random_team_does_not() {
    let results: Vec<(bool, bool)> = [2, 5, 7].into_iter().map(run).collect();
    let champions = results.iter().filter(|r| r.0).count();
    assert!(champions >= 2, "champions passed in {champions} of 3 runs");
    assert!(
        results.iter().all(|r| !r.1),
        "a random team passed: {results:?}"
    );
}
