"""The tracking-loss warning: the rule on known losses, and on a real jump the tracker cannot follow."""

from __future__ import annotations

import warnings

import torch
import yaml

from conftest import REPO

from mute_slam.data import SyntheticDataset
from mute_slam.errors import DataWarning
from mute_slam.hooks import TrackingResult
from mute_slam.loops.tracking_watch import TrackingWatch
from mute_slam.run_config import instantiate
from mute_slam.structures import Camera, Frame


def _frame(index):
    camera = Camera(4, 3, 2.0, 2.0, 1.5, 1.0)
    return Frame(index, torch.zeros(3, 4, 3), torch.ones(3, 4), camera, source=f"depth/{index}.png")


def _result(loss):
    return TrackingResult(losses=[2 * loss, loss], iterations=2, seconds=0.0, pose=torch.eye(4))


def test_warns_once_when_the_loss_jumps_and_once_when_it_recovers():
    watch = TrackingWatch(factor=8.0, window=20, warmup=5)
    losses = [0.02, 0.03, 0.025, 0.02, 0.022, 0.021, 0.5, 0.6, 0.024, 0.03, 0.17, 0.18]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        flags = [watch.check(_frame(i), _result(loss)) for i, loss in enumerate(losses)]
    # median of the normal frames before 0.5 is 0.0215: 0.5 is 23x, 0.6 likewise; 0.17 is 7.5x: not lost
    assert flags == [False] * 6 + [True, True] + [False] * 4
    assert watch.lost_frames == [6, 7]
    messages = [str(w.message) for w in caught if issubclass(w.category, DataWarning)]
    assert len(messages) == 2
    assert messages[0].startswith("frame 6 (depth/6.png): tracking loss 0.5 is 23x the recent median (0.0215)")
    assert messages[1] == "frame 8 (depth/8.png): tracking loss back to normal after 2 suspect frame(s)"
    assert not TrackingWatch(factor=0).check(_frame(9), _result(100.0))  # off


def test_a_jump_of_half_a_metre_is_flagged(tmp_path):
    """Track frames 0-7 of the synthetic room, then hand the tracker frame 30 as the next frame (the camera
    jumped about half a metre): that frame's loss stands out from the normal ones."""
    config = yaml.safe_load((REPO / "configs" / "synthetic.yaml").read_text())
    config["model"]["mapping"].update(first_iters=30, iters=5, rays=500)
    config["model"]["relocalisation"] = {"enabled": False}  # the warning itself (tests/loops/test_relocalisation.py)
    model, _ = instantiate({key: config[key] for key in ("model", "submaps", "keyframes")})
    data = SyntheticDataset(scene="room", frames=200, width=80, height=60, seed=0, noise=True, root=tmp_path)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for position, index in enumerate([*range(8), 30]):
            frame = data[index]
            frame.index = position
            model.step(frame)
    messages = [str(w.message) for w in caught if issubclass(w.category, DataWarning)]
    assert model.slam_loop.tracking_watch.lost_frames == [8], messages
    assert messages and "tracking may be lost" in messages[0]
