//! The paper's controller (SPEC 5): a fully connected, time-discrete recurrent
//! network of N = 13 inputs + H hidden + 4 outputs.
//!
//! Every non-input neuron j has a weight from every neuron i (itself and the
//! inputs included) and a bias: (H+4)(N+1) genes. Each cycle the inputs are set
//! to the observation and two synchronous steps run,
//! `o_j(k+1) = F(b_j + sum_i w_ij o_i(k))` with F = clamp to [-180, 180];
//! the 4 outputs are the raw action (dash, turn, kick power, kick direction).
//! One network plays a whole team, with one state per player.
//!
//! Gene layout (shared with the genome and the GA): one row per non-input
//! neuron, hidden neurons first then outputs, each row holding the N incoming
//! weights in neuron order (inputs, hidden, outputs) followed by the bias.

use serde::{Deserialize, Serialize};
use sos_soccer::{ACTION_SIZE, OBS_SIZE};
use thiserror::Error;

/// Largest hidden layer allowed.
pub const MAX_HIDDEN: usize = 64;
/// The paper's default hidden layer (it tried 4, 6 and 8).
pub const DEFAULT_HIDDEN: usize = 6;
/// The activation bound: F clamps every neuron to [-LIMIT, LIMIT].
pub const LIMIT: f32 = 180.0;
/// Network steps per simulator cycle (the second one lets the hidden neurons reach the outputs).
pub const STEPS_PER_CYCLE: usize = 2;

/// A shape that the controller cannot run.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum ShapeError {
    #[error("hidden = {0}: expected an integer in 0..={MAX_HIDDEN}")]
    Hidden(usize),
    #[error("inputs = {0}: the soccer controller needs {OBS_SIZE} inputs (SPEC 2)")]
    Inputs(usize),
    #[error("outputs = {0}: the soccer controller needs {ACTION_SIZE} outputs (SPEC 3)")]
    Outputs(usize),
    #[error("players = {0}: expected 1..=30 players per team")]
    Players(usize),
    #[error("{got} genes for a network of {expected} genes")]
    Genes { expected: usize, got: usize },
}

/// The size of a network. Inputs and outputs are fixed by the soccer game.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shape {
    pub inputs: usize,
    pub hidden: usize,
    pub outputs: usize,
}

impl Shape {
    /// The soccer shape: 13 inputs, `hidden` hidden neurons, 4 outputs.
    pub fn new(hidden: usize) -> Result<Self, ShapeError> {
        let shape = Self {
            inputs: OBS_SIZE,
            hidden,
            outputs: ACTION_SIZE,
        };
        shape.validate()?;
        Ok(shape)
    }

    pub fn validate(&self) -> Result<(), ShapeError> {
        if self.inputs != OBS_SIZE {
            return Err(ShapeError::Inputs(self.inputs));
        }
        if self.outputs != ACTION_SIZE {
            return Err(ShapeError::Outputs(self.outputs));
        }
        if self.hidden > MAX_HIDDEN {
            return Err(ShapeError::Hidden(self.hidden));
        }
        Ok(())
    }

    /// N: all neurons, inputs included.
    pub fn neurons(&self) -> usize {
        self.inputs + self.hidden + self.outputs
    }

    /// Non-input neurons: the rows of the gene matrix.
    pub fn rows(&self) -> usize {
        self.hidden + self.outputs
    }

    /// Genes per row: N weights and a bias.
    pub fn row_len(&self) -> usize {
        self.neurons() + 1
    }

    /// (H+4)(N+1).
    pub fn genes(&self) -> usize {
        self.rows() * self.row_len()
    }
}

impl std::fmt::Display for Shape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} inputs, {} hidden, {} outputs ({} genes)",
            self.inputs,
            self.hidden,
            self.outputs,
            self.genes()
        )
    }
}

/// F: clamp to [-180, 180]. NaN (only possible from absurd weights) maps to
/// -180 so a game never sees a non-finite action.
#[inline(always)]
#[allow(clippy::manual_clamp)] // f32::clamp keeps NaN; max/min maps it to a bound
fn activation(x: f32) -> f32 {
    x.max(-LIMIT).min(LIMIT)
}

/// Players are laid out in lanes of this width so the per-neuron loops vectorize.
const LANES: usize = 8;
/// Rows (non-input neurons) computed together: 5 x 8 sums in flight keep the
/// adders busy (with SSE2 in 10 registers, AVX2 in 5), and the default
/// network's 10 rows are two whole blocks.
const ROW_BLOCK: usize = 5;

