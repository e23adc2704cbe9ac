//! A match as plain data: its physical state, the events of a cycle and the
//! result of a game. `game` plays on these and `snapshot` stores them; neither
//! needs the other's types to say what a match is.

use serde::{Deserialize, Serialize};

use crate::fitness::GuidelineCounts;
use crate::physics::{Ball, Body};

/// Team index: 0 = home (attacks +x), 1 = away (attacks -x).
pub const HOME: usize = 0;
pub const AWAY: usize = 1;

/// What happened in a cycle, for replays and logs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Event {
    Kick { cycle: u32, player: usize },
    Goal { cycle: u32, team: usize },
    Out { cycle: u32 },
}

/// The whole physical state of a match: plain data, enough to draw or replay a cycle.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MatchState {
    /// Home players first, then away.
    pub players: Vec<Body>,
    pub ball: Ball,
    /// Cycles played so far.
    pub cycle: u32,
    /// Goals of home and away.
    pub score: [u32; 2],
}

/// The result of a game (or of the game so far).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GameResult {
    pub score: [u32; 2],
    pub fitness: [f64; 2],
    pub counts: [GuidelineCounts; 2],
    pub cycles: u32,
}

impl GameResult {
    /// 0 home won, 1 away won, None a draw: the higher fitness wins (SPEC 4).
    pub fn winner(&self) -> Option<usize> {
        if self.fitness[0] > self.fitness[1] {
            Some(HOME)
        } else if self.fitness[1] > self.fitness[0] {
            Some(AWAY)
        } else {
            None
        }
    }
}

/// Why a game ended before the whistle (a scenario's `episode` rules).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EarlyEnd {
    /// A goal, of either team (`episode.end_on_goal`).
    Goal,
    /// The ball went out (`episode.end_on_out`).
    Out,
    /// The learner's opponent kicked the ball (`episode.end_on_lost`).
    Lost,
}

impl EarlyEnd {
    pub fn name(self) -> &'static str {
        match self {
            EarlyEnd::Goal => "goal",
            EarlyEnd::Out => "out",
            EarlyEnd::Lost => "lost",
        }
    }
}
