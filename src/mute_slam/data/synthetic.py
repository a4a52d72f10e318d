"""The embedded default data: a synthetic sequence generated on first use and cached on disk."""

from __future__ import annotations

import fcntl
from pathlib import Path
from typing import Literal

from mute_slam.data.replica import ReplicaDataset
from mute_slam.native import cache_root
from mute_slam.synthetic.sequence import SequenceSpec, mesh_is_current, write_ground_truth_mesh, write_sequence


def synthetic_cache_dir() -> Path:
    return cache_root() / "synthetic"


def _render_once(spec: SequenceSpec, folder: Path) -> None:
    """Render the sequence (or only its ground-truth mesh, when an older version wrote it) unless another
    process (a parallel benchmark run) has just done it: writers take turns on a lock file, and a finished
    folder is never replaced while somebody reads it."""
    folder.parent.mkdir(parents=True, exist_ok=True)
    with open(folder.with_name(f".{folder.name}.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (folder / "sequence.json").is_file():
            write_sequence(spec, folder, overwrite=True)  # replaces an incomplete folder only
        elif not mesh_is_current(folder):
            write_ground_truth_mesh(spec, folder)


class SyntheticDataset(ReplicaDataset):
    """A procedural scene (``room`` or ``apartment``) with exact ground truth, needing no download.

    The sequence is rendered once into a folder under ``root`` (Replica layout, see :func:`write_sequence`)
    and read back like any Replica sequence, so SLAM sees exactly what ``mute-slam synth`` writes.

    Args:
        scene: ``room`` (one room) or ``apartment`` (three rooms, needs several sub-maps).
        frames: frames to render.
        width, height: image size.
        seed: scene, trajectory and noise seed.
        noise: apply the RGB-D sensor model.
        path: ``default`` or ``loop`` (a closed tour that crosses itself; see ``mute-slam synth --path``).
        root: where sequences are cached (default ``$MUTE_SLAM_CACHE/synthetic`` or
            ``~/.cache/mute_slam/synthetic``).
        stride, max_frames, resize, crop_edge: see :class:`FrameDataset`.
    """

    def __init__(
        self,
        scene: Literal["room", "apartment"] = "room",
        frames: int = 300,
        width: int = 640,
        height: int = 480,
        seed: int = 0,
        noise: bool = True,
        root: str | Path | None = None,
        path: Literal["default", "loop"] = "default",
        stride: int = 1,
        max_frames: int | None = None,
        resize: tuple[int, int] | None = None,
        crop_edge: int = 0,
    ) -> None:
        self.spec = SequenceSpec(scene, frames, width, height, seed, noise, path)
        folder = Path(root or synthetic_cache_dir()) / self.spec.key()
        if not (folder / "sequence.json").is_file() or not mesh_is_current(folder):
            _render_once(self.spec, folder)
        super().__init__(folder, stride=stride, max_frames=max_frames, resize=resize, crop_edge=crop_edge)
