//! Runs with a curriculum (`[curriculum]`): each stage's check played again
//! here game by game, the stages' games, resume, threads and restarts.

use sos_soccer::{BotKind, MatchConfig};

use super::curriculum::CurriculumConfig;
use super::run::tests::{bits, log_without_timings, tmp};
use super::run::{resume, train, ResumeOverrides, RunOptions};
use super::{hall_of_fame_file, TrainConfig, TrainError, HALL_OF_FAME_DIR};
use crate::evaluate::{Executor, GameSpec, LocalExecutor};
use crate::genome::Genome;
use crate::opponents::OpponentsConfig;
use crate::seeds::{self, stream};

const EASY: &str = "penalty-empty-goal";

/// 8 genomes of hidden 2, every champion in the hall of fame, three stages of
/// the easiest scenario before a 3-a-side game against still, a check of 6
/// games of which 4 must succeed (seed 2 passes them at generations 6, 10
/// and 11, some checks at exactly 4).
fn small(name: &str) -> TrainConfig {
    TrainConfig {
        population: 8,
        generations: 24,
        hidden: 2,
        threads: 2,
        seed: 2,
        out_dir: tmp(name),
        hall_of_fame_interval: 1,
        checkpoint_interval: 4,
        opponents: OpponentsConfig {
            bots: vec![BotKind::Still],
            games: 2,
            swiss_weight: 0.0,
            ..Default::default()
        },
        benchmark: crate::benchmark::BenchmarkConfig {
            every: 0,
            ..Default::default()
        },
        game: MatchConfig {
            max_cycles: 60,
            players_per_team: 3,
            noise: true,
            start_jitter: 1.0,
            ..Default::default()
        },
        curriculum: CurriculumConfig {
            scenarios: vec![EASY.into(); 3],
            success: 4.0 / 6.0,
            games: 6,
            patience: 0,
        },
        ..Default::default()
    }
}

/// `small` with one stage of the easiest scenario (passed once 2 of 6 check games succeed),
/// on two islands judged every 2 generations, with `ga`'s other settings.
fn one_stage_on_two_islands(
    name: &str,
    seed: u64,
    generations: u64,
    ga: crate::ga::GaConfig,
) -> TrainConfig {
    let mut c = small(name);
    c.seed = seed;
    c.generations = generations;
    c.curriculum.scenarios = vec![EASY.into()];
    c.curriculum.success = 0.3;
    c.ga = crate::ga::GaConfig {
        islands: 2,
        recolonize_interval: 2,
        ..ga
    };
    c
}

/// The check of generation `g` played again one game at a time: the share
/// of games the champion led on goals, on the scenario's learner side.
fn check_again(c: &TrainConfig, scenario: &str, champion: &Genome, g: u64) -> f64 {
    let s = sos_soccer::scenario::scenario(scenario).unwrap();
    let game = MatchConfig {
        noise: c.game.noise,
        ..s.config
    };
    let learner = game
        .learner_side()
        .expect("a scenario has a learner")
        .team();
    let executor = LocalExecutor::new(game, 1).unwrap();
    let mut led = 0;
    for k in 0..c.curriculum.games as u64 {
        let seed = seeds::derive(c.seed, &[stream::CURRICULUM, g, 0, k]);
        let spec = GameSpec::new(0, 1, (seed & !(1 << 63)) | ((learner as u64) << 63));
        let r = &executor
            .play_games(std::slice::from_ref(champion), &[s.opponent], &[spec])
            .unwrap()[0];
        led += u32::from(r.score[learner] > r.score[1 - learner]);
    }
    f64::from(led) / c.curriculum.games as f64
}

/// `c` stopped after `at` generations, then resumed to its end.
fn stopped_then_resumed(c: &TrainConfig, at: u64) -> super::run::TrainOutcome {
    let stop = RunOptions {
        stop_after: Some(at),
        ..Default::default()
    };
    assert!(train(c.clone(), stop).unwrap().stopped);
    resume(
        &c.out_dir,
        &ResumeOverrides::default(),
        None,
        RunOptions::default(),
    )
    .unwrap()
}

