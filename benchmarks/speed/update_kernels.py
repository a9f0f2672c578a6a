"""Where a RecurrentTD3 update's time goes, by kernel, and how close its matrix products run to this core's rate.

An update at the paper's sizes is a handful of RNN passes and MLP heads over B x T rows. This script
profiles ``train()`` with torch's profiler and sums the self time of the RNN kernels, the matrix
products and everything else (optimiser, losses, sampling, Python), and times a large square matrix
product as the core's attainable rate. If the RNN kernels and matrix products take nearly all of an
update, no implementation of the same arithmetic can be much faster on this machine: only fewer
passes (or faster kernels) can.

usage: python benchmarks/speed/update_kernels.py [--rnn lstm gru] [--steps 10] [--batch 64] [--len 64]
       [--hidden 128] [--arch 256 256]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

import torch as th
from torch.profiler import ProfilerActivity, profile

sys.path.insert(0, os.path.dirname(__file__))
from update_speed import project_model  # noqa: E402

#: profiler names of the RNN kernels (oneDNN's LSTM on the CPU, ATen's cell-by-cell GRU) and of matrix products
RNN_KERNELS = ("mkldnn_rnn", "aten::gru", "aten::lstm", "_thnn_fused", "GruBackward", "LstmBackward", "MkldnnRnnLayer")
MATMULS = ("aten::mm", "aten::addmm", "aten::bmm", "aten::matmul", "aten::linear", "aten::_addmm_activation")


def square_matmul_gflops(n: int = 1024, repeats: int = 20) -> float:
    """GFLOP/s of an n x n float32 matrix product: the attainable rate of this core for dense products."""
    a, b = th.randn(n, n), th.randn(n, n)
    a @ b
    start = time.perf_counter()
    for _ in range(repeats):
        a @ b
    return 2 * n**3 * repeats / (time.perf_counter() - start) / 1e9


def kernel_shares(rnn: str, steps: int, batch: int, length: int, hidden: int, arch: list[int]) -> dict[str, float]:
    """Milliseconds per update of the RNN kernels, the matrix products and the rest, and the heads' GFLOP/s."""
    model = project_model("rtd3", rnn, batch, length, "cpu", policy_delay=1, sizes=(hidden, arch))
    with profile(activities=[ProfilerActivity.CPU], with_flops=True) as prof:
        start = time.perf_counter()
        model.train(gradient_steps=steps, batch_size=batch)
        wall = (time.perf_counter() - start) / steps * 1e3
    times = {"rnn": 0.0, "matmul": 0.0}
    rest = {}
    mm_seconds = mm_flops = 0.0  # the plain products, whose FLOPs the profiler counts
    for event in prof.key_averages():
        part = "rnn" if any(k in event.key for k in RNN_KERNELS) else "matmul" if event.key in MATMULS else None
        if part:
            times[part] += event.self_cpu_time_total / 1e3 / steps
        else:
            rest[event.key] = event.self_cpu_time_total / 1e3 / steps
        if event.key in ("aten::mm", "aten::addmm"):
            mm_seconds += event.self_cpu_time_total / 1e6
            mm_flops += event.flops or 0
    return {
        "update_ms": wall,
        "rnn_ms": times["rnn"],
        "matmul_ms": times["matmul"],
        "rest_ms": wall - times["rnn"] - times["matmul"],
        "matmul_gflops": mm_flops / mm_seconds / 1e9 if mm_seconds and mm_flops else float("nan"),
        "largest_rest": sorted(rest.items(), key=lambda item: -item[1])[:5],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rnn", nargs="+", default=["lstm", "gru"])
    parser.add_argument("--steps", type=int, default=10)
    parser.add_argument("--batch", type=int, default=64)
    parser.add_argument("--len", type=int, default=64)
    parser.add_argument("--hidden", type=int, default=128)
    parser.add_argument("--arch", type=int, nargs="+", default=[256, 256])
    args = parser.parse_args()
    th.set_num_threads(1)
    print(f"torch {th.__version__}, 1 thread, B={args.batch} T={args.len}, RNN {args.hidden}, MLP {args.arch}, policy_delay 1")
    print(f"square 1024 x 1024 matrix product: {square_matmul_gflops():.1f} GFLOP/s")
    for rnn in args.rnn:
        r = kernel_shares(rnn, args.steps, args.batch, args.len, args.hidden, args.arch)
        print(
            f"{rnn}: update {r['update_ms']:.1f} ms (profiled) | RNN kernels {r['rnn_ms']:.1f} ms "
            f"({100 * r['rnn_ms'] / r['update_ms']:.0f} %) | matrix products {r['matmul_ms']:.1f} ms "
            f"({100 * r['matmul_ms'] / r['update_ms']:.0f} %) at {r['matmul_gflops']:.1f} GFLOP/s | "
            f"the rest {r['rest_ms']:.1f} ms ({100 * r['rest_ms'] / r['update_ms']:.0f} %)"
        )
        print("  largest of the rest (ms per update):", ", ".join(f"{name} {ms:.1f}" for name, ms in r["largest_rest"]))
    print(f"square 1024 x 1024 matrix product again: {square_matmul_gflops():.1f} GFLOP/s")


if __name__ == "__main__":
    main()
