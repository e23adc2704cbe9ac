//! The config of a training run: [`TrainConfig`], its checks and its TOML file.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sos_soccer::MatchConfig;

use super::curriculum::CurriculumConfig;
use super::error::TrainError;
use crate::benchmark::BenchmarkConfig;
use crate::files::read_config_text;
use crate::ga::GaConfig;
use crate::network::{Shape, DEFAULT_HIDDEN, MAX_HIDDEN};
use crate::opponents::OpponentsConfig;
use crate::ranking::Ranking;
use crate::strategy::cmaes::MAX_CMAES_GENES;
use crate::strategy::{CmaesConfig, OpenAiEsConfig, Settings, StrategyKind};

/// Most games against each opponent in the playoff (`playoff_games`).
pub const MAX_PLAYOFF_GAMES: usize = 1000;

/// Largest population accepted (a round robin of it is ~5 million games a generation).
pub const MAX_POPULATION: usize = 100_000;

/// Everything that defines a training run (the TOML file; flags override it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Genomes per generation (>= 2).
    pub population: usize,
    /// Generations to rank (>= 1).
    pub generations: u64,
    /// Hidden neurons of the network (0..=64).
    pub hidden: usize,
    pub ranking: Ranking,
    /// The run seed: every random stream derives from it.
    pub seed: u64,
    /// Worker threads for the games (0 = one per core). Does not change results.
    pub threads: usize,
    /// The run directory (`out` in a TOML file too, like the flag `--out`).
    #[serde(alias = "out")]
    pub out_dir: PathBuf,
    /// Every k-th generation's champion goes into the hall of fame (paper: 10).
    pub hall_of_fame_interval: u64,
    /// A checkpoint every k generations (and always at the end and on Ctrl-C).
    pub checkpoint_interval: u64,
    /// Games against each opponent in the playoff that picks `champion.json`
    /// from the hall of fame and the champion once the last generation is
    /// ranked (see [`super::playoff`]); 0 = no playoff. Changes no generation.
    pub playoff_games: usize,
    /// What makes the next generation from a ranked one: `ga` (the paper's,
    /// the default), `cmaes` or `openai-es` (see [`crate::strategy`]).
    pub strategy: StrategyKind,
    pub ga: GaConfig,
    /// CMA-ES settings (used with `strategy = "cmaes"`).
    pub cmaes: CmaesConfig,
    /// OpenAI-ES settings (used with `strategy = "openai-es"`).
    pub openai_es: OpenAiEsConfig,
    /// The simulator config of every game (raw units: `normalize` must stay false).
    #[serde(rename = "match")]
    pub game: MatchConfig,
    /// Opponents outside the population (empty: the paper's closed population).
    pub opponents: OpponentsConfig,
    /// The champion against fixed opponents every k generations (not selection).
    pub benchmark: BenchmarkConfig,
    /// Academy scenarios played before `match` (see [`super::curriculum`];
    /// none by default, and then not written to config.toml).
    #[serde(skip_serializing_if = "CurriculumConfig::is_default")]
    pub curriculum: CurriculumConfig,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            population: 20,
            generations: 100,
            hidden: DEFAULT_HIDDEN,
            ranking: Ranking::Swiss,
            seed: 1,
            threads: 0,
            out_dir: PathBuf::from("runs/default"),
            hall_of_fame_interval: 10,
            checkpoint_interval: 10,
            playoff_games: 0,
            strategy: StrategyKind::Ga,
            ga: GaConfig::default(),
            cmaes: CmaesConfig::default(),
            openai_es: OpenAiEsConfig::default(),
            game: MatchConfig::default(),
            opponents: OpponentsConfig::default(),
            benchmark: BenchmarkConfig::default(),
            curriculum: CurriculumConfig::default(),
        }
    }
}

