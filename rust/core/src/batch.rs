//! Many matches stepped together, in parallel, into contiguous f32 buffers.
//!
//! Each match is independent and deterministic, so the result does not depend
//! on how rayon splits the work: any thread count gives the same bits.

use rayon::prelude::*;

use crate::config::{ConfigError, MatchConfig};
use crate::game::{GameResult, Match, StepError};
use crate::units::ACTION_SIZE;
use crate::units::OBS_SIZE;

/// Matches per rayon task: one step of one match is only microseconds.
const MIN_MATCHES_PER_TASK: usize = 4;

/// What a batch does with a match that reached its final whistle (Gymnasium 1.x `AutoresetMode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Autoreset {
    /// The step after the final whistle resets the match instead of stepping it
    /// (its actions are ignored; it returns the first observation, reward 0).
    NextStep,
    /// The final step resets the match at once: it returns the first observation
    /// of the next game, and the last one goes to the `final_observations` buffer.
    SameStep,
}

/// The seed of a match's next game under autoreset: a SplitMix64 step of the
/// last seed, so every match runs its own reproducible sequence of games.
pub fn next_seed(seed: u64) -> u64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Checks each output buffer's length: (name, got, expected).
fn check_buffers(buffers: &[(&'static str, usize, usize)]) -> Result<(), StepError> {
    match buffers.iter().find(|(_, got, expected)| got != expected) {
        Some(&(name, got, expected)) => Err(StepError::WrongBuffer {
            name,
            got,
            expected,
        }),
        None => Ok(()),
    }
}

/// Caller-owned output buffers of an autoreset step (see [`MatchBatch::step_autoreset_into`]).
pub struct AutoresetBuffers<'a> {
    /// matches x players x 13.
    pub observations: &'a mut [f32],
    /// matches x players.
    pub rewards: &'a mut [f32],
    /// matches: the game ended in this step.
    pub terminated: &'a mut [bool],
    /// matches: the match was reset in this step.
    pub reset: &'a mut [bool],
    /// matches x players x 13, written only for matches that ended (SameStep mode).
    pub final_observations: &'a mut [f32],
}

/// A batch of matches of one config. Buffers are (matches, players, ...) row-major.
#[derive(Clone, Debug)]
pub struct MatchBatch {
    matches: Vec<Match>,
    observations: Vec<f32>,
    rewards: Vec<f32>,
    over: Vec<bool>,
    /// Result of each match's most recently finished game (kept across autoresets).
    finished: Vec<Option<GameResult>>,
}

impl MatchBatch {
    /// One match per seed, each reset with its seed.
    pub fn new(config: MatchConfig, seeds: &[u64]) -> Result<Self, ConfigError> {
        if seeds.is_empty() {
            return Err(ConfigError::new(
                "num_envs",
                "0".into(),
                "at least one match",
            ));
        }
        let first = Match::new(config, seeds[0])?;
        let mut matches = Vec::with_capacity(seeds.len());
        for &seed in &seeds[1..] {
            let mut m = first.clone();
            m.reset(seed);
            matches.push(m);
        }
        matches.insert(0, first);
        let players = matches[0].config().num_players();
        let n = matches.len();
        let mut batch = Self {
            matches,
            observations: vec![0.0; n * players * OBS_SIZE],
            rewards: vec![0.0; n * players],
            over: vec![false; n],
            finished: vec![None; n],
        };
        batch.gather();
        Ok(batch)
    }

    pub fn len(&self) -> usize {
        self.matches.len()
    }

    pub fn is_empty(&self) -> bool {
        self.matches.is_empty()
    }

    pub fn config(&self) -> &MatchConfig {
        self.matches[0].config()
    }

    pub fn matches(&self) -> &[Match] {
        &self.matches
    }

    /// Players per match (both teams).
    pub fn players(&self) -> usize {
        self.config().num_players()
    }

    /// Resets every match; `seeds` has one seed per match.
    pub fn reset(&mut self, seeds: &[u64]) -> Result<(), ConfigError> {
        if seeds.len() != self.len() {
            return Err(ConfigError::new(
                "seeds",
                seeds.len().to_string(),
                &format!("{} seeds, one per match", self.len()),
            ));
        }
        self.matches
            .par_iter_mut()
            .with_min_len(MIN_MATCHES_PER_TASK)
            .zip(seeds)
            .for_each(|(m, &s)| m.reset(s));
        self.gather();
        Ok(())
    }

    /// Resets one match.
    pub fn reset_one(&mut self, index: usize, seed: u64) -> Result<(), ConfigError> {
        let len = self.len();
        let m = self.matches.get_mut(index).ok_or_else(|| {
            ConfigError::new(
                "index",
                index.to_string(),
                &format!("a match index below {len}"),
            )
        })?;
        m.reset(seed);
        self.gather_one(index);
        Ok(())
    }

    /// Steps every match one cycle. `actions` holds matches x players x 4 values.
    /// Every match's actions are checked first: one bad value rejects the whole
    /// batch step and no match moves.
    pub fn step(&mut self, actions: &[f32]) -> Result<(), StepError> {
        let mut observations = std::mem::take(&mut self.observations);
        let mut rewards = std::mem::take(&mut self.rewards);
        let mut over = std::mem::take(&mut self.over);
        let result = self.step_into(actions, &mut observations, &mut rewards, &mut over);
        self.observations = observations;
        self.rewards = rewards;
        self.over = over;
        result
    }

    /// Like [`MatchBatch::step`], but writes observations (matches x players x 13),
    /// rewards (matches x players) and the final-whistle flags (matches) straight
    /// into the caller's buffers, e.g. numpy arrays, with no copy in between.
    /// The batch's own buffers are not updated.
    pub fn step_into(
        &mut self,
        actions: &[f32],
        observations: &mut [f32],
        rewards: &mut [f32],
        over: &mut [bool],
    ) -> Result<(), StepError> {
        let players = self.players();
        let per = players * ACTION_SIZE;
        let n = self.len();
        if actions.len() != per * n {
            return Err(StepError::WrongLength {
                expected: per * n,
                got: actions.len(),
                players: players * n,
            });
        }
        check_buffers(&[
            ("observations", observations.len(), n * players * OBS_SIZE),
            ("rewards", rewards.len(), n * players),
            ("over", over.len(), n),
        ])?;
        for (index, (m, a)) in self
            .matches
            .iter()
            .zip(actions.chunks_exact(per))
            .enumerate()
        {
            m.validate_actions(a).map_err(|e| StepError::InBatch {
                index,
                source: Box::new(e),
            })?;
        }
        self.matches
            .par_iter_mut()
            .with_min_len(MIN_MATCHES_PER_TASK)
            .zip(actions.par_chunks_exact(per))
            .zip(observations.par_chunks_exact_mut(players * OBS_SIZE))
            .zip(rewards.par_chunks_exact_mut(players))
            .zip(over.par_iter_mut())
            .for_each(|((((m, a), obs), rew), over)| {
                m.step(a).expect("actions were validated above");
                obs.copy_from_slice(m.observations());
                rew.copy_from_slice(m.rewards());
                *over = m.is_over();
            });
        Ok(())
    }

    /// Steps every match with Gymnasium-style autoreset, writing into the caller's buffers.
    /// Matches that are over are reset with [`next_seed`] of their last seed, as `mode` says.
    /// Actions of a match being reset (NextStep) are ignored, not validated.
    pub fn step_autoreset_into(
        &mut self,
        actions: &[f32],
        mode: Autoreset,
        out: AutoresetBuffers<'_>,
    ) -> Result<(), StepError> {
        let players = self.players();
        let per = players * ACTION_SIZE;
        let n = self.len();
        let obs_len = players * OBS_SIZE;
        if actions.len() != per * n {
            return Err(StepError::WrongLength {
                expected: per * n,
                got: actions.len(),
                players: players * n,
            });
        }
        check_buffers(&[
            ("observations", out.observations.len(), n * obs_len),
            ("rewards", out.rewards.len(), n * players),
            ("terminated", out.terminated.len(), n),
            ("reset", out.reset.len(), n),
            (
                "final_observations",
                out.final_observations.len(),
                n * obs_len,
            ),
        ])?;
        for (index, (m, a)) in self
            .matches
            .iter()
            .zip(actions.chunks_exact(per))
            .enumerate()
        {
            if !m.is_over() {
                m.validate_actions(a).map_err(|e| StepError::InBatch {
                    index,
                    source: Box::new(e),
                })?;
            }
        }
        self.matches
            .par_iter_mut()
            .with_min_len(MIN_MATCHES_PER_TASK)
            .zip(actions.par_chunks_exact(per))
            .zip(out.observations.par_chunks_exact_mut(obs_len))
            .zip(out.final_observations.par_chunks_exact_mut(obs_len))
            .zip(out.rewards.par_chunks_exact_mut(players))
            .zip(out.terminated.par_iter_mut().zip(out.reset.par_iter_mut()))
            .zip(self.finished.par_iter_mut())
            .for_each(
                |((((((m, a), obs), final_obs), rew), (terminated, reset)), finished)| {
                    *terminated = false;
                    *reset = false;
                    if m.is_over() {
                        // NextStep: this call is the reset; SameStep never leaves a match over.
                        m.reset(next_seed(m.seed()));
                        *reset = true;
                        obs.copy_from_slice(m.observations());
                        rew.fill(0.0);
                        return;
                    }
                    m.step(a).expect("actions were validated above");
                    rew.copy_from_slice(m.rewards());
                    *terminated = m.is_over();
                    if *terminated {
                        *finished = Some(m.result());
                    }
                    if *terminated && mode == Autoreset::SameStep {
                        final_obs.copy_from_slice(m.observations());
                        m.reset(next_seed(m.seed()));
                        *reset = true;
                    }
                    obs.copy_from_slice(m.observations());
                },
            );
        for (i, m) in self.matches.iter().enumerate() {
            self.over[i] = m.is_over();
        }
        Ok(())
    }

    /// The result of match `index`'s most recently finished game under autoreset.
    pub fn last_result(&self, index: usize) -> Option<&GameResult> {
        self.finished.get(index).and_then(Option::as_ref)
    }

    /// matches x players x 13.
    pub fn observations(&self) -> &[f32] {
        &self.observations
    }

    /// matches x players.
    pub fn rewards(&self) -> &[f32] {
        &self.rewards
    }

    /// Whether each match has reached its final whistle.
    pub fn over(&self) -> &[bool] {
        &self.over
    }

    fn gather(&mut self) {
        for i in 0..self.len() {
            self.gather_one(i);
        }
    }

    fn gather_one(&mut self, i: usize) {
        let players = self.players();
        let m = &self.matches[i];
        self.observations[i * players * OBS_SIZE..(i + 1) * players * OBS_SIZE]
            .copy_from_slice(m.observations());
        self.rewards[i * players..(i + 1) * players].copy_from_slice(m.rewards());
        self.over[i] = m.is_over();
    }
}
