#!/usr/bin/env bash
# The Pendulum learning benchmark of docs/benchmarks.md: recurrent agents on PendulumV/P (3 seeds), SB3's
# Markovian TD3/SAC on the same envs and on the full-state oracle, same budgets; two runs at a time.
# usage: bash benchmarks/run_pendulum.sh [out_dir]
set -euo pipefail
out=${1:-benchmarks/results/pendulum}
jobs=()
for env_steps in "PendulumV-v0 20000" "PendulumP-v0 15000"; do
  set -- $env_steps
  for seed in 0 1 2; do
    for algo in rtd3 rsac; do jobs+=("$algo $1 $seed $2"); done
  done
done
for env_steps in "PendulumV-v0 20000" "PendulumP-v0 15000" "PendulumOracle-v0 20000"; do
  set -- $env_steps
  for seed in 0 1 2; do
    for algo in td3 sac; do jobs+=("$algo $1 $seed $2"); done
  done
done
printf '%s\n' "${jobs[@]}" | xargs -P 2 -L 1 bash -c 'python benchmarks/learning.py --algo $0 --env $1 --seed $2 --steps $3 --out '"$out"
