"""A progress bar that counts frames (one batch is one frame) and shows frames/s and the ETA."""

from __future__ import annotations

from lightning.pytorch.callbacks import TQDMProgressBar
from typing_extensions import override


class FrameProgressBar(TQDMProgressBar):
    """Lightning's TQDM bar with the unit "frame", so its rate reads frames/s."""

    @override
    def init_train_tqdm(self):
        bar = super().init_train_tqdm()
        bar.unit = "frame"
        return bar
