"""The Rerun viewer callback: a short run saves an .rrd that Rerun's own reader reads back with every entity
at every frame, the camera at the estimated poses and the meshes where they were due."""

from __future__ import annotations

import collections
import subprocess
import sys

import numpy as np
import pytest

from conftest import REPO
from mute_slam.trajectory_io import read_tum

FRAMES = 8
CALLBACKS = """trainer:
  callbacks:
    - class_path: mute_slam.callbacks.RerunViewer
      init_args: {save: viewer.rrd, image_width: 32, mesh_every: 4, mesh_voxel: 0.1}
    - class_path: mute_slam.callbacks.MeshCheckpoint
      init_args: {every: 0, voxel: 0.1, per_submap: false}
"""


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    pytest.importorskip("rerun", reason="rerun-sdk is in the test extra")
    tmp = tmp_path_factory.mktemp("viewer")
    (tmp / "callbacks.yaml").write_text(CALLBACKS)
    done = subprocess.run(
        [sys.executable, "-m", "mute_slam.cli", "fit", "--config", str(REPO / "configs" / "synthetic.yaml"),
         "--config", str(tmp / "callbacks.yaml"), "--data.frames", str(FRAMES), "--data.width", "64",
         "--data.height", "48", "--data.root", str(tmp / "cache"), "--model.mapping.first_iters", "10",
         "--model.tracking.iters", "3", "--model.mapping.iters", "3", "--trainer.logger.init_args.save_dir",
         str(tmp / "runs")], capture_output=True, text=True, cwd=tmp)
    assert done.returncode == 0, done.stderr[-3000:]
    return tmp / done.stdout.strip().splitlines()[-1].removeprefix("run folder: ")


def _read(path):
    """{entity: {frame: record batch row count}} and the camera translations by frame, via Rerun's reader."""
    from rerun.chunk import RrdReader

    frames, translations = collections.defaultdict(set), {}
    for chunk in RrdReader(path).stream():
        batch = chunk.to_record_batch()
        if "frame" not in batch.schema.names:
            continue
        steps = batch.column("frame").to_pylist()
        frames[chunk.entity_path] |= set(steps)
        column = "Transform3D:translation"
        if chunk.entity_path == "/world/camera" and column in batch.schema.names:
            for step, value in zip(steps, batch.column(column).to_pylist()):
                if value:
                    translations[step] = np.asarray(value[0])
    return frames, translations


def test_the_rrd_holds_every_entity_at_every_frame(run):
    frames, translations = _read(run / "viewer.rrd")
    every = set(range(FRAMES))
    for entity in ("/world/camera", "/world/camera/image", "/world/camera/image/rgb", "/world/camera/image/depth",
                   "/rendered/rgb", "/rendered/depth", "/world/trajectory/estimated",
                   "/world/trajectory/ground_truth", "/world/submaps"):
        assert frames[entity] == every, entity
    assert frames["/world/mesh"] == {3, 7}  # every 4 frames (the final one, frame 7, is logged there too)
    # The camera is where the run says it was.
    _, poses = read_tum(run / "trajectory" / "estimated.tum")
    for step in range(FRAMES):
        assert np.allclose(translations[step], poses[step, :3, 3], atol=1e-5)


def test_a_viewer_with_no_destination_is_an_error():
    from mute_slam.callbacks import RerunViewer
    from mute_slam.errors import DataError

    with pytest.raises(DataError, match="set save, spawn or connect"):
        RerunViewer(save=None)
