"""The schemas of the ``obs`` group (what the agent sees) and the ``ae`` group (the autoencoders
behind ``obs=paper`` and ``obs=ego``: how each is built, fed and trained)."""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field
from typing import Any, List, Optional  # noqa: UP035 - OmegaConf needs typing generics

from aenav.task.config import check_int, check_real

OBS_KINDS = ("paper", "raw", "ego", "local")
AE_KINDS = ("paper", "ego")
"""The observations read through an autoencoder, and the autoencoders (``ae=``): one of each name."""
POSES = ("absolute", "relative")
TRAINING_FIELDS = (
    "kind", "grid_size", "patch_size", "hidden", "code_size", "n_maps", "test_fraction",
    "data_seed", "epochs", "lr", "batch_size", "train_seed",
)  # fmt: skip
"""The fields that decide what a trained autoencoder is: a checkpoint matches a config
when these agree (output paths, threads and the logger do not change the model)."""


@dataclass
class ObsConfig:
    """What the agent sees of the grid (``kind``) and of its pose.

    ``paper``: the code of the paper's stacked AE over the whole N×N grid (Tables 2–3; ``ae=paper``).
    ``raw``: the flattened grid itself (the paper's Table 1 baseline).
    ``ego``: the code of a ``patch_size``² egocentric patch around the robot's cell (cells beyond
    the border count as occupied), from its own stacked AE (``ae=ego``).
    ``local``: the same egocentric patch, raw: the RL loss learns its features, as an end-to-end
    encoder would.
    """

    kind: str = "paper"
    patch_size: int = 11
    """The egocentric window (``ego``, ``local``); ``obs=ego`` reads it from ``ae.patch_size``."""
    pose: str = "absolute"
    """``absolute``: the paper's [x, y, x_t, y_t] scaled to [-1, 1]. ``relative``: the goal
    as the robot sees it (vector and distance over L, unit direction, the robot's offset in
    its cell), which does not change when the whole scene is shifted."""
    history: int = 1
    """Patches stacked (``local``): 2 adds the previous step's grid seen from the current
    cell, so that a policy can tell which way obstacles move."""
    visits: bool = False
    """Add the episode's visit counts around the robot (``local``): a memory that lets a
    deterministic policy see that it is going round in circles."""
    field: bool = False
    """Add the octile distance to the goal around the robot, relative to its own cell (``local``;
    :class:`aenav.encoders.transforms.GoalField`): the routing that a local patch cannot see."""
    route: bool = False
    """Add the direction (cos, sin) of the shortest route's next waypoint (needs ``obs.field``;
    :class:`aenav.encoders.transforms.RouteDirection`): the frame that ``env.action=route_frame``
    reads the action in, so that the network knows where in the world its action points."""
    predictive: bool = False
    """Add the direction (cos, sin) of the ``predictive`` planner's heading (``local``;
    :class:`aenav.encoders.transforms.PredictiveDirection`: a space-time search against where
    obstacles can be, from the last three grids): the frame of ``env.action=predictive_frame``."""
    predictive_risk: float = 0.0
    """The risk weight of that planner's search (``PredictivePlanner(risk=...)``; needs
    ``obs.predictive``): 0 is the ``predictive`` baseline, 0.25 the ``predictive_risk`` one. It sets
    the frame of ``env.action=predictive_frame`` too, since that frame is this planner's heading."""
    predictive_depth: int = 3
    """Grids that planner remembers (``PredictivePlanner(depth=...)``; needs ``obs.predictive``): 3 is the
    committed planners, 8 with ``obs.predictive_risk=0.25`` the ``predictive_tracked`` baseline, whose
    bound also tests motion hypotheses against the older grids (:mod:`aenav.shield.tracked`)."""
    bounds: bool = False
    """Add what that planner searched against (needs ``obs.predictive``): where obstacles can be 1, 2
    and 3 steps ahead, in the cells around the robot that its steps can touch (11×11 at the
    defaults; beyond the border: occupied), so that the network sees which headings other than
    the planner's are safe, not only the one it chose."""

    def __post_init__(self) -> None:
        if self.kind not in OBS_KINDS:
            raise ValueError(f"obs.kind must be one of {OBS_KINDS}, got {self.kind!r}")
        if self.pose not in POSES:
            raise ValueError(f"obs.pose must be one of {POSES}, got {self.pose!r}")
        if isinstance(self.history, bool) or not isinstance(self.history, int) or not 1 <= self.history <= 2:
            raise ValueError(f"obs.history must be 1 or 2, got {self.history!r}")
        if self.visits and self.kind != "local":
            raise ValueError(f"obs.visits=true needs obs=local, got obs={self.kind}")
        if self.field and self.kind != "local":
            raise ValueError(f"obs.field=true needs obs=local, got obs={self.kind}")
        if self.route and not self.field:
            raise ValueError("obs.route=true reads the goal's distance field: it needs obs.field=true")
        if self.predictive and self.kind != "local":
            raise ValueError(f"obs.predictive=true needs obs=local, got obs={self.kind}")
        check_real("obs.predictive_risk", self.predictive_risk, positive=False)
        if self.predictive_risk and not self.predictive:
            raise ValueError("obs.predictive_risk weighs the predictive planner's search: it needs obs.predictive=true")
        check_int("obs.predictive_depth", self.predictive_depth, minimum=3)
        if self.predictive_depth != 3 and not self.predictive:
            raise ValueError("obs.predictive_depth sets the predictive planner's memory: it needs obs.predictive=true")
        if self.bounds and not self.predictive:
            raise ValueError("obs.bounds=true shows the predictive planner's bounds: it needs obs.predictive=true")
        if self.history > 1 and self.kind != "local":
            raise ValueError(f"obs.history={self.history} needs obs=local, got obs={self.kind}")
        if self.egocentric and (isinstance(self.patch_size, bool) or self.patch_size < 1 or self.patch_size % 2 == 0):
            raise ValueError(f"obs.patch_size must be a positive odd integer (centred patch), got {self.patch_size}")

    @property
    def encoded(self) -> bool:
        """Read through an autoencoder (``ae=`` of the same name), rather than as raw cells."""
        return self.kind in AE_KINDS

    @property
    def egocentric(self) -> bool:
        return self.kind in ("ego", "local")

    def check_autoencoder(self, ae: AEConfig) -> None:
        """Raise unless ``ae`` is the autoencoder this observation reads (no-op for the raw kinds)."""
        if not self.encoded:
            return
        if ae.kind != self.kind:
            raise ValueError(f"obs={self.kind} reads the code of ae={self.kind}, got ae={ae.kind}")
        if self.kind == "ego" and ae.patch_size != self.patch_size:
            raise ValueError(f"obs.patch_size={self.patch_size} must equal ae.patch_size={ae.patch_size} (obs=ego)")


