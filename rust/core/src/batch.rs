//! Many matches stepped together, in parallel, into contiguous f32 buffers.
//!
//! Each match is independent and deterministic, so the result does not depend
//! on how rayon splits the work: any thread count gives the same bits.

use rayon::prelude::*;

use thiserror::Error;

use crate::config::{ConfigError, MatchConfig};
use crate::game::{Event, GameResult, Match, StepError};
use crate::physics::Body;
use crate::snapshot::BatchSnapshot;
use crate::units::{ACTION_SIZE, OBS_SIZE};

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

/// Why a batch could not be made.
#[derive(Clone, Debug, Error, PartialEq)]
pub enum BatchError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The memory for the batch could not be had: nothing was allocated for it.
    #[error(
        "not enough memory for {matches} matches of {players} players: they need about \
         {mib} MiB ({per_match} bytes each); use fewer matches"
    )]
    OutOfMemory {
        matches: usize,
        players: usize,
        per_match: usize,
        mib: usize,
    },
}

/// Allocator bookkeeping per heap block, a generous guess (glibc uses 16 bytes).
const BLOCK_OVERHEAD: usize = 32;

/// Bytes one match of `config` takes in a batch, with what its scratch vectors
/// grow to while it plays (kickers and events of a cycle, the last kicks):
/// the up-front bound [`MatchBatch::new`] checks before allocating anything.
pub fn bytes_per_match(config: &MatchConfig) -> usize {
    let n = config.num_players();
    let grid = (config.fitness.coverage_grid as usize).pow(2);
    // The scratch vectors grow by doubling to a power of two; twice that covers
    // what a whole game leaves them holding (measured in tests/memory_limits.rs).
    let slots = 2 * (n + 1).next_power_of_two();
    let scratch = slots
        * (std::mem::size_of::<usize>() // kickers
            + std::mem::size_of::<Event>() // events of a cycle
            + std::mem::size_of::<(usize, bool)>()); // last kicks
    let heap = n * std::mem::size_of::<Body>()
        + grid * std::mem::size_of::<glam::Vec2>()
        + n * OBS_SIZE * 4 * 2 // the match's observations and the batch's copy
        + n * 4 * 2 // rewards, likewise
        + scratch;
    std::mem::size_of::<Match>()
        + std::mem::size_of::<Option<GameResult>>()
        + 1 // over
        + heap
        + 8 * BLOCK_OVERHEAD
}

/// A rejected match's error, with its index when the batch has more than one
/// (one env, one match: the agent's name says it all).
fn in_batch(matches: usize, index: usize, e: StepError) -> StepError {
    if matches == 1 {
        e
    } else {
        StepError::InBatch {
            index,
            source: Box::new(e),
        }
    }
}

