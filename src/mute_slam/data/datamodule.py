"""Lightning data modules: one per data set, each yielding frames in order, resumably."""

from __future__ import annotations

import lightning as L

from mute_slam.data.base import FrameDataset


class FrameStream:
    """Frames of a data set in order from ``position``; its state (the next frame) is checkpointed, so
    a resumed run continues at the right frame. After :meth:`stop` it yields no further frame, so the run
    ends as at the end of the sequence (Ctrl-C in ``mute-slam fit``)."""

    def __init__(self, dataset: FrameDataset) -> None:
        self.dataset, self.position = dataset, 0
        self.stopped = False

    def __len__(self) -> int:
        return len(self.dataset)

    def __iter__(self):
        while self.position < len(self.dataset) and not self.stopped:
            frame = self.dataset[self.position]
            self.position += 1
            yield frame

    def stop(self) -> None:
        self.stopped = True

    def state_dict(self) -> dict:
        return {"position": self.position}

    def load_state_dict(self, state: dict) -> None:
        self.position = int(state["position"])


class FrameDataModule(L.LightningDataModule):
    """Base: subclasses build their :class:`FrameDataset` in :meth:`make_dataset`, passing it
    :attr:`frame_options`, the options every data set takes (declared here once, with the data sets' defaults).

    Args:
        max_frames: stop after this many frames (after stride); None = all.
        stride: keep every ``stride``-th frame.
        resize: ``[width, height]`` to resize every frame to (colour bilinear, depth nearest); None = keep.
        crop_edge: pixels cut from every border after resizing (peers: ScanNet 10, TUM 8).
    """

    def __init__(self, max_frames: int | None = None, stride: int = 1, resize: tuple[int, int] | None = None,
                 crop_edge: int = 0) -> None:
        super().__init__()
        self.max_frames, self.stride, self.resize, self.crop_edge = max_frames, stride, resize, crop_edge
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

    def train_dataloader(self) -> FrameStream:
        if self._stream is None:
            self._stream = FrameStream(self.dataset)
        return self._stream
