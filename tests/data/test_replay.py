"""A realtime replay serves what a live sensor would: the newest frame when SLAM asks, the rest dropped."""

from __future__ import annotations

import json
import subprocess
import sys

from mute_slam.data.replay import RealtimeReplay
from tests.conftest import REPO


class FakeClock:
    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now

    def sleep(self, seconds: float) -> None:
        self.now += seconds


def _serve(replay, clock, length, work_seconds):
    served, position = [], 0
    while position < length:
        position = replay.next_index(position)
        served.append(position)
        clock.now += work_seconds  # SLAM's time on the frame
        position += 1
    return served


def test_a_slow_consumer_gets_the_newest_frame_of_a_30_hz_sequence():
    clock = FakeClock()
    replay = RealtimeReplay(lambda i: 100.0 + i / 30.0, 12, clock, clock.sleep)
    served = _serve(replay, clock, 12, work_seconds=0.1)  # 3 frame periods per frame
    # Asked at 0.1 s, 0.2 s, ...: the newest frame by then; at 0.4 s frame 11 (0.367 s) is the last one.
    assert served == [0, 3, 6, 9, 11]
    assert replay.dropped == 7 and len(served) + replay.dropped == 12


def test_a_fast_consumer_waits_for_each_frame_and_drops_none():
    clock = FakeClock()
    replay = RealtimeReplay(lambda i: i / 30.0, 10, clock, clock.sleep)
    assert _serve(replay, clock, 10, work_seconds=0.01) == list(range(10))
    assert replay.dropped == 0 and abs(clock.now - (9 / 30.0 + 0.01)) < 1e-9  # it ran at the recorded rate


def test_fit_with_realtime_replay_records_processed_and_dropped_frames(tmp_path):
    frames = 20
    done = subprocess.run(
        [sys.executable, "-m", "mute_slam.cli", "fit", "--config", str(REPO / "configs" / "synthetic.yaml"),
         "--data.frames", str(frames), "--data.width", "64", "--data.height", "48", "--data.root",
         str(tmp_path / "cache"), "--data.realtime", "true", "--data.fps", "200", "--model.mapping.first_iters", "5",
         "--model.tracking.iters", "2", "--model.mapping.iters", "2", "--trainer.logger.init_args.save_dir",
         str(tmp_path / "runs")], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    folder = tmp_path / done.stdout.strip().splitlines()[-1].removeprefix("run folder: ")
    metrics = json.loads((folder / "metrics.json").read_text())
    # At 200 frames/s no CPU keeps up: frames are dropped, each one either processed or dropped (the last
    # frame is always served: it is the newest once the sequence has ended).
    assert metrics["realtime"] and metrics["dropped_frames"] > 0
    assert metrics["frames"] + metrics["dropped_frames"] == frames
    assert "dropped=" in done.stdout