/// One network driving P players of a team, each with its own state.
///
/// The state is stored neuron-major (`state[neuron * stride + player]`), so a
/// step is, for every non-input neuron, a sum over neurons of a weight times a
/// contiguous lane of players: vectorizable and, because each player's sum is
/// taken in the same order (bias, then neurons 0..N), bit-identical to the
/// scalar formula. Nothing is allocated after construction.
#[derive(Clone, Debug)]
pub struct TeamController {
    shape: Shape,
    players: usize,
    /// Players rounded up to LANES.
    stride: usize,
    /// The weights in blocks of ROW_BLOCK rows, block-major, then neuron by
    /// neuron: `weights[block * N + i][q]` is row `block * ROW_BLOCK + q`'s
    /// weight from neuron i. Rows past the last are zero (computed, never read).
    weights: Vec<[f32; ROW_BLOCK]>,
    /// The biases, in the same blocks.
    biases: Vec<[f32; ROW_BLOCK]>,
    /// N x stride: the current outputs o(k) of every neuron for every player.
    state: Vec<f32>,
    /// (rows rounded up to ROW_BLOCK) x stride: o(k+1) of the non-input
    /// neurons while a step is computed.
    next: Vec<f32>,
}

impl TeamController {
    /// A controller for `players` players from a gene vector in the layout above.
    pub fn new(shape: Shape, genes: &[f32], players: usize) -> Result<Self, ShapeError> {
        shape.validate()?;
        if !(1..=sos_soccer::config::MAX_PLAYERS_PER_TEAM).contains(&players) {
            return Err(ShapeError::Players(players));
        }
        if genes.len() != shape.genes() {
            return Err(ShapeError::Genes {
                expected: shape.genes(),
                got: genes.len(),
            });
        }
        let n = shape.neurons();
        let rows = shape.rows();
        let stride = players.div_ceil(LANES) * LANES;
        let blocks = rows.div_ceil(ROW_BLOCK);
        let mut weights = vec![[0.0; ROW_BLOCK]; blocks * n];
        let mut biases = vec![[0.0; ROW_BLOCK]; blocks];
        for (r, row) in genes.chunks_exact(n + 1).enumerate() {
            let (block, q) = (r / ROW_BLOCK, r % ROW_BLOCK);
            for (i, &w) in row[..n].iter().enumerate() {
                weights[block * n + i][q] = w;
            }
            biases[block][q] = row[n];
        }
        Ok(Self {
            shape,
            players,
            stride,
            weights,
            biases,
            state: vec![0.0; n * stride],
            next: vec![0.0; blocks * ROW_BLOCK * stride],
        })
    }

    pub fn shape(&self) -> Shape {
        self.shape
    }

    pub fn players(&self) -> usize {
        self.players
    }

    /// Zero state, as at the start of every game.
    pub fn reset(&mut self) {
        self.state.fill(0.0);
    }

    /// The recurrent state a game carries from cycle to cycle (every neuron's
    /// output for every player, in the controller's own layout), for copies.
    pub fn state(&self) -> &[f32] {
        &self.state
    }

    /// Restores a `state()` of a controller of the same shape and team size.
    /// A wrong length or a non-finite value is refused and changes nothing.
    pub fn set_state(&mut self, state: &[f32]) -> Result<(), String> {
        if state.len() != self.state.len() {
            return Err(format!(
                "a recurrent state of {} values, expected {} (the network's neurons x players)",
                state.len(),
                self.state.len()
            ));
        }
        if let Some(i) = state.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "recurrent state value {i} is {}, not finite",
                state[i]
            ));
        }
        self.state.copy_from_slice(state);
        Ok(())
    }

    /// One cycle: `observations` holds players x 13 values (this team's rows of
    /// the match observation), `actions` receives players x 4 raw actions.
    pub fn act(&mut self, observations: &[f32], actions: &mut [f32]) {
        let p = self.players;
        let s = self.stride;
        let inputs = self.shape.inputs;
        let outputs = self.shape.outputs;
        assert_eq!(observations.len(), p * inputs, "observation rows");
        assert_eq!(actions.len(), p * outputs, "action rows");
        // Rows of the observation into the neuron-major state, a neuron's
        // column at a time (contiguous writes, no index checks in the loop).
        for (i, column) in self.state.chunks_exact_mut(s).take(inputs).enumerate() {
            for (slot, obs) in column.iter_mut().zip(observations.chunks_exact(inputs)) {
                *slot = obs[i];
            }
        }
        for _ in 0..STEPS_PER_CYCLE {
            self.step();
        }
        let first_output = inputs + self.shape.hidden;
        let output_columns = self.state[first_output * s..].chunks_exact(s);
        for (k, column) in output_columns.take(outputs).enumerate() {
            for (act, &value) in actions.chunks_exact_mut(outputs).zip(column) {
                act[k] = value;
            }
        }
    }

    /// One synchronous step of all non-input neurons for all players.
    fn step(&mut self) {
        let inputs = self.shape.inputs;
        let s = self.stride;
        let rows = self.shape.rows();
        step_all(&self.weights, &self.biases, &self.state, &mut self.next, s);
        self.state[inputs * s..].copy_from_slice(&self.next[..rows * s]);
    }

    /// The current output of every neuron of one player (inputs, hidden, outputs).
    pub fn neuron_outputs(&self, player: usize) -> Vec<f32> {
        (0..self.shape.neurons())
            .map(|i| self.state[i * self.stride + player])
            .collect()
    }
}