/// A zeroed vector of `len`, or None when the memory cannot be had.
fn try_filled<T: Clone>(len: usize, value: T) -> Option<Vec<T>> {
    let mut v = Vec::new();
    v.try_reserve_exact(len).ok()?;
    v.resize(len, value);
    Some(v)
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
    /// One match per seed, each reset with its seed. Fails with
    /// [`BatchError::OutOfMemory`], having allocated nothing that stays, when the
    /// memory for the batch ([`bytes_per_match`] each) cannot be had: a process
    /// under a memory limit gets an error, not an abort.
    pub fn new(config: MatchConfig, seeds: &[u64]) -> Result<Self, BatchError> {
        if seeds.is_empty() {
            return Err(ConfigError::new("num_envs", "0".into(), "at least one match").into());
        }
        config.validate()?;
        let n = seeds.len();
        let players = config.num_players();
        let per_match = bytes_per_match(&config);
        let out_of_memory = || BatchError::OutOfMemory {
            matches: n,
            players,
            per_match,
            mib: per_match.saturating_mul(n) >> 20,
        };
        // The up-front bound: the whole batch must fit now. The probe only
        // reserves address space (nothing is touched) and is given back at once;
        // the many small blocks of the matches are then taken from what it proved free.
        let total = per_match.checked_mul(n).ok_or_else(out_of_memory)?;
        let mut probe: Vec<u8> = Vec::new();
        probe
            .try_reserve_exact(total)
            .map_err(|_| out_of_memory())?;
        drop(probe);
        let mut matches = Vec::new();
        matches.try_reserve_exact(n).map_err(|_| out_of_memory())?;
        let observations = try_filled(n * players * OBS_SIZE, 0.0f32).ok_or_else(out_of_memory)?;
        let rewards = try_filled(n * players, 0.0f32).ok_or_else(out_of_memory)?;
        let over = try_filled(n, false).ok_or_else(out_of_memory)?;
        let finished = try_filled(n, None).ok_or_else(out_of_memory)?;
        let first = Match::new(config, seeds[0])?;
        for &seed in &seeds[1..] {
            let mut m = first.clone();
            m.reset(seed);
            matches.push(m);
        }
        matches.insert(0, first);
        let mut batch = Self {
            matches,
            observations,
            rewards,
            over,
            finished,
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
            m.validate_actions(a).map_err(|e| in_batch(n, index, e))?;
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
                m.validate_actions(a).map_err(|e| in_batch(n, index, e))?;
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

    /// The whole batch as plain data (see [`crate::snapshot`]).
    pub fn snapshot(&self) -> BatchSnapshot {
        BatchSnapshot {
            config: self.config().clone(),
            matches: self.matches.iter().map(Match::snapshot).collect(),
            finished: self.finished.clone(),
        }
    }

    /// The batch a [`snapshot`](Self::snapshot) was taken of; it plays on exactly as
    /// the original would. A snapshot that does not fit its config is rejected.
    pub fn from_snapshot(snapshot: BatchSnapshot) -> Result<Self, BatchError> {
        let n = snapshot.matches.len();
        if snapshot.finished.len() != n {
            return Err(ConfigError::new(
                "snapshot.finished",
                snapshot.finished.len().to_string(),
                &format!("{n} entries, one per match"),
            )
            .into());
        }
        let seeds: Vec<u64> = snapshot.matches.iter().map(|m| m.seed).collect();
        let mut batch = Self::new(snapshot.config.clone(), &seeds)?;
        for (slot, m) in batch.matches.iter_mut().zip(snapshot.matches) {
            *slot = Match::from_snapshot(snapshot.config.clone(), m)?;
        }
        batch.finished = snapshot.finished;
        batch.gather();
        Ok(batch)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_a_batch_of_several_matches_names_the_match_of_a_bad_action() {
        let config = MatchConfig::default();
        let per = config.num_players() * ACTION_SIZE;
        for (matches, prefix) in [(1usize, false), (2, true)] {
            let mut batch = MatchBatch::new(config.clone(), &vec![0; matches]).unwrap();
            let mut actions = vec![0.0; per * matches];
            actions[per * (matches - 1) + 4 * 3] = f32::NAN;
            let e = batch.step(&actions).unwrap_err().to_string();
            assert!(e.contains("agent home_3 index 0 (dash) is NaN"), "{e}");
            assert_eq!(e.contains("of the batch"), prefix, "{e}");
        }
    }

    #[test]
    fn the_bound_per_match_covers_what_a_match_holds() {
        // Counted by hand for 11 a side and the 8 x 8 grid: 22 bodies of 20 bytes,
        // 64 checkpoints of 8, observations 22 x 13 x 4 twice, rewards 22 x 4 twice,
        // and 2 x 32 slots of kickers (8 bytes), events (16) and last kicks (16).
        let c = MatchConfig::default();
        let heap = 22 * 20 + 64 * 8 + 2 * 22 * 13 * 4 + 2 * 22 * 4 + 64 * (8 + 16 + 16);
        let fixed = std::mem::size_of::<Match>() + std::mem::size_of::<Option<GameResult>>();
        assert_eq!(std::mem::size_of::<Event>(), 16);
        assert_eq!(bytes_per_match(&c), fixed + 1 + heap + 8 * BLOCK_OVERHEAD);
        // A batch of a million default matches needs gigabytes: the bound says so.
        assert!(bytes_per_match(&c) * 1_000_000 > 3 << 30);
    }

    #[test]
    fn config_errors_and_empty_batches_keep_their_option() {
        let c = MatchConfig {
            start_jitter: 3e38,
            ..MatchConfig::default()
        };
        match MatchBatch::new(c, &[1, 2]) {
            Err(BatchError::Config(e)) => assert_eq!(e.option, "start_jitter"),
            other => panic!("{other:?}"),
        }
        match MatchBatch::new(MatchConfig::default(), &[]) {
            Err(BatchError::Config(e)) => assert_eq!(e.option, "num_envs"),
            other => panic!("{other:?}"),
        }
        // (Running out of memory is tested under a real limit: tests/memory_limits.rs.)
    }
}
