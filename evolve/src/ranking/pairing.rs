//! What the rankings played in rounds share: a round's pairing, the points a
//! game is worth and the Swiss schedule's size (every round ranking plays the
//! Swiss game count). It sits below both `method` (the interface) and the
//! rankings themselves, so neither has to use the other for it.

use serde::{Deserialize, Serialize};

/// Points for a win, a draw and a loss (a bye counts as a win).
pub const WIN: u32 = 2;
pub const DRAW: u32 = 1;
pub const LOSS: u32 = 0;

/// Rounds for n players: ceil(log2 n) (0 for n < 2).
pub fn rounds(n: usize) -> usize {
    if n < 2 {
        0
    } else {
        (usize::BITS - (n - 1).leading_zeros()) as usize
    }
}

/// Games a Swiss ranking of n plays: ceil(log2 n) x floor(n/2).
pub fn games(n: usize) -> usize {
    rounds(n) * (n / 2)
}

/// One round's pairing: games (first, second) and the player with the bye.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Pairing {
    pub games: Vec<(usize, usize)>,
    pub bye: Option<usize>,
}
