#!/usr/bin/env bash
# One learning run through rl-zoo3 exactly as a user types it (the YAML entry of the algo/env), plus
# evaluation every 2000 steps (5 deterministic episodes) and one torch thread (neither changes the
# configuration). Writes <out>/<algo>_<env>_s<seed>/{evaluations.npz,time.txt,train.log} and the zoo's
# log folder under it, which benchmarks/learning_report.py reads like benchmarks/learning.py's runs.
# usage: bash benchmarks/zoo_run.sh ALGO ENV SEED [OUT] [extra rl_zoo3.train arguments, e.g. -n 20000]
set -euo pipefail
algo=$1 env=$2 seed=$3 out=${4:-benchmarks/results/zoo}
shift $(( $# < 4 ? $# : 4 ))
run=$out/${algo}_${env}_s${seed}
mkdir -p "$run"
start=$(date +%s.%N)
python -m rl_zoo3.train --algo "$algo" --env "$env" --seed "$seed" --num-threads 1 \
  --eval-freq 2000 --eval-episodes 5 -f "$run/logs" "$@" > "$run/train.log" 2>&1
cp "$run"/logs/"$algo"/"${env}"_*/evaluations.npz "$run/evaluations.npz"
python -c "import sys, time; print(f'{time.time() - float(sys.argv[1]):.1f}')" "$start" > "$run/time.txt"
echo "$run: $(cat "$run/time.txt") s"
