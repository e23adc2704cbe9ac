//! Scripted teams: the bot ladder every learner is measured against.
//!
//! Every bot is a [`TeamPolicy`] that reads only the 13 inputs of its own
//! players (raw units), as every learner does, so a learner can match it:
//!
//! - `still`: stands still and never kicks.
//! - `random`: uniform random actions over the raw action bounds.
//! - `chase`: every player runs at the ball and kicks it at full power
//!   towards the opponent goal (the kick direction assumes this cycle's turn
//!   is applied in full, as the original Python bot did).
//! - `positional`: holds a 1-4-4-2 that shifts with the ball; the three
//!   outfield players nearest the ball press it, the keeper guards the goal
//!   mouth, and a player with the ball stops turning and aims its kick at
//!   the goal exactly.
//! - `passing`: the two nearest press; the ball carrier shoots from 30 m,
//!   passes to the most advanced teammate with a free lane ahead of it, or
//!   dribbles with short kicks towards the goal; the rest run into space
//!   ahead of the ball.
//!
//! The stronger two need positions, which no single input gives: a player's
//! distances to both goals fix its x and |y| in its team's frame (own goal at
//! -x), the opponent goal's direction then fixes its heading for each sign of
//! y, and the sign is the one under which its view of the ball agrees with
//! its teammates' views (every player sees the same ball). See [`localize`].

use glam::Vec2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::config::{FieldConfig, MatchConfig, PhysicsConfig};
use crate::formation::home_formation;
use crate::geometry::{degrees_of, unit_from_degrees, wrap_degrees};
use crate::physics;
use crate::policy::{PolicyError, TeamPolicy};
use crate::snapshot::RngState;
use crate::state::HOME;
use crate::units::{index, ACTION_SIZE, OBS_SIZE, RAW_ACTION_BOUNDS};

/// The built-in scripted teams, weakest first (as calibrated in the README's league).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BotKind {
    Still,
    Random,
    Chase,
    Positional,
    Passing,
}

impl BotKind {
    pub const ALL: [BotKind; 5] = [
        BotKind::Still,
        BotKind::Random,
        BotKind::Chase,
        BotKind::Positional,
        BotKind::Passing,
    ];

    pub fn name(self) -> &'static str {
        match self {
            BotKind::Still => "still",
            BotKind::Random => "random",
            BotKind::Chase => "chase",
            BotKind::Positional => "positional",
            BotKind::Passing => "passing",
        }
    }

    /// The bot of a name, or an error listing the names.
    pub fn from_name(name: &str) -> Result<Self, UnknownBot> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| UnknownBot(name.to_string()))
    }
}

