"""Lightning data modules: one per data set, each yielding frames in order, resumably."""

from __future__ import annotations

import lightning as L

from mute_slam.data.base import FrameDataset
from mute_slam.data.replay import RealtimeReplay
from mute_slam.errors import DataError


class FrameStream:
    """Frames of a data set in order from ``position``; its state (the next frame, frames dropped) is
    checkpointed, so a resumed run continues at the right frame. With a :class:`RealtimeReplay` it serves the
    frames a live sensor would have (dropping those SLAM was too slow for). After :meth:`stop` it yields no
    further frame, so the run ends as at the end of the sequence (Ctrl-C in ``mute-slam fit``)."""

    def __init__(self, dataset: FrameDataset, replay: RealtimeReplay | None = None) -> None:
        self.dataset, self.position, self.replay = dataset, 0, replay
        self.stopped = False

    def __len__(self) -> int:
        return len(self.dataset)

    @property
    def dropped(self) -> int:
        return 0 if self.replay is None else self.replay.dropped

    def __iter__(self):
        while self.position < len(self.dataset) and not self.stopped:
            if self.replay is not None:
                self.position = self.replay.next_index(self.position)
            frame = self.dataset[self.position]
            self.position += 1
            yield frame

    def stop(self) -> None:
        self.stopped = True

    def state_dict(self) -> dict:
        return {"position": self.position, "dropped": self.dropped}

    def load_state_dict(self, state: dict) -> None:
        self.position = int(state["position"])
        if self.replay is not None:
            self.replay.dropped = int(state.get("dropped", 0))


class FrameDataModule(L.LightningDataModule):
    """Base: subclasses build their :class:`FrameDataset` in :meth:`make_dataset`, passing it
    :attr:`frame_options`, the options every data set takes (declared here once, with the data sets' defaults).

    Args:
        max_frames: stop after this many frames (after stride); None = all.
        stride: keep every ``stride``-th frame.
        resize: ``[width, height]`` to resize every frame to (colour bilinear, depth nearest); None = keep.
        crop_edge: pixels cut from every border after resizing (peers: ScanNet 10, TUM 8).
        realtime: replay at the recorded rate as a live sensor would deliver it: frames SLAM is too slow for
            are dropped (counted in the progress bar and ``metrics.json``).
        fps: the replay rate of a data set without time stamps (Replica, the synthetic scenes).
    """

    def __init__(self, max_frames: int | None = None, stride: int = 1, resize: tuple[int, int] | None = None,
                 crop_edge: int = 0, realtime: bool = False, fps: float = 30.0) -> None:
        super().__init__()
        if fps <= 0:
            raise DataError(f"data.fps must be > 0, got {fps}")
        self.max_frames, self.stride, self.resize, self.crop_edge = max_frames, stride, resize, crop_edge
        self.realtime, self.fps = realtime, fps
        self._dataset: FrameDataset | None = None
        self._stream: FrameStream | None = None

    @property
    def frame_options(self) -> dict:
        return {"stride": self.stride, "max_frames": self.max_frames, "resize": self.resize,
                "crop_edge": self.crop_edge}

    def make_dataset(self) -> FrameDataset:
        raise NotImplementedError

    @property
    def dataset(self) -> FrameDataset:
        if self._dataset is None:
            self._dataset = self.make_dataset()
        return self._dataset

    @property
    def frame_count(self) -> int | None:
        """Frames the run will process (None where unknown: a live source)."""
        return len(self.dataset)

    @property
    def gt_mesh_path(self):
        """The data set's ground-truth mesh, if it has one (``metrics.json`` records it for ``eval``)."""
        return self.dataset.gt_mesh_path

    def setup(self, stage: str | None = None) -> None:
        # Build (and for synthetic data, render) the sequence before the first frame's clock starts.
        _ = self.dataset

    def transfer_batch_to_device(self, batch, device, dataloader_idx):
        # Lightning's generic mover rejects frozen dataclasses (the Camera); frames move themselves.
        return batch.to(device)

    def request_stop(self) -> None:
        """End the run after the frame in progress (its outputs are written as at the end of the sequence)."""
        self.train_dataloader().stop()

    @property
    def stopped(self) -> bool:
        return self._stream is not None and self._stream.stopped

    @property
    def dropped(self) -> int:
        """Frames a realtime replay dropped so far (0 otherwise)."""
        return 0 if self._stream is None else self._stream.dropped

    def train_dataloader(self) -> FrameStream:
        if self._stream is None:
            data = self.dataset
            replay = RealtimeReplay(lambda i: data.seconds(i, self.fps), len(data)) if self.realtime else None
            self._stream = FrameStream(data, replay)
        return self._stream
