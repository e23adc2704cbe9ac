//! Runs with a playoff (`playoff_games`): what it picks, checked against the
//! candidates' games played again here, and what it leaves alone.

use std::sync::atomic::AtomicBool;

use sos_soccer::{BotKind, MatchConfig};

use super::playoff::Record;
use super::run::tests::{bits, log_without_timings, tmp};
use super::run::{resume, train, ResumeOverrides, RunOptions, TrainOutcome};
use super::{hall_of_fame_file, TrainConfig, CHAMPION_FILE, HALL_OF_FAME_DIR, PLAYOFF_FILE};
use crate::evaluate::{Executor, GameSpec, LocalExecutor};
use crate::genome::Genome;
use crate::opponents::{OpponentsConfig, ScoreRule};
use crate::seeds::{self, stream};

/// 8 genomes of hidden 2 on 2 islands against still, a never-climbed chase rung, 9
/// generations, every champion in the hall of fame, 4 playoff games.
fn small(name: &str) -> TrainConfig {
    TrainConfig {
        population: 8,
        generations: 9,
        hidden: 2,
        threads: 2,
        seed: 5,
        out_dir: tmp(name),
        hall_of_fame_interval: 1,
        checkpoint_interval: 4,
        playoff_games: 4,
        // A ladder climbs at the islands' judging.
        ga: crate::ga::GaConfig {
            islands: 2,
            recolonize_interval: 3,
            ..Default::default()
        },
        opponents: OpponentsConfig {
            bots: vec![BotKind::Still],
            games: 2,
            swiss_weight: 0.0,
            score: ScoreRule::Worst,
            ladder: vec![BotKind::Chase],
            ladder_margin: 1e5,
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
        ..Default::default()
    }
}

fn record(dir: &std::path::Path) -> Record {
    serde_json::from_slice(&std::fs::read(dir.join(PLAYOFF_FILE)).unwrap()).unwrap()
}

/// A candidate's games against opponent `o` of the playoff, a bot (`Err`)
/// or a genome (`Ok`), played again one by one: (wins by fitness, goals
/// for, goals against, mean margin).
fn played_again_against(
    c: &TrainConfig,
    team: &Genome,
    o: u64,
    opponent: Result<&Genome, BotKind>,
) -> (u32, u32, u32, f64) {
    let executor = LocalExecutor::new(c.game.clone(), 1).unwrap();
    let (teams, bots) = match opponent {
        Ok(genome) => (vec![team.clone(), genome.clone()], vec![]),
        Err(bot) => (vec![team.clone()], vec![bot]),
    };
    let (mut wins, mut gf, mut ga, mut margin) = (0, 0, 0, 0.0);
    for k in 0..c.playoff_games as u64 {
        let seed = seeds::derive(c.seed, &[stream::PLAYOFF, 0, o, k]);
        // Sides alternate, or every game is on a scenario's learner side.
        let away = c.game.learner_side().map_or(k % 2, |s| s.team() as u64);
        let spec = GameSpec::new(0, 1, (seed & !(1 << 63)) | (away << 63));
        let r = &executor.play_games(&teams, &bots, &[spec]).unwrap()[0];
        let (me, them) = (away as usize, 1 - away as usize);
        wins += u32::from(r.fitness[me] > r.fitness[them]);
        gf += r.score[me];
        ga += r.score[them];
        margin += (r.fitness[me] - r.fitness[them]) / c.game.fitness.goal_weight;
    }
    (wins, gf, ga, margin / c.playoff_games as f64)
}

/// Checks each of `team`'s tallies in `cand` against its games played again
/// (`opponents` in the playoff's order); returns the replayed mean margins.
fn check_tallies(
    c: &TrainConfig,
    team: &Genome,
    cand: &super::playoff::Candidate,
    opponents: &[Result<&Genome, BotKind>],
) -> Vec<f64> {
    let games = c.playoff_games as u32;
    assert_eq!(cand.against.len(), opponents.len(), "{}", cand.file);
    let mut margins = Vec::new();
    for (o, (t, &opponent)) in cand.against.iter().zip(opponents).enumerate() {
        let (wins, gf, ga, margin) = played_again_against(c, team, o as u64, opponent);
        assert_eq!(
            (t.games, t.wins, t.goals_for, t.goals_against),
            (games, wins, gf, ga),
            "{} against {}",
            cand.file,
            t.opponent
        );
        assert_eq!(t.wins + t.draws + t.losses, games);
        assert_eq!(t.goal_wins + t.goal_draws + t.goal_losses, games);
        assert!((t.margin - margin).abs() < 1e-9, "{}", cand.file);
        margins.push(margin);
    }
    margins
}

const STILL_CHASE: [Result<&Genome, BotKind>; 2] = [Err(BotKind::Still), Err(BotKind::Chase)];

#[test]
fn the_playoff_picks_the_best_weakest_matchup_of_the_hall_of_fame_and_changes_no_generation() {
    let with = small("playoff-with");
    let mut without = with.clone();
    without.playoff_games = 0;
    without.out_dir = tmp("playoff-without");
    let a = train(with.clone(), RunOptions::default()).unwrap();
    let b = train(without.clone(), RunOptions::default()).unwrap();
    // The run is the same: its log and every hall-of-fame file.
    assert_eq!(
        log_without_timings(&a.log_path()),
        log_without_timings(&b.log_path())
    );
    for g in 0..with.generations {
        let name = hall_of_fame_file(g);
        assert_eq!(
            std::fs::read(with.out_dir.join(HALL_OF_FAME_DIR).join(&name)).unwrap(),
            std::fs::read(without.out_dir.join(HALL_OF_FAME_DIR).join(&name)).unwrap(),
            "{name}"
        );
    }
    assert!(b.playoff.is_none() && !without.out_dir.join(PLAYOFF_FILE).exists());
    let rec = record(&with.out_dir);
    // The never-climbed rung plays too: the team the run was set to make.
    assert_eq!(rec.opponents, ["still", "chase"]);
    assert_eq!((rec.games, rec.rule), (4, ScoreRule::Worst));
    // Every generation's champion is in the hall of fame, the last one too:
    // no separate champion.json candidate.
    assert_eq!(rec.candidates.len(), with.generations as usize);
    let mut best = (f64::NEG_INFINITY, 0);
    for (i, cand) in rec.candidates.iter().enumerate() {
        assert_eq!(
            cand.file,
            format!("hall_of_fame/{}", hall_of_fame_file(i as u64))
        );
        let names: Vec<_> = cand.against.iter().map(|t| t.opponent.as_str()).collect();
        assert_eq!(names, ["still", "chase"]);
        let genome = Genome::load(&with.out_dir.join(&cand.file)).unwrap();
        let worst = check_tallies(&with, &genome, cand, &STILL_CHASE)
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        assert!((cand.score - worst).abs() < 1e-9, "{}", cand.file);
        // Ties go to the later candidate.
        if worst >= best.0 {
            best = (worst, i);
        }
    }
    assert_eq!(rec.chosen, best.1);
    // A pick to check: the scores differ, and the last generation's lost.
    assert!(best.1 + 1 < rec.candidates.len(), "{rec:?}");
    let chosen = Genome::load(&with.out_dir.join(&rec.candidates[best.1].file)).unwrap();
    assert_eq!(bits(&a.champion), bits(&chosen));
    assert_eq!(
        bits(&Genome::load(&with.out_dir.join(CHAMPION_FILE)).unwrap()),
        bits(&chosen)
    );
    let choice = a.playoff.unwrap();
    assert_eq!(choice.generation, Some(best.1 as u64));
    assert_eq!(choice.candidates, with.generations as usize);
    // Without a playoff champion.json is the last generation's.
    assert_eq!(
        bits(&b.champion),
        bits(&Genome::load(&b.champion_path()).unwrap())
    );
    assert_eq!(b.champion.provenance.generation, Some(with.generations - 1));
    for d in [&with.out_dir, &without.out_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

fn resume_with_playoff(
    dir: &std::path::Path,
    games: usize,
    stop: Option<&'static AtomicBool>,
) -> TrainOutcome {
    let overrides = ResumeOverrides {
        playoff_games: Some(games),
        ..Default::default()
    };
    let options = RunOptions {
        stop,
        ..Default::default()
    };
    resume(dir, &overrides, None, options).unwrap()
}

#[test]
fn a_finished_run_plays_the_playoff_on_resume_and_a_stopped_playoff_keeps_the_champion() {
    let with = small("playoff-straight");
    let mut later = with.clone();
    later.playoff_games = 0;
    later.out_dir = tmp("playoff-later");
    train(with.clone(), RunOptions::default()).unwrap();
    let last = train(later.clone(), RunOptions::default())
        .unwrap()
        .champion;
    let champion = |c: &TrainConfig| std::fs::read(c.out_dir.join(CHAMPION_FILE)).unwrap();

    // A stop request before the playoff's games: nothing written, the
    // champion stays the last generation's.
    static STOP: AtomicBool = AtomicBool::new(true);
    let stopped = resume_with_playoff(&later.out_dir, 4, Some(&STOP));
    assert!(stopped.stopped && stopped.playoff.is_none());
    assert!(!later.out_dir.join(PLAYOFF_FILE).exists());
    assert_eq!(
        bits(&Genome::load(&later.out_dir.join(CHAMPION_FILE)).unwrap()),
        bits(&last)
    );

    // Played on a later resume: the files of the run that had it all along.
    let played = resume_with_playoff(&later.out_dir, 4, None);
    assert!(played.playoff.is_some());
    assert_eq!(champion(&later), champion(&with));
    assert_eq!(record(&later.out_dir), record(&with.out_dir));
    // Again: the same pick, and champion.json never went back meanwhile.
    resume_with_playoff(&later.out_dir, 4, None);
    assert_eq!(champion(&later), champion(&with));

    // Stopped in a replay: champion.json stays the pick, and the summary says so.
    let pick = champion(&later);
    let stopped = resume_with_playoff(&later.out_dir, 4, Some(&STOP));
    assert!(stopped.stopped && later.out_dir.join(PLAYOFF_FILE).exists());
    assert_eq!(champion(&later), pick);
    assert_eq!(stopped.playoff, played.playoff);
    assert_eq!(bits(&stopped.champion), bits(&played.champion));

    // Switched off: the record goes, champion.json is the last generation's.
    let off = resume_with_playoff(&later.out_dir, 0, None);
    assert!(off.playoff.is_none() && !later.out_dir.join(PLAYOFF_FILE).exists());
    assert_eq!(
        bits(&Genome::load(&later.out_dir.join(CHAMPION_FILE)).unwrap()),
        bits(&last)
    );
    for d in [&with.out_dir, &later.out_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn playoff_settings_out_of_range_are_refused() {
    let mut odd = small("playoff-odd");
    odd.playoff_games = 3;
    let e = train(odd, RunOptions::default()).unwrap_err().to_string();
    assert!(e.contains("playoff_games") && e.contains("even"), "{e}");
    let mut many = small("playoff-many");
    many.playoff_games = 1002;
    let e = many.validate().unwrap_err().to_string();
    assert!(e.contains("2..=1000"), "{e}");
    let mut closed = small("playoff-closed");
    closed.opponents = OpponentsConfig::default();
    let e = closed.validate().unwrap_err().to_string();
    assert!(
        e.contains("playoff_games") && e.contains("opponents.bots"),
        "{e}"
    );
}

#[test]
fn the_last_champion_plays_when_the_hall_of_fame_lacks_it_and_other_runs_files_do_not() {
    // A hall of fame of generation 0 alone: the last champion (9) is a
    // candidate of its own.
    let mut with = small("playoff-sparse");
    with.generations = 10;
    with.hall_of_fame_interval = 100;
    let mut without = with.clone();
    without.playoff_games = 0;
    without.out_dir = tmp("playoff-sparse-without");
    train(with.clone(), RunOptions::default()).unwrap();
    let last = train(without.clone(), RunOptions::default())
        .unwrap()
        .champion;
    let rec = record(&with.out_dir);
    let files: Vec<_> = rec.candidates.iter().map(|c| c.file.as_str()).collect();
    assert_eq!(files, ["hall_of_fame/gen-000000.json", "champion.json"]);
    let own = &rec.candidates[1];
    assert_eq!(own.generation, Some(9));
    check_tallies(&with, &last, own, &STILL_CHASE);
    // A genome of another run (another seed) in the hall of fame is no candidate.
    let mut stranger = last.clone();
    stranger.provenance.run_seed = Some(with.seed + 1);
    stranger.provenance.generation = Some(2);
    stranger
        .save(
            &with
                .out_dir
                .join(HALL_OF_FAME_DIR)
                .join(hall_of_fame_file(2)),
        )
        .unwrap();
    resume_with_playoff(&with.out_dir, 4, None);
    assert_eq!(record(&with.out_dir), rec);
    for d in [&with.out_dir, &without.out_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

#[test]
fn a_genome_opponent_plays_the_playoff_before_the_bots() {
    // The opponent: another run's champion, as a file.
    let mut source = small("playoff-source");
    source.playoff_games = 0;
    source.seed = 77;
    let opponent = train(source.clone(), RunOptions::default())
        .unwrap()
        .champion;
    let file = tmp("playoff-opponent.json");
    opponent.save(&file).unwrap();
    let mut with = small("playoff-genomes");
    with.opponents.genomes = vec![file.clone()];
    train(with.clone(), RunOptions::default()).unwrap();
    let rec = record(&with.out_dir);
    assert_eq!(
        rec.opponents,
        [
            format!("genome:{}", file.display()),
            "still".into(),
            "chase".into()
        ]
    );
    let opponents = [Ok(&opponent), Err(BotKind::Still), Err(BotKind::Chase)];
    for cand in &rec.candidates {
        let genome = Genome::load(&with.out_dir.join(&cand.file)).unwrap();
        check_tallies(&with, &genome, cand, &opponents);
    }
    for d in [&source.out_dir, &with.out_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
    std::fs::remove_file(&file).unwrap();
}

#[test]
fn in_a_scenario_every_playoff_game_is_on_the_learners_side() {
    let mut with = small("playoff-scenario");
    with.game = sos_soccer::scenario::scenario("empty-goal").unwrap().config;
    with.generations = 4;
    assert!(with.game.learner_side().is_some());
    train(with.clone(), RunOptions::default()).unwrap();
    let rec = record(&with.out_dir);
    for cand in &rec.candidates {
        let genome = Genome::load(&with.out_dir.join(&cand.file)).unwrap();
        check_tallies(&with, &genome, cand, &STILL_CHASE);
    }
    std::fs::remove_dir_all(&with.out_dir).unwrap();
}
