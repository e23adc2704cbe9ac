//! One match: the only way to advance a game is `reset(seed)` then `step(actions)`.

use glam::Vec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

use crate::config::{ConfigError, MatchConfig, RewardMode};
use crate::fitness::{self, FitnessTracker};
use crate::formation::home_formation;
use crate::geometry::units_from_degrees;
use crate::physics::{self, Ball, Body};
use crate::sensors;
use crate::shaping;
use crate::snapshot::{MatchSnapshot, RngState};
pub use crate::state::{EarlyEnd, Event, GameResult, MatchState, AWAY, HOME};
use crate::units::{self, ACTION_NAMES, ACTION_SIZE, OBS_SIZE};

/// Why a step was rejected. A rejected step changes nothing.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum StepError {
    #[error("actions have {got} values, expected {expected} ({players} players x 4: dash, turn, kick_power, kick_direction)")]
    WrongLength {
        expected: usize,
        got: usize,
        players: usize,
    },
    #[error(
        "action of agent {agent} index {index} ({name}) is {value}: actions must be finite numbers"
    )]
    NotFinite {
        agent: String,
        index: usize,
        name: &'static str,
        value: f32,
    },
    #[error("the game is over after {cycles} cycles: call reset(seed) before stepping again")]
    GameOver { cycles: u32 },
    #[error("output buffer `{name}` has {got} values, expected {expected}")]
    WrongBuffer {
        name: &'static str,
        got: usize,
        expected: usize,
    },
    #[error("match {index} of the batch: {source}")]
    InBatch {
        index: usize,
        #[source]
        source: Box<StepError>,
    },
}

/// A game of two teams. Same config, seed and actions: bit-identical observations.
#[derive(Clone, Debug)]
pub struct Match {
    config: MatchConfig,
    state: MatchState,
    seed: u64,
    rng: ChaCha8Rng,
    tracker: FitnessTracker,
    checkpoints: Vec<Vec2>,
    observations: Vec<f32>,
    rewards: Vec<f32>,
    events: Vec<Event>,
    /// Scratch: team of each kicker this cycle.
    kickers: Vec<usize>,
    /// Scratch: each player's heading as a unit vector after this cycle's
    /// turn, for the dash and the sensors (one sine and cosine a player).
    headings: Vec<Vec2>,
    /// Why the game ended before the whistle (`episode` rules), if it did.
    early_end: Option<EarlyEnd>,
}

/// Every position, velocity and direction of a state is finite (a NaN
/// direction, say, would put every other player in one sector).
fn state_is_finite(s: &MatchState) -> bool {
    s.players
        .iter()
        .all(|b| b.pos.is_finite() && b.vel.is_finite() && b.dir.is_finite())
        && s.ball.pos.is_finite()
        && s.ball.vel.is_finite()
}

impl Match {
    /// A match reset with `seed`. Fails when the config is out of range.
    pub fn new(config: MatchConfig, seed: u64) -> Result<Self, ConfigError> {
        config.validate()?;
        let n = config.num_players();
        let mut m = Self {
            checkpoints: fitness::checkpoints(&config.field, config.fitness.coverage_grid),
            state: MatchState {
                players: vec![Body::default(); n],
                ball: Ball::default(),
                cycle: 0,
                score: [0, 0],
            },
            observations: vec![0.0; n * OBS_SIZE],
            rewards: vec![0.0; n],
            rng: ChaCha8Rng::seed_from_u64(seed),
            seed,
            tracker: FitnessTracker::default(),
            events: Vec::new(),
            kickers: Vec::with_capacity(n),
            headings: vec![Vec2::ZERO; n],
            early_end: None,
            config,
        };
        m.reset(seed);
        Ok(m)
    }

    pub fn config(&self) -> &MatchConfig {
        &self.config
    }

    /// Starts a new game: the formation (jittered when `start_jitter` > 0), ball
    /// at the centre; or the config's `start`, jittered and kept on the field.
    pub fn reset(&mut self, seed: u64) {
        self.seed = seed;
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        self.early_end = None;
        if self.config.start.is_some() {
            self.reset_to_start();
        } else {
            self.reset_to_formation();
        }
        self.state.cycle = 0;
        self.state.score = [0, 0];
        self.tracker = FitnessTracker::default();
        self.rewards.fill(0.0);
        self.events.clear();
        self.observe();
    }

