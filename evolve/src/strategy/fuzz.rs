//! Property tests of both strategies (issue 39): any settings the checks
//! accept sample and update without a panic and stay within the bounds a
//! checkpoint is read with; any state that loads samples finite genes and
//! updates to a finite state. Settings and states are drawn across every
//! magnitude f64 has (subnormals, 1e308, 0, negatives, NaN, infinities).

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;

/// A number of any magnitude, the edges that broke before, and the special values.
fn any_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => (-330.0f64..310.0).prop_map(|e| 10f64.powf(e)),
        4 => (-14.0f64..7.0).prop_map(|e| 10f64.powf(e)),
        1 => (-330.0f64..310.0).prop_map(|e| -(10f64.powf(e))),
        2 => prop::sample::select(vec![
            0.0, -0.0, 5e-324, 1e-310, 1e-300, f64::MIN_POSITIVE, 1e-12, 1e-6, 1e6,
            1e6 + 1.0, f64::MAX, f64::NAN, f64::INFINITY, f64::NEG_INFINITY,
        ]),
        1 => any::<f64>(),
    ]
}

/// Mostly a magnitude from 10^(low - 1) to 10^(high + 1) (about the range a
/// value is accepted in, and just past it), sometimes [`any_number`]: so that
/// the accepted cases are many and the edges are crossed.
fn about(low: f64, high: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => (low - 1.0..high + 1.0).prop_map(|e| 10f64.powf(e)),
        1 => any_number(),
    ]
}

/// A decay rate: mostly in [0, 1), its edges, and outside.
fn any_beta() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => 0.0f64..1.0,
        1 => prop::sample::select(vec![0.0, 1.0 - f64::EPSILON, 1.0, -0.1, f64::NAN]),
    ]
}

pub(crate) fn cmaes_config() -> impl Strategy<Value = CmaesConfig> {
    (
        about(-12.0, 6.0),
        0usize..14,
        about(-6.0, 6.0),
        about(-6.0, 6.0),
    )
        .prop_map(|(sigma0, mu, w, b)| CmaesConfig {
            sigma0,
            mu,
            weight_scale: w,
            bias_scale: b,
        })
}

pub(crate) fn openai_es_config() -> impl Strategy<Value = OpenAiEsConfig> {
    (
        (about(-12.0, 6.0), about(-12.0, 6.0), about(-12.0, 6.0)),
        (any_beta(), any_beta(), 0.0f64..1.0),
        (about(-6.0, 6.0), about(-6.0, 6.0)),
    )
        .prop_map(
            |((sigma, learning_rate, epsilon), (beta1, beta2, weight_decay), (w, b))| {
                OpenAiEsConfig {
                    sigma,
                    learning_rate,
                    beta1,
                    beta2,
                    epsilon,
                    weight_decay,
                    weight_scale: w,
                    bias_scale: b,
                }
            },
        )
}

/// A start genome of hidden 0 (72 genes) with genes up to `spread` (at most f32::MAX).
fn start(spread: f64, rng: &mut ChaCha8Rng) -> Genome {
    let shape = Shape::new(0).unwrap();
    let limit = spread.min(f64::from(f32::MAX));
    let genes = (0..shape.genes())
        .map(|_| (rng.random_range(-1.0..=1.0) * limit) as f32)
        .collect();
    Genome::from_genes(shape, genes).unwrap()
}

/// A random ranking of `lambda`, with ties now and then.
fn standing(lambda: usize, rng: &mut ChaCha8Rng) -> Standing {
    let mut order: Vec<usize> = (0..lambda).collect();
    for i in (1..lambda).rev() {
        order.swap(i, rng.random_range(0..=i));
    }
    let tie: u64 = rng.random();
    Standing::new(order, move |a, b| {
        (a as u64 ^ b as u64 ^ tie).is_multiple_of(5)
    })
}

