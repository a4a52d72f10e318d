"""A progress bar that counts frames (one batch is one frame) and shows frames/s, the ETA and the sub-maps."""

from __future__ import annotations

from lightning.pytorch.callbacks import TQDMProgressBar
from typing_extensions import override


class FrameProgressBar(TQDMProgressBar):
    """Lightning's TQDM bar reading ``Frames: 12/37 [..., 0.8frame/s, submaps=2]``: the frame count of the
    sequence (a resumed run starts at its checkpoint's frame; a realtime replay adds ``dropped=N``), no epoch
    and no logger version. It closes before an error is printed, so the message gets a line of its own."""

    @property
    @override
    def train_description(self) -> str:
        return "Frames"

    @override
    def init_train_tqdm(self):
        bar = super().init_train_tqdm()
        bar.unit = "frame"
        return bar

    @override
    def on_train_start(self, trainer, pl_module) -> None:
        super().on_train_start(trainer, pl_module)
        self._count_frames(trainer, pl_module)

    @override
    def on_train_epoch_start(self, trainer, pl_module) -> None:
        self._count_frames(trainer, pl_module)  # (Lightning skips this hook when it resumes mid-epoch)

    def _count_frames(self, trainer, pl_module) -> None:
        data = trainer.datamodule
        bar = self.train_progress_bar
        bar.reset(total=getattr(data, "frame_count", None))
        bar.n = bar.initial = pl_module.slam_loop.frames_done  # the rate counts this run's frames only
        bar.refresh()

    @override
    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        bar = self._train_progress_bar
        if bar is not None and self._should_update(batch.index + 1, bar.total):
            bar.n = batch.index + 1
            bar.set_postfix(self.get_metrics(trainer, pl_module))

    @override
    def get_metrics(self, trainer, pl_module) -> dict:
        shown = {"submaps": len(pl_module.scene.multimap)}
        if getattr(trainer.datamodule, "realtime", False):
            shown["dropped"] = trainer.datamodule.dropped
        return shown

    @override
    def on_exception(self, trainer, pl_module, exception: BaseException) -> None:
        if self._train_progress_bar is not None:
            self._train_progress_bar.close()