/// One step of every non-input neuron for every player, as one small matrix
/// product: `next[r] = F(b_r + sum_i w_ri state[i])`, a row of players at a
/// time. Each output is summed in the same order as the scalar formula (bias,
/// then neurons 0..N), so the result does not depend on the lane width or the
/// instruction set; Rust never fuses a multiply and an add, so the AVX2 build
/// of this same code gives the same bits as the SSE2 one.
fn step_all(
    weights: &[[f32; ROW_BLOCK]],
    biases: &[[f32; ROW_BLOCK]],
    state: &[f32],
    next: &mut [f32],
    stride: usize,
) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        // SAFETY: the CPU has just been checked to support AVX2.
        unsafe { step_all_avx2(weights, biases, state, next, stride) };
        return;
    }
    step_all_portable(weights, biases, state, next, stride);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn step_all_avx2(
    weights: &[[f32; ROW_BLOCK]],
    biases: &[[f32; ROW_BLOCK]],
    state: &[f32],
    next: &mut [f32],
    stride: usize,
) {
    step_all_portable(weights, biases, state, next, stride);
}

/// The step itself: for each block of ROW_BLOCK rows and each lane of
/// players, ROW_BLOCK x LANES sums run side by side in registers, so no add
/// waits for the one before it.
#[inline(always)]
fn step_all_portable(
    weights: &[[f32; ROW_BLOCK]],
    biases: &[[f32; ROW_BLOCK]],
    state: &[f32],
    next: &mut [f32],
    stride: usize,
) {
    let n = state.len() / stride;
    let blocks = next.chunks_exact_mut(ROW_BLOCK * stride);
    for (b, (bias, out)) in biases.iter().zip(blocks).enumerate() {
        let w = &weights[b * n..(b + 1) * n];
        for lane in (0..stride).step_by(LANES) {
            let mut acc = [[0.0f32; LANES]; ROW_BLOCK];
            for (a, &b) in acc.iter_mut().zip(bias) {
                *a = [b; LANES];
            }
            for (wi, o) in w.iter().zip(state.chunks_exact(stride)) {
                let o: &[f32; LANES] = o[lane..lane + LANES].try_into().expect("LANES values");
                for (a, &wq) in acc.iter_mut().zip(wi) {
                    for k in 0..LANES {
                        a[k] += wq * o[k];
                    }
                }
            }
            for (q, a) in acc.iter().enumerate() {
                let row = &mut out[q * stride + lane..q * stride + lane + LANES];
                for (v, &x) in row.iter_mut().zip(a) {
                    *v = activation(x);
                }
            }
        }
    }
}

/// An evolved team plays through the simulator's one game loop. The network
/// has no randomness: `reset` only clears the recurrent state.
impl sos_soccer::TeamPolicy for TeamController {
    fn reset(&mut self, _seed: u64) {
        TeamController::reset(self);
    }

