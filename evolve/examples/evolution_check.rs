//! Does evolution work? Trains population 20 for G generations (Swiss), then
//! plays the champion against the generation-0 champion in 20 seeded games
//! (start jitter and noise on, sides alternating), and a fresh random genome
//! against the same opponent.
//! `cargo run --release -p sos-evolve --example evolution_check [SEED] [GENERATIONS]`
//!
//! GA settings for tuning come from the environment: W (weight_range),
//! B (bias_range), SIG (mutation_sigma), BSIG (bias_mutation_sigma), RATE
//! (mutation_rate); NOISY=1 trains on jittered, noisy games too.
use rand::SeedableRng;
use sos_evolve::train::{self, RunOptions};
use sos_evolve::{GaConfig, Genome, Player, TrainConfig};
use sos_soccer::MatchConfig;

fn score(player: &mut Player, team: &Genome, opponent: &Genome) -> (u32, [f64; 5]) {
    let mut wins = 0;
    let mut c = [0.0; 5];
    for k in 0..20u64 {
        let home = k % 2 == 0;
        let (h, a) = if home {
            (team, opponent)
        } else {
            (opponent, team)
        };
        let r = player.play(h, a, 1000 + k).unwrap();
        let side = usize::from(!home);
        if r.winner() == Some(side) {
            wins += 1;
        }
        let g = &r.counts[side];
        for (x, v) in c.iter_mut().zip([
            g.coverage,
            g.near_ball,
            g.counted_kicks,
            g.ball_towards_goal,
            g.goals,
        ]) {
            *x += v as f64 / 20.0;
        }
    }
    (wins, c)
}

fn main() {
    let args: Vec<u64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().unwrap())
        .collect();
    let seed = args.first().copied().unwrap_or(1);
    let generations = args.get(1).copied().unwrap_or(30);
    let dir = std::env::temp_dir().join(format!("sos-evocheck-{seed}"));
    let _ = std::fs::remove_dir_all(&dir);
    let env = |k: &str, d: f64| std::env::var(k).map_or(d, |v| v.parse().unwrap());
    let ga = GaConfig {
        weight_range: env("W", 0.1),
        bias_range: env("B", 100.0),
        mutation_sigma: env("SIG", 0.3),
        bias_mutation_sigma: env("BSIG", 300.0),
        mutation_rate: env("RATE", 0.05),
        ..Default::default()
    };
    let noisy = env("NOISY", 0.0) > 0.0;
    let config = TrainConfig {
        population: 20,
        generations,
        seed,
        out_dir: dir.clone(),
        ga,
        game: MatchConfig {
            start_jitter: if noisy { 2.0 } else { 0.0 },
            noise: noisy,
            ..Default::default()
        },
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let out = train::train(config, RunOptions::default()).unwrap();
    let train_s = t.elapsed().as_secs_f64();
    let gen0 = Genome::load(&dir.join("hall_of_fame/gen-000000.json")).unwrap();
    let random = GaConfig::default().random_genome(
        gen0.shape,
        &mut rand_chacha::ChaCha8Rng::seed_from_u64(seed + 99),
    );
    for (name, cfg) in [
        ("paper game", MatchConfig::default()),
        (
            "jitter 2 m + noise",
            MatchConfig {
                start_jitter: 2.0,
                noise: true,
                ..Default::default()
            },
        ),
    ] {
        let mut p = Player::new(cfg).unwrap();
        let (w, c) = score(&mut p, &out.champion, &gen0);
        let (wr, cr) = score(&mut p, &random, &gen0);
        let (w0, c0) = score(&mut p, &gen0, &gen0);
        println!(
            "seed {seed} {name}: champion {w}/20 {c:.1?} | random {wr}/20 {cr:.1?} | gen0 self {w0}/20 {c0:.1?}"
        );
    }
    println!("train {train_s:.1} s");
    let _ = std::fs::remove_dir_all(&dir);
}
