"""Tracking beside mapping: every frame is tracked and mapped, the map side keeps its per-frame order, the
tracker never runs more than ``max_lag`` frames ahead, and the trajectory is as good as a tracker's."""

from __future__ import annotations

import threading

import numpy as np
import pytest
import torch

from mute_slam.data import SyntheticDataset
from mute_slam.hooks import SLAMHooks
from mute_slam.keyframing import Keyframing
from mute_slam.loops import BundleAdjustmentConfig, ConcurrencyConfig, MappingConfig, TrackingConfig
from mute_slam.metrics import absolute_trajectory_error
from mute_slam.system import MuteSLAM

FRAMES = 12


class Recorder(SLAMHooks):
    def __init__(self) -> None:
        self.events: list[tuple[str, int, str]] = []
        self.lock = threading.Lock()

    def _add(self, name: str, index: int) -> None:
        with self.lock:
            self.events.append((name, index, threading.current_thread().name))

    def on_tracking_start(self, frame):
        self._add("tracking_start", frame.index)

    def on_mapping_start(self, frame):
        self._add("mapping_start", frame.index)

    def on_mapping_end(self, frame, result):
        self._add("mapping_end", frame.index)

    def on_keyframe_added(self, frame_index):
        self._add("keyframe_added", frame_index)


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    return SyntheticDataset("room", frames=FRAMES, width=160, height=120, root=tmp_path_factory.mktemp("synthetic"))


def _run(frames, concurrency: ConcurrencyConfig):
    torch.manual_seed(0)
    system = MuteSLAM(
        tracking=TrackingConfig(iters=10, rays=500),
        mapping=MappingConfig(every=2, iters=10, rays=1000, first_iters=60, lr_pose=2e-4),
        bundle_adjustment=BundleAdjustmentConfig(every=8, min_keyframes=4, keyframes=8, iters=3, rays=1000),
        keyframes=Keyframing(every=1),  # every frame: keyframe_added marks the end of its map side
        concurrency=concurrency,
    )
    recorder = Recorder()
    for index in range(len(frames)):
        system.step(frames[index], recorder)
    system.slam_loop.close()
    return system, recorder


def test_concurrent_tracking_maps_every_frame_in_order_and_tracks_well(frames):
    system, recorder = _run(frames, ConcurrencyConfig(enabled=True, max_lag=1))
    events = recorder.events
    assert sorted(system.state.trajectory.estimated) == list(range(FRAMES))
    assert system.state.keyframes.indices == list(range(FRAMES))
    mapped = [i for name, i, _ in events if name == "mapping_start"]
    assert mapped == [0, 2, 4, 6, 8, 10]
    assert [name for name, _, _ in events if name.startswith("mapping")] == ["mapping_start", "mapping_end"] * 6
    # Frames after the first are mapped on the worker thread, tracked on this one.
    assert {thread for name, i, thread in events if name == "mapping_start" and i > 0} == {"mute-slam-mapping"}
    assert {thread for name, _, thread in events if name == "tracking_start"} == {threading.current_thread().name}
    # max_lag 1: when frame k is tracked, the map side of frame k - 1 is done.
    for position, (name, index, _) in enumerate(events):
        if name == "tracking_start":
            done = [i for n, i, _ in events[:position] if n == "keyframe_added"]
            assert max(done) >= index - 1, (index, done)
    _, _, estimated, truth = system.state.trajectory.arrays()
    ate = absolute_trajectory_error(estimated[:, :3, 3].numpy(), truth[:, :3, 3].numpy()).rmse
    untracked = absolute_trajectory_error(np.repeat(truth[:1, :3, 3].numpy(), FRAMES, 0), truth[:, :3, 3].numpy()).rmse
    assert ate < 0.3 * untracked, (ate, untracked)


