"""The compact replay buffer (lossless: the same batches, the same learning) and the agents' update paths."""

from __future__ import annotations

import io

import pytest
import torch
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf
from tensordict import TensorDict

from aenav.agents import build_agent
from aenav.config import CONF_DIR, register_configs
from aenav.encoders.config import AEConfig, ObsConfig
from aenav.encoders.transforms import ObservationLayout
from aenav.envs.factory import feature_layout, make_env
from aenav.task import NavConfig
from aenav.training.buffer import BUFFER_KEYS, add_batch, make_buffer
from aenav.training.loop import train

TINY_TD3 = ["experiment=local_td3", "train.total_frames=384", "train.eval_every=384", "train.eval_episodes=8",
            "train.num_envs=8", "train.frames_per_batch=64", "train.updates_per_batch=4",
            "agent.init_random_frames=128", "agent.buffer_size=1000", "agent.batch_size=32", "logger=none",
            "progress=false", "train.threads=1", "train.compile=false"]  # fmt: skip


def composed(*overrides):
    register_configs()
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return OmegaConf.to_object(compose(config_name="train", overrides=list(overrides)))


@pytest.mark.parametrize("obs, nav", [(ObsConfig(kind="local", patch_size=7, pose="relative", visits=True, history=2),
                                       NavConfig(moving=True)),
                                      (ObsConfig(kind="local", patch_size=7, pose="relative", visits=True, history=2,
                                                 predictive=True, bounds=True), NavConfig(moving=True)),
                                      (ObsConfig(kind="raw"), NavConfig(grid_size=10))],
                         ids=["local", "local-bounds", "raw"])  # fmt: skip
def test_compact_buffer_samples_exactly_what_the_float_one_does(obs, nav):
    env = make_env(nav, obs, None, batch_size=16, seed=0, for_agent=True)
    data = env.rollout(12, break_when_any_done=False).reshape(-1).select(*BUFFER_KEYS)
    batches = []
    for layout in (None, feature_layout(nav, obs, AEConfig(grid_size=nav.grid_size))):
        buffer = make_buffer(500, 64, layout=layout)
        buffer.extend(data)
        torch.manual_seed(1)
        batches.append(buffer.sample())
    float_batch, compact_batch = batches
    for key in BUFFER_KEYS:
        assert torch.equal(float_batch[key], compact_batch[key]), key
    stored = buffer.storage[: len(buffer)]  # what is kept: no float observation, uint8 cells
    assert "observation" not in stored.keys() and stored["observation_cells"].dtype == torch.uint8  # noqa: SIM118


def _batches(env, robots_steps, count):
    """``count`` consecutive collector batches of ``robots_steps[1]`` steps (episodes end and restart inside)."""
    return (
        env.rollout(robots_steps[1] * count, break_when_any_done=False).select(*BUFFER_KEYS).split(robots_steps[1], 1)
    )


def test_linked_buffer_samples_exactly_what_the_plain_one_does_through_wraps_and_a_checkpoint():
    obs, nav = (
        ObsConfig(kind="local", patch_size=5, pose="relative", visits=True, history=2),
        NavConfig(moving=True, max_steps=6),
    )
    env = make_env(nav, obs, None, batch_size=4, seed=0, for_agent=True)
    layout = feature_layout(nav, obs, AEConfig())
    plain, linked = make_buffer(40, 16, layout=layout), make_buffer(40, 16, layout=layout, linked=True)
    for k, batch in enumerate(_batches(env, (4, 3), 30)):  # 360 frames through 40 places: many wraps
        plain.extend(batch.reshape(-1))
        add_batch(linked, batch)
        torch.manual_seed(k)
        expected = plain.sample()
        torch.manual_seed(k)
        got = linked.sample()
        for key in BUFFER_KEYS:
            assert torch.equal(got[key], expected[key]), (k, key)
    assert linked.side_tail > linked.side_head  # some next observations are episodes' last: kept aside
    restored = make_buffer(40, 16, layout=layout, linked=True)
    restored.load_state_dict(torch.load(_saved(linked.state_dict()), weights_only=False))
    torch.manual_seed(7)
    expected = linked.sample()
    torch.manual_seed(7)
    got = restored.sample()
    assert all(torch.equal(got[key], expected[key]) for key in BUFFER_KEYS)
    stored = linked.frames.storage[: len(linked)]
    assert ("next", "observation_cells") not in stored.keys(True) and "next_offset" in stored.keys()  # noqa: SIM118


