"""ATE between TUM-format files: time-stamp association as TUM's associate.py, numbers equal to evo's."""

from __future__ import annotations

import numpy as np
import pytest

from mute_slam.metrics import associate, trajectory_files_error
from mute_slam.trajectory_io import read_tum, write_tum
from tests.conftest import require_data


def _stamps(path):
    return np.array([float(line.split()[0]) for line in path.read_text().splitlines() if not line.startswith("#")])


def test_associate_matches_tum_associate_on_the_real_lists():
    root = require_data("tum_fr1_xyz_37")
    i, j = associate(_stamps(root / "rgb.txt"), _stamps(root / "depth.txt"), max_difference=0.02)
    assert len(i) == 32  # what TUM's associate.py gives on these lists (data README)
    assert len(set(i)) == len(i) and len(set(j)) == len(j)


def test_index_stamps_pair_equal_indices():
    i, j = associate(np.arange(10.0), np.arange(3.0, 20.0))
    assert np.array_equal(i, np.arange(3, 10)) and np.array_equal(j, np.arange(0, 7))


@pytest.fixture
def files(tmp_path):
    gt_path = require_data("tum_fr1_xyz_37") / "groundtruth.txt"
    stamps, poses = read_tum(gt_path)
    rng = np.random.default_rng(1)
    pick = np.arange(0, len(stamps), 3)
    est = poses[pick].copy()
    est[:, :3, 3] += rng.normal(0, 0.01, (len(pick), 3))
    angle = 0.4
    turn = np.eye(4)
    turn[:3, :3] = [[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]]
    turn[:3, 3] = [0.5, -1.0, 2.0]
    est = turn @ est  # a different world frame: alignment must remove it
    est_path = tmp_path / "estimated.tum"
    write_tum(est_path, stamps[pick] + rng.uniform(-0.004, 0.004, len(pick)), est)
    return est_path, gt_path


def test_ate_equals_evo(files):
    from evo.core import metrics, sync
    from evo.tools import file_interface

    est_path, gt_path = files
    ours = trajectory_files_error(est_path, gt_path, max_difference=0.01)
    ref = file_interface.read_tum_trajectory_file(str(gt_path))
    est = file_interface.read_tum_trajectory_file(str(est_path))
    ref, est = sync.associate_trajectories(ref, est, max_diff=0.01)
    est.align(ref, correct_scale=False)
    ape = metrics.APE(metrics.PoseRelation.translation_part)
    ape.process_data((ref, est))
    assert ours.pairs == ref.num_poses
    assert ours.rmse == pytest.approx(ape.get_statistic(metrics.StatisticsType.rmse), abs=1e-6)
    assert 0.005 < ours.rmse < 0.03  # about the injected 1 cm-per-axis noise (sqrt(3) cm)


def test_too_few_matches_is_a_clear_error(tmp_path, files):
    est_path, gt_path = files
    far = tmp_path / "far.tum"
    stamps, poses = read_tum(est_path)
    write_tum(far, stamps + 1000.0, poses)
    with pytest.raises(ValueError, match="only 0 poses of .* match"):
        trajectory_files_error(far, gt_path)
