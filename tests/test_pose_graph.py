"""The pose graph against analytic answers: exact edges give back the ground truth, a single loop spreads the
drift evenly over its edges, one wrong loop pulls less under the robust loss."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from mute_slam.pose_graph import Edge, optimise, residuals


def _pose(rotvec, translation) -> np.ndarray:
    pose = np.eye(4)
    pose[:3, :3] = Rotation.from_rotvec(rotvec).as_matrix()
    pose[:3, 3] = translation
    return pose


def _ring(count: int = 24) -> np.ndarray:
    angles = 2 * np.pi * np.arange(count) / count
    return np.stack([_pose([0, -a, 0], [np.cos(a), 0.1 * np.sin(3 * a), np.sin(a)]) for a in angles])


def _relative(poses, i, j) -> np.ndarray:
    return np.linalg.inv(poses[i]) @ poses[j]


def test_residuals_are_whitened_rotation_vector_and_translation():
    poses = _ring()
    edge = Edge(0, 1, _relative(poses, 0, 1), sigma_translation=0.01, sigma_rotation=0.02)
    assert np.abs(residuals(poses, [edge])).max() < 1e-12
    moved = poses.copy()
    moved[1] = moved[1] @ _pose([0, 0, 0.01], [0.003, 0, 0])  # in node 1's own frame
    np.testing.assert_allclose(residuals(moved, [edge])[0], [0, 0, 0.5, 0.3, 0, 0], atol=1e-9)


def test_consistent_edges_bring_a_drifted_estimate_back_to_the_truth():
    truth = _ring()
    rng = np.random.default_rng(0)
    drifted = np.stack([p @ _pose(rng.normal(0, 0.02, 3), rng.normal(0, 0.05, 3)) for p in truth])
    drifted[0] = truth[0]  # the fixed node
    edges = [Edge(k, k + 1, _relative(truth, k, k + 1)) for k in range(len(truth) - 1)]
    edges.append(Edge(0, len(truth) - 1, _relative(truth, 0, len(truth) - 1)))
    solved = optimise(drifted, edges, fixed=0)
    assert np.abs(solved - truth).max() < 1e-6


def test_one_loop_spreads_translation_drift_evenly():
    # A straight path with identity rotations; odometry overestimates every step by d, the loop edge measures
    # the true end-to-end offset. With equal weights each of the N edges keeps the same error, (N - 1) d / N,
    # so the end lands (N - 1) d / N beyond the truth instead of (N - 1) d.
    count, step, d = 20, 0.1, 0.001
    truth = np.stack([_pose([0, 0, 0], [k * step, 0, 0]) for k in range(count)])
    estimate = np.stack([_pose([0, 0, 0], [k * (step + d), 0, 0]) for k in range(count)])
    edges = [Edge(k, k + 1, _relative(estimate, k, k + 1)) for k in range(count - 1)]
    edges.append(Edge(0, count - 1, _relative(truth, 0, count - 1)))
    solved = optimise(estimate, edges)
    end_error = solved[-1, 0, 3] - truth[-1, 0, 3]
    assert abs(end_error - (count - 1) * d / count) < 1e-7
    np.testing.assert_allclose(np.diff(solved[:, 0, 3]), step + d - (count - 1) * d / count, atol=1e-7)  # each step


def test_the_robust_loss_limits_a_wrong_loop():
    truth = _ring()
    edges = [Edge(k, k + 1, _relative(truth, k, k + 1)) for k in range(len(truth) - 1)]
    wrong = Edge(0, len(truth) // 2, _relative(truth, 0, len(truth) // 2) @ _pose([0, 0, 0], [0.5, 0, 0]))
    robust = optimise(truth, edges + [wrong], robust_scale=3.0)
    quadratic = optimise(truth, edges + [wrong], robust_scale=1e6)
    shift = lambda solved: np.linalg.norm(solved[:, :3, 3] - truth[:, :3, 3], axis=1).max()  # noqa: E731
    assert shift(robust) < 0.5 * shift(quadratic)
