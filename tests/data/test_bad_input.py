"""Bad input fails with one line that names the file or option and what is wrong."""

from __future__ import annotations

import shutil
import warnings
from contextlib import contextmanager

import cv2
import numpy as np
import pytest

from mute_slam.cli import main
from mute_slam.data import (
    DataError,
    DataWarning,
    FolderDataset,
    ReplicaDataset,
    ScanNetDataset,
    SyntheticDataset,
    TUMDataset,
)
from tests.conftest import REPO
from tests.data.layouts import write_folder, write_scannet, write_tum_sequence


@pytest.fixture(scope="module")
def source(tmp_path_factory):
    data = SyntheticDataset("room", frames=3, width=32, height=24, noise=False,
                            root=tmp_path_factory.mktemp("synthetic"))
    return [data[i] for i in range(len(data))]


@pytest.fixture
def folder(tmp_path, source):
    return write_folder(tmp_path / "mine", source)


@contextmanager
def raises_one_line(match: str):
    with pytest.raises(DataError, match=match) as info:
        yield info
    assert "\n" not in str(info.value)


def test_missing_folder(tmp_path):
    with raises_one_line(f"folder not found: {tmp_path / 'nope'}"):
        FolderDataset(tmp_path / "nope")


def test_no_frames(folder):
    for path in (folder / "color").iterdir():
        path.unlink()
    with raises_one_line(f"no colour frames .* in {folder / 'color'}"):
        FolderDataset(folder)


def test_colour_depth_count_mismatch(folder):
    (folder / "depth" / "000002.png").unlink()
    with raises_one_line("3 colour frames but 2 depth frames"):
        FolderDataset(folder)


def test_corrupt_image(folder):
    bad = folder / "color" / "000001.png"
    bad.write_bytes(b"\x89PNG not really")
    data = FolderDataset(folder)
    with raises_one_line(f"cannot read colour image {bad}"):
        data[1]


def test_wrongly_sized_depth(folder):
    bad = folder / "depth" / "000000.png"
    cv2.imwrite(str(bad), np.zeros((10, 12), np.uint16))
    with raises_one_line(f"depth image {bad} is 12x10, expected 32x24"):
        FolderDataset(folder)[0]


def test_depth_not_16_bit(folder):
    bad = folder / "depth" / "000000.png"
    cv2.imwrite(str(bad), np.full((24, 32), 100, np.uint8))
    with raises_one_line(f"depth image {bad} must be single-channel 16-bit, got uint8"):
        FolderDataset(folder)[0]


def test_pose_line_with_wrong_count(folder):
    poses = folder / "poses.txt"
    lines = poses.read_text().splitlines()
    poses.write_text("\n".join([lines[0], " ".join(lines[1].split()[:12]), lines[2]]))
    with raises_one_line(f"{poses}:2: expected 16 numbers"):
        FolderDataset(folder)


def test_pose_matrix_file_with_wrong_shape(tmp_path, source):
    root = write_scannet(tmp_path / "scene", source)
    bad = root / "pose" / "1.txt"
    bad.write_text("1 0 0 0\n0 1 0 0\n0 0 1 0\n")
    with raises_one_line(f"{bad}: expected a 4x4 matrix, got shape \\(3, 4\\)"):
        ScanNetDataset(root)


def test_too_few_poses(folder):
    poses = folder / "poses.txt"
    poses.write_text("\n".join(poses.read_text().splitlines()[:2]))
    with raises_one_line(f"{poses}: 2 poses for 3 frames"):
        FolderDataset(folder)


def test_tum_list_names_the_bad_line(tmp_path, source):
    root = write_tum_sequence(tmp_path / "tum_fr1", source)
    with open(root / "rgb.txt", "a") as f:
        f.write("1305031199.0\n")
    with raises_one_line(f"{root / 'rgb.txt'}:5: expected 'timestamp filename'"):
        TUMDataset(root)


def test_tum_unknown_sensor_needs_intrinsics(tmp_path, source):
    root = write_tum_sequence(tmp_path / "my_sequence", source)
    with raises_one_line("cannot tell the TUM camera .* set sensor or intrinsics"):
        TUMDataset(root)


def test_missing_trajectory(tmp_path, source):
    root = tmp_path / "replica"
    shutil.copytree(SyntheticDataset("room", 3, 32, 24, noise=False, root=tmp_path / "c").root, root)
    (root / "traj.txt").unlink()
    with raises_one_line(f"trajectory file not found: {root / 'traj.txt'}"):
        ReplicaDataset(root)


def test_bad_options():
    with raises_one_line("stride must be >= 1"):
        FolderDataset("x", stride=0)
    with raises_one_line("resize must be \\[width, height\\]"):
        FolderDataset("x", resize=(640,))


def _claim_depth_scale(tmp_path, source, stored_scale, claimed_scale):
    root = write_folder(tmp_path / "mine", source, depth_scale=stored_scale)
    intrinsics = root / "intrinsics.json"
    intrinsics.write_text(intrinsics.read_text().replace(f'"depth_scale": {stored_scale}',
                                                         f'"depth_scale": {claimed_scale}'))
    return FolderDataset(root)


def test_plausible_depth_scale_is_silent(tmp_path, source):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _claim_depth_scale(tmp_path, source, 5000.0, 6553.5)[0]  # a 30 % error: plausible depth


def test_unusual_depth_scale_warns_with_the_likely_one(tmp_path, source):
    data = _claim_depth_scale(tmp_path, source, 1000.0, 30.0)  # a room at about 60 m
    with pytest.warns(DataWarning, match="median depth is .* m with depth scale 30 \\(depth_scale in .*intrinsics"
                                         ".json\\), outside 0.1-20 m; the likely depth scale is 1000"):
        data[0]


@pytest.mark.parametrize("stored_scale, claimed_scale, likely", [(1000.0, 1.0, "1000"), (5000.0, 5e6, "5000")])
def test_absurd_depth_scale_is_an_error_naming_the_likely_one(tmp_path, source, stored_scale, claimed_scale, likely):
    data = _claim_depth_scale(tmp_path, source, stored_scale, claimed_scale)
    with raises_one_line(f"{data.depth_paths[0]}: median depth is .* which no RGB-D sensor measures; the likely "
                         f"depth scale is {likely} raw units per metre"):
        data[0]


def test_cli_reports_bad_data_in_one_line(tmp_path, capsys):
    missing = tmp_path / "no_such_sequence"
    code = main(["fit", "--config", str(REPO / "configs" / "tum.yaml"), "--data.root", str(missing),
                 "--trainer.logger.init_args.save_dir", str(tmp_path / "runs")])
    err = capsys.readouterr().err.strip().splitlines()
    assert code == 2
    assert err[-1] == f"mute-slam fit: error: TUM sequence folder not found: {missing}"
    assert not any("Traceback" in line for line in err)
