"""The pictures: convergence curves, path figures, an animated episode, plan pictures."""

from __future__ import annotations

import json

from PIL import Image

from aenav.plots import main


def fake_run(folder, offset: float) -> None:
    folder.mkdir()
    evaluations = [{"frames": 1000 * k, "episodes": 40 * k, "success": min(1.0, 0.1 * k + offset),
                    "episode_length": 60 - 5 * k} for k in range(1, 8)]  # fmt: skip
    (folder / "metrics.json").write_text(json.dumps({"evaluations": evaluations}))


def test_curves_from_several_runs(tmp_path):
    fake_run(tmp_path / "s0", 0.0)
    fake_run(tmp_path / "s1", 0.1)
    main(["curves", str(tmp_path / "s0"), str(tmp_path / "s1"), "--out", str(tmp_path / "curves.png")])
    assert Image.open(tmp_path / "curves.png").size[0] > 500


def test_paths_and_gif(tmp_path):
    main(["paths", "--policy", "straight,apf", "--out", str(tmp_path / "paths.png")])
    assert Image.open(tmp_path / "paths.png").size[0] > 500
    main(["gif", "--policy", "straight", "--out", str(tmp_path / "episode.gif")])
    gif = Image.open(tmp_path / "episode.gif")
    assert gif.n_frames > 2
