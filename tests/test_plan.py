"""``aenav plan`` end to end on a small map, and its bad inputs."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from aenav.plan import main

ROOM = Path(__file__).parent / "data" / "room-32-32-4.map"


def test_plan_with_astar_writes_path_and_picture(tmp_path, capsys):
    main(["--checkpoint", "astar", "--map", str(ROOM), "--start", "0.55,0.65", "--goal", "3.35,3.35",
          "--out", str(tmp_path / "p.json"), "--plot", str(tmp_path / "p.png")])  # fmt: skip
    printed = capsys.readouterr().out
    assert printed.startswith("reached the goal after")
    result = json.loads((tmp_path / "p.json").read_text())
    assert result["outcome"] == "success" and result["path"][0] == pytest.approx([0.55, 0.65])
    assert result["ratio"] is not None and result["astar_path"][-1] == pytest.approx([3.35, 3.35])
    assert (tmp_path / "p.png").stat().st_size > 5000


def test_straight_line_collides_on_the_same_map(capsys):
    main(["--checkpoint", "straight", "--map", str(ROOM), "--start", "0.55,0.65", "--goal", "3.35,3.35"])
    assert capsys.readouterr().out.startswith("collided")


@pytest.mark.parametrize(
    "args, message",
    [
        (["--start", "9,9", "--goal", "3.35,3.35"], "outside"),
        (["--start", "0.55,0.65", "--goal", "2.95,3.15"], "inside an obstacle"),
        (["--start", "zero", "--goal", "3.35,3.35"], "must be 'x,y'"),
    ],
)
def test_bad_points(args, message):
    with pytest.raises(SystemExit, match=message):
        main(["--checkpoint", "astar", "--map", str(ROOM), *args])


def test_bad_files(tmp_path):
    (tmp_path / "bad.map").write_text("not a map")
    for checkpoint, map_file, message in (
        ("astar", str(tmp_path / "bad.map"), "--map"),
        ("astar", str(tmp_path / "missing.map"), "--map"),
        (str(tmp_path / "missing.pt"), str(ROOM), "--checkpoint"),
    ):
        with pytest.raises(SystemExit, match=message):
            main(["--checkpoint", checkpoint, "--map", map_file, "--start", "0.55,0.65", "--goal", "3.35,3.35"])


def test_console_script():
    command = [sys.executable, "-m", "aenav.cli", "plan", "--checkpoint", "astar", "--map", str(ROOM),
               "--start", "0.55,0.65", "--goal", "3.35,3.35"]  # fmt: skip
    done = subprocess.run(command, capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert "reached the goal" in done.stdout


def test_plan_with_a_policy_file(tmp_path, capsys):
    from aenav.encoders.config import ObsConfig
    from aenav.task import NavConfig
    from tests.test_policy import saved_policy

    path, _, _ = saved_policy(tmp_path, ObsConfig(), NavConfig())
    main(["--checkpoint", str(path), "--map", str(ROOM), "--start", "0.55,0.65", "--goal", "3.35,3.35",
          "--out", str(tmp_path / "p.json")])  # fmt: skip
    result = json.loads((tmp_path / "p.json").read_text())
    assert result["outcome"] in ("success", "collision", "out_of_map", "truncated")
    assert len(result["path"]) == result["steps"] + 1
