"""Every loader reads back a fixture written in its layout: same frames, metres, intrinsics and poses."""

from __future__ import annotations

import numpy as np
import pytest

from mute_slam.data import (
    ApartmentDataset,
    FolderDataset,
    ScanNetDataset,
    SevenScenesDataset,
    SyntheticDataset,
    TUMDataset,
)
from mute_slam.structures import Camera
from tests.data.layouts import (
    write_apartment,
    write_folder,
    write_scannet,
    write_seven_scenes,
    write_tum_sequence,
)

FRAMES = 12  # more than 10, so "10.png" sorting before "2.png" would show


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    data = SyntheticDataset("room", frames=FRAMES, width=64, height=48, noise=False,
                            root=tmp_path_factory.mktemp("synthetic"))
    return [data[i] for i in range(len(data))]


def assert_same_frames(dataset, source, depth_step: float, rgb_tol: float = 0.01, camera: Camera | None = None):
    assert len(dataset) == len(source)
    for i in (0, 5, FRAMES - 1):
        got, want = dataset[i], source[i]
        cam = camera or want.camera
        assert (got.camera.width, got.camera.height) == (cam.width, cam.height)
        assert [got.camera.fx, got.camera.fy, got.camera.cx, got.camera.cy] == pytest.approx(
            [cam.fx, cam.fy, cam.cx, cam.cy], abs=1e-5)
        valid = got.depth > 0
        assert valid.float().mean() > 0.9
        assert float((got.depth - want.depth)[valid].abs().max()) <= depth_step / 2 + 1e-6
        assert float((got.rgb - want.rgb).abs().mean()) < rgb_tol
        np.testing.assert_allclose(got.pose.numpy(), want.pose.numpy(), atol=1e-5)


@pytest.mark.parametrize("frames_level", [False, True])
def test_scannet(tmp_path, source, frames_level):
    root = write_scannet(tmp_path / "scene0000_00", source, frames_level)
    assert_same_frames(ScanNetDataset(root), source, 1e-3, rgb_tol=0.03)  # colour went through 2x + JPEG


def test_scannet_frames_with_inf_pose_have_no_ground_truth(tmp_path, source):
    root = write_scannet(tmp_path / "scene", source)
    (root / "pose" / "3.txt").write_text("\n".join(["-inf -inf -inf -inf"] * 4))
    data = ScanNetDataset(root)
    assert len(data) == FRAMES and data[3].pose is None and data[4].pose is not None


def test_tum(tmp_path, source):
    cam = source[0].camera
    root = write_tum_sequence(tmp_path / "tum", source)
    data = TUMDataset(root, intrinsics=[cam.fx, cam.fy, cam.cx, cam.cy], distortion=[])
    assert_same_frames(data, source, 1 / 5000)  # the nearest mocap sample wins over the decoy
    assert data[1].timestamp == pytest.approx(1305031102.0 + 1 / 30.0, abs=1e-6)


def test_tum_without_groundtruth_has_no_poses(tmp_path, source):
    cam = source[0].camera
    root = write_tum_sequence(tmp_path / "tum", source)
    (root / "groundtruth.txt").unlink()
    data = TUMDataset(root, intrinsics=[cam.fx, cam.fy, cam.cx, cam.cy], distortion=[])
    assert len(data) == FRAMES and data[0].pose is None


def test_apartment(tmp_path, source):
    root = write_apartment(tmp_path / "apartment", source)
    cam = source[0].camera
    data = ApartmentDataset(root, intrinsics=[cam.fx, cam.fy, cam.cx, cam.cy])
    assert_same_frames(data, source, 1e-3, rgb_tol=0.02)


def test_seven_scenes_marks_65535_invalid(tmp_path, source):
    root = write_seven_scenes(tmp_path / "seq-01", source)
    data = SevenScenesDataset(root)
    assert float(data[0].depth[:4, :4].abs().max()) == 0.0
    assert_same_frames(data, source, 1e-3)


def test_seven_scenes_defaults_to_published_intrinsics(tmp_path, source):
    root = write_seven_scenes(tmp_path / "seq-01", source)
    (root / "camera-intrinsics.txt").unlink()
    # fx = fy = 585, cx = 320, cy = 240 at 640x480, scaled to this fixture's 64x48
    assert SevenScenesDataset(root).camera == Camera(640, 480, 585.0, 585.0, 320.0, 240.0).scaled(64, 48)


def test_folder(tmp_path, source):
    root = write_folder(tmp_path / "mine", source)
    assert_same_frames(FolderDataset(root), source, 1e-3)


def test_stride_max_frames_resize_and_crop(tmp_path, source):
    root = write_folder(tmp_path / "mine", source)
    data = FolderDataset(root, stride=3, max_frames=3, resize=(32, 24), crop_edge=2)
    assert len(data) == 3
    frame = data[2]
    assert frame.index == 2 and np.allclose(frame.pose.numpy(), source[6].pose.numpy(), atol=1e-5)
    cam = source[0].camera.scaled(32, 24).cropped(2)
    assert frame.camera == cam and tuple(frame.depth.shape) == (20, 28)
