//! Criterion benchmarks of the simulator's hot paths.
//!
//!     cargo bench -p sos-soccer-bench --bench step
//!
//! Throughput is in env-steps (one cycle of one 11 v 11 match).

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sos_soccer::sensors::observe_all;
use sos_soccer::{Match, MatchBatch, MatchConfig, OBS_SIZE};

fn busy_actions(players: usize) -> Vec<f32> {
    (0..players)
        .flat_map(|i| [60.0, 10.0 + i as f32, 100.0, 0.0])
        .collect()
}

fn single_match(c: &mut Criterion) {
    let mut group = c.benchmark_group("match_step");
    group.throughput(Throughput::Elements(1));
    for players in [1usize, 11, 30] {
        let config = MatchConfig {
            players_per_team: players,
            ..Default::default()
        };
        let mut m = Match::new(config, 1).unwrap();
        let a = busy_actions(2 * players);
        group.bench_with_input(BenchmarkId::from_parameter(players), &players, |b, _| {
            b.iter(|| {
                if m.is_over() {
                    m.reset(1);
                }
                m.step(black_box(&a)).unwrap();
            })
        });
    }
    group.finish();
}

fn batch_step(c: &mut Criterion) {
    let mut group = c.benchmark_group("batch_step");
    for matches in [16usize, 64, 256] {
        group.throughput(Throughput::Elements(matches as u64));
        let seeds: Vec<u64> = (0..matches as u64).collect();
        let mut batch = MatchBatch::new(MatchConfig::default(), &seeds).unwrap();
        let a: Vec<f32> = (0..matches).flat_map(|_| busy_actions(22)).collect();
        group.bench_with_input(BenchmarkId::from_parameter(matches), &matches, |b, _| {
            b.iter(|| {
                if batch.over()[0] {
                    batch.reset(&seeds).unwrap();
                }
                batch.step(black_box(&a)).unwrap();
            })
        });
    }
    group.finish();
}

fn sensors(c: &mut Criterion) {
    let m = Match::new(MatchConfig::default(), 1).unwrap();
    let mut out = vec![0.0; 22 * OBS_SIZE];
    let mut group = c.benchmark_group("observe_all");
    group.throughput(Throughput::Elements(1));
    group.bench_function("11v11", |b| {
        b.iter(|| {
            observe_all(
                m.config(),
                &m.state().players,
                &m.state().ball,
                black_box(&mut out),
            )
        })
    });
    group.finish();
}

criterion_group!(benches, single_match, batch_step, sensors);
criterion_main!(benches);