    fn act(
        &mut self,
        observations: &[f32],
        actions: &mut [f32],
    ) -> Result<(), sos_soccer::PolicyError> {
        let (p, i, o) = (self.players, self.shape.inputs, self.shape.outputs);
        if observations.len() != p * i || actions.len() != p * o {
            return Err(sos_soccer::PolicyError(format!(
                "an evolved team of {p} players takes {} inputs and writes {} outputs, got {} and {}",
                p * i,
                p * o,
                observations.len(),
                actions.len()
            )));
        }
        TeamController::act(self, observations, actions);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shape(h: usize) -> Shape {
        Shape::new(h).unwrap()
    }

    /// The SPEC's formula for one player, neuron by neuron, in gene order:
    /// `o_j(k+1) = F(b_j + sum_i w_ij o_i(k))`, the sum taken from the bias over
    /// i = 0..N. The batched controller must give these bits.
    fn one_player_cycle(sh: Shape, genes: &[f32], neurons: &mut [f32], obs: &[f32]) {
        let n = sh.neurons();
        neurons[..sh.inputs].copy_from_slice(obs);
        for _ in 0..STEPS_PER_CYCLE {
            let before = neurons.to_vec();
            for (r, row) in genes.chunks_exact(n + 1).enumerate() {
                let mut sum = row[n];
                for (w, o) in row[..n].iter().zip(&before) {
                    sum += w * o;
                }
                neurons[sh.inputs + r] = activation(sum);
            }
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(300))]

        /// All players in one batched step against each player's own scalar
        /// recurrence, bit for bit, over several cycles.
        #[test]
        fn the_batched_step_gives_every_player_the_scalar_formula_s_bits(
            hidden in 0usize..=16,
            players in 1usize..=30,
            seed in proptest::prelude::any::<u64>(),
        ) {
            use rand::{Rng, SeedableRng};
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let sh = shape(hidden);
            let genes: Vec<f32> = (0..sh.genes()).map(|_| rng.random_range(-3.0..3.0)).collect();
            let mut team = TeamController::new(sh, &genes, players).unwrap();
            let mut alone = vec![vec![0.0f32; sh.neurons()]; players];
            let mut act = vec![0.0f32; players * ACTION_SIZE];
            for _cycle in 0..4 {
                let obs: Vec<f32> = (0..players * OBS_SIZE)
                    .map(|_| rng.random_range(-180.0..180.0))
                    .collect();
                team.act(&obs, &mut act);
                for (p, neurons) in alone.iter_mut().enumerate() {
                    one_player_cycle(sh, &genes, neurons, &obs[p * OBS_SIZE..(p + 1) * OBS_SIZE]);
                    let got: Vec<u32> = team.neuron_outputs(p).iter().map(|v| v.to_bits()).collect();
                    let want: Vec<u32> = neurons.iter().map(|v| v.to_bits()).collect();
                    proptest::prop_assert_eq!(got, want, "player {}", p);
                    let outputs = &neurons[sh.inputs + hidden..];
                    proptest::prop_assert_eq!(&act[p * ACTION_SIZE..(p + 1) * ACTION_SIZE], outputs);
                }
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_avx2_step_gives_the_portable_step_s_bits() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        let sh = shape(6);
        let genes: Vec<f32> = (0..sh.genes())
            .map(|i| ((i * 53 % 211) as f32 - 105.0) / 37.0)
            .collect();
        let team = TeamController::new(sh, &genes, 11).unwrap();
        let state: Vec<f32> = (0..team.state.len())
            .map(|i| ((i * 97 % 359) as f32 - 179.0) * 0.731)
            .collect();
        let mut portable = vec![0.0f32; team.next.len()];
        let mut avx2 = vec![0.0f32; team.next.len()];
        let s = team.stride;
        step_all_portable(&team.weights, &team.biases, &state, &mut portable, s);
        // SAFETY: AVX2 support was checked above.
        unsafe { step_all_avx2(&team.weights, &team.biases, &state, &mut avx2, s) };
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&portable), bits(&avx2));
    }

    #[test]
    fn gene_count_is_rows_times_n_plus_one() {
        assert_eq!(shape(6).genes(), 10 * 24);
        assert_eq!(shape(0).genes(), 4 * 18);
        assert_eq!(shape(64).genes(), 68 * 82);
        assert!(Shape::new(65).is_err());
    }