    /// The paper's start: the formation in each half, the ball at the centre.
    fn reset_to_formation(&mut self) {
        let [home, away] = self.config.team_sizes();
        let jitter = self.config.start_jitter;
        let players = &mut self.state.players;
        for (team, size, sign) in [(0usize, home, 1.0f32), (1, away, -1.0)] {
            let formation = home_formation(size, &self.config.field);
            for (k, spot) in formation.iter().enumerate() {
                let mut pos = *spot * sign;
                if jitter > 0.0 {
                    pos += Vec2::new(
                        self.rng.random_range(-jitter..=jitter),
                        self.rng.random_range(-jitter..=jitter),
                    );
                }
                players[team * home + k] = Body {
                    pos,
                    vel: Vec2::ZERO,
                    dir: if team == 0 { 0.0 } else { -180.0 },
                };
            }
        }
        self.state.ball = Ball::default();
    }

    /// A scenario's start: its spots (home then away, then the ball), each
    /// jittered (players by `start_jitter`, the ball by `ball_jitter`) and
    /// clamped to the field.
    fn reset_to_start(&mut self) {
        let Some(start) = &self.config.start else {
            return;
        };
        let (hl, hw) = (
            self.config.field.half_length(),
            self.config.field.half_width(),
        );
        let rng = &mut self.rng;
        let mut place = |spot: [f32; 2], jitter: f32| {
            let mut pos = Vec2::new(spot[0], spot[1]);
            if jitter > 0.0 {
                pos += Vec2::new(
                    rng.random_range(-jitter..=jitter),
                    rng.random_range(-jitter..=jitter),
                );
            }
            Vec2::new(pos.x.clamp(-hl, hl), pos.y.clamp(-hw, hw))
        };
        let jitter = self.config.start_jitter;
        let spots = start
            .home
            .iter()
            .map(|s| (s, 0.0))
            .chain(start.away.iter().map(|s| (s, -180.0)));
        for (body, (spot, dir)) in self.state.players.iter_mut().zip(spots) {
            *body = Body {
                pos: place(*spot, jitter),
                vel: Vec2::ZERO,
                dir,
            };
        }
        self.state.ball = Ball {
            pos: place(start.ball, start.ball_jitter),
            vel: Vec2::ZERO,
        };
    }

