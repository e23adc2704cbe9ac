//! Opponents during evolution: games against teams outside the population.
//!
//! The paper ranks each generation only by games inside it (a closed
//! population). A population that only ever meets itself can drift into
//! habits nobody in it punishes (running into the margin to win on coverage),
//! and never meets the team that mobs the ball. So each generation every
//! candidate may also play:
//!
//! - scripted teams from the bot ladder ([`sos_soccer::BotKind`]),
//! - `hall_of_fame` past champions of the run, drawn afresh each generation
//!   (Rosin and Belew's hall of fame: the run must keep beating its past),
//! - fixed genome files.
//!
//! Every candidate meets the same opponents with the same game seeds (common
//! random numbers), `games` games each, sides alternating. A candidate's
//! opponent score is its mean fitness margin over those games in goals
//! (own fitness minus the opponent's, divided by the goal weight): the
//! paper's lexicographic fitness, so a team that loses to chase on goals but
//! keeps the ball in chase's half more scores higher than one that does not.
//!
//! The generation's order combines both: each candidate's place in the Swiss
//! standings and its place by opponent score are averaged with
//! `swiss_weight` (1 = the Swiss order alone, 0 = the opponent order alone),
//! ties going to the better opponent score, then the better Swiss place.
//! With `swiss_weight` 0 the Swiss games are not played at all (they could
//! only break exact ties): a generation with opponents is ranked by its
//! opponent games alone, ties in generation order.

use std::path::PathBuf;

use rand::seq::index::sample;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sos_soccer::{BotKind, GameResult};

use crate::evaluate::GameSpec;
use crate::genome::Genome;
use crate::seeds::{self, stream};

/// The `[opponents]` table of a training config. Empty: the paper's closed population.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OpponentsConfig {
    /// Scripted teams every candidate plays each generation.
    pub bots: Vec<BotKind>,
    /// Past champions (hall-of-fame entries of this run) drawn each generation.
    pub hall_of_fame: usize,
    /// Genome files of fixed opponents (the run's network shape).
    pub genomes: Vec<PathBuf>,
    /// Games against each opponent per candidate and generation (sides alternate).
    pub games: usize,
    /// Weight of the Swiss place in the combined order, in [0, 1].
    pub swiss_weight: f64,
    /// How a candidate's opponent games make its score: `mean`, the mean
    /// margin over all of them (the default), or `worst`, its mean margin
    /// against the opponent it does worst against (a team that scores four
    /// goals a game against still then cannot outrank one that beats chase),
    /// or `mixed`, the islands alternating between the two.
    pub score: ScoreRule,
    /// Bots that join `bots` one at a time, in this order: a rung is climbed
    /// at a judging of the islands (`ga.recolonize_interval`) where an
    /// island's best beats every opponent of the time by `ladder_margin`
    /// goals a game (its weakest matchup). The bots below stay, so nothing
    /// learned against them is lost.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub ladder: Vec<BotKind>,
    /// The weakest-matchup score (goals a game) that climbs the next rung.
    pub ladder_margin: f64,
}

/// How the opponent games of a candidate make its score.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum ScoreRule {
    /// The mean fitness margin in goals over every opponent game.
    #[default]
    Mean,
    /// The lowest, over the opponents, of the mean margin against each.
    Worst,
    /// The islands alternate: even islands (0, 2, ...) rank by `mean`, odd
    /// ones by `worst`, and the islands' judging goes by `worst`. A mean
    /// island learns to score against a standing defence first; once one of
    /// its teams beats the judging's weakest matchup, its copies go on under
    /// `worst`. One population (no islands) ranks by `mean`.
    Mixed,
}

impl ScoreRule {
    /// The rule the islands' judging uses (`mixed` judges by `worst`).
    pub fn judge(self) -> ScoreRule {
        match self {
            ScoreRule::Mixed => ScoreRule::Worst,
            rule => rule,
        }
    }

