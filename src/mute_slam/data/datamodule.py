"""Lightning data modules: one per data set, each yielding frames in order, resumably."""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import lightning as L

from mute_slam.data.base import FrameDataset
from mute_slam.data.replica import REPLICA_DEPTH_SCALE, ReplicaDataset
from mute_slam.data.synthetic import SyntheticDataset


class FrameStream:
    """Frames of a data set in order from ``position``; its state (the next frame) is checkpointed, so
    a resumed run continues at the right frame."""

    def __init__(self, dataset: FrameDataset) -> None:
        self.dataset, self.position = dataset, 0

    def __len__(self) -> int:
        return len(self.dataset)

    def __iter__(self):
        while self.position < len(self.dataset):
            frame = self.dataset[self.position]
            self.position += 1
            yield frame

    def state_dict(self) -> dict:
        return {"position": self.position}

    def load_state_dict(self, state: dict) -> None:
        self.position = int(state["position"])


class FrameDataModule(L.LightningDataModule):
    """Base: subclasses build their :class:`FrameDataset` in :meth:`make_dataset`."""

    def __init__(self, max_frames: int | None = None, stride: int = 1) -> None:
        super().__init__()
        self.max_frames, self.stride = max_frames, stride
        self._dataset: FrameDataset | None = None
        self._stream: FrameStream | None = None

    def make_dataset(self) -> FrameDataset:
        raise NotImplementedError

    @property
    def dataset(self) -> FrameDataset:
        if self._dataset is None:
            self._dataset = self.make_dataset()
        return self._dataset

    def setup(self, stage: str | None = None) -> None:
        # Build (and for synthetic data, render) the sequence before the first frame's clock starts.
        _ = self.dataset

    def transfer_batch_to_device(self, batch, device, dataloader_idx):
        # Lightning's generic mover rejects frozen dataclasses (the Camera); frames move themselves.
        return batch.to(device)

    def train_dataloader(self) -> FrameStream:
        if self._stream is None:
            self._stream = FrameStream(self.dataset)
        return self._stream


class SyntheticDataModule(FrameDataModule):
    """The embedded synthetic scenes (generated on first use, cached under ``root``).

    Args:
        scene: ``room`` or ``apartment``.
        frames: frames to render.
        width, height: image size.
        seed: scene, trajectory and noise seed.
        noise: sensor model on or off.
        root: cache folder (default ``~/.cache/mute_slam/synthetic``).
        max_frames: stop after this many frames.
        stride: keep every ``stride``-th frame.
    """

    def __init__(self, scene: Literal["room", "apartment"] = "room", frames: int = 300, width: int = 320,
                 height: int = 240, seed: int = 0, noise: bool = True, root: str | None = None,
                 max_frames: int | None = None, stride: int = 1) -> None:
        super().__init__(max_frames, stride)
        self.scene, self.frames, self.width, self.height = scene, frames, width, height
        self.seed, self.noise, self.root = seed, noise, root

    def make_dataset(self) -> FrameDataset:
        return SyntheticDataset(self.scene, self.frames, self.width, self.height, self.seed, self.noise,
                                self.root, self.stride, self.max_frames)


class ReplicaDataModule(FrameDataModule):
    """A Replica sequence (NICE-SLAM layout) or a sequence written by ``mute-slam synth``.

    Args:
        root: the sequence folder (with ``results/`` and ``traj.txt``).
        depth_scale: raw depth units per metre when no cam_params.json is found.
        max_frames: stop after this many frames.
        stride: keep every ``stride``-th frame.
    """

    def __init__(self, root: str = "data/Replica/room0", depth_scale: float = REPLICA_DEPTH_SCALE,
                 max_frames: int | None = None, stride: int = 1) -> None:
        super().__init__(max_frames, stride)
        self.root, self.depth_scale = root, depth_scale

    def make_dataset(self) -> FrameDataset:
        return ReplicaDataset(Path(self.root), depth_scale=self.depth_scale, stride=self.stride,
                              max_frames=self.max_frames)