    /// The seed of the current game.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    pub fn state(&self) -> &MatchState {
        &self.state
    }

    /// Puts the match into a constructed state (tests, replays, curricula) and
    /// recomputes the observations. The fitness counts are kept. A state of
    /// another player count or with a non-finite position, velocity or
    /// direction is refused and changes nothing.
    pub fn set_state(&mut self, state: MatchState) -> Result<(), ConfigError> {
        if state.players.len() != self.config.num_players() {
            return Err(ConfigError::new(
                "state.players",
                state.players.len().to_string(),
                &format!(
                    "{} bodies (home's players_per_team, then away's)",
                    self.config.num_players()
                ),
            ));
        }
        if !state_is_finite(&state) {
            return Err(ConfigError::new(
                "state",
                "a non-finite number".into(),
                "finite positions, velocities and directions",
            ));
        }
        self.state = state;
        self.observe();
        Ok(())
    }

    /// Everything that carries over to the next cycle, as plain data.
    pub fn snapshot(&self) -> MatchSnapshot {
        MatchSnapshot {
            state: self.state.clone(),
            seed: self.seed,
            rng: RngState::of(&self.rng),
            tracker: self.tracker.clone(),
            rewards: self.rewards.clone(),
            events: self.events.clone(),
            early_end: self.early_end,
        }
    }

    /// The match a [`snapshot`](Self::snapshot) was taken of, in `config` (the config
    /// the match was playing): it plays on exactly as the original would. A snapshot
    /// that does not fit the config (player count, cycle, non-finite values) is
    /// rejected with the field that is wrong.
    pub fn from_snapshot(
        config: MatchConfig,
        snapshot: MatchSnapshot,
    ) -> Result<Self, ConfigError> {
        let mut m = Self::new(config, snapshot.seed)?;
        let n = m.config.num_players();
        let bodies = format!("{n} bodies (home's players_per_team, then away's)");
        if snapshot.state.players.len() != n {
            let got = snapshot.state.players.len().to_string();
            return Err(ConfigError::new("snapshot.state.players", got, &bodies));
        }
        if snapshot.rewards.len() != n {
            let got = snapshot.rewards.len().to_string();
            return Err(ConfigError::new(
                "snapshot.rewards",
                got,
                &format!("{n} rewards"),
            ));
        }
        if snapshot.state.cycle > m.config.max_cycles {
            return Err(ConfigError::new(
                "snapshot.state.cycle",
                snapshot.state.cycle.to_string(),
                &format!("a cycle in 0..={} (max_cycles)", m.config.max_cycles),
            ));
        }
        let finite =
            state_is_finite(&snapshot.state) && snapshot.rewards.iter().all(|r| r.is_finite());
        if !finite {
            return Err(ConfigError::new(
                "snapshot.state",
                "a non-finite number".into(),
                "finite positions, velocities, directions and rewards",
            ));
        }
        if !snapshot.tracker.is_consistent() {
            return Err(ConfigError::new(
                "snapshot.tracker",
                "a kick of team 2 or more".into(),
                "kicks of team 0 (home) or 1 (away)",
            ));
        }
        m.state = snapshot.state;
        m.rng = snapshot.rng.to_rng();
        m.tracker = snapshot.tracker;
        m.rewards = snapshot.rewards;
        m.events = snapshot.events;
        m.early_end = snapshot.early_end;
        m.observe();
        Ok(m)
    }

    /// Observations of all players, num_players x 13, home first.
    pub fn observations(&self) -> &[f32] {
        &self.observations
    }

    /// Rewards of the last step, one per player (see `RewardMode`).
    pub fn rewards(&self) -> &[f32] {
        &self.rewards
    }

    /// Events of the last step.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    pub fn cycle(&self) -> u32 {
        self.state.cycle
    }

    /// The final whistle has blown, or an `episode` rule ended the game early.
    pub fn is_over(&self) -> bool {
        self.state.cycle >= self.config.max_cycles || self.early_end.is_some()
    }

    /// Why the game ended before the whistle (None: it did not, or goes on).
    pub fn early_end(&self) -> Option<EarlyEnd> {
        self.early_end
    }

    /// The learner (`episode.learner`) leads on goals: at the end of a game,
    /// its success (a scenario won by a goal, or the whole game won on goals).
    pub fn success(&self) -> bool {
        let learner = self.config.episode.learner.team();
        self.state.score[learner] > self.state.score[1 - learner]
    }

    pub fn result(&self) -> GameResult {
        GameResult {
            score: self.state.score,
            fitness: self.tracker.fitness(&self.config.fitness),
            counts: self.tracker.counts,
            cycles: self.state.cycle,
        }
    }

    /// Checks a step's actions without touching the match.
    pub fn validate_actions(&self, actions: &[f32]) -> Result<(), StepError> {
        let players = self.config.num_players();
        if self.is_over() {
            return Err(StepError::GameOver {
                cycles: self.state.cycle,
            });
        }
        if actions.len() != players * ACTION_SIZE {
            return Err(StepError::WrongLength {
                expected: players * ACTION_SIZE,
                got: actions.len(),
                players,
            });
        }
        if let Some(pos) = actions.iter().position(|a| !a.is_finite()) {
            let index = pos % ACTION_SIZE;
            return Err(StepError::NotFinite {
                agent: self.config.agent_name(pos / ACTION_SIZE),
                index,
                name: ACTION_NAMES[index],
                value: actions[pos],
            });
        }
        Ok(())
    }

    /// Plays one cycle. `actions` holds num_players x 4 values in match order
    /// (raw units, or [-1,1] when `normalize`). Out-of-range finite values are
    /// clamped; NaN, infinity, a wrong length or a step after the final whistle
    /// are rejected and leave the match unchanged.
    pub fn step(&mut self, actions: &[f32]) -> Result<(), StepError> {
        self.validate_actions(actions)?;
        self.advance(actions);
        Ok(())
    }

    /// The cycle itself, on validated actions.
    fn advance(&mut self, actions: &[f32]) {
        let cfg = &self.config;
        let p = &cfg.physics;
        let n = cfg.players_per_team;
        let before = self.tracker.fitness(&cfg.fitness);
        let score_before = self.state.score;
        let potential_before = self.home_potential();
        let mut players_before = Vec::new();
        if cfg.shaping.player_approach != 0.0 {
            shaping::player_potentials(
                &cfg.shaping,
                &cfg.field,
                &self.state.players,
                &self.state.ball,
                &mut players_before,
            );
        }
        self.events.clear();
        self.kickers.clear();
        let cycle = self.state.cycle + 1;

        // Turn, dash, kick (kicks use positions at the start of the cycle).
        // Every player turns first: the directions are final for the cycle
        // then (nothing after a turn changes them), and the headings of all
        // players are computed at once, for the dash and the sensors.
        let mut kick_total = Vec2::ZERO;
        let ball = self.state.ball;
        let mut raws = [[0.0f32; ACTION_SIZE]; 2 * crate::config::MAX_PLAYERS_PER_TEAM];
        let mut directions = [0.0f32; 2 * crate::config::MAX_PLAYERS_PER_TEAM];
        for (((body, a), raw), direction) in self
            .state
            .players
            .iter_mut()
            .zip(actions.chunks_exact(ACTION_SIZE))
            .zip(raws.iter_mut())
            .zip(directions.iter_mut())
        {
            *raw = [a[0], a[1], a[2], a[3]];
            if cfg.normalize {
                units::denormalize_action(raw);
            }
            physics::turn(body, raw[1], p);
            *direction = body.dir;
        }
        let players = self.state.players.len();
        units_from_degrees(&directions[..players], &mut self.headings);
        for (i, ((body, raw), heading)) in self
            .state
            .players
            .iter_mut()
            .zip(raws)
            .zip(self.headings.iter())
            .enumerate()
        {
            let [dash, _turn, power, direction] = raw;
            physics::dash_along(body, *heading, dash, p);
            if let Some(acc) = physics::kick_accel(body, &ball, power, direction, p) {
                kick_total += acc;
                self.kickers.push(usize::from(i >= n));
                self.events.push(Event::Kick { cycle, player: i });
            }
        }
        physics::accelerate_ball(&mut self.state.ball, kick_total, p);
        self.tracker.record_kicks(&self.kickers, &cfg.fitness);

        // Move and decay, with the optional rcssserver noise.
        let hx = cfg.field.half_length() + cfg.field.player_margin;
        let hy = cfg.field.half_width() + cfg.field.player_margin;
        for body in &mut self.state.players {
            if cfg.noise {
                body.vel += noise(&mut self.rng, body.vel, p.player_rand);
            }
            physics::move_and_decay(&mut body.pos, &mut body.vel, p.player_decay);
            // Held inside the margin: stop against the invisible wall.
            if body.pos.x.abs() > hx {
                body.pos.x = body.pos.x.clamp(-hx, hx);
                body.vel.x = 0.0;
            }
            if body.pos.y.abs() > hy {
                body.pos.y = body.pos.y.clamp(-hy, hy);
                body.vel.y = 0.0;
            }
        }
        let ball = &mut self.state.ball;
        if cfg.noise {
            ball.vel += noise(&mut self.rng, ball.vel, p.ball_rand);
        }
        let from = ball.pos;
        physics::move_and_decay(&mut ball.pos, &mut ball.vel, p.ball_decay);

        // Goal or out: the ball goes back to the centre at rest.
        match crate::rules::ball_exit(from, ball.pos, &cfg.field) {
            crate::rules::Exit::None => {}
            crate::rules::Exit::Goal(team) => {
                self.state.score[team] += 1;
                self.tracker.record_goal(team);
                self.events.push(Event::Goal { cycle, team });
                *ball = Ball::default();
            }
            crate::rules::Exit::Out => {
                self.tracker.record_out();
                self.events.push(Event::Out { cycle });
                *ball = Ball::default();
            }
        }
        self.state.cycle = cycle;
        if cfg.episode.ends_early() {
            self.early_end = self.early_end_of_cycle();
        }

        // Fitness sampling.
        let w = &cfg.fitness;
        let (home, away) = self.state.players.split_at(n);
        if cycle.is_multiple_of(w.coverage_every) {
            let got = fitness::coverage(home, away, &self.checkpoints);
            self.tracker.counts[0].coverage += got[0];
            self.tracker.counts[1].coverage += got[1];
        }
        if cycle.is_multiple_of(w.near_ball_every) {
            if let Some(team) = fitness::near_ball(home, away, &self.state.ball) {
                self.tracker.counts[team].near_ball += 1;
            }
        }
        if cycle.is_multiple_of(w.ball_towards_goal_every) {
            if let Some(team) = fitness::ball_towards_goal(&self.state.ball, &cfg.field) {
                self.tracker.counts[team].ball_towards_goal += 1;
            }
        }

        // Rewards.
        let after = self.tracker.fitness(w);
        let gain = [
            ((after[0] - before[0]) / w.goal_weight) as f32,
            ((after[1] - before[1]) / w.goal_weight) as f32,
        ];
        let team_reward = match cfg.reward_mode {
            RewardMode::Fitness => gain,
            RewardMode::ZeroSum => [gain[0] - gain[1], gain[1] - gain[0]],
            RewardMode::Goals => {
                let scored = [
                    (self.state.score[0] - score_before[0]) as f32,
                    (self.state.score[1] - score_before[1]) as f32,
                ];
                [scored[0] - scored[1], scored[1] - scored[0]]
            }
        };
        let mut team_reward = team_reward;
        if !cfg.shaping.is_off() {
            let f = shaping::shaping_term(&cfg.shaping, potential_before, self.home_potential());
            team_reward[0] += f as f32;
            team_reward[1] -= f as f32;
        }
        let (home_r, away_r) = self.rewards.split_at_mut(n);
        home_r.fill(team_reward[0]);
        away_r.fill(team_reward[1]);
        if !players_before.is_empty() {
            let mut after = Vec::with_capacity(players_before.len());
            shaping::player_potentials(
                &cfg.shaping,
                &cfg.field,
                &self.state.players,
                &self.state.ball,
                &mut after,
            );
            for ((r, before), after) in self.rewards.iter_mut().zip(&players_before).zip(after) {
                *r += shaping::shaping_term(&cfg.shaping, *before, after) as f32;
            }
        }

        sensors::observe_all_with_headings(
            &self.config,
            &self.state.players,
            &self.headings,
            &self.state.ball,
            &mut self.observations,
        );
    }

    /// The `episode` rule this cycle's events trigger, first goal, then out, then lost.
    fn early_end_of_cycle(&self) -> Option<EarlyEnd> {
        let rules = &self.config.episode;
        let opponent = rules.learner.other().team();
        let goal = self.events.iter().any(|e| matches!(e, Event::Goal { .. }));
        let out = self.events.iter().any(|e| matches!(e, Event::Out { .. }));
        if rules.end_on_goal && goal {
            Some(EarlyEnd::Goal)
        } else if rules.end_on_out && out {
            Some(EarlyEnd::Out)
        } else if rules.end_on_lost && self.kickers.contains(&opponent) {
            Some(EarlyEnd::Lost)
        } else {
            None
        }
    }

    /// Home's shaping potential of the current state (`shaping.rs`).
    fn home_potential(&self) -> f64 {
        let cfg = &self.config;
        let (home, away) = self.state.players.split_at(cfg.players_per_team);
        shaping::home_potential(&cfg.shaping, &cfg.field, home, away, &self.state.ball)
    }

    fn observe(&mut self) {
        sensors::observe_all(
            &self.config,
            &self.state.players,
            &self.state.ball,
            &mut self.observations,
        );
    }
}

/// rcssserver movement noise: each component uniform in +-rand * speed.
fn noise(rng: &mut ChaCha8Rng, vel: Vec2, rand: f32) -> Vec2 {
    let r = rand * vel.length();
    if r <= 0.0 {
        return Vec2::ZERO;
    }
    Vec2::new(rng.random_range(-r..=r), rng.random_range(-r..=r))
}
