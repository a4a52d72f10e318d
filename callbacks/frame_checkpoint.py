"""Checkpoints on a frame cadence (Lightning's ``global_step`` counts optimiser steps, not frames)."""

from __future__ import annotations

from pathlib import Path

import lightning as L
from typing_extensions import override

from mute_slam.atomic import atomic_write, remove_stale_temporaries
from mute_slam.errors import DataError
from mute_slam.run_outputs import run_folder


class FrameCheckpoint(L.Callback):
    """Write ``checkpoints/last.ckpt`` every ``every`` frames and at the end, atomically (a kill at any moment
    leaves the previous checkpoint intact); with ``keep`` > 0 also ``checkpoints/frame_%05d.ckpt``, keeping
    the newest ``keep`` of them. Resume with ``mute-slam fit --config ... --ckpt_path last``.

    A checkpoint holds the sub-maps (boxes and tables), decoders, optimiser state, poses, keyframes, loop
    counters, random-number state and the position in the sequence.

    Args:
        every: frames between checkpoints.
        keep: numbered checkpoints to keep besides ``last.ckpt``.
    """

    def __init__(self, every: int = 10, keep: int = 0) -> None:
        if every < 1 or keep < 0:
            raise DataError(f"FrameCheckpoint needs every >= 1 and keep >= 0, got {every}, {keep}")
        self.every, self.keep = every, keep

    @staticmethod
    def folder(trainer) -> Path | None:
        run = run_folder(trainer)
        return None if run is None else run / "checkpoints"

    @override
    def on_fit_start(self, trainer, pl_module) -> None:
        folder = self.folder(trainer)
        if folder is not None:
            remove_stale_temporaries(folder, ".ckpt")

    @staticmethod
    def save(trainer, pl_module, path: Path) -> None:
        pl_module.slam_loop.synchronise()  # a mapping worker, if any, finishes first: one consistent state
        atomic_write(path, lambda tmp: trainer.save_checkpoint(tmp, weights_only=False))  # the full state

    @override
    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        folder = self.folder(trainer)
        if folder is None or (batch.index + 1) % self.every:
            return
        if self.keep:
            self.save(trainer, pl_module, folder / f"frame_{batch.index:05d}.ckpt")
            for old in sorted(folder.glob("frame_*.ckpt"))[: -self.keep]:
                old.unlink()
        self.save(trainer, pl_module, folder / "last.ckpt")

    @override
    def on_train_end(self, trainer, pl_module) -> None:
        folder = self.folder(trainer)
        if folder is not None:
            self.save(trainer, pl_module, folder / "last.ckpt")
