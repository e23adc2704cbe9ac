#!/usr/bin/env bash
# Reruns the figures of BENCHMARKS.md that take minutes, not hours: the Rust step
# API (one match, a batch of 64), the Python envs, full evolved games per core,
# and the scaling table and plot. Needs the .venv of the README's test command.
# The long trainer runs (scenarios 1 and 2) are listed in BENCHMARKS.md.
#   bash benchmarks/run.sh [OUT_DIR]    (default runs/benchmarks: scaling.json, scaling.png;
#                                        the committed copies are benchmarks/ and docs/images/)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-runs/benchmarks}
mkdir -p "$out"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), load: $(cut -d' ' -f1-3 /proc/loadavg)"
cargo build --quiet --release -p sos-soccer --example bench_steps -p sos-evolve --example bench_games --example scaling
./target/release/examples/bench_steps
# The release build of the extension (the test command's is the dev profile).
.venv/bin/pip install -q -e .
.venv/bin/python benchmarks/bench_env.py
./target/release/examples/bench_games 200 7 6
./target/release/examples/scaling > "$out/scaling.json"
.venv/bin/python benchmarks/plot_scaling.py "$out/scaling.json" "$out/scaling.png"
# RL training throughput and its parts (needs the rl extra; a few minutes).
.venv/bin/python benchmarks/bench_train.py --timesteps 2000000 --repeats 1
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)"
