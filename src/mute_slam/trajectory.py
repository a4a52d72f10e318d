"""The estimated trajectory of a run, beside the ground truth and time stamps of each frame."""

from __future__ import annotations

import bisect
import functools
import threading

import torch

from mute_slam.structures import Frame


def _locked(method):
    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        with self.lock:
            return method(self, *args, **kwargs)

    return wrapper


class Trajectory:
    """Camera-to-world poses by frame index; mapping and BA refine entries in place.

    Every method holds one lock, so a tracker and a mapper on two threads see whole updates.
    """

    def __init__(self) -> None:
        self.estimated: dict[int, torch.Tensor] = {}
        self.ground_truth: dict[int, torch.Tensor | None] = {}
        self.timestamps: dict[int, float] = {}
        self.lock = threading.RLock()

    def __len__(self) -> int:  # a single dict read: atomic
        return len(self.estimated)

    @_locked
    def record(self, frame: Frame, pose: torch.Tensor) -> None:
        self.estimated[frame.index] = pose.detach().clone()
        self.ground_truth[frame.index] = None if frame.pose is None else frame.pose.clone()
        self.timestamps[frame.index] = float(frame.timestamp)

    def pose(self, index: int) -> torch.Tensor:
        return self.estimated[index]

    @_locked
    def update(self, index: int, pose: torch.Tensor) -> None:
        self.estimated[index] = pose.detach().clone()

    @_locked
    def last(self, count: int) -> list[torch.Tensor]:
        """The ``count`` most recent estimated poses, oldest first."""
        return [self.estimated[i] for i in sorted(self.estimated)[-count:]]

    @_locked
    def propagate_keyframe_corrections(self, before: dict[int, torch.Tensor], keyframes: list[int]) -> None:
        """Keep each non-keyframe pose relative to the latest keyframe before it (whose old pose is in
        ``before``), so corrections of keyframe poses reach the whole trajectory."""
        keys = sorted(k for k in keyframes if k in before)
        if not keys:
            return
        for index in sorted(self.estimated):
            if index in before:
                continue
            at = bisect.bisect_right(keys, index) - 1
            if at < 0:
                continue
            k = keys[at]
            correction = self.estimated[k] @ torch.linalg.inv(before[k])
            self.estimated[index] = correction @ self.estimated[index]

    @_locked
    def known(self) -> torch.Tensor:
        """(N,) bool in :meth:`arrays` order: frames whose ground-truth pose is known (and finite)."""
        gt = [self.ground_truth[i] for i in sorted(self.estimated)]
        return torch.tensor([p is not None and bool(torch.isfinite(p).all()) for p in gt], dtype=torch.bool)

    def has_ground_truth(self) -> bool:
        return any(p is not None for p in self.ground_truth.values())

    @_locked
    def arrays(self):
        """(indices, timestamps, estimated (N, 4, 4), ground truth (N, 4, 4) with NaN where unknown)."""
        indices = sorted(self.estimated)
        nan = torch.full((4, 4), float("nan"))
        est = torch.stack([self.estimated[i] for i in indices]) if indices else torch.zeros(0, 4, 4)
        gt = torch.stack([self.ground_truth[i] if self.ground_truth[i] is not None else nan for i in indices]) \
            if indices else torch.zeros(0, 4, 4)
        return indices, [self.timestamps[i] for i in indices], est, gt

    @_locked
    def state_dict(self) -> dict:
        return {"estimated": self.estimated, "ground_truth": self.ground_truth, "timestamps": self.timestamps}

    @_locked
    def load_state_dict(self, state: dict) -> None:
        self.estimated = dict(state["estimated"])
        self.ground_truth = dict(state["ground_truth"])
        self.timestamps = dict(state["timestamps"])