fn champion_of(c: &TrainConfig, g: u64) -> Genome {
    Genome::load(&c.out_dir.join(HALL_OF_FAME_DIR).join(hall_of_fame_file(g))).unwrap()
}

#[test]
fn the_curriculum_moves_on_when_the_champions_check_succeeds_played_again_game_by_game() {
    let c = small("curriculum");
    let outcome = train(c.clone(), RunOptions::default()).unwrap();
    let lines = log_without_timings(&outcome.log_path());
    let mut stage = 0;
    let mut own_game = None;
    for (g, line) in lines.iter().enumerate() {
        let g = g as u64;
        match c.curriculum.scenarios.get(stage) {
            Some(name) => {
                assert_eq!(line["stage"], name.as_str(), "generation {g}");
                // Only the scenario's bot, one candidate's games a bot.
                assert_eq!(line["opponents"], serde_json::json!(["still"]));
                assert_eq!(line["opponent_games"], 8 * 2);
                let rate = check_again(&c, name, &champion_of(&c, g), g);
                assert_eq!(line["stage_success"], rate, "generation {g}");
                let advanced = rate >= c.curriculum.success;
                assert_eq!(line.get("advanced").is_some(), advanced, "generation {g}");
                stage += usize::from(advanced);
                if stage == c.curriculum.scenarios.len() {
                    own_game = Some(g + 1);
                }
            }
            None => {
                for key in ["stage", "stage_success", "advanced"] {
                    assert!(line.get(key).is_none(), "generation {g}: {key}");
                }
            }
        }
    }
    // All stages were passed, with generations of the run's own game after.
    let own_game = own_game.expect("the run reached its own game");
    assert!(own_game < c.generations, "{own_game}");
    assert_eq!((outcome.scenarios_passed, outcome.scenarios), (3, 3));
    // The stages' ranking games were the scenario's and the own game's the
    // run's: each generation's champion plays its 2 games against still again.
    for (g, line) in lines.iter().enumerate() {
        let g = g as u64;
        let game = match line.get("stage") {
            Some(_) => MatchConfig {
                noise: c.game.noise,
                ..sos_soccer::scenario::scenario(EASY).unwrap().config
            },
            None => c.game.clone(),
        };
        let mean = ranking_games_again(&c, game, &champion_of(&c, g), g);
        assert_eq!(line["champion"]["games"], 2, "generation {g}");
        assert_eq!(line["champion"]["mean_fitness"], mean, "generation {g}");
    }
}

/// The mean fitness of `champion` in its 2 opponent games of generation `g`
/// against still, played again in `game` (the learner's side, or alternating).
fn ranking_games_again(c: &TrainConfig, game: MatchConfig, champion: &Genome, g: u64) -> f64 {
    let learner = game.learner_side().map(|s| s.team() as u64);
    let executor = LocalExecutor::new(game, 1).unwrap();
    let mut fitness = 0.0;
    for k in 0..2u64 {
        let seed = seeds::derive(c.seed, &[stream::OPPONENT_GAME, g, 0, k]);
        let away = learner.unwrap_or(k % 2);
        let spec = GameSpec::new(0, 1, (seed & !(1 << 63)) | (away << 63));
        let r = &executor
            .play_games(std::slice::from_ref(champion), &[BotKind::Still], &[spec])
            .unwrap()[0];
        fitness += r.fitness[away as usize];
    }
    fitness / 2.0
}