/// `generations` of ask and tell from `state`: every genome finite (a
/// non-finite gene panics in `genome_at`), every told state finite, and,
/// `bounded`, within the bounds a checkpoint is read with.
fn evolve(
    mut state: StrategyState,
    settings: &Settings,
    lambda: usize,
    generations: u64,
    seed: u64,
    bounded: bool,
) -> Result<(), TestCaseError> {
    let shape = Shape::new(0).unwrap();
    let genes = shape.genes();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for g in 0..generations {
        let population = state.ask(settings, shape, lambda, &mut rng);
        prop_assert_eq!(population.len(), lambda);
        for genome in &population {
            prop_assert!(genome.genes.iter().all(|x| x.is_finite()));
        }
        state.tell(settings, &population, &standing(lambda, &mut rng));
        let text = serde_json::to_string(&state).unwrap();
        prop_assert!(
            !text.contains("null"),
            "a non-finite value after generation {}",
            g
        );
        if bounded {
            let why = state.problem(settings.kind, genes);
            prop_assert!(why.is_none(), "generation {}: {:?}", g, why);
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(160))]

    #[test]
    fn accepted_cmaes_settings_evolve_within_the_bounds(
        config in cmaes_config(), lambda in 2usize..13, spread in any_number(), seed in any::<u64>(),
    ) {
        let es = OpenAiEsConfig::default();
        let settings = Settings { kind: StrategyKind::Cmaes, cmaes: &config, openai_es: &es };
        // Accepted settings only (a refused one never starts): counted cases.
        prop_assume!(settings.problem(lambda).is_none());
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let start = start(spread.abs(), &mut rng);
        let state = settings.start(&start).unwrap();
        prop_assert!(state.problem(StrategyKind::Cmaes, 72).is_none());
        evolve(state, &settings, lambda, 4, seed, true)?;
    }

    #[test]
    fn accepted_openai_es_settings_evolve_within_the_bounds(
        config in openai_es_config(), pairs in 1usize..7, spread in any_number(), seed in any::<u64>(),
    ) {
        let cm = CmaesConfig::default();
        let settings = Settings { kind: StrategyKind::OpenaiEs, cmaes: &cm, openai_es: &config };
        let lambda = 2 * pairs;
        prop_assume!(settings.problem(lambda).is_none());
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let start = start(spread.abs(), &mut rng);
        let state = settings.start(&start).unwrap();
        prop_assert!(state.problem(StrategyKind::OpenaiEs, 72).is_none());
        evolve(state, &settings, lambda, 4, seed, true)?;
    }

    #[test]
    fn any_cmaes_state_that_loads_samples_finite_genes(
        scales in (
            (about(-30.0, 12.0), about(-12.0, 6.0), about(-30.0, 90.0), about(-30.0, 40.0)),
            (about(-30.0, 140.0), about(-3.0, 0.0), about(-100.0, 50.0), 0.0f64..60.0),
        ),
        updates in prop_oneof![0u64..40, Just(u64::MAX)],
        lambda in 2usize..9,
        seed in any::<u64>(),
    ) {
        let n = 72;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut fill = |len: usize, scale: f64, positive: bool| -> Vec<f64> {
            (0..len)
                .map(|_| {
                    let u: f64 = rng.random_range(-1.0..=1.0);
                    (if positive { u.abs() } else { u }) * scale
                })
                .collect()
        };
        let ((mean, sigma, cov, pc), (ps, b, d, gap)) = scales;
        let state = CmaesState {
            mean: fill(n, mean, false),
            sigma,
            covariance: fill(n * n, cov, false),
            path_c: fill(n, pc, false),
            path_sigma: fill(n, ps, false),
            eigenvectors: fill(n * n, b, false),
            // Lengths in [d / 2, d]: a zero one is refused, as it should be.
            axis_lengths: fill(n, d, true).into_iter().map(|x| d / 2.0 + x / 2.0).collect(),
            updates,
            decomposed_at: updates.saturating_sub((gap as u64).min(updates)),
        };
        let state = StrategyState::Cmaes(state);
        prop_assume!(state.problem(StrategyKind::Cmaes, n).is_none());
        let config = CmaesConfig::default();
        let es = OpenAiEsConfig::default();
        let settings = Settings { kind: StrategyKind::Cmaes, cmaes: &config, openai_es: &es };
        // A forged state (a covariance that is no covariance) may leave the
        // bounds after an update (the run then stops with a clear error), but
        // it samples finite genes and its update is finite.
        evolve(state, &settings, lambda, 2, seed, false)?;
    }

    #[test]
    fn any_openai_es_state_that_loads_samples_finite_genes(
        scales in (about(-30.0, 12.0), about(-30.0, 30.0), about(-30.0, 60.0)),
        steps in prop_oneof![0u64..40, Just(u64::MAX)],
        pairs in 1usize..5,
        config in openai_es_config(),
        seed in any::<u64>(),
    ) {
        let n = 72;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut fill = |scale: f64, positive: bool| -> Vec<f64> {
            (0..n)
                .map(|_| {
                    let u: f64 = rng.random_range(-1.0..=1.0);
                    (if positive { u.abs() } else { u }) * scale
                })
                .collect()
        };
        let state = StrategyState::OpenaiEs(OpenAiEsState {
            mean: fill(scales.0, false),
            adam_m: fill(scales.1, false),
            adam_v: fill(scales.2, true),
            steps,
        });
        let cm = CmaesConfig::default();
        let settings = Settings { kind: StrategyKind::OpenaiEs, cmaes: &cm, openai_es: &config };
        prop_assume!(state.problem(StrategyKind::OpenaiEs, n).is_none());
        prop_assume!(settings.problem(2 * pairs).is_none());
        // A state within the bounds stays within them under any accepted settings.
        evolve(state, &settings, 2 * pairs, 3, seed, true)?;
    }
}
