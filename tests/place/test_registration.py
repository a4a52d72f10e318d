"""Place recognition and RGB-D registration against ground truth on synthetic frames."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from mute_slam.geometry import pose_gap
from mute_slam.keyframes import KeyframeStore
from mute_slam.place import PlaceDescriber, PlaceIndex, refine_point_to_plane, register
from mute_slam.structures import Frame
from mute_slam.synthetic.render import DEFAULT_CAMERA, render_frame
from mute_slam.synthetic.scene import build_scene
from mute_slam.synthetic.sensor import SensorModel
from mute_slam.synthetic.trajectory import camera_path

CAMERA = DEFAULT_CAMERA.scaled(320, 240)


@pytest.fixture(scope="module")
def apartment():
    scene = build_scene("apartment", seed=0)
    poses = torch.tensor(camera_path(scene, 400, seed=0), dtype=torch.float32)

    def frame(index: int) -> Frame:
        rgb, depth = render_frame(scene, poses[index], CAMERA, SensorModel(), torch.Generator().manual_seed(index))
        return Frame(index, rgb, depth, CAMERA, poses[index])

    return frame


@pytest.mark.parametrize("pair", [(200, 230), (300, 320)])
def test_registration_recovers_the_relative_pose_and_icp_refines_it(apartment, pair):
    """Two noisy views 0.4-0.6 m apart: PnP on ORB matches lands within centimetres, point-to-plane ICP on
    the keyframe's stored depth pixels within millimetres of the ground-truth relative pose."""
    reference, query = apartment(pair[0]), apartment(pair[1])
    describe = PlaceDescriber()
    keyframe = KeyframeStore().add(reference, 8192, torch.Generator().manual_seed(0))
    truth = torch.linalg.inv(reference.pose) @ query.pose
    pnp = register(describe(query), query, describe(reference))
    icp = register(describe(query), query, describe(reference), keyframe.points())
    assert pnp is not None and icp is not None and pnp.inliers >= 40
    pnp_t, pnp_r = pose_gap(truth, pnp.pose)
    icp_t, icp_r = pose_gap(truth, icp.pose)
    assert pnp_t < 0.06 and pnp_r < 2.0, (pnp_t, pnp_r)
    assert icp_t < 0.01 and icp_r < 0.5 and icp_t < pnp_t, (icp_t, icp_r, pnp_t)
    assert 0.003 < icp.icp_rmse < 0.02  # the sensor's depth noise, not a misfit


def test_point_to_plane_icp_converges_from_a_known_offset(apartment):
    """Noise-free depth: a 3 cm, 2 degree offset is undone to below a millimetre."""
    scene = build_scene("apartment", seed=0)
    pose = apartment(100).pose
    _, depth = render_frame(scene, pose, CAMERA)
    keyframe = KeyframeStore().add(Frame(0, torch.zeros(240, 320, 3), depth, CAMERA), 8192,
                                   torch.Generator().manual_seed(0))
    angle = np.radians(2.0)
    offset = torch.eye(4, dtype=torch.float64)
    offset[:3, :3] = torch.tensor([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    offset[:3, 3] = torch.tensor([0.02, -0.015, 0.015])
    refined, rmse, used = refine_point_to_plane(keyframe.points(), offset, depth, CAMERA)
    t, r = pose_gap(torch.eye(4), refined)
    assert t < 1e-3 and r < 0.05 and rmse < 1e-3 and used > 4000, (t, r, rmse, used)


def test_no_registration_without_overlap(apartment):
    """Views of different rooms share no place: too few consistent matches, no pose."""
    describe = PlaceDescriber()
    assert register(describe(apartment(390)), apartment(390), describe(apartment(0))) is None


def test_the_thumbnail_finds_the_nearest_keyframe_and_survives_a_checkpoint(apartment):
    describe, index = PlaceDescriber(), PlaceIndex()
    for k in range(0, 101, 10):
        index.add(describe(apartment(k)))
    best = index.candidates(describe(apartment(52)), 3)
    assert best[0][0].index == 50 and best[0][1] > best[1][1]
    assert sorted(p.index for p, _ in index.candidates(describe(apartment(52)), 5, before=30)) == [0, 10, 20]
    restored = PlaceIndex()
    restored.load_state_dict(index.state_dict())
    assert [p.index for p, _ in restored.candidates(describe(apartment(52)), 3)] == [p.index for p, _ in best]
