"""The tracking-loss warning: the rule on known losses, on a real jump the tracker cannot follow, and the terms it
reads."""

from __future__ import annotations

import warnings

import pytest
import torch
import yaml

from conftest import REPO, use_field

from mute_slam.components import DepthLoss, FreeSpaceLoss, RGBLoss, TSDFLoss, TSDFRenderer
from mute_slam.data import SyntheticDataset
from mute_slam.errors import DataWarning
from mute_slam.hooks import TrackingResult
from mute_slam.loops.tracking_watch import TrackingWatch
from mute_slam.objective import Objective
from mute_slam.run_config import instantiate
from mute_slam.structures import Camera, Frame
from mute_slam.system import MuteSLAM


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


def test_it_reads_the_watched_terms_not_free_space():
    """A frame whose total loss jumps only through the free-space term (the camera entering space the map has
    not learned) is not lost; a jump in the watched terms is."""
    watch = TrackingWatch(factor=8.0, window=20, warmup=5)
    for i in range(6):
        assert not watch.check(_frame(i), TrackingResult([0.05, 0.04], 2, 0.0, torch.eye(4), watched=[0.03, 0.02]))
    free_space_only = TrackingResult([0.9, 0.8], 2, 0.0, torch.eye(4), watched=[0.03, 0.025])
    assert not watch.suspect(free_space_only) and not watch.check(_frame(6), free_space_only)
    assert watch.check(_frame(7), TrackingResult([0.9, 0.8], 2, 0.0, torch.eye(4), watched=[0.4, 0.3]))


def test_the_objective_reports_its_watched_terms():
    scene = MuteSLAM(renderer=TSDFRenderer(beta=25.0, perturb=False)).scene
    use_field(scene, lambda x: (((2.0 - x[:, 2]) / 0.06).clamp(-1, 1), torch.full((len(x), 3), 0.5)))
    scene.multimap.add_submap(torch.tensor([[-2.0, -2.0, 0.0], [2.0, 2.0, 3.0]]))
    generator = torch.Generator().manual_seed(0)
    directions = torch.cat([torch.rand(30, 2, generator=generator) * 0.4 - 0.2, torch.ones(30, 1)], dim=1)
    origins, rgb = torch.zeros(30, 3), torch.rand(30, 3, generator=generator)
    depth = 1.9 + 0.2 * torch.rand(30, generator=generator)  # off the wall: every term has a residual
    terms = [RGBLoss(5.0), DepthLoss(1.0), FreeSpaceLoss(10.0), TSDFLoss(200.0, 50.0)]
    objective = Objective(terms)
    with torch.no_grad():
        total = objective(scene, origins, directions, rgb, depth)
        output = scene.render(origins, directions, depth)
        values = [float(term(output, rgb, depth)) for term in terms]
    assert values[2] > 0.01 * float(total)  # free space is part of the total ...
    assert float(objective.last_watched) == pytest.approx(values[0] + values[1] + values[3], rel=1e-5)  # ... not watched
    assert float(total) == pytest.approx(sum(values), rel=1e-5)
    only_free_space = Objective([FreeSpaceLoss(10.0)])
    with torch.no_grad():
        value = only_free_space(scene, origins, directions, rgb, depth)
    assert float(only_free_space.last_watched) == float(value)  # nothing watched: the watch reads the total
