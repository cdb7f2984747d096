"""The main job, until training lands: roll the straight-line baseline out on a
batch of random maps, draw some episodes and print a one-line summary.

    python -m aenav.demo                      # 40×40 static maps
    python -m aenav.demo env=grid40_moving episodes=512 seed=3
"""

from __future__ import annotations

import json
from pathlib import Path

import hydra
import torch
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from aenav.config import CONF_DIR, DemoConfig, register_configs
from aenav.evaluation import rollout
from aenav.planners import StraightLine
from aenav.plots import plot_episodes
from aenav.task import NavTask


def summary_line(name: str, rates: dict[str, float], episodes: int, env: str, seed: int) -> str:
    return (
        f"{name} · {env} · {episodes} episodes · seed {seed}: "
        f"success {rates['success']:.1%} | collision {rates['collision']:.1%} | "
        f"out-of-map {rates['out_of_map']:.1%} | timeout {rates['truncated']:.1%}"
    )


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="demo")
def _main(cfg: DictConfig) -> None:
    demo: DemoConfig = OmegaConf.to_object(cfg)
    if demo.episodes < 1:
        raise ValueError(f"episodes must be ≥ 1, got {demo.episodes}")
    torch.set_num_threads(demo.threads)
    run_dir = Path(HydraConfig.get().runtime.output_dir)
    task = NavTask(demo.env, device=demo.device, seed=demo.seed)
    episodes = rollout(task, StraightLine(), demo.episodes)
    rates = episodes.rates()
    env_name = f"{demo.env.grid_size}×{demo.env.grid_size} {'moving' if demo.env.moving else 'static'}"
    line = summary_line("straight-line baseline", rates, demo.episodes, env_name, demo.seed)
    picture = plot_episodes(episodes, demo.env, run_dir / "episodes.png", panels=demo.panels, title=line)
    (run_dir / "summary.json").write_text(
        json.dumps({"policy": "straight", **rates, "episodes": demo.episodes}, indent=2)
    )
    print(line)
    print(f"picture: {picture}")


def main() -> None:
    register_configs()  # the typed schemas, before Hydra composes (not at import: no side effects)
    _main()


if __name__ == "__main__":
    main()