def migrate_features(config: dict) -> dict:
    """A saved run config (or policy file) from before the ``obs`` group: its ``ae`` section named the
    observation too (``ae.kind`` ``none`` / ``local`` for raw cells; ``ae.pose``, ``ae.history``, ``ae.visits``)."""
    if "obs" in config or "ae" not in config:
        return config
    ae = config["ae"]
    kind = ae.get("kind", "paper")
    obs = {"kind": {"none": "raw"}.get(kind, kind)}
    obs.update({key: ae.pop(key) for key in ("pose", "history", "visits") if key in ae})
    if kind in ("ego", "local") and "patch_size" in ae:
        obs["patch_size"] = ae["patch_size"]
    if kind not in AE_KINDS:  # no autoencoder was used: keep the default one's place
        config["ae"] = {key: ae[key] for key in ("grid_size", "cache_dir", "threads") if key in ae}
    config["obs"] = obs
    return config


@dataclass
class AEConfig:
    """A stacked autoencoder: what it reads (``kind``), its sizes and how it is trained.

    ``paper``: the paper's, on the whole N×N grid (Tables 2–3). ``ego``: one on a
    ``patch_size``² egocentric patch around the robot's cell. ``obs=paper`` / ``obs=ego``
    feed its code to the agent; the raw observations use none.
    """

    kind: str = "paper"
    grid_size: int = 40
    patch_size: int = 15
    hidden: List[int] = field(default_factory=lambda: [100])  # noqa: UP006
    code_size: int = 10
    n_maps: int = 100_000
    test_fraction: float = 0.2
    data_seed: int = 0
    epochs: int = 100
    lr: float = 1e-4
    batch_size: int = 32
    """The paper gives none; 32 is the default of Keras' ``fit`` (the paper's optimiser
    is spelt the Keras way, "Nadam"), which makes 250k updates in 100 epochs of 80k maps."""
    train_seed: int = 0
    checkpoint: Optional[str] = None
    """A checkpoint to use; ``None`` looks in ``cache_dir`` for one made by this config."""
    cache_dir: str = "checkpoints/ae"
    train_missing: bool = False
    """With no checkpoint made by this config (named, cached or committed), train one before the
    agent (``true``) rather than stop and say how to make one (``false``): the paper's takes tens
    of minutes on a CPU."""
    threads: int = 2

    def __post_init__(self) -> None:
        if self.kind not in AE_KINDS:
            raise ValueError(f"ae.kind must be one of {AE_KINDS}, got {self.kind!r} (raw cells are obs=raw|local)")
        for name in ("grid_size", "code_size", "n_maps", "epochs", "batch_size", "threads"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"ae.{name} must be a positive integer, got {value!r}")
        if self.kind == "ego" and (self.patch_size < 1 or self.patch_size % 2 == 0):
            raise ValueError(f"ae.patch_size must be a positive odd integer (centred patch), got {self.patch_size}")
        if any(isinstance(h, bool) or not isinstance(h, int) or h < 1 for h in self.hidden):
            raise ValueError(f"ae.hidden must list positive layer widths, got {list(self.hidden)}")
        if not 0.0 < self.test_fraction < 1.0:
            raise ValueError(f"ae.test_fraction must be in (0, 1), got {self.test_fraction}")
        if not self.lr > 0:
            raise ValueError(f"ae.lr must be > 0, got {self.lr}")
        if int(self.n_maps * (1 - self.test_fraction)) < 1 or int(self.n_maps * self.test_fraction) < 1:
            raise ValueError(f"ae.n_maps={self.n_maps} is too small to split with test_fraction={self.test_fraction}")

    @property
    def input_shape(self) -> tuple[int, int]:
        """The grid the autoencoder reads: the whole map or the egocentric patch."""
        side = self.patch_size if self.kind == "ego" else self.grid_size
        return side, side

    def identity(self) -> dict[str, Any]:
        """What makes the trained model: the fields a checkpoint must match."""
        values = asdict(self)
        return {name: values[name] for name in TRAINING_FIELDS if self.kind == "ego" or name != "patch_size"}

    def fingerprint(self) -> str:
        blob = json.dumps(self.identity(), sort_keys=True).encode()
        return hashlib.sha256(blob).hexdigest()[:12]
