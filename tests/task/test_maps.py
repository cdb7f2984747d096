"""Users' maps: loading, orientation, centring, and clear errors on bad maps."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch
from PIL import Image

from aenav.envs import NavEnv
from aenav.task import NavConfig, NavTask, load_map, place_centered

DATA = Path(__file__).resolve().parents[1] / "data"


def test_movingai_map_loads_with_y_up():
    grid = load_map(DATA / "random-32-32-10.map")
    assert grid.shape == (32, 32) and int(grid.sum()) == 102
    first_file_row = (DATA / "random-32-32-10.map").read_text().splitlines()[4]
    # The file's first row is the top of the map: row N-1 in TASK.md's orientation.
    assert grid[-1].tolist() == [1.0 if ch == "@" else 0.0 for ch in first_file_row]


def test_room_map_and_padding():
    grid = place_centered(load_map(DATA / "room-32-32-4.map"), 40)
    assert grid.shape == (40, 40) and int(grid.sum()) == 342
    assert grid[:4].sum() == 0 and grid[-4:].sum() == 0 and grid[:, :4].sum() == 0 and grid[:, -4:].sum() == 0


def test_npy_is_taken_as_is(tmp_path):
    array = np.zeros((5, 7), dtype=np.uint8)
    array[0, 6] = 1
    np.save(tmp_path / "m.npy", array)
    grid = load_map(tmp_path / "m.npy")
    assert grid.shape == (5, 7) and grid[0, 6] == 1


def test_png_dark_is_occupied_and_top_row_is_high_y(tmp_path):
    image = np.full((4, 6), 255, dtype=np.uint8)
    image[0, 1] = 0  # top-left area of the picture
    Image.fromarray(image).save(tmp_path / "m.png")
    grid = load_map(tmp_path / "m.png")
    assert grid.shape == (4, 6) and grid[3, 1] == 1 and grid.sum() == 1


def test_env_runs_on_a_loaded_map():
    grid = place_centered(load_map(DATA / "random-32-32-10.map"), 40)
    env = NavEnv(batch_size=4, maps=grid, seed=0)
    td = env.reset()
    assert torch.equal(td["grid"], grid.expand(4, 40, 40))
    env.rollout(20, break_when_any_done=False)


@pytest.mark.parametrize(
    "maps, message",
    [
        (torch.zeros(39, 40), "shape"),
        (torch.zeros(2, 3, 40, 40), "shape"),
        (torch.full((40, 40), 0.5), "only 0"),
        (torch.full((40, 40), float("nan")), "NaN"),
        ([], "empty"),
        ("grid.map", "must be"),
    ],
)
def test_bad_maps_raise(maps, message):
    with pytest.raises(ValueError, match=message):
        NavTask(NavConfig(), maps=maps)


def test_map_too_big_for_grid():
    with pytest.raises(ValueError, match="larger"):
        place_centered(torch.zeros(41, 41), 40)


def test_full_map_cannot_place_start():
    grid = torch.ones(10, 10)
    grid[0, 0] = 0
    with pytest.raises(ValueError, match=r"start|target"):
        NavTask(NavConfig(grid_size=10), maps=grid).reset(1)


@pytest.mark.parametrize(
    "name, content",
    [("x.map", "type octile\nheight 2\n"), ("x.npy", "not numpy"), ("x.png", "not a png"), ("x.txt", "")],
)
def test_bad_files_raise(tmp_path, name, content):
    (tmp_path / name).write_text(content)
    with pytest.raises(ValueError):
        load_map(tmp_path / name)


def test_missing_file():
    with pytest.raises(FileNotFoundError):
        load_map("/nonexistent/map.map")
