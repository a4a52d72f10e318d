"""ROS bags: bags written in every format from the synthetic scene read back to the same frames as the folder
layout (colour, depth, camera, ground truth, stamps); bad bags get one line naming the topic."""

from __future__ import annotations

import numpy as np
import pytest

from mute_slam.cli import main
from mute_slam.data import DataError, FolderDataset, RosbagDataset, SyntheticDataset
from tests.data.layouts import write_folder, write_rosbag


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    data = SyntheticDataset("room", frames=4, width=32, height=24, noise=False,
                            root=tmp_path_factory.mktemp("synthetic"))
    return [data[i] for i in range(len(data))]


@pytest.fixture(scope="module")
def folder(frames, tmp_path_factory):
    return FolderDataset(write_folder(tmp_path_factory.mktemp("folder") / "mine", frames))


def _bag(tmp_path, frames, storage, **kwargs):
    return write_rosbag(tmp_path / ("seq.bag" if storage == "ros1" else storage), frames, storage, **kwargs)


@pytest.mark.parametrize("storage, depth, color, ground_truth", [
    ("ros1", "16UC1", "rgb8", "pose"),
    ("sqlite3", "32FC1", "bgr8", "tf"),
    ("mcap", "16UC1", "png", "tf"),
    ("ros1", "32FC1", "bgr8", "tf"),
])
def test_every_bag_format_reads_back_the_frames_of_the_folder_layout(tmp_path, frames, folder, storage, depth,
                                                                      color, ground_truth):
    bag = _bag(tmp_path, frames, storage, depth=depth, color=color, ground_truth=ground_truth)
    data = RosbagDataset(bag, pose_topic="/groundtruth" if ground_truth == "pose" else None, tf_child="/optical")
    assert len(data) == len(folder) == 4
    for i in range(4):
        got, want = data[i], folder[i]
        assert got.camera == want.camera
        assert np.array_equal(got.rgb.numpy(), want.rgb.numpy())
        assert np.array_equal(got.depth.numpy(), want.depth.numpy())  # millimetre depth, either encoding
        # The pose topic, or the /tf chain (a moving link and a static mount), gives the frame's pose.
        assert np.abs(got.pose.numpy() - want.pose.numpy()).max() < 1e-6
        assert got.timestamp == pytest.approx(1305031102.0 + i / 30.0, abs=1e-6)  # the colour header stamp


def test_without_ground_truth_frames_have_no_pose_and_intrinsics_can_be_given(tmp_path, frames):
    bag = _bag(tmp_path, frames, "ros1", ground_truth=None, camera_info=False)
    c = frames[0].camera
    data = RosbagDataset(bag, intrinsics=[c.fx, c.fy, c.cx, c.cy], distortion=[])
    assert data[0].pose is None and data.camera == c


@pytest.mark.parametrize("kwargs, match", [
    ({"color_topic": "/rgb"}, "no topic /rgb \\(--data.color_topic\\); the bag has: /camera/depth/image "
                              "\\(sensor_msgs/msg/Image, 4\\), /camera/rgb/camera_info"),
    ({"camera_info_topic": "/info"}, "no camera info topic /info \\(--data.camera_info_topic\\); give "
                                     "--data.intrinsics"),
    ({"tf_child": "/nowhere"}, "/tf has no chain from /world to /nowhere .*its frames: kinect, optical, world"),
])
def test_bad_topics_are_one_line_errors_naming_the_topic(tmp_path, frames, kwargs, match):
    bag = _bag(tmp_path, frames, "sqlite3", ground_truth="tf")
    with pytest.raises(DataError, match=match) as info:
        RosbagDataset(bag, **kwargs)
    assert "\n" not in str(info.value)


def test_unknown_encoding_names_the_topic(tmp_path, frames):
    bag = _bag(tmp_path, frames, "ros1", color="yuv422")
    with pytest.raises(DataError, match="/camera/rgb/image_color: colour encoding 'yuv422' is not supported"):
        RosbagDataset(bag, pose_topic="/groundtruth")


def test_not_a_bag(tmp_path):
    bad = tmp_path / "x.bag"
    bad.write_bytes(b"not a bag")
    with pytest.raises(DataError, match=f"{bad}: not a readable ROS bag"):
        RosbagDataset(bad)


def test_bag_info_lists_topics_and_what_the_config_needs(tmp_path, frames, capsys):
    bag = _bag(tmp_path, frames, "mcap", ground_truth="tf")
    assert main(["bag-info", str(bag)]) == 0
    out = capsys.readouterr().out
    assert "ROS 2 bag" in out and "/camera/rgb/image_color" in out and "sensor_msgs/msg/Image" in out
    assert "tf2_msgs/msg/TFMessage" in out and "reads it with its default topics" in out
