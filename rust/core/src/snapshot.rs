//! The running state of a match, a batch or a bot as plain data.
//!
//! A snapshot holds everything that carries over from one cycle to the next
//! (positions, score, the fitness counts, the random stream's position), so a
//! match rebuilt from one plays on bit for bit: this is how the Python envs are
//! pickled and deep-copied mid-game.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::config::MatchConfig;
use crate::fitness::FitnessTracker;
use crate::state::{EarlyEnd, Event, GameResult, MatchState};

/// Where a ChaCha8 stream stands: its key, stream number and word position.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RngState {
    pub seed: [u8; 32],
    pub stream: u64,
    pub word_pos: u128,
}

impl RngState {
    pub fn of(rng: &ChaCha8Rng) -> Self {
        Self {
            seed: rng.get_seed(),
            stream: rng.get_stream(),
            word_pos: rng.get_word_pos(),
        }
    }

    /// The stream, at the same position: it draws what the original would draw next.
    pub fn to_rng(&self) -> ChaCha8Rng {
        use rand::SeedableRng;
        let mut rng = ChaCha8Rng::from_seed(self.seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(self.word_pos);
        rng
    }
}

/// One match mid-game (its config is kept beside it: [`BatchSnapshot`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MatchSnapshot {
    pub state: MatchState,
    /// The seed of the current game.
    pub seed: u64,
    pub rng: RngState,
    pub tracker: FitnessTracker,
    /// Rewards and events of the last step (what `rewards()` and `events()` return).
    pub rewards: Vec<f32>,
    pub events: Vec<Event>,
    /// Why the game ended before the whistle, if it did (absent when it did not).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub early_end: Option<EarlyEnd>,
}

/// A whole batch: the config, every match, and the last finished game of each
/// (kept across autoresets).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BatchSnapshot {
    pub config: MatchConfig,
    pub matches: Vec<MatchSnapshot>,
    pub finished: Vec<Option<GameResult>>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bots::{Bot, BotKind};
    use crate::game::Match;
    use crate::policy::TeamPolicy;
    use crate::units::ACTION_SIZE;
    use crate::MatchBatch;

    fn noisy() -> MatchConfig {
        MatchConfig {
            noise: true,
            start_jitter: 1.0,
            max_cycles: 60,
            ..MatchConfig::default()
        }
    }

    /// Actions that differ per player and cycle, so that kicks and noise happen.
    fn actions(players: usize, cycle: u32) -> Vec<f32> {
        (0..players * ACTION_SIZE)
            .map(|i| ((i as f32 * 7.3 + cycle as f32 * 1.9).sin()) * 90.0 + 10.0)
            .collect()
    }

    #[test]
    fn a_match_rebuilt_from_its_json_snapshot_plays_on_bit_for_bit() {
        let config = noisy();
        let players = config.num_players();
        let mut original = Match::new(config.clone(), 11).unwrap();
        for cycle in 0..25 {
            original.step(&actions(players, cycle)).unwrap();
        }
        let json = serde_json::to_string(&original.snapshot()).unwrap();
        let mut copy = Match::from_snapshot(config, serde_json::from_str(&json).unwrap()).unwrap();
        assert_eq!(copy.observations(), original.observations());
        for cycle in 25..60 {
            let a = actions(players, cycle);
            original.step(&a).unwrap();
            copy.step(&a).unwrap();
            assert_eq!(
                copy.observations(),
                original.observations(),
                "cycle {cycle}"
            );
            assert_eq!(copy.rewards(), original.rewards());
        }
        assert_eq!(copy.result(), original.result());
        assert_eq!(copy.state(), original.state());
        // Noise draws from the stream after the copy: a copy whose stream starts over
        // from the seed plays a different game, so the stream's position matters.
        let mut stale = Match::new(noisy(), 11).unwrap();
        for cycle in 0..25 {
            stale.step(&actions(players, cycle)).unwrap();
        }
        let mut s = stale.snapshot();
        s.rng = RngState::of(&<ChaCha8Rng as rand::SeedableRng>::seed_from_u64(11));
        let mut stale = Match::from_snapshot(noisy(), s).unwrap();
        for cycle in 25..60 {
            stale.step(&actions(players, cycle)).unwrap();
        }
        assert_ne!(stale.state(), original.state());
    }

    #[test]
    fn a_batch_snapshot_keeps_every_match_and_the_last_results() {
        let config = noisy();
        let players = config.num_players();
        let mut batch = MatchBatch::new(config.clone(), &[1, 2, 3]).unwrap();
        let mut buffers = (vec![0.0; 3 * players * 13], vec![0.0; 3 * players]);
        let (mut term, mut reset) = (vec![false; 3], vec![false; 3]);
        let mut finals = vec![0.0; 3 * players * 13];
        let mut step = |b: &mut MatchBatch, cycle: u32| {
            let a: Vec<f32> = (0..3).flat_map(|_| actions(players, cycle)).collect();
            let out = crate::AutoresetBuffers {
                observations: &mut buffers.0,
                rewards: &mut buffers.1,
                terminated: &mut term,
                reset: &mut reset,
                final_observations: &mut finals,
            };
            b.step_autoreset_into(&a, crate::Autoreset::NextStep, out)
                .unwrap();
            buffers.0.clone()
        };
        for cycle in 0..70 {
            step(&mut batch, cycle);
        }
        let json = serde_json::to_string(&batch.snapshot()).unwrap();
        let mut copy = MatchBatch::from_snapshot(serde_json::from_str(&json).unwrap()).unwrap();
        assert_eq!(copy.last_result(0), batch.last_result(0));
        assert!(
            copy.last_result(0).is_some(),
            "a game finished before the copy"
        );
        for cycle in 70..100 {
            assert_eq!(
                step(&mut copy, cycle),
                step(&mut batch, cycle),
                "cycle {cycle}"
            );
        }
        assert_eq!(copy.snapshot(), batch.snapshot());
    }

    #[test]
    fn a_random_bot_copy_draws_what_the_original_draws() {
        let config = MatchConfig::default();
        let mut bot = Bot::new(BotKind::Random, &config);
        bot.reset(5);
        let obs = vec![1.0; 11 * 13];
        let mut a = vec![0.0; 11 * 4];
        bot.act(&obs, &mut a).unwrap();
        let mut copy = Bot::new(BotKind::Random, &config);
        copy.set_rng_state(&bot.rng_state());
        let mut b = vec![0.0; 11 * 4];
        bot.act(&obs, &mut a).unwrap();
        copy.act(&obs, &mut b).unwrap();
        assert_eq!(a, b);
    }

    #[test]
    fn a_snapshot_that_does_not_fit_its_config_is_rejected_by_field() {
        let config = MatchConfig::default();
        let m = Match::new(config.clone(), 0).unwrap();
        let mut s = m.snapshot();
        s.state.players.pop();
        let e = Match::from_snapshot(config.clone(), s).unwrap_err();
        assert!(e.to_string().contains("snapshot.state.players"), "{e}");
        let mut s = m.snapshot();
        s.state.cycle = config.max_cycles + 1;
        let e = Match::from_snapshot(config.clone(), s).unwrap_err();
        assert!(e.to_string().contains("max_cycles"), "{e}");
        let mut s = m.snapshot();
        s.state.ball.pos.x = f32::NAN;
        let e = Match::from_snapshot(config.clone(), s).unwrap_err();
        assert!(e.to_string().contains("finite"), "{e}");
        let mut s = m.snapshot();
        s.rewards.push(0.0);
        let e = Match::from_snapshot(config, s).unwrap_err();
        assert!(e.to_string().contains("snapshot.rewards"), "{e}");
    }
}
