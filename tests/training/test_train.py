"""The training pipeline: config composition, the paper's agent, tiny end-to-end runs."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from tensordict import TensorDict
from torchrl.envs.utils import ExplorationType, set_exploration_type

import aenav
from aenav.agents import AgentConfig, build_agent, build_ddpg
from aenav.config import CONF_DIR, register_configs
from aenav.encoders.config import AE_KINDS, AEConfig, ObsConfig
from aenav.envs.factory import make_env
from aenav.task import NavConfig
from aenav.training.config import ConvergenceConfig
from aenav.training.convergence import ConvergenceTracker

register_configs()
ENVS = ["grid10", "grid20", "grid40", "grid40_moving"]


def composed(*overrides):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return OmegaConf.to_object(compose(config_name="train", overrides=list(overrides)))


@pytest.mark.parametrize("env", ENVS)
@pytest.mark.parametrize("agent, obs", [("ddpg_ae", "paper"), ("ddpg", "raw"), ("ddpg", "ego"), ("td3", "local")])
@pytest.mark.parametrize("logger", ["wandb", "csv", "none"])
def test_every_group_combination_composes(env, agent, obs, logger):
    run = composed(f"env={env}", f"agent={agent}", f"obs={obs}", f"logger={logger}")
    assert run.obs.kind == obs and run.ae.grid_size == run.env.grid_size and run.logger.kind == logger
    assert run.ae.kind == (obs if obs in AE_KINDS else "paper")  # obs=ego picks its autoencoder


def test_the_default_is_the_papers_method_and_ddpg_ae_is_ddpg():
    run = composed()
    assert (run.obs.kind, run.ae.kind, run.agent) == ("paper", "paper", AgentConfig())
    assert composed("agent=ddpg_ae").agent == composed("agent=ddpg").agent == AgentConfig()
    assert composed("agent=ddpg_ae", "obs=raw").obs.kind == "raw"


@pytest.mark.parametrize("experiment, moving, history, maps", [("local_td3", False, 1, "scatter"),
                                                               ("local_td3_moving", True, 2, "scatter"),
                                                               ("routed_td3", False, 1, "mixed"),
                                                               ("route_td3", False, 1, "mixed"),
                                                               ("route_td3_moving", True, 2, "mixed"),
                                                               ("route_td3_quick", False, 1, "mixed")])  # fmt: skip
def test_navigating_experiments_compose(experiment, moving, history, maps):
    run = composed(f"experiment={experiment}")
    routed = experiment.startswith("route_")
    action, reward = ("route_frame", "route_progress") if routed else ("vector", "progress")
    assert (run.agent.name, run.env.action, run.env.reward, run.obs.kind) == ("td3", action, reward, "local")
    assert (run.env.moving, run.obs.history, run.obs.visits, run.env.map_kind) == (moving, history, True, maps)
    assert run.obs.field == (experiment == "routed_td3" or routed)
    assert run.obs.route == routed and (run.agent.actor_start is not None) == routed
    assert composed("agent=ddpg_ae").agent == AgentConfig()  # the reproduction stays the paper's


@pytest.mark.parametrize("experiment, risk, depth", [("predictive_td3", 0.0, 3), ("predictive_risk_td3", 0.25, 3),
                                                   ("predictive_tracked_td3", 0.25, 8)])  # fmt: skip
def test_the_predictive_frame_experiments_compose(experiment, risk, depth):
    run = composed(f"experiment={experiment}")
    assert (run.env.action, run.obs.predictive, run.env.moving) == ("predictive_frame", True, True)
    assert (run.obs.predictive_risk, run.obs.predictive_depth) == (risk, depth)


def test_ae_override_beats_the_observations_default_and_experiment_composes():
    assert composed("obs=raw", "ae=ego").ae.kind == "ego"  # unused by obs=raw, but still the user's choice
    ego = composed("obs=ego", "ae.patch_size=7")
    assert (ego.ae.kind, ego.obs.patch_size) == ("ego", 7)  # obs=ego picks ae=ego and reads its patch size
    quick = composed("experiment=quick")
    assert quick.train.total_frames < 20_000 and quick.logger.kind == "csv"


def test_an_observation_without_its_autoencoder_is_refused():
    with pytest.raises(ValueError, match="obs=ego reads the code of ae=ego, got ae=paper"):
        composed("obs=ego", "ae=paper")
    with pytest.raises(ValueError, match="obs=paper reads the code of ae=paper, got ae=ego"):
        composed("obs=paper", "ae=ego")
    with pytest.raises(ValueError, match=r"obs\.patch_size=9 must equal ae\.patch_size=15"):
        composed("obs=ego", "obs.patch_size=9")


@pytest.mark.parametrize("obs, env, subdir", [("raw", "grid10", "ddpg_raw_grid10"),
                                              ("paper", "grid40", "ddpg_paper_grid40")])  # fmt: skip
def test_table1_pins_the_papers_ddpg_and_names_runs_by_observation(obs, env, subdir):
    from hydra.core.hydra_config import HydraConfig

    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="train", overrides=["experiment=table1", f"obs={obs}", f"env={env}"],
                      return_hydra_config=True)  # fmt: skip
    HydraConfig.instance().set_config(cfg)
    try:
        assert cfg.hydra.sweep.subdir == f"{subdir}/seed0"
    finally:
        HydraConfig.instance().cfg = None
    run = composed("experiment=table1", f"obs={obs}", f"env={env}")
    assert (run.agent.name, run.agent, run.obs.kind) == ("ddpg", AgentConfig(), obs)


@pytest.mark.parametrize("override, key", [("agent.gama=0.5", "gama"), ("train.total_frame=9", "total_frame"),
                                           ("agent.batch_size=big", "batch_size")])  # fmt: skip
def test_bad_override_names_the_key(override, key):
    with pytest.raises(Exception, match=key):
        composed(override)


def test_impossible_value_names_the_key():
    with pytest.raises(ValueError, match=r"agent\.tau"):
        composed("agent.tau=0")
    with pytest.raises(ValueError, match=r"map_kind must be one of .*'room'"):
        composed("env.map_kind=room")


def test_paper_agent_defaults():
    cfg = AgentConfig()
    ae = AEConfig()
    from aenav.encoders.checkpoint import AECheckpoint
    from aenav.encoders.training import build_model

    env = make_env(NavConfig(), ObsConfig(), AECheckpoint(build_model(ae), ae.identity()), batch_size=4, for_agent=True)
    agent = build_ddpg(cfg, env)
    linears = [m for m in agent.actor.modules() if isinstance(m, torch.nn.Linear)]
    assert [(m.in_features, m.out_features) for m in linears] == [(14, 1024), (1024, 256), (256, 1)]
    critic = [m for m in agent.loss.value_network.modules() if isinstance(m, torch.nn.Linear)]
    assert [(m.in_features, m.out_features) for m in critic] == [(15, 256), (256, 1)]
    assert agent.loss.delay_actor and agent.loss.delay_value
    assert agent.loss.value_estimator.gamma == pytest.approx(0.9)
    assert [g["lr"] for g in agent.optimiser.param_groups] == [1e-4, 1e-3]
    # The output layer is π·tanh (TanhModule given the action spec), not ±1.
    squash = agent.actor[-1]
    params = torch.tensor([[20.0], [-20.0], [0.5]])
    out = squash(TensorDict({"param": params}, [3]))["action"]
    assert torch.allclose(out, math.pi * torch.tanh(params), atol=1e-5)
    with set_exploration_type(ExplorationType.DETERMINISTIC):
        assert agent.actor(env.reset())["action"].abs().max() <= math.pi
    # Exploration std = 0.5 · 0.995^episodes.
    agent.exploration.set_episodes(100)
    assert agent.exploration.std == pytest.approx(0.5 * 0.995**100)


def test_soft_update_moves_targets_by_tau():
    env = make_env(NavConfig(grid_size=10), ObsConfig(kind="raw"), None, batch_size=4, for_agent=True)
    agent = build_ddpg(AgentConfig(), env)
    data = env.rollout(20, break_when_any_done=False).reshape(-1)
    target = agent.loss.target_value_network_params.clone()
    online_before = agent.loss.value_network_params.clone()
    agent.update(data)
    online_after = agent.loss.value_network_params
    key = next(iter(target.flatten_keys().keys()))
    new_target = agent.loss.target_value_network_params.flatten_keys()[key]
    expected = (1 - 0.001) * target.flatten_keys()[key] + 0.001 * online_after.flatten_keys()[key]
    assert torch.allclose(new_target, expected, atol=1e-6)
    assert not torch.equal(online_before.flatten_keys()[key], online_after.flatten_keys()[key])


def test_convergence_rule():
    tracker = ConvergenceTracker(ConvergenceConfig(success=0.8, hold=2))
    for k, success in enumerate([0.5, 0.85, 0.7, 0.9, 0.95, 0.1]):
        tracker.update(success, frames=k)
    assert tracker.summary()["converged"] and tracker.summary()["frames"] == 3


def run_train(tmp_path, *overrides):
    return subprocess.run(
        [sys.executable, "train.py", "experiment=quick", "train.total_frames=768", "train.eval_every=384",
         "train.eval_episodes=16", "train.updates_per_batch=4", "progress=false", f"hydra.run.dir={tmp_path}",
         *overrides],
        capture_output=True, text=True, timeout=600,
    )  # fmt: skip


@pytest.mark.parametrize(
    "agent, env, extra",
    [("ddpg_ae", "grid40", []), ("ddpg", "grid10", ["obs=raw"]),
     ("td3", "grid40_moving", ["obs=local", "obs.history=2", "env.map_kind=mixed", "obs.field=true", "env.shield=true",
                               "env.shield_penalty=0.1"])],
)  # fmt: skip
def test_tiny_run_writes_metrics_and_checkpoint(tmp_path, agent, env, extra):
    done = run_train(tmp_path, f"agent={agent}", f"env={env}", "agent.init_random_frames=128", *extra)
    assert done.returncode == 0, done.stderr[-3000:]
    assert "final evaluation" in done.stdout and str(tmp_path) in done.stdout
    summary = json.loads((tmp_path / "metrics.json").read_text())
    assert summary["frames"] >= 768 and len(summary["evaluations"]) == 2
    final = summary["final_eval"]
    assert sum(final[k] for k in ("success", "collision", "out_of_map", "truncated")) == pytest.approx(1.0)
    assert (tmp_path / "agent.pt").is_file() and (tmp_path / ".hydra" / "config.yaml").is_file()
    assert list(tmp_path.glob("csv/**/eval/success.csv"))
    assert bool(list(tmp_path.glob("csv/**/train/shield_rate.csv"))) == ("env.shield=true" in extra)
    policy = aenav.Policy.load(tmp_path / "agent.pt")
    n = policy.grid_size
    heading = policy.act(torch.zeros(3, n, n), torch.full((3, 2), 0.5), torch.full((3, 2), 1.5))
    assert heading.shape == (3,) and (heading.abs() <= math.pi).all()


def test_a_missing_autoencoder_stops_the_run_with_how_to_make_one(tmp_path):
    """No checkpoint for this ae config anywhere (a fresh install, say): a message, not a long training
    or a traceback."""
    done = run_train(tmp_path / "run", "ae.epochs=3", f"ae.cache_dir={tmp_path / 'cache'}",
                     f"+hydra.job.env_set.AENAV_SOTA_RUNS={tmp_path / 'nowhere'}")  # fmt: skip
    assert done.returncode != 0 and "Traceback" not in done.stderr
    assert "aenav train: no autoencoder checkpoint made by this ae config" in done.stderr
    assert "aenav train-ae ae=paper" in done.stderr and "ae.train_missing=true" in done.stderr
    assert not (tmp_path / "cache").exists()


def test_wandb_offline_logging_needs_no_network(tmp_path):
    done = run_train(tmp_path, "obs=raw", "env=grid10", "logger=wandb")
    assert done.returncode == 0, done.stderr[-3000:]
    runs = list(tmp_path.glob("wandb/offline-run-*"))
    assert runs and list(runs[0].glob("*.wandb"))


def test_td3_steps_the_actor_and_targets_every_policy_delay_updates():
    cfg = AgentConfig(name="td3", actor_hidden=[16], critic_hidden=[16], policy_delay=2, tau=0.5)
    env = make_env(NavConfig(), ObsConfig(kind="local", patch_size=5, pose="relative"), None, batch_size=8,
                   for_agent=True, action="vector", reward="progress")  # fmt: skip
    agent = build_agent(cfg, env)
    batch = env.rollout(4, break_when_any_done=False).reshape(-1)
    loss = agent.loss

    def snapshot(params):
        return [p.detach().clone() for p in params.flatten_keys().values()]

    actor, critic, target = (snapshot(p) for p in (loss.actor_network_params, loss.qvalue_network_params,
                                                     loss.target_actor_network_params))  # fmt: skip
    first = agent.update(batch.clone())
    assert "loss_actor" not in first
    assert all(torch.equal(a, b) for a, b in zip(actor, snapshot(loss.actor_network_params), strict=True))
    assert all(torch.equal(a, b) for a, b in zip(target, snapshot(loss.target_actor_network_params), strict=True))
    assert not all(torch.equal(a, b) for a, b in zip(critic, snapshot(loss.qvalue_network_params), strict=True))
    second = agent.update(batch.clone())
    assert "loss_actor" in second
    assert not all(torch.equal(a, b) for a, b in zip(actor, snapshot(loss.actor_network_params), strict=True))
    assert not all(torch.equal(a, b) for a, b in zip(target, snapshot(loss.target_actor_network_params), strict=True))


@pytest.mark.parametrize("override, key", [("agent.name=sac", "agent.name"), ("env.action=angle", "env.action"),
                                           ("agent.policy_delay=0", "agent.policy_delay"),
                                           ("env.action=route_frame", "obs.field=true")])  # fmt: skip
def test_bad_agent_choices_name_the_key(override, key):
    with pytest.raises(ValueError, match=key):
        composed("agent=td3", "obs=local", override)


def test_actor_start_is_what_the_untrained_actor_outputs():
    env = make_env(NavConfig(map_kind="rooms"), ObsConfig(kind="local", field=True), None, batch_size=16, seed=0,
                   action="route_frame")  # fmt: skip
    agent = build_agent(composed("agent=td3", "agent.actor_start=[0.8,0.0]").agent, env)
    with torch.no_grad():
        action = agent.actor(env.reset())["action"]
    assert torch.allclose(action, torch.tensor([0.8, 0.0]).expand(16, 2), atol=0.05)
    with pytest.raises(ValueError, match=r"actor_start has 1 components, the action 2"):
        build_agent(composed("agent=td3", "agent.actor_start=[0.5]").agent, env)
    with pytest.raises(ValueError, match=r"agent\.actor_start=\[1\.0, 0\.0\] must lie strictly inside"):
        build_agent(composed("agent=td3", "agent.actor_start=[1.0,0.0]").agent, env)


def test_prior_weight_pulls_the_actor_to_actor_start():
    env = make_env(NavConfig(map_kind="rooms"), ObsConfig(kind="local", field=True), None, batch_size=8, seed=0,
                   action="route_frame")  # fmt: skip
    torch.manual_seed(0)
    batch = env.rollout(4, break_when_any_done=False).reshape(-1)
    batch["action"] = torch.rand(32, 2) * 2 - 1
    prior = torch.tensor([0.8, 0.0])

    def distance_after_updates(weight: float) -> float:
        torch.manual_seed(1)
        cfg = composed("agent=td3", "agent.actor_start=[0.8,0.0]", f"agent.prior_weight={weight}").agent
        agent = build_agent(cfg, env)
        with torch.no_grad():  # the actor starts away from the prior
            for p in agent.loss.actor_network_params.values(True, True):
                p.add_(0.3 * torch.randn_like(p))
        for _ in range(100):
            agent.update(batch.clone())
        with torch.no_grad():
            return float((agent.actor(batch.clone())["action"] - prior).norm(dim=-1).mean())

    assert distance_after_updates(100.0) < distance_after_updates(0.0)  # the same start, batches and noise
    with pytest.raises(ValueError, match=r"agent\.prior_weight=1\.0 pulls the actor to agent\.actor_start"):
        build_agent(composed("agent=td3", "agent.prior_weight=1.0").agent, env)
    with pytest.raises(ValueError, match=r"agent\.prior_weight must be ≥ 0 and needs agent\.name=td3"):
        composed("agent=ddpg", "agent.prior_weight=1.0")


def test_route_clearance_out_of_range_names_the_key():
    with pytest.raises(ValueError, match=r"env\.route_clearance must be in \[0, 1\) cells, got 1\.5"):
        composed("env.route_clearance=1.5")
