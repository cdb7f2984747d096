"""Named evaluation suites: fixed episodes on maps no training run draws.

Training envs are seeded with small integers; every suite here uses seeds from
``SUITE_SEED`` up, so evaluation episodes never coincide with training ones.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from aenav.task import NavConfig, NavTask, load_map, place_centered

SUITE_SEED = 2_000_000_000
SPEEDS = (0.0, 0.25, 0.5, 0.75, 1.0)
"""The obstacle speeds (v_max, m/s) of the ``speeds`` suite: the dynamic-environment sweep."""
WALLED = (("rooms", 0.5), ("rooms", 1.0), ("mazes", 0.5), ("mazes", 1.0))
"""The ``walled`` suite: generated maps (``env.map_kind``) whose K obstacles move over their walls (v_max, m/s)."""


def speed_suite(speed: float) -> str:
    """The name of the ``speeds`` suite at ``speed`` m/s (``speed_0.25``)."""
    return f"speed_{speed:g}"


MOVINGAI_DIR = Path(__file__).resolve().parent / "maps"
"""The four MovingAI benchmark maps, shipped with the package (sources in its README);
``--maps-dir`` evaluates on another folder of ``.map`` files."""


@dataclass
class Suite:
    name: str
    task: NavTask


def make_suites(names: list[str], *, grid_size: int = 40, maps_dir: Path | None = None, device="cpu") -> list[Suite]:
    """``static`` (the paper's maps), ``moving`` (v_max 0.25, 0.5, 1.0 m/s), ``speeds`` (the
    paper's maps at each v_max of ``SPEEDS``, 0 included: the dynamic-environment sweep),
    ``movingai`` (each MovingAI map of ``maps_dir`` padded to the grid, random start/target
    pairs), ``walled`` (generated rooms and mazes whose obstacles move over the walls, :data:`WALLED`:
    no training run draws these seeds). A suite's episodes depend on its position in ``names``."""
    suites: list[Suite] = []
    for k, name in enumerate(names):
        seed = SUITE_SEED + 1000 * k
        if name == "static":
            suites.append(Suite("static", NavTask(NavConfig(grid_size=grid_size), device=device, seed=seed)))
        elif name == "moving":
            for j, speed in enumerate((0.25, 0.5, 1.0)):
                cfg = NavConfig(grid_size=grid_size, moving=True, v_max=speed)
                suites.append(Suite(f"moving_{speed:g}", NavTask(cfg, device=device, seed=seed + j)))
        elif name == "speeds":
            for j, speed in enumerate(SPEEDS):
                cfg = NavConfig(grid_size=grid_size, moving=speed > 0, v_max=speed)
                suites.append(Suite(speed_suite(speed), NavTask(cfg, device=device, seed=seed + j)))
        elif name == "movingai":
            folder = Path(maps_dir) if maps_dir is not None else MOVINGAI_DIR
            files = sorted(folder.glob("*.map"))
            if not files:
                raise ValueError(f"no MovingAI .map files in {folder} (give --maps-dir)")
            for j, path in enumerate(files):
                grid = place_centered(load_map(path), grid_size, name=path.name)
                task = NavTask(NavConfig(grid_size=grid_size), maps=grid, device=device, seed=seed + j)
                suites.append(Suite(f"movingai/{path.stem}", task))
        elif name == "walled":
            for j, (kind, speed) in enumerate(WALLED):
                cfg = NavConfig(grid_size=grid_size, moving=True, v_max=speed, map_kind=kind)
                suites.append(Suite(f"{kind}_{speed:g}", NavTask(cfg, device=device, seed=seed + j)))
        else:
            raise ValueError(f"unknown suite {name!r}: choose from static, moving, speeds, movingai, walled")
    return suites