    /// The rule island `island` ranks its candidates by.
    pub fn on_island(self, island: usize) -> ScoreRule {
        match self {
            ScoreRule::Mixed if island.is_multiple_of(2) => ScoreRule::Mean,
            ScoreRule::Mixed => ScoreRule::Worst,
            rule => rule,
        }
    }
}

impl Default for OpponentsConfig {
    fn default() -> Self {
        Self {
            bots: vec![],
            hall_of_fame: 0,
            genomes: vec![],
            games: 2,
            swiss_weight: 0.5,
            score: ScoreRule::Mean,
            ladder: vec![],
            ladder_margin: 1.0,
        }
    }
}

/// Most opponents of each kind a generation may have.
pub const MAX_OPPONENTS: usize = 64;

impl OpponentsConfig {
    /// No opponents: the population plays only itself.
    pub fn is_closed(&self) -> bool {
        self.bots.is_empty() && self.hall_of_fame == 0 && self.genomes.is_empty()
    }

    /// Whether the Swiss tournament inside the population counts: with
    /// `swiss_weight` 0 a generation that has opponents is ranked by them alone.
    pub fn plays_swiss(&self) -> bool {
        self.swiss_weight > 0.0
    }

    /// Why the table is invalid: (option, value, what is allowed).
    pub fn problem(&self) -> Option<(&'static str, String, &'static str)> {
        if self.bots.len() > MAX_OPPONENTS {
            return Some((
                "opponents.bots",
                format!("{} bots", self.bots.len()),
                "at most 64 bots",
            ));
        }
        if self.hall_of_fame > MAX_OPPONENTS {
            return Some((
                "opponents.hall_of_fame",
                self.hall_of_fame.to_string(),
                "an integer in 0..=64",
            ));
        }
        if self.genomes.len() > MAX_OPPONENTS {
            return Some((
                "opponents.genomes",
                format!("{} files", self.genomes.len()),
                "at most 64 files",
            ));
        }
        if !(1..=64).contains(&self.games) {
            return Some((
                "opponents.games",
                self.games.to_string(),
                "an integer in 1..=64",
            ));
        }
        if !(0.0..=1.0).contains(&self.swiss_weight) {
            return Some((
                "opponents.swiss_weight",
                self.swiss_weight.to_string(),
                "a number in [0, 1]",
            ));
        }
        let mut seen = self.bots.clone();
        seen.sort_by_key(|b| b.name());
        seen.dedup();
        if seen.len() != self.bots.len() {
            return Some((
                "opponents.bots",
                format!("{:?}", self.bots),
                "each bot at most once",
            ));
        }
        let mut both = [self.bots.clone(), self.ladder.clone()].concat();
        both.sort_by_key(|b| b.name());
        both.dedup();
        if both.len() != self.bots.len() + self.ladder.len() || self.ladder.len() > MAX_OPPONENTS {
            return Some((
                "opponents.ladder",
                format!("{:?}", self.ladder),
                "at most 64 bots, each once and none of opponents.bots",
            ));
        }
        if !(self.ladder_margin.is_finite() && self.ladder_margin.abs() < 1e6) {
            return Some((
                "opponents.ladder_margin",
                self.ladder_margin.to_string(),
                "a finite number of goals, -1e6 < m < 1e6",
            ));
        }
        None
    }

    /// Opponents a candidate meets in a generation once the archive holds `archived` champions.
    pub fn opponents(&self, archived: usize) -> usize {
        if self.is_closed() {
            return 0;
        }
        self.bots.len() + self.hall_of_fame.min(archived) + self.genomes.len()
    }
}