impl std::fmt::Display for BotKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A bot name that is not one of [`BotKind::ALL`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown bot {0:?}; the bots are still, random, chase, positional, passing")]
pub struct UnknownBot(pub String);

/// Outfield players that press the ball in the positional team.
const POSITIONAL_PRESSERS: usize = 3;
/// Players that press the ball in the passing team.
const PASSING_PRESSERS: usize = 2;
/// Shoot from this close to the opponent goal (m).
const SHOOTING_RANGE: f32 = 30.0;
/// Passes go this far at most (a full kick rolls 45 m).
const PASS_RANGE: f32 = 35.0;
/// A dribble pushes the ball this far ahead (m).
const DRIBBLE_DISTANCE: f32 = 5.0;
/// Two players' views of the ball agree when within this distance (m).
const AGREE: f32 = 1.5;

/// One scripted team for a match config (it needs the field and the physics).
#[derive(Clone, Debug)]
pub struct Bot {
    kind: BotKind,
    rng: ChaCha8Rng,
    field: FieldConfig,
    physics: PhysicsConfig,
    max_distance: f32,
    /// The team's start formation in its own frame (own goal at -x).
    formation: Vec<Vec2>,
    seen: Vec<Seen>,
}

impl Bot {
    /// A bot for a team of `players_per_team` (either side when the teams are equal).
    pub fn new(kind: BotKind, config: &MatchConfig) -> Self {
        Self::for_team(kind, config, HOME)
    }

    /// A bot for the players of `team` (0 home, 1 away), whose sizes may differ.
    pub fn for_team(kind: BotKind, config: &MatchConfig, team: usize) -> Self {
        let players = config.team_sizes()[team.min(1)];
        Self {
            kind,
            rng: ChaCha8Rng::seed_from_u64(0),
            field: config.field.clone(),
            physics: config.physics.clone(),
            max_distance: config.max_distance,
            formation: home_formation(players, &config.field),
            seen: Vec::with_capacity(players),
        }
    }

    pub fn kind(&self) -> BotKind {
        self.kind
    }

    /// Where the bot's random stream stands (only `random` draws from it).
    pub fn rng_state(&self) -> RngState {
        RngState::of(&self.rng)
    }

    /// Puts the random stream where [`rng_state`](Self::rng_state) found it, so a
    /// copy of the bot acts as the original would.
    pub fn set_rng_state(&mut self, state: &RngState) {
        self.rng = state.to_rng();
    }

    fn check(&self, observations: &[f32], actions: &[f32]) -> Result<usize, PolicyError> {
        let players = observations.len() / OBS_SIZE;
        if !observations.len().is_multiple_of(OBS_SIZE) || actions.len() != players * ACTION_SIZE {
            return Err(PolicyError(format!(
                "bot {}: {} observation values and {} action slots; expected players x {OBS_SIZE} and players x {ACTION_SIZE}",
                self.kind,
                observations.len(),
                actions.len()
            )));
        }
        Ok(players)
    }
}

impl TeamPolicy for Bot {
    fn reset(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    fn act(&mut self, observations: &[f32], actions: &mut [f32]) -> Result<(), PolicyError> {
        let players = self.check(observations, actions)?;
        let rows = observations.chunks_exact(OBS_SIZE);
        let outs = actions.chunks_exact_mut(ACTION_SIZE);
        match self.kind {
            BotKind::Still => actions.fill(0.0),
            BotKind::Random => {
                for a in outs {
                    for (v, (lo, hi)) in a.iter_mut().zip(RAW_ACTION_BOUNDS) {
                        *v = self.rng.random_range(lo..hi);
                    }
                }
            }
            BotKind::Chase => {
                for (o, a) in rows.zip(outs) {
                    chase(o, a);
                }
            }
            BotKind::Positional | BotKind::Passing => {
                if players != self.formation.len()
                    || !localize(observations, &self.field, self.max_distance, &mut self.seen)
                {
                    // Positions cannot be worked out (another team size, distances
                    // at the cap): play as chase.
                    for (o, a) in rows.zip(outs) {
                        chase(o, a);
                    }
                    return Ok(());
                }
                let plan = Plan::new(self, observations);
                for (i, (o, a)) in rows.zip(outs).enumerate() {
                    plan.act(self, i, o, a);
                }
            }
        }
        Ok(())
    }
}

/// The chase bot's action for one player (the original Python bot's arithmetic).
fn chase(o: &[f32], a: &mut [f32]) {
    let ball_dir = o[index::BALL_DIRECTION];
    let goal_dir = o[index::OPPONENT_GOAL_DIRECTION];
    a[0] = if ball_dir.abs() < 45.0 { 100.0 } else { 20.0 };
    a[1] = ball_dir;
    a[2] = 100.0;
    a[3] = python_wrap(goal_dir - ball_dir);
}

/// `(x + 180) % 360 - 180` with Python's (floored) modulo, in f32 as numpy computes it.
fn python_wrap(x: f32) -> f32 {
    let mut m = (x + 180.0) % 360.0;
    if m < 0.0 {
        m += 360.0;
    }
    m - 180.0
}

/// Where one player is, in its team's frame (own goal at -x).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Seen {
    pub pos: Vec2,
    /// Body direction, degrees.
    pub heading: f32,
    /// Where this player sees the ball.
    pub ball: Vec2,
}

impl Seen {
    /// Direction of `target` relative to the body, degrees in [-180, 180).
    fn bearing(&self, target: Vec2) -> f32 {
        wrap_degrees(degrees_of(target - self.pos) - self.heading)
    }
}

/// Both readings of one player's inputs: y >= 0 and y <= 0.
fn readings(o: &[f32], half_length: f32) -> [Seen; 2] {
    let l = half_length;
    let (own, opp) = (
        o[index::OWN_GOAL_DISTANCE],
        o[index::OPPONENT_GOAL_DISTANCE],
    );
    let x = (own * own - opp * opp) / (4.0 * l);
    let abs_y = (own * own - (x + l) * (x + l)).max(0.0).sqrt();
    [abs_y, -abs_y].map(|y| {
        let pos = Vec2::new(x, y);
        let heading = degrees_of(Vec2::new(l, 0.0) - pos) - o[index::OPPONENT_GOAL_DIRECTION];
        let ball =
            pos + unit_from_degrees(heading + o[index::BALL_DIRECTION]) * o[index::BALL_DISTANCE];
        Seen { pos, heading, ball }
    })
}

/// Works out every player's position and heading in the team's frame from
/// the team's inputs (see the module doc). False when a goal or the ball is
/// at the distance cap, where the inputs no longer fix a position.
pub fn localize(
    observations: &[f32],
    field: &FieldConfig,
    max_distance: f32,
    out: &mut Vec<Seen>,
) -> bool {
    out.clear();
    let rows: Vec<[Seen; 2]> = observations
        .chunks_exact(OBS_SIZE)
        .map(|o| readings(o, field.half_length()))
        .collect();
    let capped = observations.chunks_exact(OBS_SIZE).any(|o| {
        [
            index::BALL_DISTANCE,
            index::OWN_GOAL_DISTANCE,
            index::OPPONENT_GOAL_DISTANCE,
        ]
        .iter()
        .any(|&k| o[k] >= max_distance)
    });
    if capped || rows.is_empty() {
        return false;
    }
    // The ball position most players agree on (first wins a tie).
    let agree = |c: Vec2| {
        rows.iter()
            .filter(|r| r.iter().any(|s| s.ball.distance(c) < AGREE))
            .count()
    };
    let mut ball = rows[0][0].ball;
    let mut best = 0;
    for r in &rows {
        for s in r {
            let votes = agree(s.ball);
            if votes > best {
                best = votes;
                ball = s.ball;
            }
        }
    }
    let nearer = |[up, down]: &[Seen; 2], ball: Vec2| {
        if up.ball.distance(ball) <= down.ball.distance(ball) {
            *up
        } else {
            *down
        }
    };
    // Refine on the mean of every player's nearer view, then choose again:
    // near y = 0 the two readings differ by little, and so does the choice.
    let mean = rows.iter().map(|r| nearer(r, ball).ball).sum::<Vec2>() / rows.len() as f32;
    out.extend(rows.iter().map(|r| nearer(r, mean)));
    true
}

/// What the team does this cycle: who presses, where the ball is.
struct Plan {
    ball: Vec2,
    pressers: Vec<usize>,
}

impl Plan {
    fn new(bot: &Bot, observations: &[f32]) -> Self {
        let n = bot.seen.len();
        let count = match bot.kind {
            BotKind::Positional => POSITIONAL_PRESSERS,
            _ => PASSING_PRESSERS,
        };
        // Outfield players by distance to the ball; the keeper (player 0 of a
        // team of 2 or more) presses only inside its own penalty area.
        let first = usize::from(n >= 2);
        let mut by_distance: Vec<usize> = (first..n).collect();
        let dist = |i: usize| observations[i * OBS_SIZE + index::BALL_DISTANCE];
        by_distance.sort_by(|&a, &b| dist(a).total_cmp(&dist(b)).then(a.cmp(&b)));
        let mut pressers: Vec<usize> = by_distance.into_iter().take(count).collect();
        let ball = bot.seen.iter().map(|s| s.ball).sum::<Vec2>() / n as f32;
        let hl = bot.field.half_length();
        if first == 1 && ball.x < -hl + 16.5 && ball.y.abs() < 20.0 {
            pressers.push(0);
        }
        Self { ball, pressers }
    }

    fn act(&self, bot: &Bot, i: usize, o: &[f32], a: &mut [f32]) {
        let me = bot.seen[i];
        let p = &bot.physics;
        let gap = physics::surface_gap(o[index::BALL_DISTANCE], p);
        if gap <= p.kickable_margin {
            self.kick(bot, i, o, gap, a);
            return;
        }
        a[2] = 0.0;
        a[3] = 0.0;
        if self.pressers.contains(&i) {
            // Run at the ball: fast when facing it, slowly while turning
            // (a moving player turns less).
            let bd = o[index::BALL_DIRECTION];
            a[1] = bd;
            a[0] = if bd.abs() < 30.0 { 100.0 } else { 15.0 };
            return;
        }
        let target = self.spot(bot, i);
        go_to(&me, target, self.ball, a);
    }

    /// Where a player that does not press stands.
    fn spot(&self, bot: &Bot, i: usize) -> Vec2 {
        let (hl, hw) = (bot.field.half_length(), bot.field.half_width());
        let home = bot.formation[i];
        if i == 0 && bot.formation.len() >= 2 {
            // Keeper: on the goal line's centre, following the ball sideways.
            let y =
                (self.ball.y * 0.15).clamp(-bot.field.goal_half_width, bot.field.goal_half_width);
            return Vec2::new(-hl + 2.0, y);
        }
        let (shift, lead) = match bot.kind {
            BotKind::Positional => (0.6, 0.0),
            _ => (0.7, 12.0),
        };
        // The block moves with the ball; the passing team's runners stay ahead of it.
        let x = home.x + hl * 0.45 + shift * self.ball.x + lead * (home.x + hl) / hl - 10.0;
        let y = home.y * 0.9 + 0.3 * self.ball.y;
        Vec2::new(x.clamp(-hl + 5.0, hl - 3.0), y.clamp(-hw + 2.0, hw - 2.0))
    }

    /// A player with the ball in reach: stop turning (the kick direction is
    /// then exact) and kick.
    fn kick(&self, bot: &Bot, i: usize, o: &[f32], gap: f32, a: &mut [f32]) {
        let me = bot.seen[i];
        let p = &bot.physics;
        let goal_dir = o[index::OPPONENT_GOAL_DIRECTION];
        a[0] = 0.0;
        a[1] = 0.0;
        // rcssserver's effective kick power for this ball position.
        let rate =
            p.kick_power_rate * physics::kick_effectiveness(o[index::BALL_DIRECTION].abs(), gap, p);
        let power_for = |distance: f32| {
            // A ball rolls v / (1 - decay) in all.
            let speed = distance * (1.0 - p.ball_decay);
            (speed / rate.max(1e-6)).clamp(0.0, p.max_power)
        };
        let goal_distance = o[index::OPPONENT_GOAL_DISTANCE];
        if bot.kind == BotKind::Positional || goal_distance < SHOOTING_RANGE {
            a[2] = p.max_power;
            a[3] = goal_dir;
            return;
        }
        // Passing: the most advanced teammate ahead of the ball with a free lane.
        let hl = bot.field.half_length();
        let mut best: Option<(f32, usize)> = None;
        for (j, mate) in bot.seen.iter().enumerate() {
            let d = mate.pos.distance(me.pos);
            if j == i || mate.pos.x < me.pos.x + 4.0 || !(6.0..=PASS_RANGE).contains(&d) {
                continue;
            }
            let bearing = me.bearing(mate.pos);
            if !lane_is_free(o, bearing, d) {
                continue;
            }
            let gain = mate.pos.x - me.pos.x;
            if best.is_none_or(|(g, _)| gain > g) {
                best = Some((gain, j));
            }
        }
        if let Some((_, j)) = best {
            let mate = bot.seen[j].pos;
            // Lead the pass a little towards the opponent goal.
            let aim = mate + (Vec2::new(hl, 0.0) - mate).normalize_or_zero() * 2.0;
            a[2] = power_for(aim.distance(me.pos) * 1.05);
            a[3] = me.bearing(aim);
        } else {
            a[2] = power_for(DRIBBLE_DISTANCE);
            a[3] = goal_dir;
        }
    }
}

/// No opponent seen nearer than the teammate in the sector the pass goes through.
fn lane_is_free(o: &[f32], bearing: f32, distance: f32) -> bool {
    let sector = if (-45.0..-15.0).contains(&bearing) {
        index::OPPONENT_SECTOR_1
    } else if (-15.0..=15.0).contains(&bearing) {
        index::OPPONENT_SECTOR_2
    } else if bearing > 15.0 && bearing <= 45.0 {
        index::OPPONENT_SECTOR_3
    } else {
        // Outside the view: pass only short.
        return distance < 15.0;
    };
    o[sector] > distance
}

/// Walks to `target`, then faces the ball.
fn go_to(me: &Seen, target: Vec2, ball: Vec2, a: &mut [f32]) {
    let d = me.pos.distance(target);
    if d < 1.5 {
        a[0] = 0.0;
        a[1] = me.bearing(ball);
        return;
    }
    let rel = me.bearing(target);
    a[1] = rel;
    a[0] = if rel.abs() < 25.0 {
        (d * 40.0).min(100.0)
    } else {
        10.0
    };
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::Match;
    use crate::policy::play;
    use crate::MatchConfig;

    #[test]
    fn names_round_trip_and_unknown_names_list_the_bots() {
        for k in BotKind::ALL {
            assert_eq!(BotKind::from_name(k.name()), Ok(k));
        }
        let e = BotKind::from_name("chaser").unwrap_err();
        assert!(e
            .to_string()
            .contains("still, random, chase, positional, passing"));
    }

    #[test]
    fn chase_turns_to_the_ball_and_aims_at_the_goal() {
        let mut o = [0.0f32; OBS_SIZE];
        o[index::BALL_DIRECTION] = 30.0;
        o[index::OPPONENT_GOAL_DIRECTION] = -170.0;
        let mut a = [0.0f32; ACTION_SIZE];
        chase(&o, &mut a);
        // -170 - 30 = -200 wraps to 160; facing within 45 deg: full dash.
        assert_eq!(a, [100.0, 30.0, 100.0, 160.0]);
        o[index::BALL_DIRECTION] = -90.0;
        chase(&o, &mut a);
        assert_eq!(a, [20.0, -90.0, 100.0, -80.0]);
    }

    #[test]
    fn localization_recovers_positions_and_headings() {
        // Observations of a real match state, jittered, some time into a game.
        let config = MatchConfig {
            start_jitter: 2.0,
            noise: true,
            ..Default::default()
        };
        let mut game = Match::new(config.clone(), 11).unwrap();
        let mut chase_home = Bot::new(BotKind::Chase, &config);
        let mut random_away = Bot::new(BotKind::Random, &config);
        random_away.reset(3);
        let n = config.players_per_team;
        let mut actions = vec![0.0; 2 * n * ACTION_SIZE];
        for _ in 0..40 {
            let obs = game.observations().to_vec();
            let (h, w) = actions.split_at_mut(n * ACTION_SIZE);
            chase_home.act(&obs[..n * OBS_SIZE], h).unwrap();
            random_away.act(&obs[n * OBS_SIZE..], w).unwrap();
            game.step(&actions).unwrap();
        }
        let obs = game.observations();
        let state = game.state();
        for team in [0usize, 1] {
            let mut seen = Vec::new();
            let rows = &obs[team * n * OBS_SIZE..(team + 1) * n * OBS_SIZE];
            assert!(localize(
                rows,
                &config.field,
                config.max_distance,
                &mut seen
            ));
            // The away team's frame is the world turned by 180 degrees.
            let flip = if team == 0 { 1.0 } else { -1.0 };
            for (k, s) in seen.iter().enumerate() {
                let body = &state.players[team * n + k];
                // Near y = 0 both signs fit the inputs almost equally: the error
                // is then at most the distance to the mirrored position, 2|y|.
                let slack = 0.05
                    + if body.pos.y.abs() < 1.0 {
                        2.0 * body.pos.y.abs()
                    } else {
                        0.0
                    };
                assert!(
                    s.pos.distance(body.pos * flip) < slack,
                    "team {team} player {k}: {:?} vs {:?}",
                    s.pos,
                    body.pos * flip
                );
                let heading = if team == 0 {
                    body.dir
                } else {
                    body.dir + 180.0
                };
                assert!(wrap_degrees(s.heading - heading).abs() < 0.1 + slack * 2.0);
                assert!(s.ball.distance(state.ball.pos * flip) < 0.05 + slack);
            }
        }
    }

    fn record(home: BotKind, away: BotKind, seeds: u64) -> (u32, u32, u32, u32) {
        let config = MatchConfig {
            noise: true,
            start_jitter: 1.0,
            ..Default::default()
        };
        let mut game = Match::new(config.clone(), 0).unwrap();
        let (mut wins, mut losses, mut goals_for, mut goals_against) = (0, 0, 0, 0);
        for seed in 0..seeds {
            let mut h = Bot::new(home, &config);
            let mut a = Bot::new(away, &config);
            let r = play(&mut game, &mut h, &mut a, seed).unwrap();
            goals_for += r.score[0];
            goals_against += r.score[1];
            match r.winner() {
                Some(0) => wins += 1,
                Some(_) => losses += 1,
                None => {}
            }
        }
        (wins, losses, goals_for, goals_against)
    }

    #[test]
    fn the_ladder_is_ordered_against_still() {
        // Every moving bot beats a team that stands still; the scripted
        // teams that play football score.
        for bot in [BotKind::Chase, BotKind::Positional, BotKind::Passing] {
            let (w, _, gf, ga) = record(bot, BotKind::Still, 4);
            assert_eq!(w, 4, "{bot} against still");
            assert!(gf >= 4 && ga == 0, "{bot}: {gf}:{ga}");
        }
    }

    #[test]
    fn a_bot_rejects_a_wrong_shape() {
        let mut bot = Bot::new(BotKind::Chase, &MatchConfig::default());
        let e = bot.act(&[0.0; 14], &mut [0.0; 4]).unwrap_err();
        assert!(e.0.contains("players x 13"), "{e}");
    }
}
