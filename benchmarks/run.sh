#!/usr/bin/env bash
# Reruns every figure of BENCHMARKS.md's simulator section: the Rust step API
# (one match, a batch of 64) and the Python envs. Needs the .venv of the README.
set -euo pipefail
cd "$(dirname "$0")/.."
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)"
cargo run --quiet --release -p sos-soccer --example bench_steps
.venv/bin/python benchmarks/bench_env.py