impl TrainConfig {
    /// The `chase` preset: a team that beats the chase bot. Every candidate
    /// plays `chase` (the team that mobs the ball) 4 times a generation, sides
    /// alternating, and the generation is ordered by those games alone
    /// (`swiss_weight` 0: no Swiss games, see [`crate::opponents`]). The GA
    /// is the paper's, started from the minimal network (all weights zero)
    /// with about 2 of the 240 genes changed per mutant, so that single
    /// connections (turn to the ball, kick towards the goal) switch on one at
    /// a time, and biases stay within 360 (twice the widest output range) so
    /// that one mutation can still flip an output. The noisy game with 1 m
    /// start jitter keeps the champion robust.
    /// 3 000 generations are 240 000 opponent games.
    pub fn chase() -> Self {
        use sos_soccer::BotKind;
        Self {
            generations: 3000,
            ga: GaConfig {
                weight_range: 0.0,
                mutation_rate: 0.01,
                bias_limit: 360.0,
                ..GaConfig::default()
            },
            opponents: OpponentsConfig {
                bots: vec![BotKind::Chase],
                games: 4,
                swiss_weight: 0.0,
                ..Default::default()
            },
            game: MatchConfig {
                noise: true,
                start_jitter: 1.0,
                ..Default::default()
            },
            ..Self::default()
        }
    }
}

impl TrainConfig {
    /// The `islands` preset: the `chase` preset's start and game, with 4 games
    /// against `still` beside the 4 against `chase` (a team that only ever
    /// meets chase learns to stop it more than to score past a standing
    /// defence), bred on 4 islands of 20 that share nothing but the judging.
    /// Every 100 generations each island's best plays both bots 10 times each
    /// (seeds of their own) and the worse two islands are replaced by copies
    /// of the best one. A population
    /// of the `chase` preset settles in one basin within a few hundred
    /// generations, and on most seeds a poor one (players spinning, or running
    /// backwards into the ball); the judging gives each of 4 starts a chance and
    /// moves the games to the one that works. A mutated weight moves by
    /// N(0, 1) (the `chase` preset: 0.3), so that one mutation can make a unit
    /// connection, as from the ball's direction to the turn.
    /// The champion of a judged generation (every 100th) is the best island's
    /// best. 800 generations are 512 000 opponent games and 640 judging games.
    pub fn islands() -> Self {
        let chase = Self::chase();
        Self {
            population: 80,
            generations: 800,
            opponents: OpponentsConfig {
                bots: vec![sos_soccer::BotKind::Chase, sos_soccer::BotKind::Still],
                ..chase.opponents.clone()
            },
            ga: GaConfig {
                mutation_sigma: 1.0,
                islands: 4,
                migration_interval: 0,
                recolonize_interval: 100,
                recolonize_games: 10,
                ..chase.ga.clone()
            },
            ..chase
        }
    }
}

impl TrainConfig {
    /// The `restarts` preset: the `islands` preset ranked by each
    /// candidate's weakest matchup (`opponents.score = "worst"`), which wins
    /// big where an island finds a team that beats both bots and collapses
    /// where none does (every candidate's weakest matchup is then chase, the
    /// games against still stop counting and the players never learn to
    /// score). A run shows which within a few hundred generations: in the
    /// runs measured, every start that ended beating chase had an island
    /// beating both bots by more than a goal a game at a judging by generation
    /// 400, and none that failed had. So a start with no such island within
    /// 400 generations is dropped for a fresh population
    /// (`ga.restart_after = 400`, `ga.restart_margin = 1`), and one whose
    /// islands are all below -0.5 goals a game at a judging from generation
    /// 200 of its start is dropped then (`ga.restart_early_margin`): of the
    /// starts measured, all but one that found a team were above it at 200,
    /// and most that found none were below. 2 400 generations give six to
    /// twelve starts (about one start in four finds a team: docs/sos-evolve.md).
    /// At the end a playoff of the hall of fame, 80 games against each bot
    /// (`playoff_games`), picks champion.json: the last champion of seed
    /// 7009 (whose last start found nothing) won 3 of 40 fresh games against
    /// chase, the playoff's pick 37.
    pub fn restarts() -> Self {
        let islands = Self::islands();
        Self {
            generations: 2400,
            playoff_games: 80,
            opponents: OpponentsConfig {
                score: crate::opponents::ScoreRule::Worst,
                ..islands.opponents.clone()
            },
            ga: GaConfig {
                restart_after: 400,
                restart_early_margin: Some(-0.5),
                ..islands.ga.clone()
            },
            ..islands
        }
    }

