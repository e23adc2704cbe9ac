//! Evolution against an opponent works, with a fixed seed: 240 generations
//! of the `chase` preset (every candidate ranked by 4 games a generation
//! against the chase bot) raise the champion's win rate against chase.
//!
//! Two independent checks: the benchmark in `log.jsonl` (fixed seeds, not
//! part of selection) wins no game against chase at generation 9 and a
//! quarter of them by generation 239; and on 20 games with seeds neither
//! training nor the benchmark used, the final champion beats chase at least
//! twice and concedes at most half the goals of the generation-0 champion,
//! which wins none. (Measured at this seed: benchmark 0 -> 11 of 20 wins;
//! fresh seeds 0 wins, goals 0:41 -> 3 wins, 1:12; and 20 of 20 benchmark
//! wins by generation 700: see the README's `chase` preset.)

use sos_evolve::train::{self, RunOptions};
use sos_evolve::{Executor, GameSpec, Genome, LocalExecutor, TrainConfig};
use sos_soccer::BotKind;

const SEED: u64 = 3;
const GENERATIONS: u64 = 240;

/// Wins and goals for and against of `team` in 20 games against chase,
/// seeds 900 000.. (used nowhere else), sides alternating.
fn against_chase(config: &TrainConfig, team: &Genome) -> (u32, u32, u32) {
    let executor = LocalExecutor::new(config.game.clone(), 0).unwrap();
    let specs: Vec<GameSpec> = (0..20u64)
        .map(|k| GameSpec::new(0, 1, (900_000 + k) | ((k % 2) << 63)))
        .collect();
    let results = executor
        .play_games(std::slice::from_ref(team), &[BotKind::Chase], &specs)
        .unwrap();
    let (mut wins, mut goals_for, mut goals_against) = (0, 0, 0);
    for (spec, r) in specs.iter().zip(&results) {
        let me = spec.side_of_a();
        wins += u32::from(r.winner() == Some(me));
        goals_for += r.score[me];
        goals_against += r.score[1 - me];
    }
    (wins, goals_for, goals_against)
}

#[test]
fn the_chase_preset_learns_to_beat_chase() {
    let dir = std::env::temp_dir().join(format!("sos-vs-chase-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let config = TrainConfig {
        generations: GENERATIONS,
        seed: SEED,
        out_dir: dir.clone(),
        ..TrainConfig::chase()
    };
    let out = train::train(config.clone(), RunOptions::default()).unwrap();
    assert!(out.finished);

    let chase_win_rate: Vec<(u64, f64)> = std::fs::read_to_string(out.log_path())
        .unwrap()
        .lines()
        .filter_map(|l| {
            let v: serde_json::Value = serde_json::from_str(l).unwrap();
            let rate = v.get("benchmark")?["chase"]["win_rate"].as_f64()?;
            Some((v["generation"].as_u64().unwrap(), rate))
        })
        .collect();
    assert_eq!(chase_win_rate.len(), 24, "a benchmark every 10 generations");
    let (first, last) = (chase_win_rate[0], chase_win_rate[23]);
    eprintln!("benchmark win rate against chase: {first:?} -> {last:?}");
    assert_eq!(first, (9, 0.0));
    assert!(last.0 == 239 && last.1 >= 0.25, "{last:?}");

    let start = Genome::load(&dir.join("hall_of_fame/gen-000000.json")).unwrap();
    let before = against_chase(&config, &start);
    let after = against_chase(&config, &out.champion);
    eprintln!(
        "fresh seeds (wins, goals for, goals against): generation 0 {before:?}, final {after:?}"
    );
    assert_eq!(before.0, 0);
    assert!(after.0 >= 2, "{after:?}");
    assert!(2 * after.2 <= before.2, "{after:?} vs {before:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}
