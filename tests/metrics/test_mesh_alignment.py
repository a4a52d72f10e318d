"""ICP alignment of a mesh onto the ground truth (the peers' step before their mesh metrics)."""

from __future__ import annotations

import numpy as np
import pytest
import trimesh
from scipy.spatial.transform import Rotation

from mute_slam.errors import DataError
from mute_slam.eval_command import parser
from mute_slam.evaluation import evaluate_reconstruction, summary
from mute_slam.metrics.mesh_alignment import align_mesh
from mute_slam.metrics.reconstruction import reconstruction_metrics


def corner() -> trimesh.Trimesh:
    """Floor, two walls and a box on the floor: no rigid motion slides it along itself."""
    parts = [trimesh.creation.box([4.0, 3.0, 0.02]), trimesh.creation.box([4.0, 0.02, 2.5]),
             trimesh.creation.box([0.02, 3.0, 2.5]), trimesh.creation.box([0.6, 0.4, 0.5])]
    for part, at in zip(parts, [(2, 1.5, 0), (2, 0, 1.25), (0, 1.5, 1.25), (2.5, 1.8, 0.25)]):
        part.apply_translation(at)
    return trimesh.util.concatenate(parts).subdivide_to_size(0.1)


def moved(mesh: trimesh.Trimesh) -> tuple[trimesh.Trimesh, np.ndarray]:
    transform = np.eye(4)
    transform[:3, :3] = Rotation.from_euler("xyz", [1.0, -1.5, 2.0], degrees=True).as_matrix()
    transform[:3, 3] = [0.03, -0.02, 0.015]
    copy = mesh.copy()
    copy.apply_transform(transform)
    return copy, transform


def test_icp_undoes_a_known_rigid_motion():
    truth = corner()
    shifted, transform = moved(truth)
    aligned, alignment = align_mesh(shifted, truth, samples=50_000)
    recovered = alignment.transform @ transform  # the identity when ICP undid the motion
    assert np.degrees(Rotation.from_matrix(recovered[:3, :3]).magnitude()) < 0.1
    assert np.linalg.norm(recovered[:3, 3]) < 0.002
    assert alignment.inlier_fraction > 0.99
    before = reconstruction_metrics(shifted, truth, samples=50_000)
    after = reconstruction_metrics(aligned, truth, samples=50_000)
    floor = reconstruction_metrics(truth, truth, samples=50_000)
    assert before.accuracy_m > 0.02 and after.accuracy_m == pytest.approx(floor.accuracy_m, abs=0.001)


def test_eval_with_icp_reports_the_transform_and_aligned_figures(tmp_path):
    truth = corner()
    shifted, _ = moved(truth)
    shifted.export(tmp_path / "mesh.ply")
    truth.export(tmp_path / "gt.ply")
    plain = evaluate_reconstruction(tmp_path / "mesh.ply", tmp_path / "gt.ply", None, 50_000, depth_views=5)
    aligned = evaluate_reconstruction(tmp_path / "mesh.ply", tmp_path / "gt.ply", None, 50_000, depth_views=5,
                                      align="icp")
    assert plain["reconstruction_protocol"]["alignment"] == "none" and "mesh_alignment" not in plain
    assert aligned["reconstruction_protocol"]["alignment"].startswith("rigid point-to-point ICP")
    assert aligned["accuracy_m"] < plain["accuracy_m"] / 2
    assert aligned["depth_l1_m"] < plain["depth_l1_m"]
    assert np.linalg.norm(np.array(aligned["mesh_alignment"]["transform"])[:3, 3]) > 0.02
    assert "moved onto the ground truth by ICP first (shift 3." in summary(aligned)
    assert parser().parse_args(["run", "--align", "icp"]).align == "icp"


def test_meshes_that_do_not_overlap_and_unknown_alignments_are_clear_errors(tmp_path):
    truth = corner()
    far = truth.copy()
    far.apply_translation([10.0, 0, 0])
    far.export(tmp_path / "far.ply")
    truth.export(tmp_path / "gt.ply")
    with pytest.raises(DataError, match=r"far\.ply: ICP: fewer than 3 points .* do not overlap"):
        evaluate_reconstruction(tmp_path / "far.ply", tmp_path / "gt.ply", None, 10_000, depth_views=1, align="icp")
    with pytest.raises(DataError, match="--align must be one of none, icp, got 'umeyama'"):
        evaluate_reconstruction(tmp_path / "far.ply", tmp_path / "gt.ply", None, 10_000, align="umeyama")