/// The opponents of one generation, as teams of an executor call: genome
/// opponents are `population.len() + k`, then the bots.
#[derive(Clone, Debug)]
pub struct GenerationOpponents {
    /// Genome opponents (drawn hall-of-fame entries, then the fixed files).
    pub genomes: Vec<Genome>,
    pub bots: Vec<BotKind>,
    /// A name per opponent, in team-index order after the population (for logs).
    pub names: Vec<String>,
    /// The team (0 home, 1 away) a candidate always plays, a scenario's learner
    /// ([`sos_soccer::MatchConfig::learner_side`]); None: the sides alternate.
    pub learner_team: Option<usize>,
}

impl GenerationOpponents {
    /// The opponents of generation `generation`: `hall_of_fame` entries of the
    /// archive drawn without replacement (all of them while it is smaller),
    /// then the fixed genomes, then the bots and the first `rungs` of the ladder.
    pub fn draw(
        config: &OpponentsConfig,
        archive: &[Genome],
        fixed: &[Genome],
        rungs: usize,
        run_seed: u64,
        generation: u64,
    ) -> Self {
        let mut genomes = Vec::new();
        let mut names = Vec::new();
        let k = config.hall_of_fame.min(archive.len());
        if k > 0 {
            let mut rng = ChaCha8Rng::seed_from_u64(seeds::derive(
                run_seed,
                &[stream::OPPONENTS, generation],
            ));
            let mut picks = sample(&mut rng, archive.len(), k).into_vec();
            picks.sort_unstable();
            for i in picks {
                let g = &archive[i];
                names.push(format!(
                    "hall-of-fame:{}",
                    g.provenance
                        .generation
                        .map_or("?".into(), |x| x.to_string())
                ));
                genomes.push(g.clone());
            }
        }
        for (g, path) in fixed.iter().zip(&config.genomes) {
            names.push(format!("genome:{}", path.display()));
            genomes.push(g.clone());
        }
        let bots = [
            &config.bots[..],
            &config.ladder[..rungs.min(config.ladder.len())],
        ]
        .concat();
        names.extend(bots.iter().map(|b| b.name().to_string()));
        Self {
            genomes,
            bots,
            names,
            learner_team: None,
        }
    }

