"""Relocalisation: frames dropped from the synthetic apartment make the camera jump 0.4 m; tracking alone
loses it, place recognition on the keyframes gives the pose back."""

from __future__ import annotations

import warnings

import pytest
import torch
import yaml

from conftest import REPO

from mute_slam.data import SyntheticDataset
from mute_slam.errors import DataWarning
from mute_slam.run_config import instantiate

KEEP = [*range(10), 30, 31]  # frames 10-29 dropped: 0.4 m along the path


def _run(data, enabled: bool):
    torch.manual_seed(0)
    config = yaml.safe_load((REPO / "configs" / "synthetic.yaml").read_text())
    config["model"]["mapping"].update(first_iters=30, iters=5, rays=500)
    config["model"]["relocalisation"] = {"enabled": enabled}
    config["model"]["loop_closure"] = {"enabled": enabled}  # off: no keyframe is described
    model, _ = instantiate({key: config[key] for key in ("model", "submaps", "keyframes")})
    errors = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for position, index in enumerate(KEEP):
            frame = data[index]
            frame.index = position
            model.step(frame)
            errors.append(float((model.state.trajectory.pose(position)[:3, 3] - frame.pose[:3, 3]).norm()))
    return model, errors, [str(w.message) for w in caught if issubclass(w.category, DataWarning)]


@pytest.fixture(scope="module")
def apartment(tmp_path_factory):
    return SyntheticDataset(scene="apartment", frames=32, width=160, height=120, seed=0, noise=True,
                            root=tmp_path_factory.mktemp("cache"))


def test_a_jump_is_relocalised_against_a_keyframe(apartment):
    model, errors, messages = _run(apartment, enabled=True)
    assert model.slam_loop.relocaliser.relocalised == [10], messages
    assert model.slam_loop.tracking_watch.lost_frames == []
    assert max(errors[10:]) < 0.05, errors  # back on the ground truth, and tracking goes on from there
    assert any("relocalised against keyframe" in m for m in messages)
    assert len(model.state.places) == len(model.state.keyframes)


def test_without_relocalisation_the_jump_is_lost(apartment):
    model, errors, _ = _run(apartment, enabled=False)
    assert model.slam_loop.tracking_watch.lost_frames == [10, 11]
    assert min(errors[10:]) > 0.2, errors
    assert len(model.state.places) == 0