def test_state_dict_waits_for_the_worker(frames):
    threads = torch.get_num_threads()
    system = MuteSLAM(tracking=TrackingConfig(iters=2, rays=200), mapping=MappingConfig(every=1, iters=3, rays=500,
                      first_iters=5), concurrency=ConcurrencyConfig(enabled=True, max_lag=3))
    for index in range(4):
        system.step(frames[index])
    state = system.slam_loop.state_dict()  # a checkpoint sees every tracked frame mapped
    assert system.slam_loop.worker.pending == 0
    assert state["mapping"]["runs"] == 4
    system.slam_loop.close()
    assert system.slam_loop.worker is None
    assert torch.get_num_threads() == threads  # the cores split between tracker and worker are given back


def test_concurrent_fit_under_a_trainer_checkpoints_a_consistent_state(tmp_path):
    # Under a Trainer the worker steps Adam itself (Lightning's wrapper belongs to the training step) and
    # FrameCheckpoint waits for it, so a checkpoint holds every tracked frame mapped.
    import lightning as L

    from mute_slam.callbacks import FrameCheckpoint
    from mute_slam.data import SyntheticDataModule

    saved: list[dict] = []

    class Recording(FrameCheckpoint):
        def save(self, trainer, pl_module, path):
            super().save(trainer, pl_module, path)
            saved.append({"frames": len(pl_module.state.trajectory), "pending": pl_module.slam_loop.worker.pending
                          if pl_module.slam_loop.worker else 0})

    system = MuteSLAM(tracking=TrackingConfig(iters=2, rays=200),
                      mapping=MappingConfig(every=1, iters=2, rays=300, first_iters=3),
                      bundle_adjustment=BundleAdjustmentConfig(enabled=False),
                      concurrency=ConcurrencyConfig(enabled=True, max_lag=3))
    logger = L.pytorch.loggers.CSVLogger(tmp_path)
    trainer = L.Trainer(max_epochs=1, accelerator="cpu", logger=logger, enable_checkpointing=False,
                        enable_progress_bar=False, enable_model_summary=False, num_sanity_val_steps=0,
                        callbacks=[Recording(every=2)])
    trainer.fit(system, datamodule=SyntheticDataModule(frames=6, width=64, height=48, root=str(tmp_path / "c")))
    assert sorted(system.state.trajectory.estimated) == list(range(6))
    assert system.slam_loop.mapping.progress.runs == 6
    assert system.slam_loop.mapping.progress.iterations == 3 + 5 * 2
    decoder_weight = system.scene.decoder_parameters()[0]
    assert int(system.map_optimiser.optimizer.state[decoder_weight]["step"]) == 3 + 5 * 2
    assert saved and all(s["pending"] == 0 for s in saved)
    assert (tmp_path / "lightning_logs" / "version_0" / "checkpoints" / "last.ckpt").is_file()


def test_concurrent_fit_from_the_command_line(tmp_path):
    # The CLI builds the encoder factory with jsonargparse (it holds a lock, which the tracker's view of the scene
    # must share, not copy), and its image callback renders beside the worker.
    import json
    import subprocess
    import sys

    from conftest import REPO
    from mute_slam.trajectory_io import read_tum

    command = [sys.executable, "-m", "mute_slam.cli", "fit", "--config", str(REPO / "configs" / "synthetic.yaml"),
               "--data.frames", "6", "--data.width", "64", "--data.height", "48", "--data.root", str(tmp_path / "c"),
               "--model.concurrency.enabled", "true", "--model.mapping.first_iters", "5", "--model.tracking.iters", "3",
               "--model.mapping.iters", "3", "--model.bundle_adjustment.enabled", "false",
               "--trainer.logger.init_args.save_dir", str(tmp_path / "runs")]
    done = subprocess.run(command, capture_output=True, text=True, cwd=tmp_path, check=False)
    assert done.returncode == 0, done.stderr[-3000:]
    run = tmp_path / done.stdout.strip().splitlines()[-1].removeprefix("run folder: ")
    metrics = json.loads((run / "metrics.json").read_text())
    assert metrics["status"] == "finished" and metrics["frames"] == 6
    assert len(read_tum(run / "trajectory" / "estimated.tum")[0]) == 6
