"""The RealSense source through librealsense's own software device (no camera): frames, intrinsics and depth
scale as injected; dropping when SLAM is slower than the camera; a live fit stopped by Ctrl-C."""

from __future__ import annotations

import json
import os
import signal
import threading
import time

import numpy as np
import pytest

from conftest import REPO
from mute_slam.data import SyntheticDataset
from mute_slam.data.live import LiveStream
from mute_slam.errors import DataError


def _pyrealsense2():
    from mute_slam.data.realsense import import_pyrealsense2

    try:
        return import_pyrealsense2()
    except DataError as error:
        pytest.skip(f"pyrealsense2 is not usable here: {error}")


@pytest.fixture(scope="module")
def frames():
    data = SyntheticDataset(scene="room", frames=8, width=80, height=60, seed=0, noise=True)
    return [data[i] for i in range(len(data))]


def test_camera_reads_the_injected_frames_with_the_device_intrinsics_and_depth_scale(frames):
    rs = _pyrealsense2()
    from realsense_device import SoftwareCamera

    from mute_slam.data.realsense import RealSenseCamera

    software = SoftwareCamera(rs, frames[:1], depth_units=0.00025)  # the same frame, again and again
    camera = RealSenseCamera(80, 60, 30, device=software.device)
    intrinsics = camera.start()
    done = threading.Event()
    player = software.play(done.is_set)
    try:
        assert intrinsics == frames[0].camera and camera.depth_scale == pytest.approx(0.00025)
        got = camera.read(0)
    finally:
        done.set()
        player.join()
        camera.stop()
    expected_rgb, expected_depth = software.raw(frames[0])
    assert np.array_equal(np.round(got.rgb.numpy() * 255).astype(np.uint8), expected_rgb)
    metres = expected_depth.astype(np.float32) * np.float32(camera.depth_scale)
    aligned = got.depth.numpy()
    # librealsense's alignment splats each depth pixel's footprint into the colour image (identity extrinsics
    # here): pixels come back as themselves or, at depth edges, a neighbour's value; a few are left empty.
    assert np.isclose(aligned, metres, atol=1e-6).mean() > 0.9
    padded = np.pad(metres, 1, mode="edge")
    nearest = np.min([np.abs(aligned - padded[1 + dv:61 + dv, 1 + du:81 + du]) for dv in (-1, 0, 1) for du in (-1, 0, 1)],
                     axis=0)
    filled = aligned > 0
    assert filled.mean() > 0.95 and nearest[filled].max() < 1e-6
    assert got.camera == frames[0].camera and got.depth.dtype == got.rgb.dtype


class FastSensor:
    """Frames every ``period`` seconds, as a camera does, whoever reads them."""

    def __init__(self, frames, period: float, fail_after: int | None = None) -> None:
        self.frames, self.period, self.fail_after = frames, period, fail_after

    def __call__(self, index):
        time.sleep(self.period)
        if self.fail_after is not None and index >= self.fail_after:
            raise OSError("camera unplugged")
        return self.frames[index % len(self.frames)]


def test_live_stream_keeps_the_newest_frame_and_counts_the_dropped(frames):
    stream = LiveStream(FastSensor(frames, 0.01), max_frames=4)
    seen = []
    for frame in stream:
        seen.append(frame.index)
        time.sleep(0.1)  # SLAM is ten times slower than the sensor
    assert seen == [0, 1, 2, 3] and stream.position == 4 and not stream.stopped
    assert stream.dropped >= 8  # about 9 frames arrive per processed one
    assert stream.received >= stream.position + stream.dropped


def test_live_stream_stops_and_reports_a_failed_sensor(frames):
    stream = LiveStream(FastSensor(frames, 0.01))
    for frame in stream:
        if frame.index == 2:
            stream.stop()
    assert stream.position == 3 and stream.stopped
    with pytest.raises(OSError, match="unplugged"):
        list(LiveStream(FastSensor(frames, 0.01, fail_after=3)))
    with pytest.raises(DataError, match="no frame for 0 s"):
        list(LiveStream(FastSensor(frames, 1.0), timeout=0.2))


def test_live_fit_drops_frames_and_stops_cleanly_on_ctrl_c(frames, tmp_path, monkeypatch, capsys):
    rs = _pyrealsense2()
    from realsense_device import SoftwareCamera

    from mute_slam.cli import main as cli
    from mute_slam.data import modules
    from mute_slam.data.realsense import RealSenseCamera

    software = SoftwareCamera(rs, frames, depth_units=0.001)
    monkeypatch.setattr(RealSenseCamera, "_find", lambda self, serial: software.device)
    streams = []
    monkeypatch.setattr(modules, "LiveStream", lambda *a, **k: streams.append(LiveStream(*a, **k)) or streams[-1])
    interrupted = threading.Event()

    def ctrl_c_after_three_frames():
        if streams and streams[0].position >= 3 and not interrupted.is_set():
            interrupted.set()
            os.kill(os.getpid(), signal.SIGINT)
        return bool(streams) and streams[0].stopped

    player = software.play(ctrl_c_after_three_frames)
    monkeypatch.chdir(tmp_path)
    # A shell that starts the tests in the background (``make test &``) leaves SIGINT ignored, and fit then
    # leaves Ctrl-C alone (it was not meant for it): the stream would never stop.
    restore = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        code = cli(["fit", "--config", str(REPO / "configs" / "realsense.yaml"), "--data.width=80", "--data.height=60",
                    "--model.mapping.first_iters=20", "--model.mapping.iters=5", "--model.tracking.iters=5",
                    "--model.tracking.border=4", f"--trainer.logger.init_args.save_dir={tmp_path / 'runs'}"])
    finally:
        signal.signal(signal.SIGINT, restore)
    player.join(timeout=10)
    assert code == 0 and interrupted.is_set()
    [run] = (tmp_path / "runs" / "realsense").glob("version_*")
    metrics = json.loads((run / "metrics.json").read_text())
    stream = streams[0]
    assert metrics["status"] == "stopped" and metrics["realtime"] is True
    assert metrics["frames"] == stream.position >= 3  # the frame in progress at Ctrl-C was finished
    assert metrics["dropped_frames"] == stream.dropped > 0
    stamps = np.loadtxt(run / "trajectory" / "estimated.tum")[:, 0]
    assert len(stamps) == metrics["frames"] and np.all(np.diff(stamps) > 0)  # the camera's own time stamps
    assert (run / "mesh" / "final.ply").is_file() and (run / "checkpoints" / "last.ckpt").is_file()
    assert f"stopped by Ctrl-C after {metrics['frames']} frames" in capsys.readouterr().out