def _saved(state) -> io.BytesIO:
    out = io.BytesIO()
    torch.save(state, out)
    out.seek(0)
    return out


def test_linked_buffer_refuses_a_batch_that_does_not_follow_and_writes_nothing():
    obs, nav = ObsConfig(kind="raw"), NavConfig(grid_size=10)
    env = make_env(nav, obs, None, batch_size=4, seed=0, for_agent=True)
    linked = make_buffer(64, 8, layout=feature_layout(nav, obs, AEConfig(grid_size=10)), linked=True)
    add_batch(linked, env.rollout(3, break_when_any_done=False))
    with pytest.raises(ValueError, match="does not follow the previous one"):
        add_batch(linked, env.rollout(3, break_when_any_done=False))  # rollout() starts new episodes
    assert len(linked) == 12 and linked.written == 12
    with pytest.raises(ValueError, match=r"\[robots, steps\]"):
        linked.extend(env.rollout(3, break_when_any_done=False).reshape(-1))


def test_compact_buffer_refuses_an_observation_that_does_not_fit():
    buffer = make_buffer(100, 4, layout=ObservationLayout(floats=1, cells=2))
    bad = torch.tensor([[0.3, 1.0, 0.5]] * 4)  # 0.5 is not a cell value
    data = {"observation": bad, "next": {"observation": bad}}
    with pytest.raises(ValueError, match="cells must be 0/1"):
        buffer.extend(TensorDict(data, batch_size=[4]))


def test_a_seeded_run_learns_the_same_with_and_without_the_compact_buffer(tmp_path):
    summaries, actors = [], []
    for name, flags in (
        ("linked", []),
        ("compact", ["train.link_next=false"]),
        ("float", ["train.compact_buffer=false"]),
    ):
        run_dir = tmp_path / name
        summary = train(composed(*TINY_TD3, *flags), run_dir)
        summaries.append([{k: v for k, v in e.items() if k != "seconds"} for e in summary["evaluations"]])
        actors.append(torch.load(run_dir / "agent.pt", weights_only=False)["actor"])
    assert summaries[0] == summaries[1] == summaries[2]
    assert all(torch.equal(actors[0][k], actors[j][k]) for k in actors[0] for j in (1, 2))


def test_each_agent_carries_its_own_fields_and_compiles_its_own_losses():
    run = composed("experiment=local_td3", "agent.actor_hidden=[16]", "agent.critic_hidden=[16]")
    env = make_env(run.env, run.obs, None, batch_size=8, for_agent=True, **run.env.learning())
    td3 = build_agent(run.agent, env)
    assert td3.halves == ("value_loss", "actor_loss") and td3.policy_delay == run.agent.policy_delay
    assert not td3.compiled and td3.compile() is td3 and td3.compiled  # compiled on the first update (test_compile)
    paper = composed("env=grid10", "agent=ddpg", "obs=raw")
    ddpg = build_agent(paper.agent, make_env(paper.env, paper.obs, None, batch_size=2, for_agent=True))
    assert ddpg.halves == ("loss_value", "loss_actor") and ddpg.target_update_every == 1
    assert not hasattr(ddpg, "policy_delay") and not hasattr(td3, "target_update_every")


def test_configs_saved_before_the_move_resume_with_the_action_on_the_env_side():
    from aenav.envs.config import migrate_learning

    old = {"agent": {"name": "td3", "action": "vector", "reward": "progress", "step_cost": 0.1}, "env": {}}
    assert migrate_learning(old) == {"agent": {"name": "td3"},
                            "env": {"action": "vector", "reward": "progress", "step_cost": 0.1}}  # fmt: skip
