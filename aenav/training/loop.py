"""The training loop behind ``python train.py`` (``aenav.train``).

A flat loop over small factories, as in TorchRL's sota-implementations: the env with its
observation transforms, the agent (TorchRL's ``DDPGLoss`` or ``TD3Loss`` + ``SoftUpdate``), a
``Collector`` over the batched env, a ``TensorDictReplayBuffer``, a periodic
deterministic evaluation on held-out episodes, and the convergence rule.
"""

from __future__ import annotations

import json
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

import torch
from omegaconf import OmegaConf
from torchrl.collectors import Collector
from tqdm.auto import tqdm

from aenav.agents import OffPolicyAgent, build_agent
from aenav.config import TrainConfig
from aenav.encoders.provider import resolve_autoencoder
from aenav.envs.factory import feature_layout, make_env
from aenav.envs.shielded import SHIELD_KEY
from aenav.logger import make_logger
from aenav.policy import save_policy
from aenav.training.buffer import ReplayBuffer, add_batch, make_buffer
from aenav.training.checkpoint import (
    parameter_checksum,
    restore_episodes,
    restore_learner,
    save_training_state,
)
from aenav.training.convergence import ConvergenceTracker
from aenav.training.evaluator import Evaluator


def make_collector(env, agent: OffPolicyAgent, run: TrainConfig, frames_done: int = 0) -> Collector:
    """Collects the frames still to do (all of them, unless the run resumes)."""
    return Collector(
        env,
        agent.policy,
        frames_per_batch=run.train.frames_per_batch,
        total_frames=max(run.train.total_frames - frames_done, run.train.frames_per_batch),
        init_random_frames=max(run.agent.init_random_frames - frames_done, 0),
        device=run.device,
    )


def log_all(logger, metrics: dict[str, float], frames: int) -> None:
    for name, value in metrics.items():
        logger.log_scalar(name, value, step=frames)


def episode_stats(data) -> dict[str, float]:
    """Lengths and returns of the training episodes that ended in this batch, and (``env.shield``)
    the share of its steps on which the shield turned the agent's heading."""
    stats = {}
    if ("next", SHIELD_KEY) in data.keys(True):
        stats["train/shield_rate"] = data["next", SHIELD_KEY].float().mean().item()
    ended = data["next", "done"][..., 0]
    if ended.any():
        stats["train/episode_length"] = data["next", "step_count"][ended].float().mean().item()
        stats["train/return"] = data["next", "episode_reward"][ended].mean().item()
        stats["train/success"] = data["next", "success"][ended].float().mean().item()
    return stats


@dataclass
class Progress:
    """Counters and clocks of a run (what a checkpoint must restore to resume it)."""

    frames: int = 0
    episodes: int = 0
    collect_s: float = 0.0
    update_s: float = 0.0
    next_eval: int = 0
    next_checkpoint: int = 0
    seconds_before: float = 0.0  # wall time of earlier sessions of a resumed run
    started: float = field(default_factory=time.perf_counter)
    evaluations: list[dict] = field(default_factory=list)

    @property
    def seconds(self) -> float:
        return self.seconds_before + time.perf_counter() - self.started

    def throughput(self, updates: int) -> dict[str, float]:
        """Collection frames/s and gradient updates/s, each over the time spent on it."""
        return {"fps": self.frames / max(self.collect_s, 1e-9), "updates_per_s": updates / max(self.update_s, 1e-9)}

    def state(self) -> dict:
        keys = ("frames", "episodes", "collect_s", "update_s", "next_eval", "next_checkpoint", "evaluations")
        return {**{k: getattr(self, k) for k in keys}, "seconds_before": self.seconds}

    def load(self, state: dict) -> None:
        for key, value in state.items():
            setattr(self, key, value)
        self.started = time.perf_counter()


def update_agent(agent: OffPolicyAgent, buffer: ReplayBuffer, run: TrainConfig, progress: Progress) -> dict:
    """``updates_per_batch`` gradient steps once the random warm-up frames are in."""
    if progress.frames < run.agent.init_random_frames or len(buffer) < run.agent.batch_size:
        return {}
    tick = time.perf_counter()
    for _ in range(run.train.updates_per_batch):
        losses = agent.update(buffer.sample())
    progress.update_s += time.perf_counter() - tick
    if run.train.updates_per_batch == 0:
        return {}
    metrics = {"train/loss_value": losses["loss_value"].item(), "train/q": losses["pred_value"].mean().item()}
    if "loss_actor" in losses:  # TD3 steps its actor on every policy_delay-th update only
        metrics["train/loss_actor"] = losses["loss_actor"].item()
    return metrics


def evaluate_now(evaluate: Evaluator, agent: OffPolicyAgent, tracker: ConvergenceTracker, progress: Progress) -> dict:
    result = evaluate(agent.actor)
    at = {"frames": progress.frames, "episodes": progress.episodes, "seconds": progress.seconds}
    tracker.update(result["success"], **at)
    progress.evaluations.append({**at, **result})
    return {f"eval/{k}": v for k, v in result.items()}


def summarise(agent: OffPolicyAgent, tracker: ConvergenceTracker, progress: Progress) -> dict:
    return {
        "final_eval": progress.evaluations[-1] if progress.evaluations else None,
        "convergence": tracker.summary(),
        "frames": progress.frames,
        "episodes": progress.episodes,
        "updates": agent.updates,
        "seconds": progress.seconds,
        **progress.throughput(agent.updates),
        "evaluations": progress.evaluations,
    }