    /// H = 1: neurons 0..13 inputs, 13 hidden, 14 dash, 15 turn, 16 kick power,
    /// 17 kick direction. Row r holds the weights into neuron 13 + r, then its bias.
    #[test]
    fn hand_computed_forward_pass() {
        let sh = shape(1);
        let n = sh.neurons();
        assert_eq!(n, 18);
        let mut genes = vec![0.0f32; sh.genes()];
        let w = |genes: &mut Vec<f32>, to: usize, from: usize, v: f32| {
            genes[(to - 13) * (n + 1) + from] = v;
        };
        let b = |genes: &mut Vec<f32>, to: usize, v: f32| {
            genes[(to - 13) * (n + 1) + n] = v;
        };
        // hidden h = 2 * ball_distance + 1, self-loop 0.5.
        w(&mut genes, 13, 0, 2.0);
        w(&mut genes, 13, 13, 0.5);
        b(&mut genes, 13, 1.0);
        // dash = h (reads the hidden neuron: only sees it after one step).
        w(&mut genes, 14, 13, 1.0);
        // turn = 10 * ball_direction: clamps at 180.
        w(&mut genes, 15, 1, 10.0);
        // kick power = bias 5 + 1 * own output (self loop).
        w(&mut genes, 16, 16, 1.0);
        b(&mut genes, 16, 5.0);
        // kick direction = -1 * dash.
        w(&mut genes, 17, 14, -1.0);

        let mut c = TeamController::new(sh, &genes, 2).unwrap();
        let mut obs = vec![0.0f32; 2 * 13];
        obs[0] = 3.0; // player 0: ball distance 3
        obs[1] = 4.0; // ball direction 4
        obs[13] = 100.0; // player 1: ball distance 100
        obs[14] = -30.0; // ball direction -30
        let mut act = vec![0.0f32; 8];
        c.act(&obs, &mut act);
        // Player 0, from zero state:
        // step 1: h = 2*3 + 0.5*0 + 1 = 7, dash = 0, turn = 40, kp = 5, kd = 0
        // step 2: h = 6 + 3.5 + 1 = 10.5, dash = 7, turn = 40, kp = 10, kd = -0
        assert_eq!(c.neuron_outputs(0)[13], 10.5);
        assert_eq!(&act[..4], &[7.0, 40.0, 10.0, 0.0]);
        // Player 1: step 1: h = 201, turn = -300 -> -180 (clamped), h clamps to 180.
        // step 2: h = 200 + 90 + 1 -> 180, dash = 180, kp = 10.
        assert_eq!(&act[4..], &[180.0, -180.0, 10.0, 0.0]);
        // Cycle 2 for player 0 starts from h = 10.5, dash 7, kp 10, kd 0:
        // step 1: h = 6 + 5.25 + 1 = 12.25, dash = 10.5, kp = 15, kd = -7
        // step 2: h = 6 + 6.125 + 1 = 13.125, dash = 12.25, kp = 20, kd = -10.5
        c.act(&obs, &mut act);
        assert_eq!(&act[..4], &[12.25, 40.0, 20.0, -10.5]);
        // Reset gives the zero state back: the first cycle repeats exactly.
        c.reset();
        c.act(&obs, &mut act);
        assert_eq!(&act[..4], &[7.0, 40.0, 10.0, 0.0]);
    }

    #[test]
    fn absurd_weights_never_give_nan() {
        let sh = shape(2);
        let genes = vec![f32::MAX; sh.genes()];
        let mut c = TeamController::new(sh, &genes, 3).unwrap();
        let mut genes2 = genes.clone();
        genes2[0] = -f32::MAX;
        let obs = vec![100.0f32; 3 * 13];
        let mut act = vec![0.0f32; 12];
        for _ in 0..3 {
            c.act(&obs, &mut act);
            assert!(act.iter().all(|a| a.is_finite() && a.abs() <= 180.0));
        }
        let mut c2 = TeamController::new(sh, &genes2, 3).unwrap();
        c2.act(&obs, &mut act);
        assert!(act.iter().all(|a| a.is_finite()));
    }

    #[test]
    fn players_are_independent_and_lane_padding_is_invisible() {
        // 11 players (2 lanes, 5 padding) give each player what a 1-player controller gives.
        let sh = shape(6);
        let genes: Vec<f32> = (0..sh.genes())
            .map(|i| ((i * 37 % 101) as f32 - 50.0) / 50.0)
            .collect();
        let mut team = TeamController::new(sh, &genes, 11).unwrap();
        let obs: Vec<f32> = (0..11 * 13).map(|i| (i % 29) as f32 * 3.0 - 20.0).collect();
        let mut act = vec![0.0f32; 44];
        team.act(&obs, &mut act);
        team.act(&obs, &mut act);
        for p in 0..11 {
            let mut one = TeamController::new(sh, &genes, 1).unwrap();
            let mut a = [0.0f32; 4];
            one.act(&obs[p * 13..(p + 1) * 13], &mut a);
            one.act(&obs[p * 13..(p + 1) * 13], &mut a);
            assert_eq!(&act[p * 4..(p + 1) * 4], &a);
        }
    }
}