    pub fn len(&self) -> usize {
        self.genomes.len() + self.bots.len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The games of every candidate against every opponent: candidate `c`,
    /// opponent `o`, game `k` is seeded by (run seed, generation, o, k) for
    /// every candidate alike, and A plays home in even games (or always
    /// `learner_team`'s side).
    pub fn games(
        &self,
        population: usize,
        games_each: usize,
        run_seed: u64,
        generation: u64,
    ) -> Vec<GameSpec> {
        self.games_of(
            stream::OPPONENT_GAME,
            population,
            games_each,
            run_seed,
            generation,
        )
    }

    /// [`Self::games`] with the seeds of another stream (the island judges' games).
    pub fn games_of(
        &self,
        seed_stream: u64,
        population: usize,
        games_each: usize,
        run_seed: u64,
        generation: u64,
    ) -> Vec<GameSpec> {
        let mut specs = Vec::with_capacity(population * self.len() * games_each);
        for c in 0..population {
            for o in 0..self.len() {
                for k in 0..games_each {
                    let seed =
                        seeds::derive(run_seed, &[seed_stream, generation, o as u64, k as u64]);
                    // The top bit decides the sides (GameSpec): even games home,
                    // or always the learner's side of a scenario.
                    let away = self.learner_team.unwrap_or(k % 2) as u64;
                    let seed = (seed & !(1 << 63)) | (away << 63);
                    specs.push(GameSpec::new(c, population + o, seed));
                }
            }
        }
        specs
    }
}

/// Each candidate's opponent score by `rule`: from the fitness margins of its
/// opponent games in goals (the fitness difference divided by `goal_weight`),
/// their mean ([`ScoreRule::Mean`], [`scores`]) or the lowest of its mean
/// margins against each opponent ([`ScoreRule::Worst`]); the population is
/// `islands` equal contiguous islands, each ranked by
/// [`ScoreRule::on_island`].
pub fn scores_by(
    rule: ScoreRule,
    islands: usize,
    population: usize,
    games: &[(GameSpec, GameResult)],
    goal_weight: f64,
) -> Vec<f64> {
    match rule {
        ScoreRule::Mean => scores(population, games, goal_weight),
        ScoreRule::Worst => worst_scores(population, games, goal_weight),
        ScoreRule::Mixed => {
            let (mean, worst) = (
                scores(population, games, goal_weight),
                worst_scores(population, games, goal_weight),
            );
            let size = population / islands.max(1);
            (0..population)
                .map(|c| match rule.on_island(c / size.max(1)) {
                    ScoreRule::Mean => mean[c],
                    _ => worst[c],
                })
                .collect()
        }
    }
}

/// The lowest of each candidate's mean margins against each opponent.
fn worst_scores(population: usize, games: &[(GameSpec, GameResult)], goal_weight: f64) -> Vec<f64> {
    // (candidate, opponent) -> (sum, count), opponents in the order met.
    let mut per: Vec<std::collections::BTreeMap<usize, (f64, u32)>> =
        vec![Default::default(); population];
    for (spec, result) in games {
        if spec.a >= population {
            continue;
        }
        let a = spec.side_of_a();
        let entry = per[spec.a].entry(spec.b).or_insert((0.0, 0));
        entry.0 += (result.fitness[a] - result.fitness[1 - a]) / goal_weight;
        entry.1 += 1;
    }
    per.iter()
        .map(|by_opponent| {
            by_opponent
                .values()
                .map(|&(sum, count)| sum / f64::from(count))
                .reduce(f64::min)
                .unwrap_or(0.0)
        })
        .collect()
}

/// Each candidate's opponent score: the mean fitness margin of its opponent
/// games, in goals (the fitness difference divided by `goal_weight`).
pub fn scores(population: usize, games: &[(GameSpec, GameResult)], goal_weight: f64) -> Vec<f64> {
    let mut sum = vec![0.0; population];
    let mut count = vec![0u32; population];
    for (spec, result) in games {
        if spec.a >= population {
            continue;
        }
        let a = spec.side_of_a();
        sum[spec.a] += (result.fitness[a] - result.fitness[1 - a]) / goal_weight;
        count[spec.a] += 1;
    }
    sum.iter()
        .zip(&count)
        .map(|(s, &c)| if c == 0 { 0.0 } else { s / f64::from(c) })
        .collect()
}

/// The combined order (best first) of a population from its Swiss order
/// (`swiss_order[place] = candidate`) and its opponent scores.
pub fn combine(swiss_order: &[usize], scores: &[f64], swiss_weight: f64) -> Vec<usize> {
    let n = swiss_order.len();
    let mut swiss_place = vec![0usize; n];
    for (place, &c) in swiss_order.iter().enumerate() {
        swiss_place[c] = place;
    }
    let mut by_score: Vec<usize> = (0..n).collect();
    by_score.sort_by(|&a, &b| {
        scores[b]
            .total_cmp(&scores[a])
            .then(swiss_place[a].cmp(&swiss_place[b]))
    });
    let mut score_place = vec![0usize; n];
    for (place, &c) in by_score.iter().enumerate() {
        score_place[c] = place;
    }
    let key = |c: usize| {
        swiss_weight * swiss_place[c] as f64 + (1.0 - swiss_weight) * score_place[c] as f64
    };
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| {
        key(a)
            .total_cmp(&key(b))
            .then(score_place[a].cmp(&score_place[b]))
            .then(swiss_place[a].cmp(&swiss_place[b]))
    });
    order
}

#[cfg(test)]
mod tests {
    use super::*;
    use sos_soccer::GuidelineCounts;

    fn result(fitness: [f64; 2]) -> GameResult {
        GameResult {
            score: [0, 0],
            fitness,
            counts: [GuidelineCounts::default(), GuidelineCounts::default()],
            cycles: 300,
        }
    }