#[test]
fn a_curriculum_run_is_the_same_on_one_thread_and_resumed_inside_a_stage() {
    let c = small("curriculum-whole");
    let whole = train(c.clone(), RunOptions::default()).unwrap();
    let lines = log_without_timings(&whole.log_path());
    let mut one = c.clone();
    one.threads = 1;
    one.out_dir = tmp("curriculum-one");
    let single = train(one.clone(), RunOptions::default()).unwrap();
    assert_eq!(bits(&single.champion), bits(&whole.champion));
    assert_eq!(log_without_timings(&single.log_path()), lines);
    // Stopped in the first stage (generation 1 has not passed it).
    assert!(lines[1]["stage"] == EASY && lines[1].get("advanced").is_none());
    let part = TrainConfig {
        out_dir: tmp("curriculum-part"),
        ..c.clone()
    };
    let resumed = stopped_then_resumed(&part, 2);
    assert_eq!(bits(&resumed.champion), bits(&whole.champion));
    assert_eq!(log_without_timings(&resumed.log_path()), lines);
    // The curriculum may not change on resume (the checkpoint is not touched).
    let checkpoint = std::fs::read(part.out_dir.join(super::CHECKPOINT_FILE)).unwrap();
    let changes: [&dyn Fn(&mut CurriculumConfig); 3] =
        [&|c| c.success = 0.9, &|c| c.scenarios.truncate(1), &|c| {
            c.games = 7
        }];
    for change in changes {
        let mut other = part.clone();
        change(&mut other.curriculum);
        let e = resume(
            &part.out_dir,
            &ResumeOverrides::default(),
            Some(&other),
            RunOptions::default(),
        )
        .unwrap_err();
        assert!(
            matches!(&e, TrainError::ResumeChange { option, .. } if *option == "curriculum"),
            "{e}"
        );
    }
    assert_eq!(
        std::fs::read(part.out_dir.join(super::CHECKPOINT_FILE)).unwrap(),
        checkpoint
    );
}

#[test]
fn a_restart_starts_again_at_the_first_scenario_and_its_clock_starts_on_the_runs_own_game() {
    // Seed 3 passes the scenario 4 times in 40 generations. Never found (margin
    // 1e5), a start on the own game is restarted 4 generations into it.
    let ga = crate::ga::GaConfig {
        restart_after: 4,
        restart_margin: 1e5,
        ..Default::default()
    };
    let c = one_stage_on_two_islands("curriculum-restarts", 3, 40, ga);
    let outcome = train(c.clone(), RunOptions::default()).unwrap();
    let lines = log_without_timings(&outcome.log_path());
    let (mut entered, mut starts_on_own_game, mut restarts) = (None, 0, 0);
    for (g, line) in lines.iter().enumerate() {
        let g = g as u64;
        let in_stage = line.get("stage").is_some();
        assert_eq!(in_stage, entered.is_none(), "generation {g}");
        if line.get("advanced").is_some() {
            entered = Some(g + 1);
            starts_on_own_game += 1;
        }
        if line.get("restarted").is_some() {
            assert!(
                !in_stage,
                "generation {g}: no restart inside the curriculum"
            );
            let start = entered.expect("restarted on the own game");
            // At the first judging at least restart_after into the own game.
            assert!(
                g + 1 - start >= 4 && g + 1 - start < 4 + 2,
                "generation {g}, own game from {start}"
            );
            restarts += 1;
            entered = None;
        }
    }
    assert!(
        restarts >= 2 && starts_on_own_game >= 3,
        "{restarts} restarts, {starts_on_own_game}"
    );
    assert_eq!(outcome.restarts, restarts);
    // Cut where a start passes the curriculum after a restart: that start at the own
    // game, not yet played, is no restart of its own (a restart on the last
    // generation would be one not counted).
    let passed_last = (0..lines.len())
        .rev()
        .find(|&g| lines[g].get("advanced").is_some())
        .unwrap();
    let before = lines[..passed_last]
        .iter()
        .filter(|l| l.get("restarted").is_some())
        .count() as u64;
    assert!(before > 0);
    let cut = TrainConfig {
        generations: passed_last as u64 + 1,
        out_dir: tmp("curriculum-restarts-cut"),
        ..c.clone()
    };
    let short = train(cut, RunOptions::default()).unwrap();
    assert_eq!((short.restarts, short.scenarios_passed), (before, 1));
    // With patience, every start's first stage lasts that long: a restart's clock
    // for it begins with the start.
    let mut patient = c.clone();
    patient.out_dir = tmp("curriculum-restarts-patience");
    patient.generations = 30;
    patient.curriculum.success = 1.0;
    patient.curriculum.patience = 3;
    let p = train(patient, RunOptions::default()).unwrap();
    let lines = log_without_timings(&p.log_path());
    let mut runs = vec![];
    for line in &lines {
        let in_stage = line.get("stage").is_some();
        match runs.last_mut() {
            Some((stage, n)) if *stage == in_stage => *n += 1,
            _ => runs.push((in_stage, 1)),
        }
    }
    // Stage (3), own game until the first judging 4 into it, and again.
    assert!(
        runs.len() >= 5 && runs.iter().all(|(s, n)| !s || *n == 3),
        "{runs:?}"
    );
}

