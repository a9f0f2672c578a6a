"""``python -m sb3_recurrent_offpolicy.zoo SCRIPT [ARGS...]``: an rl-zoo3 script with this package registered.

The explicit alternative to the start-up hook: ``SCRIPT`` is an rl-zoo3 module run as a script
(``train``, ``enjoy``, ``record_video``, ...) and ``ARGS`` are its usual arguments, e.g.
``python -m sb3_recurrent_offpolicy.zoo train --algo rtd3 --env PendulumV-v0 -n 2000``.
"""

from __future__ import annotations

import runpy
import sys

from sb3_recurrent_offpolicy.zoo import register

SCRIPTS = ("train", "enjoy", "record_video", "record_training", "benchmark", "push_to_hub", "load_from_hub")


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] not in SCRIPTS:
        raise SystemExit(f"usage: python -m sb3_recurrent_offpolicy.zoo {{{','.join(SCRIPTS)}}} [rl-zoo3 arguments]")
    register()
    sys.argv = [f"rl_zoo3.{argv[0]}", *argv[1:]]
    runpy.run_module(f"rl_zoo3.{argv[0]}", run_name="__main__", alter_sys=True)


if __name__ == "__main__":
    main()