    /// The `strong` preset: the `restarts` preset with `positional` as a rung
    /// of the ladder (`opponents.ladder`): once an island's best beats chase
    /// and still by a goal a game, positional joins them, and the rest of
    /// 3 000 generations rank by the weakest of the three. A run that meets
    /// positional from the start never finds a team (its weakest matchup
    /// stayed near -2 goals a game for 400 generations); one that has found
    /// a team against chase and still learns to beat it. The champion is the
    /// best the judgings saw (`ga.keep_best`): seed 8000's best judged island
    /// was 1.14 goals a game ahead of its weakest matchup at generation 2 399
    /// and 0.19 at the last judging, and its last champion lost to positional.
    /// Then the playoff (80 games against each of the three, every rung
    /// included) picks champion.json from the hall of fame: the kept champions of seeds
    /// 8003 and 8005 won 23 and 19 of 40 fresh games against positional
    /// (goals 13:15 and 8:9), the playoff's picks 27 and 26 (21:15, 14:10).
    pub fn strong() -> Self {
        let restarts = Self::restarts();
        Self {
            generations: 3000,
            opponents: OpponentsConfig {
                ladder: vec![sos_soccer::BotKind::Positional],
                ..restarts.opponents.clone()
            },
            ga: GaConfig {
                keep_best: true,
                ..restarts.ga.clone()
            },
            ..restarts
        }
    }
}

fn bad(option: &str, value: impl ToString, allowed: &str) -> TrainError {
    TrainError::Option {
        option: option.into(),
        value: value.to_string(),
        allowed: allowed.into(),
    }
}

impl TrainConfig {
    /// Reads a TOML config; missing keys take their defaults, unknown keys are an error.
    pub fn from_toml_file(path: &Path) -> Result<Self, TrainError> {
        let text = read_config_text(path).map_err(|message| TrainError::ConfigFile {
            path: path.into(),
            message,
        })?;
        toml::from_str(&text).map_err(|e| TrainError::ConfigFile {
            path: path.into(),
            message: e.to_string(),
        })
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a TrainConfig always serializes")
    }

    pub fn shape(&self) -> Shape {
        Shape::new(self.hidden).expect("validated")
    }

