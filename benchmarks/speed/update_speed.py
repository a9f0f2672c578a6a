"""Updates/s of RecurrentTD3.train and RecurrentSAC.train at the paper's sizes, against a reference update.

The reference is ``reference_update.py`` beside this script (a plain PyTorch recurrent TD3 update at
the same sizes); ``--floor PATH`` takes any other script with its command line and its
``updates_per_s=`` output instead. It runs in a subprocess, alternating with the project's
measurements in the same run, so that both see the same machine.

usage: python benchmarks/speed/update_speed.py [--steps 20] [--rounds 3] [--batch 64] [--len 64] [--threads 1] [--floor PATH]
       [--hidden 128] [--arch 256 256]   (other sizes than the paper's: the reference must take --hidden/--arch)
       [--burn-in N]   (also RecurrentTD3 with burn_in=N, alternated with the rest: what the burn-in costs)
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
import warnings

import numpy as np
import torch as th

sys.path.insert(0, os.path.dirname(__file__))
from common import RandomWalkEnv  # noqa: E402

from sb3_recurrent_offpolicy import RecurrentSAC, RecurrentTD3  # noqa: E402

REFERENCE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "reference_update.py")


PAPER_SIZES = (128, [256, 256])  # RNN hidden size, MLP heads


def project_model(
    algo: str,
    rnn: str,
    batch: int,
    length: int,
    device: str,
    policy_delay: int,
    sizes: tuple = PAPER_SIZES,
    burn_in: int = 0,
) -> RecurrentTD3 | RecurrentSAC:
    """A model at the given sizes on a 6-dim observation, 3-dim action env, its buffer filled, warmed up by 3 updates."""
    env = RandomWalkEnv(obs_dim=6, action_dim=3)
    kwargs = dict(policy_delay=policy_delay) if algo == "rtd3" else {}
    cls = RecurrentTD3 if algo == "rtd3" else RecurrentSAC
    model = cls(
        "MlpLstmPolicy" if rnn == "lstm" else "MlpGruPolicy",
        env,
        batch_size=batch,
        context_length=length,
        learning_starts=3000,
        buffer_size=10_000,
        device=device,
        policy_kwargs=dict(rnn_hidden_size=sizes[0], net_arch=list(sizes[1])),
        seed=0,
        burn_in=burn_in,
        **kwargs,
    )
    with warnings.catch_warnings():  # learn() warns that no update is taken: none is wanted here
        warnings.simplefilter("ignore", UserWarning)
        model.learn(3000)  # fills the buffer with random steps, no update yet
    model.train(gradient_steps=3, batch_size=batch)  # warm-up
    return model


def project_rate(model: RecurrentTD3 | RecurrentSAC, steps: int, device: str) -> float:
    """Updates/s of ``model.train`` over ``steps`` gradient steps (a model of :func:`project_model`)."""
    if device != "cpu":
        th.cuda.synchronize()
    start = time.perf_counter()
    model.train(gradient_steps=steps, batch_size=model.batch_size)
    if device != "cpu":
        th.cuda.synchronize()
    return steps / (time.perf_counter() - start)


def floor_rate(path: str, rnn: str, batch: int, length: int, steps: int, threads: int, sizes: tuple = PAPER_SIZES) -> float:
    command = [sys.executable, path, "--rnn", rnn, "--batch", str(batch), "--len", str(length), "--steps", str(steps)]
    if tuple(sizes) != PAPER_SIZES:  # other sizes: only for a reference that takes them (reference_update.py does)
        command += ["--hidden", str(sizes[0]), "--arch", *map(str, sizes[1])]
    out = subprocess.run(
        command + (["--threads", str(threads)] if threads else []),
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    return float(re.search(r"updates_per_s=([0-9.]+)", out).group(1))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--batch", type=int, default=64)
    parser.add_argument("--len", type=int, default=64)
    parser.add_argument("--floor", default=REFERENCE, help="the reference update script (default: reference_update.py)")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--rnn", nargs="+", default=["lstm", "gru"])
    parser.add_argument("--threads", type=int, default=0, help="torch threads of both (0: torch's default)")
    parser.add_argument("--hidden", type=int, default=PAPER_SIZES[0], help="RNN hidden size (default: the paper's 128)")
    parser.add_argument("--arch", type=int, nargs="+", default=PAPER_SIZES[1], help="MLP heads (default: 256 256)")
    parser.add_argument("--burn-in", type=int, default=0, help="also measure RecurrentTD3 with this burn_in (default: not)")
    args = parser.parse_args()
    sizes = (args.hidden, list(args.arch))
    if args.threads:
        th.set_num_threads(args.threads)
    print(
        f"torch {th.__version__}, threads {th.get_num_threads()}, device {args.device}, B={args.batch} T={args.len}, "
        f"RNN {sizes[0]}, MLP {sizes[1]}"
    )
    for rnn in args.rnn:
        runs = [("rtd3", "rtd3", 1, 0), ("rtd3_delay2", "rtd3", 2, 0), ("rsac", "rsac", 1, 0)]
        if args.burn_in:
            runs.append(("rtd3_burn_in", "rtd3", 1, args.burn_in))
        rates: dict[str, list[float]] = {"floor": [], **{name: [] for name, *_ in runs}}
        for _ in range(args.rounds):  # alternate so that both see the same machine state
            if args.device == "cpu" and os.path.exists(args.floor):
                rates["floor"].append(floor_rate(args.floor, rnn, args.batch, args.len, args.steps, args.threads, sizes))
            for name, algo, delay, burn_in in runs:
                model = project_model(algo, rnn, args.batch, args.len, args.device, delay, sizes, burn_in)
                rates[name].append(project_rate(model, args.steps, args.device))
        med = {k: float(np.median(v)) for k, v in rates.items() if v}
        line = " | ".join(f"{k} {v:.2f}/s" for k, v in med.items())
        if "floor" in med:
            line += (
                f" | rtd3/floor {med['rtd3'] / med['floor']:.2f} | rtd3(delay 2)/floor {med['rtd3_delay2'] / med['floor']:.2f}"
            )
        if args.burn_in:  # per round, as the rounds alternate
            cost = [a / b for a, b in zip(rates["rtd3"], rates["rtd3_burn_in"])]
            line += f" | time per update with burn_in={args.burn_in} / without: {', '.join(f'{c:.2f}' for c in cost)}"
        print(f"{rnn}: {line}", flush=True)
        print(f"{rnn} raw: {rates}", flush=True)


if __name__ == "__main__":
    main()
