"""``aenav`` console script: one entry, a sub-command per job.

aenav demo [hydra overrides...]      the main job (see aenav.demo)
aenav bench-env [--quick]            env throughput benchmark
"""

from __future__ import annotations

import sys

COMMANDS = {
    "demo": ("aenav.demo", "roll the straight-line baseline out on random maps and draw it"),
    "train": ("aenav.train", "train an agent (python train.py ...): env=, obs=, ae=, agent=, logger=, experiment="),
    "plan": ("aenav.plan", "run a policy on a user's map: --checkpoint --map --start x,y --goal x,y"),
    "evaluate": ("aenav.evaluate", "evaluate policies on the named suites (--policy, --suites, --episodes)"),
    "train-ae": ("aenav.encoders.train", "train an autoencoder (ae=paper|ego), report its quality, save it"),
    "train-forecast": ("aenav.forecast.train", "train the obstacle forecaster behind --policy forecast:PATH"),
    "bench-env": ("aenav.bench.env_throughput", "robot-steps/s of the core, NavEnv and the Gymnasium env"),
    "bench-ae": ("aenav.bench.ae_throughput", "autoencoder training vs matmul roofline; encoder throughput"),
}


def main(argv: list[str] | None = None) -> None:
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in ("-h", "--help"):
        print("usage: aenav COMMAND [args...]\n\ncommands:")
        for name, (_, help_text) in COMMANDS.items():
            print(f"  {name:<12} {help_text}")
        return
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        raise SystemExit(f"aenav: unknown command {name!r}; choose from {', '.join(COMMANDS)}")
    import importlib

    module = importlib.import_module(COMMANDS[name][0])
    sys.argv = [f"aenav {name}", *rest]
    module.main()


if __name__ == "__main__":
    main()