    #[test]
    fn combine_by_hand() {
        // Swiss order 0 1 2 3; opponent scores put 3 first, then 2, 0, 1.
        let swiss = [0, 1, 2, 3];
        let scores = [0.1, -0.5, 0.2, 0.9];
        // Swiss alone and opponents alone.
        assert_eq!(combine(&swiss, &scores, 1.0), vec![0, 1, 2, 3]);
        assert_eq!(combine(&swiss, &scores, 0.0), vec![3, 2, 0, 1]);
        // Half and half: places (swiss, score): 0 (0,2) 1 (1,3) 2 (2,1) 3 (3,0);
        // keys 1, 2, 1.5, 1.5; 2 and 3 tie at 1.5 and 3 has the better score.
        assert_eq!(combine(&swiss, &scores, 0.5), vec![0, 3, 2, 1]);
    }

    #[test]
    fn scores_are_mean_margins_in_goals_from_the_candidate_s_side() {
        // Candidate 0 home (top bit 0) wins by one goal; away (top bit 1) loses by half.
        let games = vec![
            (GameSpec::new(0, 2, 4), result([2.0e7, 1.0e7])),
            (GameSpec::new(0, 2, 1 << 63), result([1.5e7, 1.0e7])),
            (GameSpec::new(1, 2, 8), result([0.0, 0.0])),
        ];
        let s = scores(2, &games, 1.0e7);
        assert_eq!(s, vec![(1.0 - 0.5) / 2.0, 0.0]);
    }

    #[test]
    fn the_worst_rule_takes_each_candidate_s_weakest_opponent() {
        // Candidate 0: +3 and +5 goals against opponent 2 (mean 4), -1 against
        // opponent 3; candidate 1: +0.5 and +0.5. Mean: 0 gets 7/3, 1 gets 0.5;
        // worst: 0 gets -1 (opponent 3), 1 gets 0.5, so 1 ranks first.
        let games = vec![
            (GameSpec::new(0, 2, 4), result([3.0e7, 0.0])),
            (GameSpec::new(0, 2, 8), result([5.0e7, 0.0])),
            (GameSpec::new(0, 3, 12), result([0.0, 1.0e7])),
            (GameSpec::new(1, 2, 16), result([0.5e7, 0.0])),
            (GameSpec::new(1, 3, 20), result([0.5e7, 0.0])),
        ];
        let mean = scores_by(ScoreRule::Mean, 1, 2, &games, 1.0e7);
        assert!((mean[0] - 7.0 / 3.0).abs() < 1e-12 && mean[1] == 0.5);
        assert_eq!(
            scores_by(ScoreRule::Worst, 1, 2, &games, 1.0e7),
            vec![-1.0, 0.5]
        );
        let c: OpponentsConfig = toml::from_str("score = \"worst\"").unwrap();
        assert_eq!(c.score, ScoreRule::Worst);
        // Mixed, two islands of one: candidate 0 (island 0) by the mean,
        // candidate 1 (island 1) by its weakest opponent, which is +0.5 too.
        let mixed = scores_by(ScoreRule::Mixed, 2, 2, &games, 1.0e7);
        assert!((mixed[0] - 7.0 / 3.0).abs() < 1e-12 && mixed[1] == 0.5);
        // Swapped islands: candidate 1's games become candidate 0's.
        let swapped: Vec<_> = games
            .iter()
            .map(|(spec, r)| (GameSpec::new(1 - spec.a, spec.b, spec.seed), r.clone()))
            .collect();
        let mixed = scores_by(ScoreRule::Mixed, 2, 2, &swapped, 1.0e7);
        assert_eq!(mixed[1], -1.0);
        assert_eq!(mixed[0], 0.5);
        // One population ranks by the mean; the judging by the weakest matchup.
        let one = scores_by(ScoreRule::Mixed, 1, 2, &games, 1.0e7);
        assert!((one[0] - 7.0 / 3.0).abs() < 1e-12);
        assert_eq!(ScoreRule::Mixed.judge(), ScoreRule::Worst);
        let c: OpponentsConfig = toml::from_str("score = \"mixed\"").unwrap();
        assert_eq!(c.score, ScoreRule::Mixed);
        assert!(toml::from_str::<OpponentsConfig>("score = \"median\"").is_err());
    }