#[test]
fn with_patience_a_stage_that_is_not_passed_is_left_after_that_many_generations() {
    let mut c = small("curriculum-patience");
    c.generations = 12;
    // Never passed in this run: every check needs all 6 games, and
    // empty-goal's champions score in none of them.
    c.curriculum.scenarios = vec!["empty-goal".into(), EASY.into()];
    c.curriculum.success = 1.0;
    c.curriculum.patience = 4;
    let outcome = train(c.clone(), RunOptions::default()).unwrap();
    let lines = log_without_timings(&outcome.log_path());
    let stages: Vec<_> = lines
        .iter()
        .map(|l| l["stage"].as_str().unwrap_or("own game"))
        .collect();
    let mut expected = vec!["empty-goal"; 4];
    expected.extend([EASY; 4]);
    expected.extend(["own game"; 4]);
    assert_eq!(stages, expected);
    for (g, line) in lines.iter().enumerate() {
        let last_of_stage = g == 3 || g == 7;
        let short = line["stage_success"].as_f64().is_some_and(|r| r < 1.0);
        assert_eq!(
            line.get("advanced").is_some(),
            last_of_stage,
            "generation {g}"
        );
        assert_eq!(
            line.get("out_of_patience").is_some(),
            last_of_stage && short,
            "{g}"
        );
    }
    assert_eq!((outcome.scenarios_passed, outcome.scenarios), (2, 2));
    // A resume inside a stage keeps its count.
    let part = TrainConfig {
        out_dir: tmp("curriculum-patience-part"),
        ..c
    };
    let resumed = stopped_then_resumed(&part, 6);
    assert_eq!(log_without_timings(&resumed.log_path()), lines);
}

#[test]
fn keep_best_keeps_champions_of_the_own_game_and_its_checkpoints_read_back() {
    // Seed 11 passes the scenario at generation 9.
    let ga = crate::ga::GaConfig {
        keep_best: true,
        ..Default::default()
    };
    let mut c = one_stage_on_two_islands("curriculum-keep-best", 11, 30, ga);
    c.checkpoint_interval = 1;
    // Every checkpoint is read back whole: none is taken for damaged.
    let warnings = std::sync::Mutex::new(Vec::new());
    let collect = || RunOptions {
        warnings: super::Warnings::Collect(&warnings),
        ..Default::default()
    };
    let whole = train(c.clone(), collect()).unwrap();
    let lines = log_without_timings(&whole.log_path());
    let entered = lines
        .iter()
        .position(|l| l.get("stage").is_none())
        .expect("own game");
    assert!(entered > 1, "a stage of {entered} generations");
    // Kept only at judgings of the own game: the first of them keeps.
    let kept: Vec<usize> = (0..lines.len())
        .filter(|&g| lines[g].get("kept").is_some())
        .collect();
    let first_judging = (entered..).find(|g| (g + 1) % 2 == 0).unwrap();
    assert_eq!(kept.first(), Some(&first_judging), "{kept:?}");
    assert_eq!(whole.kept_from, Some(*kept.last().unwrap() as u64));
    // A stop in the stage, and one in the own game before its first judging.
    for at in [entered as u64 - 1, entered as u64 + 1] {
        let part = TrainConfig {
            out_dir: tmp(&format!("curriculum-keep-best-{at}")),
            ..c.clone()
        };
        let stop = RunOptions {
            stop_after: Some(at),
            ..collect()
        };
        assert!(train(part.clone(), stop).unwrap().stopped);
        let resumed = resume(&part.out_dir, &ResumeOverrides::default(), None, collect()).unwrap();
        assert_eq!(bits(&resumed.champion), bits(&whole.champion));
        assert_eq!(log_without_timings(&resumed.log_path()), lines);
    }
    assert_eq!(warnings.into_inner().unwrap(), Vec::<String>::new());
}
