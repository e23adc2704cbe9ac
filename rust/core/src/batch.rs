//! Many matches stepped together, in parallel, into contiguous f32 buffers.
//!
//! Each match is independent and deterministic, so the result does not depend
//! on how rayon splits the work: any thread count gives the same bits.

use rayon::prelude::*;

use crate::config::{ConfigError, MatchConfig};
use crate::game::{Match, StepError, ACTION_SIZE};
use crate::sensors::OBS_SIZE;

/// Matches per rayon task: one step of one match is only microseconds.
const MIN_MATCHES_PER_TASK: usize = 4;

/// A batch of matches of one config. Buffers are (matches, players, ...) row-major.
#[derive(Clone, Debug)]
pub struct MatchBatch {
    matches: Vec<Match>,
    observations: Vec<f32>,
    rewards: Vec<f32>,
    over: Vec<bool>,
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
        for (name, got, expected) in [
            ("observations", observations.len(), n * players * OBS_SIZE),
            ("rewards", rewards.len(), n * players),
            ("over", over.len(), n),
        ] {
            if got != expected {
                return Err(StepError::WrongBuffer {
                    name,
                    got,
                    expected,
                });
            }
        }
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
