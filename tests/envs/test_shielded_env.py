"""``env.shield=true`` (``ShieldedNavEnv``): the shield in the training loop. Its interventions are
counted, a step it leaves alone is the plain env's step, its memory restarts per robot on partial
resets and survives a checkpoint, and ``env.shield_penalty`` charges exactly the turned steps."""

from __future__ import annotations

import math

import pytest
import torch

from aenav.encoders.config import ObsConfig
from aenav.envs.config import EnvConfig
from aenav.envs.factory import make_env
from aenav.envs.nav_env import NavEnv
from aenav.envs.shielded import SHIELD_KEY, ShieldedNavEnv
from aenav.shield.history import GridHistory
from aenav.task import NavConfig

LOCAL = ObsConfig(kind="local", patch_size=11, pose="relative")


def _towards_target(td):
    goal = td["target"] - td["position"]
    return torch.atan2(goal[:, 1], goal[:, 0])[:, None]


@pytest.mark.parametrize("moving", [False, True])
def test_a_step_the_shield_leaves_alone_is_the_plain_step(moving):
    cfg = NavConfig(map_kind="mixed", moving=moving)
    plain, shielded = NavEnv(cfg, batch_size=64, seed=0), ShieldedNavEnv(cfg, batch_size=64, seed=0)
    plain.reset()
    td_shielded = shielded.reset()
    turned = 0
    for _ in range(6):
        plain._state = shielded.state  # the same states: compare one step from each
        action = _towards_target(td_shielded) + 0.3 * torch.randn(64, 1)
        out_plain = plain.step(td_shielded.clone().set("action", action))["next"]
        out = shielded.step(td_shielded.clone().set("action", action))["next"]
        alone = ~out[SHIELD_KEY][:, 0]
        turned += int((~alone).sum())
        for key in ("position", "reward", "collision", "out_of_map", "success"):
            assert torch.equal(out[key][alone], out_plain[key][alone]), key
        if not moving:  # on a static map a turned step never collides
            assert not out["collision"][~alone].any()
        td_shielded = shielded.reset(out.set("_reset", out["done"])) if out["done"].any() else out
    assert turned > 0  # the obstacles were met, and the interventions counted


def test_restarted_robots_forget_their_grids_and_are_treated_as_moving():
    history = GridHistory()
    grids = torch.zeros(3, 2, 10, 10)
    grids[1, :, 4, 4] = 1.0  # the map changes: both robots see motion
    for g in grids[:2]:
        history.update(g)
    assert history.moving.all()
    history.restart(torch.tensor([1]))
    moving = history.update(grids[2])
    assert moving[0] and moving[1]  # robot 0 saw a change; robot 1 has seen one grid of its episode
    assert (history.frames[0][1] == 1).all() and (history.frames[1][1] == 1).all()  # no history: all motion allowed
    history.update(grids[2])
    assert history.moving[0] and not history.moving[1]  # robot 1's grid stayed: static, as for a new batch


def test_the_shields_memory_travels_in_a_snapshot():
    cfg = NavConfig(moving=True)
    env = ShieldedNavEnv(cfg, batch_size=8, seed=2)
    td = env.reset()
    for _ in range(3):
        td = env.step(td.set("action", _towards_target(td)))["next"]
    snapshot = env.snapshot()
    other = ShieldedNavEnv(cfg, batch_size=8, seed=99)
    other.reset()
    other.restore(snapshot)
    for _ in range(3):
        a = env.step(td.clone().set("action", _towards_target(td)))["next"]
        b = other.step(td.clone().set("action", _towards_target(td)))["next"]
        assert torch.equal(a["position"], b["position"]) and torch.equal(a[SHIELD_KEY], b[SHIELD_KEY])
        td = a


def test_the_penalty_charges_the_turned_steps_only():
    kwargs = {"batch_size": 32, "seed": 0, "action": "vector", "reward": "progress", "shield": True}
    free, charged = (make_env(NavConfig(map_kind="rooms"), LOCAL, None, shield_penalty=p, **kwargs) for p in (0.0, 0.5))
    td_free, td_charged = free.reset(), charged.reset()
    for _ in range(5):
        action = torch.randn(32, 2)
        a = free.step(td_free.set("action", action))["next"]
        b = charged.step(td_charged.set("action", action))["next"]
        turned = a[SHIELD_KEY].float()
        assert torch.allclose(b["reward"], a["reward"] - 0.5 * turned)
        td_free, td_charged = a, b
        if a["done"].any():
            break


def test_a_penalty_without_the_shield_is_refused():
    with pytest.raises(ValueError, match=r"env\.shield_penalty"):
        EnvConfig(shield_penalty=0.1)
    with pytest.raises(ValueError, match=r"shield_penalty=0\.1 needs shield=true"):
        make_env(NavConfig(), LOCAL, None, batch_size=2, shield_penalty=0.1)
    assert math.isfinite(EnvConfig(shield=True, shield_penalty=0.1).shield_penalty)
