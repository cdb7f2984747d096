"""The replay buffer of ``train.py``: TorchRL's ``TensorDictReplayBuffer`` over the keys an update
reads, its observations stored compactly and turned back into float32 only when sampled, and each
next observation stored once (:class:`LinkedTransitions`)."""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from torchrl.data import LazyTensorStorage, TensorDictReplayBuffer
from torchrl.envs import Transform

from aenav.encoders.transforms import ObservationLayout

BUFFER_KEYS = ("observation", "action", ("next", "observation"), ("next", "reward"), ("next", "done"),
               ("next", "terminated"))  # fmt: skip
"""What a TD(0) update reads; the collector's other keys (counters, events) are not stored."""
OBSERVATIONS = ("observation", ("next", "observation"))
PARTS = ("observation_floats", "observation_cells", "observation_counts")


def _part(key, name: str):
    return (*key[:-1], name) if isinstance(key, tuple) else name


class CompactObservations(Transform):
    """A replay-buffer transform: stores each observation as its float features (float32), its 0/1
    cells (uint8) and its visit counts (uint8, k for k / cap), and rebuilds the float32 observation
    when a batch is sampled. Lossless: every stored batch is checked to decode to what it was."""

    def __init__(self, layout: ObservationLayout) -> None:
        super().__init__(in_keys=[], out_keys=[])
        self.layout = layout
        self.widths = (layout.floats, layout.cells, layout.counts)

    def encode(self, obs: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        if obs.shape[-1] != sum(self.widths):
            raise ValueError(f"observation has {obs.shape[-1]} features, {self.layout} has {sum(self.widths)}")
        floats, cells, counts = obs.split(self.widths, dim=-1)
        return floats, cells.to(torch.uint8), (counts * self.layout.cap).round().to(torch.uint8)

    def decode(self, floats: torch.Tensor, cells: torch.Tensor, counts: torch.Tensor) -> torch.Tensor:
        """The float observation, each part converted straight into its place in one tensor."""
        f, c, _ = self.widths
        out = torch.empty(*floats.shape[:-1], sum(self.widths), dtype=floats.dtype, device=floats.device)
        out[..., :f] = floats
        out[..., f : f + c] = cells
        torch.div(counts, self.layout.cap, out=out[..., f + c :])
        return out

    def checked_encode(self, obs: torch.Tensor, key) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """:meth:`encode`, refusing an observation that would not decode to itself (``key`` names it)."""
        parts = self.encode(obs)
        if not torch.equal(self.decode(*parts), obs):
            raise ValueError(f"{key!r} does not fit {self.layout}: cells must be 0/1 and counts k / cap")
        return parts

    def _inv_call(self, tensordict: TensorDictBase) -> TensorDictBase:  # ReplayBuffer.extend
        out = tensordict.exclude(*OBSERVATIONS)
        for key in OBSERVATIONS:
            for name, part in zip(PARTS, self.checked_encode(tensordict.get(key), key), strict=True):
                out.set(_part(key, name), part)
        return out

    def _call(self, tensordict: TensorDictBase) -> TensorDictBase:  # ReplayBuffer.sample
        for key in OBSERVATIONS:
            names = [_part(key, name) for name in PARTS]
            tensordict.set(key, self.decode(*(tensordict.get(n) for n in names)))
            tensordict = tensordict.exclude(*names)
        return tensordict

    # TorchRL's defaults map in_keys to out_keys one by one; this transform rewrites whole keys.
    def inv(self, tensordict: TensorDictBase) -> TensorDictBase:
        return self._inv_call(tensordict)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return self._call(tensordict)


class LinkedTransitions:
    """A replay buffer that stores each next observation once: a transition's next observation is,
    unless its episode ended there, the observation of the same robot's next frame, so the frame
    stores how many frames later (in write order) that one lies, ``next_offset``, instead of a copy.
    Next observations that are no other frame's observation (an episode's last, or one that differs)
    go to a side table; the last frame of each robot in the newest batch points into the batch to
    come, and its next observation waits in ``pending`` until that batch is written.

    Frames are TorchRL's ``TensorDictReplayBuffer`` over a ``LazyTensorStorage``, sampled by its
    ``RandomSampler`` as the plain buffer is, so a seeded run draws the same batches and learns the
    same. Observations are stored as :class:`CompactObservations` encodes them. Batches must come
    as the collector gives them, ``[robots, steps]``, one after the other (a batch whose first
    observations are not the previous batch's last next observations is refused, nothing written).
    """

    def __init__(self, size: int, batch_size: int, layout: ObservationLayout, device: str | torch.device = "cpu"):
        self.frames = TensorDictReplayBuffer(storage=LazyTensorStorage(size, device=device), batch_size=batch_size)
        self.codec = CompactObservations(layout)
        self.size, self.device = size, torch.device(device)
        self.written = 0  # frames written so far; frame g sits at g % size while g >= written - size
        self.shape: tuple[int, int] | None = None  # [robots, steps] of every batch
        self.pending: torch.Tensor | None = None  # [robots, D]: the newest batch's last next observations
        self.waits: torch.Tensor | None = None  # [robots]: which of them the next batch's first frames hold
        self.side = TensorDict({}, batch_size=[0], device=self.device)  # encoded next observations, a ring
        self.side_owner = torch.zeros(0, dtype=torch.long, device=self.device)  # global id of the frame
        self.side_head = self.side_tail = 0  # global ids of the live side entries: [head, tail)
        self._view: TensorDictBase | None = None

    def __len__(self) -> int:
        return len(self.frames)

    def extend(self, data: TensorDictBase) -> None:
        """Add a collector batch ``[robots, steps]`` (the keys of :data:`BUFFER_KEYS`)."""
        if data.batch_dims != 2:
            raise ValueError(f"LinkedTransitions takes a [robots, steps] batch, got batch size {tuple(data.shape)}")
        n, t = data.shape
        if self.shape not in (None, (n, t)):
            raise ValueError(f"every batch must be {list(self.shape)} [robots, steps], got {[n, t]}")
        if 2 * n * t > self.size:
            raise ValueError(f"the buffer ({self.size} frames) must hold at least two batches of {n * t}")
        obs, nxt = data["observation"], data["next", "observation"]
        if self.waits is not None and not torch.equal(self.pending[self.waits], obs[self.waits, 0]):
            raise ValueError(
                "this batch does not follow the previous one: its first observations are not the previous "
                "batch's last next observations (batches must come from one collector, in order)"
            )
        done = data["next", "done"].reshape(n, t)
        follows = torch.zeros(n, t, dtype=torch.bool, device=obs.device)
        follows[:, :-1] = ~done[:, :-1] & (nxt[:, :-1] == obs[:, 1:]).all(-1)
        follows[:, -1] = ~done[:, -1]  # the same robot's first frame of the next batch
        offset = torch.where(follows, 1, 0)
        offset[:, -1] = torch.where(follows[:, -1], n * t - t + 1, 0)  # from (e, t-1) here to (e, 0) there
        frame_ids = self.written + torch.arange(n * t, device=obs.device).view(n, t)
        slots = self._to_side(nxt[~follows], frame_ids[~follows])
        side_slot = torch.full((n, t), -1, dtype=torch.long, device=obs.device)
        side_slot[~follows] = slots
        frames = data.exclude("observation", ("next", "observation"))
        for name, part in zip(PARTS, self.codec.checked_encode(obs, "observation"), strict=True):
            frames.set(name, part)
        frames.set("next_offset", offset.to(torch.int32))
        frames.set("next_slot", side_slot)
        self.frames.extend(frames.reshape(-1))
        self.written += n * t
        self.shape = (n, t)
        self.pending, self.waits = nxt[:, -1].clone(), follows[:, -1].clone()

    def sample(self) -> TensorDictBase:
        """A batch as the plain buffer samples it (TorchRL's sampler, the same draws), gathered from the
        stored tensors directly: one index per stored tensor, no TensorDict indexing on the way."""
        index, _ = self.frames.sampler.sample(self.frames.storage, self.frames.batch_size)
        leaves, offset = self._leaves, self._leaves["next_offset"][index].long()
        # Frame g at place i: g = written - 1 - age; the frame it links to (g + offset) exists once offset <= age.
        age = (self.written - 1 - index) % self.size
        target = torch.where((offset > 0) & (offset <= age), (index + offset) % self.size, index)
        obs, nxt = self._decode(leaves, torch.cat([index, target])).chunk(2)  # one gather for both
        in_side = offset == 0
        if in_side.any():
            nxt[in_side] = self._decode(self.side, leaves["next_slot"][index[in_side]] % self.side.shape[0])
        waiting = offset > age  # the newest batch's last frames: their next frames are not written yet
        if waiting.any():
            n, t = self.shape
            nxt[waiting] = self.pending[(n * t - 1 - age[waiting]) // t]  # the frame's robot, env-major
        reward, done, terminated = (leaves["next", key][index] for key in ("reward", "done", "terminated"))
        return TensorDict(
            {"observation": obs, "action": leaves["action"][index], "index": index,
             "next": {"observation": nxt, "reward": reward, "done": done, "terminated": terminated}},
            batch_size=index.shape, device=self.device,
        )  # fmt: skip

    def _decode(self, store: TensorDictBase, index: torch.Tensor) -> torch.Tensor:
        """The float observations of the rows ``index`` of ``store`` (the frames or the side table)."""
        return self.codec.decode(*(torch.index_select(store.get(name), 0, index) for name in PARTS))

    @property
    def _leaves(self) -> TensorDictBase:
        """The stored frames as views of the storage's tensors (refreshed as the buffer fills)."""
        if self._view is None or self._view.shape[0] != len(self.frames):
            self._view = self.frames.storage.get(slice(None))
        return self._view

    def _to_side(self, observations: torch.Tensor, owners: torch.Tensor) -> torch.Tensor:
        """Store next observations that no frame holds; their global side ids (the slot is id % capacity)."""
        k = observations.shape[0]
        while self.side_head < self.side_tail and self.side_owner[self.side_head % self.side.shape[0]] < (
            self.written - self.size
        ):  # entries of overwritten frames are free, oldest first
            self.side_head += 1
        if k == 0:
            return torch.zeros(0, dtype=torch.long, device=self.device)
        parts = dict(zip(PARTS, self.codec.checked_encode(observations, ("next", "observation")), strict=True))
        live = self.side_tail - self.side_head
        if live + k > self.side.shape[0]:
            self._grow(max(2 * self.side.shape[0], live + k, 64), parts)
        ids = self.side_tail + torch.arange(k, device=self.device)
        pos = ids % self.side.shape[0]
        for name, part in parts.items():
            self.side.get(name)[pos] = part
        self.side_owner[pos] = owners
        self.side_tail += k
        return ids

    def _grow(self, capacity: int, parts: dict[str, torch.Tensor]) -> None:
        """A larger ring, shaped like ``parts`` (encoded observations), the live entries moved to their
        slots in it (their ids do not change)."""
        side = TensorDict({name: part.new_zeros(capacity, part.shape[-1]) for name, part in parts.items()},
                          batch_size=[capacity], device=self.device)  # fmt: skip
        owner = torch.zeros(capacity, dtype=torch.long, device=self.device)
        if self.side_tail > self.side_head:
            ids = torch.arange(self.side_head, self.side_tail, device=self.device)
            old = ids % self.side.shape[0]
            side[ids % capacity] = self.side[old]
            owner[ids % capacity] = self.side_owner[old]
        self.side, self.side_owner = side, owner

    def state_dict(self) -> dict:
        return {"frames": self.frames.state_dict(), "written": self.written, "shape": self.shape,
                "pending": self.pending, "waits": self.waits, "side": self.side.to_dict(),
                "side_owner": self.side_owner, "side_head": self.side_head, "side_tail": self.side_tail}  # fmt: skip

    def load_state_dict(self, state: dict) -> None:
        self.frames.load_state_dict(state["frames"])
        self._view = None
        self.written, self.shape, self.pending = state["written"], state["shape"], state["pending"]
        self.waits = state["waits"]
        self.side = TensorDict(state["side"], batch_size=[state["side_owner"].shape[0]], device=self.device)
        self.side_owner, self.side_head, self.side_tail = state["side_owner"], state["side_head"], state["side_tail"]


def make_buffer(size: int, batch_size: int, device: str | torch.device = "cpu", layout: ObservationLayout | None = None,
                linked: bool = False) -> ReplayBuffer:  # fmt: skip
    """``layout``: store observations compactly (see :class:`CompactObservations`); ``None``: as float32.
    ``linked``: and each next observation once (:class:`LinkedTransitions`; needs ``layout``)."""
    if linked:
        if layout is None:
            raise ValueError("a linked buffer stores compact observations: it needs their layout")
        return LinkedTransitions(size, batch_size, layout, device)
    transform = None if layout is None else CompactObservations(layout)
    return TensorDictReplayBuffer(storage=LazyTensorStorage(size, device=device), batch_size=batch_size,
                                  transform=transform)  # fmt: skip


ReplayBuffer = TensorDictReplayBuffer | LinkedTransitions


def add_batch(buffer: ReplayBuffer, data: TensorDictBase) -> None:
    """Store a collector batch (``[robots, steps]``): a linked buffer takes it as it is, a plain one flat."""
    data = data.select(*BUFFER_KEYS)
    buffer.extend(data if isinstance(buffer, LinkedTransitions) else data.reshape(-1))
