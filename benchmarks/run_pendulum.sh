#!/usr/bin/env bash
# The Pendulum learning benchmark of docs/benchmarks.md, N runs at a time: the recurrent agents on
# PendulumV (3 seeds, 15k env steps), SB3's Markovian TD3/SAC on the same env and on the full-state
# oracle (same budget), then PendulumP (3 seeds, 10k env steps) with its SB3 baselines.
# usage: bash benchmarks/run_pendulum.sh [out_dir] [parallel_runs]
set -euo pipefail
out=${1:-benchmarks/results/pendulum}
parallel=${2:-2}
jobs=()
for seed in 0 1 2; do for algo in rtd3 rsac; do jobs+=("$algo PendulumV-v0 $seed 15000"); done; done
for env in PendulumV-v0 PendulumOracle-v0; do
  for seed in 0 1 2; do for algo in td3 sac; do jobs+=("$algo $env $seed 15000"); done; done
done
for seed in 0 1 2; do for algo in rtd3 rsac td3 sac; do jobs+=("$algo PendulumP-v0 $seed 10000"); done; done
printf '%s\n' "${jobs[@]}" | xargs -P "$parallel" -L 1 bash -c 'python benchmarks/learning.py --algo $0 --env $1 --seed $2 --steps $3 --out '"$out"