    #[test]
    fn every_candidate_meets_every_opponent_with_the_same_seeds() {
        let config = OpponentsConfig {
            bots: vec![BotKind::Chase, BotKind::Still],
            ..Default::default()
        };
        let o = GenerationOpponents::draw(&config, &[], &[], 0, 1, 5);
        assert_eq!(o.names, vec!["chase", "still"]);
        let games = o.games(3, 2, 1, 5);
        assert_eq!(games.len(), 3 * 2 * 2);
        for c in 0..3 {
            let mine: Vec<_> = games.iter().filter(|g| g.a == c).collect();
            assert_eq!(mine.len(), 4);
            assert_eq!(
                mine.iter().map(|g| (g.b, g.seed)).collect::<Vec<_>>(),
                games[..4].iter().map(|g| (g.b, g.seed)).collect::<Vec<_>>()
            );
            // Sides alternate: game 0 home, game 1 away.
            assert!(mine[0].a_is_home() && !mine[1].a_is_home());
            assert_eq!(mine[0].b, 3);
            assert_eq!(mine[2].b, 4);
        }
        // A scenario's learner keeps its side: every game away for team 1.
        let mut fixed = o.clone();
        fixed.learner_team = Some(1);
        let away = fixed.games(3, 2, 1, 5);
        assert!(away.iter().all(|g| g.side_of_a() == 1));
        // The seeds but the side bit are the same games.
        let strip = |g: &GameSpec| (g.a, g.b, g.seed & !(1 << 63));
        assert!(away.iter().map(strip).eq(games.iter().map(strip)));
    }

    #[test]
    fn the_hall_of_fame_draw_is_deterministic_and_without_replacement() {
        let ga = crate::ga::GaConfig::default();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let archive: Vec<Genome> = (0..10)
            .map(|g| {
                let mut x = ga.random_genome(crate::network::Shape::new(2).unwrap(), &mut rng);
                x.provenance.generation = Some(g * 10);
                x
            })
            .collect();
        let config = OpponentsConfig {
            hall_of_fame: 3,
            ..Default::default()
        };
        let a = GenerationOpponents::draw(&config, &archive, &[], 0, 7, 40);
        let b = GenerationOpponents::draw(&config, &archive, &[], 0, 7, 40);
        assert_eq!(a.names, b.names);
        assert_eq!(a.genomes.len(), 3);
        let mut names = a.names.clone();
        names.dedup();
        assert_eq!(names.len(), 3);
        // A small archive: all of it.
        let c = GenerationOpponents::draw(&config, &archive[..2], &[], 0, 7, 40);
        assert_eq!(c.names, vec!["hall-of-fame:0", "hall-of-fame:10"]);
        assert_eq!(config.opponents(2), 2);
        assert_eq!(config.opponents(10), 3);
    }

    #[test]
    fn bad_tables_name_the_option() {
        let bad = OpponentsConfig {
            swiss_weight: 1.5,
            ..Default::default()
        };
        assert_eq!(bad.problem().unwrap().0, "opponents.swiss_weight");
        let bad = OpponentsConfig {
            bots: vec![BotKind::Chase, BotKind::Chase],
            ..Default::default()
        };
        assert_eq!(bad.problem().unwrap().0, "opponents.bots");
        let bad = OpponentsConfig {
            games: 0,
            ..Default::default()
        };
        assert_eq!(bad.problem().unwrap().0, "opponents.games");
        assert!(OpponentsConfig::default().is_closed());
        assert!(toml::from_str::<OpponentsConfig>("bots = [\"chaser\"]").is_err());
    }
}