    /// The strategy and the settings of every strategy.
    pub fn settings(&self) -> Settings<'_> {
        Settings {
            kind: self.strategy,
            cmaes: &self.cmaes,
            openai_es: &self.openai_es,
        }
    }

    pub fn validate(&self) -> Result<(), TrainError> {
        if !(2..=MAX_POPULATION).contains(&self.population) {
            return Err(bad(
                "population",
                self.population,
                "an integer in 2..=100000",
            ));
        }
        if self.generations == 0 {
            return Err(bad("generations", 0, "an integer >= 1"));
        }
        if self.hidden > MAX_HIDDEN {
            return Err(bad("hidden", self.hidden, "an integer in 0..=64"));
        }
        if self.hall_of_fame_interval == 0 {
            return Err(bad("hall_of_fame_interval", 0, "an integer >= 1"));
        }
        if self.checkpoint_interval == 0 {
            return Err(bad("checkpoint_interval", 0, "an integer >= 1"));
        }
        if self.playoff_games > MAX_PLAYOFF_GAMES || !self.playoff_games.is_multiple_of(2) {
            return Err(bad(
                "playoff_games",
                self.playoff_games,
                "0 (no playoff) or an even integer in 2..=1000 (half on each side, or all on a scenario's learner side)",
            ));
        }
        if self.playoff_games > 0
            && self.opponents.bots.is_empty()
            && self.opponents.ladder.is_empty()
            && self.opponents.genomes.is_empty()
        {
            return Err(bad(
                "playoff_games",
                self.playoff_games,
                "0 in a run without opponents.bots, opponents.ladder or opponents.genomes (the \
                 playoff plays them)",
            ));
        }
        if self.threads > 1024 {
            return Err(bad("threads", self.threads, "0 (one per core) or 1..=1024"));
        }
        if let Some((option, value, allowed)) = self
            .opponents
            .problem()
            .or_else(|| self.benchmark.problem())
        {
            return Err(bad(option, value, allowed));
        }
        if let Some((option, value, allowed)) = self.curriculum.problem() {
            return Err(bad(option, value, &allowed));
        }
        self.ga.validate()?;
        if let Some((option, value, allowed)) = self.settings().problem(self.population) {
            return Err(bad(option, value, &allowed));
        }
        if self.strategy == StrategyKind::Cmaes && self.shape().genes() > MAX_CMAES_GENES {
            let most = (0..=MAX_HIDDEN)
                .take_while(|&h| Shape::new(h).is_ok_and(|s| s.genes() <= MAX_CMAES_GENES))
                .last()
                .unwrap_or(0);
            return Err(bad(
                "hidden",
                self.hidden,
                &format!(
                    "an integer in 0..={most} with strategy = \"cmaes\" (its covariance holds \
                     genes^2 numbers; at most {MAX_CMAES_GENES} genes)"
                ),
            ));
        }
        let islands = self.ga.islands;
        if !self.population.is_multiple_of(islands) || self.population / islands < 4 {
            return Err(bad(
                "ga.islands",
                islands,
                "a divisor of the population that leaves at least 4 genomes an island",
            ));
        }
        if self.ga.recolonize_interval > 0 && (islands < 2 || self.opponents.is_closed()) {
            return Err(bad(
                "ga.recolonize_interval",
                self.ga.recolonize_interval,
                "0 (never), or with ga.islands >= 2 and opponents (islands are judged by games \
                 against them)",
            ));
        }
        if self.ga.restart_after > 0
            && (self.ga.recolonize_interval == 0 || self.strategy != StrategyKind::Ga)
        {
            return Err(bad(
                "ga.restart_after",
                self.ga.restart_after,
                "0 (never), or with strategy = \"ga\" and ga.recolonize_interval > 0 (a restart \
                 is decided at the GA islands' judging)",
            ));
        }
        if self.ga.keep_best
            && (self.ga.recolonize_interval == 0 || self.strategy != StrategyKind::Ga)
        {
            return Err(bad(
                "ga.keep_best",
                true,
                "false, or with strategy = \"ga\" and ga.recolonize_interval > 0 (the champion \
                 is kept by the GA islands' judging)",
            ));
        }
        if !self.opponents.ladder.is_empty()
            && (self.ga.recolonize_interval == 0 || self.strategy != StrategyKind::Ga)
        {
            return Err(bad(
                "opponents.ladder",
                format!("{:?}", self.opponents.ladder),
                "empty, or with strategy = \"ga\" and ga.recolonize_interval > 0 (a rung is \
                 climbed at the GA islands' judging)",
            ));
        }
        self.game.validate()?;
        if self.game.normalize {
            return Err(bad(
                "match.normalize",
                true,
                "false: the paper's networks read and write raw units",
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_validation_names_the_option() {
        let c = TrainConfig {
            population: 1,
            ..Default::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("population"));
        let c = TrainConfig {
            hidden: 65,
            ..Default::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("hidden"));
        let mut c = TrainConfig::default();
        c.game.normalize = true;
        assert!(c.validate().unwrap_err().to_string().contains("normalize"));
        let mut c = TrainConfig::restarts();
        c.strategy = StrategyKind::Cmaes;
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("ga.restart_after"));
        let mut c = TrainConfig::default();
        c.ga.restart_margin = f64::NAN;
        assert!(c
            .validate()
            .unwrap_err()
            .to_string()
            .contains("ga.restart_margin"));
        let e = toml::from_str::<TrainConfig>("populaton = 3").unwrap_err();
        assert!(e.to_string().contains("populaton"), "{e}");
        let c: TrainConfig = toml::from_str("population = 30\nranking = \"round-robin\"\n[ga]\nmutation_rate = 0.1\n[match]\nplayers_per_team = 5\n").unwrap();
        assert_eq!(c.population, 30);
        assert_eq!(c.ranking, Ranking::RoundRobin);
        assert_eq!(c.ga.mutation_rate, 0.1);
        assert_eq!(c.game.players_per_team, 5);
        // The written config reads back.
        let back: TrainConfig = toml::from_str(&c.to_toml()).unwrap();
        assert_eq!(back, c);
    }

    #[test]
    fn the_islands_preset_is_the_chase_preset_on_judged_islands() {
        let (islands, chase) = (TrainConfig::islands(), TrainConfig::chase());
        islands.validate().unwrap();
        assert_eq!(islands.population, 80);
        assert_eq!(islands.population / islands.ga.islands, 20);
        assert_eq!(islands.generations, 800);
        assert_eq!(
            islands.opponents.bots,
            vec![sos_soccer::BotKind::Chase, sos_soccer::BotKind::Still]
        );
        assert_eq!(islands.ga.mutation_sigma, 1.0);
        assert_eq!(
            (islands.ga.recolonize_interval, islands.ga.recolonize_games),
            (100, 10)
        );
        assert_eq!(islands.ga.migration_interval, 0);
        // Everything else is the chase preset's.
        let mut back = islands.clone();
        back.population = chase.population;
        back.generations = chase.generations;
        back.opponents.bots = chase.opponents.bots.clone();
        back.ga.mutation_sigma = chase.ga.mutation_sigma;
        back.ga.islands = 1;
        back.ga.migration_interval = chase.ga.migration_interval;
        back.ga.recolonize_interval = 0;
        assert_eq!(back, chase);
        // Its TOML file reads back (every key a user can set).
        let read: TrainConfig = toml::from_str(&islands.to_toml()).unwrap();
        assert_eq!(read, islands);
    }

    #[test]
    fn the_restarts_preset_is_islands_by_the_weakest_matchup_with_restarts_and_a_playoff() {
        let (restarts, islands) = (TrainConfig::restarts(), TrainConfig::islands());
        restarts.validate().unwrap();
        assert_eq!(restarts.generations, 2400);
        assert_eq!(restarts.ga.restart_after, 400);
        assert_eq!(restarts.ga.restart_margin, 1.0);
        assert_eq!(restarts.opponents.score, crate::opponents::ScoreRule::Worst);
        assert_eq!(restarts.ga.restart_early_margin, Some(-0.5));
        let mut back = restarts.clone();
        back.generations = islands.generations;
        back.ga.restart_after = 0;
        back.ga.restart_early_margin = None;
        back.opponents.score = islands.opponents.score;
        assert_eq!(restarts.playoff_games, 80);
        back.playoff_games = 0;
        assert_eq!(back, islands);
        let read: TrainConfig = toml::from_str(&restarts.to_toml()).unwrap();
        assert_eq!(read, restarts);
        // The islands preset and the paper's never restart.
        assert_eq!(islands.ga.restart_after, 0);
        assert_eq!(TrainConfig::default().ga.restart_after, 0);
    }

    #[test]
    fn the_strong_preset_is_the_restarts_preset_with_positional_on_the_ladder_a_kept_champion_and_a_playoff(
    ) {
        let (strong, restarts) = (TrainConfig::strong(), TrainConfig::restarts());
        strong.validate().unwrap();
        assert_eq!(strong.generations, 3000);
        assert_eq!(
            strong.opponents.ladder,
            vec![sos_soccer::BotKind::Positional]
        );
        assert_eq!(strong.opponents.ladder_margin, 1.0);
        assert!(strong.ga.keep_best);
        assert_eq!(strong.playoff_games, 80);
        let mut back = strong.clone();
        back.generations = restarts.generations;
        back.opponents.ladder.clear();
        back.ga.keep_best = false;
        assert_eq!(back, restarts);
        let read: TrainConfig = toml::from_str(&strong.to_toml()).unwrap();
        assert_eq!(read, strong);
        // No preset but this one has a ladder.
        for other in [
            TrainConfig::default(),
            TrainConfig::chase(),
            TrainConfig::islands(),
            restarts,
        ] {
            assert!(other.opponents.ladder.is_empty());
        }
    }

    #[test]
    fn the_toml_key_out_is_the_flag_out() {
        let c: TrainConfig = toml::from_str("out = \"runs/x\"\n").unwrap();
        assert_eq!(c.out_dir, PathBuf::from("runs/x"));
        let c: TrainConfig = toml::from_str("out_dir = \"runs/y\"\n").unwrap();
        assert_eq!(c.out_dir, PathBuf::from("runs/y"));
        // Both at once is one key given twice.
        assert!(toml::from_str::<TrainConfig>("out = \"a\"\nout_dir = \"b\"\n").is_err());
    }
}
