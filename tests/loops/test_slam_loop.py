"""The SLAM loop under a real Trainer: hook order, counters, resumable frame stream."""

from __future__ import annotations

import lightning as L

from typing_extensions import override

from mute_slam.callbacks import SLAMCallback
from mute_slam.data import SyntheticDataModule
from mute_slam.keyframing import Keyframing
from mute_slam.loops import BundleAdjustmentConfig, MappingConfig, TrackingConfig
from mute_slam.map.allocation import SubmapAllocation
from mute_slam.system import MuteSLAM


class Recorder(SLAMCallback):
    def __init__(self) -> None:
        self.events: list[tuple] = []

        self.iterations: dict[str, list[int]] = {"tracking": [], "mapping": [], "ba": []}

    @override
    def on_tracking_start(self, trainer, pl_module, frame):
        self.events.append(("tracking_start", frame.index))

    @override
    def on_tracking_end(self, trainer, pl_module, frame, result):
        self.events.append(("tracking_end", frame.index))
        self.iterations["tracking"].append(result.iterations)

    @override
    def on_mapping_start(self, trainer, pl_module, frame):
        self.events.append(("mapping_start", frame.index))

    @override
    def on_mapping_end(self, trainer, pl_module, frame, result):
        self.events.append(("mapping_end", frame.index))
        self.iterations["mapping"].append(result.iterations)

    @override
    def on_bundle_adjustment_start(self, trainer, pl_module, frame):
        self.events.append(("ba_start", frame.index))

    @override
    def on_bundle_adjustment_end(self, trainer, pl_module, frame, result):
        self.events.append(("ba_end", frame.index))
        self.iterations["ba"].append(result.iterations)

    @override
    def on_submap_added(self, trainer, pl_module, submap_index):
        self.events.append(("submap_added", submap_index))

    @override
    def on_keyframe_added(self, trainer, pl_module, frame_index):
        self.events.append(("keyframe_added", frame_index))


def _tiny_system() -> MuteSLAM:
    return MuteSLAM(
        tracking=TrackingConfig(iters=2, first_iters=5, rays=64),
        mapping=MappingConfig(every=2, iters=2, rays=128, first_iters=2),
        bundle_adjustment=BundleAdjustmentConfig(every=4, min_keyframes=2, keyframes=4, iters=1, rays=64),
        submaps=SubmapAllocation(threshold=0.99, expand=2.0),
        keyframes=Keyframing(every=2, pixels=256),
    )


def test_hooks_fire_in_the_documented_order(tmp_path):
    recorder = Recorder()
    trainer = L.Trainer(
        max_epochs=1, accelerator="cpu", logger=False, enable_checkpointing=False, enable_progress_bar=False,
        enable_model_summary=False, num_sanity_val_steps=0, default_root_dir=tmp_path,
        callbacks=[recorder],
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
    # What each phase reports to its end hook adds up to the loops' counters.
    assert recorder.iterations == {"tracking": [5, 2, 2, 2], "mapping": [2, 2, 2], "ba": [1]}
    assert sorted(system.state.trajectory.estimated) == [0, 1, 2, 3, 4]
    assert trainer.global_step == 7  # map-optimiser steps (6 mapping + 1 BA), not frames


def test_frame_stream_resumes_at_its_position(tmp_path):
    data = SyntheticDataModule(frames=4, width=32, height=24, root=str(tmp_path))
    stream = data.train_dataloader()
    first = [f.index for _, f in zip(range(2), stream)]
    state = stream.state_dict()
    again = SyntheticDataModule(frames=4, width=32, height=24, root=str(tmp_path)).train_dataloader()
    again.load_state_dict(state)
    assert first == [0, 1] and [f.index for f in again] == [2, 3] and len(again) == 4


class _SecondSubmapAt(SubmapAllocation):
    """The paper's first sub-map, then one more at frame ``at`` (over the first one's box) and no other."""

    def __init__(self, at: int) -> None:
        super().__init__()
        self.at, self.first = at, None

    def new_bound(self, multimap, frame, pose, generator):
        if len(multimap) == 0:
            self.first = super().new_bound(multimap, frame, pose, generator)
            return self.first
        return self.first.clone() if frame.index == self.at else None


def test_the_frame_that_creates_a_sub_map_maps_with_new_submap_iters(tmp_path):
    """A new sub-map's tables start empty: its frame's mapping run takes ``new_submap_iters``, the others
    ``iters`` (first frame: ``first_iters``)."""
    recorder = Recorder()
    trainer = L.Trainer(
        max_epochs=1, accelerator="cpu", logger=False, enable_checkpointing=False, enable_progress_bar=False,
        enable_model_summary=False, num_sanity_val_steps=0, default_root_dir=tmp_path, callbacks=[recorder],
    )
    system = MuteSLAM(
        tracking=TrackingConfig(iters=2, first_iters=2, rays=64),
        mapping=MappingConfig(every=2, iters=2, rays=128, first_iters=4, new_submap_iters=7),
        bundle_adjustment=BundleAdjustmentConfig(enabled=False),
        submaps=_SecondSubmapAt(3),
        keyframes=Keyframing(every=2, pixels=256),
    )
    trainer.fit(system, datamodule=SyntheticDataModule(frames=7, width=64, height=48, root=str(tmp_path)))
    mapping_frames = [value for event, value in recorder.events if event == "mapping_start"]
    assert dict(zip(mapping_frames, recorder.iterations["mapping"])) == {0: 4, 2: 2, 3: 7, 4: 2, 6: 2}
    assert len(system.scene.multimap) == 2