def train(run: TrainConfig, run_dir: Path, resume: dict | None = None) -> dict:
    """Train from scratch, or go on from ``resume`` (a loaded training checkpoint)."""
    torch.set_num_threads(run.train.threads)
    torch.manual_seed(run.seed)
    logger = make_logger(run.logger, run_dir, exp_name=f"{run.agent.name}_{run.obs.kind}_{run.env.grid_size}")
    checkpoint = resolve_autoencoder(run.obs, run.ae, run.env, run_dir, logger=logger, device=run.device)

    def env_for(batch: int, seed: int):
        return make_env(
            run.env,
            run.obs,
            checkpoint,
            batch_size=batch,
            device=run.device,
            seed=seed,
            for_agent=True,
            **run.env.learning(),
        )

    env, eval_env = env_for(run.train.num_envs, run.seed), env_for(run.train.eval_episodes, run.train.eval_seed)
    agent = build_agent(run.agent, env)
    if run.train.compile:
        agent.compile()
    layout = feature_layout(run.env, run.obs, run.ae) if run.train.compact_buffer else None
    buffer = make_buffer(
        run.agent.buffer_size,
        run.agent.batch_size,
        run.device,
        layout=layout,
        linked=run.train.compact_buffer and run.train.link_next,
    )
    tracker = ConvergenceTracker(run.convergence)
    evaluate = Evaluator(eval_env, run.train.eval_seed, run.env.max_steps)
    progress = Progress(next_eval=run.train.eval_every, next_checkpoint=run.train.checkpoint_every)
    if resume is not None:
        restore_learner(resume, agent=agent, buffer=buffer, progress=progress, tracker=tracker)
        print(f"resuming {resume['path']}: {progress.frames} frames, {progress.episodes} episodes, "
              f"{agent.updates} updates, parameter checksum {parameter_checksum(agent):.6f}")  # fmt: skip
    if progress.frames >= run.train.total_frames:
        print(f"the run is complete ({progress.frames} of {run.train.total_frames} frames): nothing to resume")
        return summarise(agent, tracker, progress)
    collector = make_collector(env, agent, run, progress.frames)
    if resume is not None:
        restore_episodes(resume, env=env, collector=collector)
    config = OmegaConf.to_container(OmegaConf.structured(run))

    def save_state() -> None:
        path = save_training_state(run_dir / "checkpoint.pt", agent=agent, buffer=buffer, progress=progress,
                                   tracker=tracker, env=env, collector=collector, config=config)  # fmt: skip
        if run.train.keep_checkpoints:
            (run_dir / "checkpoints").mkdir(exist_ok=True)
            shutil.copyfile(path, run_dir / "checkpoints" / f"frames_{progress.frames:09d}.pt")

    bar = tqdm(total=run.train.total_frames, initial=progress.frames, unit="frame", disable=not run.progress)
    tick = time.perf_counter()
    for data in collector:
        progress.collect_s += time.perf_counter() - tick
        progress.frames += data.numel()
        metrics = episode_stats(data)
        progress.episodes += int(data["next", "done"].sum())
        agent.exploration.set_episodes(progress.episodes)
        add_batch(buffer, data)
        metrics.update(update_agent(agent, buffer, run, progress))
        last = progress.frames >= run.train.total_frames
        if progress.frames >= progress.next_eval or last:
            progress.next_eval += run.train.eval_every
            metrics.update(evaluate_now(evaluate, agent, tracker, progress))
            bar.set_postfix(
                success=f"{metrics['eval/success']:.2f}", eval_steps=f"{metrics['eval/episode_length']:.0f}"
            )
        metrics.update(
            {
                "train/episodes": progress.episodes,
                "train/explore_std": agent.exploration.std,
                **{f"time/{k}": v for k, v in progress.throughput(agent.updates).items()},
            }
        )
        log_all(logger, metrics, progress.frames)
        if progress.frames >= progress.next_checkpoint or last:
            progress.next_checkpoint += run.train.checkpoint_every
            save_state()
        bar.update(data.numel())
        tick = time.perf_counter()
        if last:
            break
    bar.close()
    collector.shutdown()
    summary = summarise(agent, tracker, progress)
    save_policy(run_dir / "agent.pt", agent.actor, env=run.env, obs=run.obs, ae=run.ae, agent=run.agent,
                checkpoint=checkpoint, summary=summary)  # fmt: skip
    (run_dir / "metrics.json").write_text(json.dumps(summary, indent=2) + "\n")
    return summary


def report(summary: dict, run_dir: Path) -> str:
    final = summary["final_eval"]
    conv = summary["convergence"]
    lines = [
        f"final evaluation ({summary['frames']} frames, {summary['episodes']} episodes, {summary['seconds']:.0f} s): "
        f"success {final['success']:.1%} | collision {final['collision']:.1%} | out-of-map {final['out_of_map']:.1%} "
        f"| timeout {final['truncated']:.1%} | return {final['return']:.1f} | steps {final['episode_length']:.1f}",
        "converged: "
        + (
            f"at {conv['frames']} frames, {conv['episodes']} episodes, {conv['seconds']:.0f} s"
            if conv["converged"]
            else f"no ({conv['rule']}, within budget)"
        ),
        f"throughput: {summary['fps']:.0f} frames/s collecting, {summary['updates_per_s']:.0f} updates/s",
        f"run dir: {run_dir}",
    ]
    return "\n".join(lines)
