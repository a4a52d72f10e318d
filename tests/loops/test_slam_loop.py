"""The SLAM loop under a real Trainer: hook order, counters, resumable frame stream."""

from __future__ import annotations

import lightning as L

from mute_slam.callbacks import Keyframing, SLAMCallback, SubmapAllocation
from mute_slam.data import SyntheticDataModule
from mute_slam.loops import BundleAdjustmentConfig, MappingConfig, TrackingConfig
from mute_slam.system import MuteSLAM


class Recorder(SLAMCallback):
    def __init__(self) -> None:
        self.events: list[tuple] = []

    def _frame(name):  # noqa: N805 - hook factory
        def hook(self, trainer, pl_module, frame):
            self.events.append((name, frame.index))

        return hook

    on_tracking_start, on_tracking_end = _frame("tracking_start"), _frame("tracking_end")
    on_mapping_start, on_mapping_end = _frame("mapping_start"), _frame("mapping_end")
    on_bundle_adjustment_start = _frame("ba_start")
    on_bundle_adjustment_end = _frame("ba_end")

    def on_submap_added(self, trainer, pl_module, submap_index):
        self.events.append(("submap_added", submap_index))

    def on_keyframe_added(self, trainer, pl_module, frame_index):
        self.events.append(("keyframe_added", frame_index))


def _tiny_system() -> MuteSLAM:
    return MuteSLAM(
        tracking=TrackingConfig(iters=2, first_iters=5, rays=64),
        mapping=MappingConfig(every=2, iters=2, rays=128, first_iters=2),
        bundle_adjustment=BundleAdjustmentConfig(every=4, min_keyframes=2, keyframes=4, iters=1, rays=64),
    )


def test_hooks_fire_in_the_documented_order(tmp_path):
    recorder = Recorder()
    trainer = L.Trainer(
        max_epochs=1, accelerator="cpu", logger=False, enable_checkpointing=False, enable_progress_bar=False,
        enable_model_summary=False, num_sanity_val_steps=0, default_root_dir=tmp_path,
        callbacks=[recorder, SubmapAllocation(threshold=0.99, expand=2.0), Keyframing(every=2, pixels=256)],
    )
    system = _tiny_system()
    trainer.fit(system, datamodule=SyntheticDataModule(frames=5, width=64, height=48, root=str(tmp_path)))
    expected = [
        ("submap_added", 0), ("mapping_start", 0), ("mapping_end", 0), ("keyframe_added", 0),
        ("tracking_start", 1), ("tracking_end", 1),
        ("tracking_start", 2), ("tracking_end", 2), ("mapping_start", 2), ("mapping_end", 2), ("keyframe_added", 2),
        ("tracking_start", 3), ("tracking_end", 3),
        ("tracking_start", 4), ("tracking_end", 4), ("mapping_start", 4), ("mapping_end", 4), ("keyframe_added", 4),
        ("ba_start", 4), ("ba_end", 4),
    ]
    assert recorder.events == expected
    loop = system.slam_loop.state_dict()
    assert loop["frames_done"] == 5
    assert loop["tracking"] == {"runs": 4, "iterations": 5 + 3 * 2}  # frame 1 runs first_iters
    assert loop["mapping"] == {"runs": 3, "iterations": 6} and loop["bundle_adjustment"] == {"runs": 1, "iterations": 1}
    assert sorted(system.trajectory.estimated) == [0, 1, 2, 3, 4]
    assert trainer.global_step == 7  # map-optimiser steps (6 mapping + 1 BA), not frames


def test_frame_stream_resumes_at_its_position(tmp_path):
    data = SyntheticDataModule(frames=4, width=32, height=24, root=str(tmp_path))
    stream = data.train_dataloader()
    first = [f.index for _, f in zip(range(2), stream)]
    state = stream.state_dict()
    again = SyntheticDataModule(frames=4, width=32, height=24, root=str(tmp_path)).train_dataloader()
    again.load_state_dict(state)
    assert first == [0, 1] and [f.index for f in again] == [2, 3] and len(again) == 4
