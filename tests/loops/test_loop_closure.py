"""Loop closure on the synthetic room's loop path (rendered, noisy): keyframe poses with drift injected, the
revisit of the start found and verified against ground truth, the pose graph takes the drift out, sub-maps
and the frames between keyframes follow their keyframes."""

from __future__ import annotations

import threading
from types import SimpleNamespace

import numpy as np
import pytest
import torch
from scipy.spatial.transform import Rotation

from mute_slam.components import TriPlaneHashEncoder
from mute_slam.data import SyntheticDataset
from mute_slam.errors import DataWarning
from mute_slam.geometry import pose_gap
from mute_slam.hooks import SLAMHooks
from mute_slam.keyframes import KeyframeStore
from mute_slam.keyframing import Keyframing
from mute_slam.loops import BundleAdjustmentConfig, ConcurrencyConfig, LoopClosureConfig, MappingConfig, TrackingConfig
from mute_slam.loops.loop_closure import LoopCloser
from mute_slam.map.allocation import SubmapAllocation
from mute_slam.map.multi_map import MultiMap
from mute_slam.place import PlaceDescriber, PlaceIndex
from mute_slam.structures import Frame, LoopEdge
from mute_slam.synthetic.render import DEFAULT_CAMERA, render_frame
from mute_slam.synthetic.scene import build_scene
from mute_slam.synthetic.sensor import SensorModel
from mute_slam.synthetic.trajectory import camera_path
from mute_slam.system import MuteSLAM
from mute_slam.trajectory import Trajectory

CAMERA = DEFAULT_CAMERA.scaled(320, 240)
LAP = 460
KEYFRAMES = [*range(0, 440, 10), 440, 445, 450, 455]  # every 5 at the revisit: loops need two in a row


def _drift(index: int) -> torch.Tensor:
    """World-frame drift growing along the lap: 8 cm and 1.5 degrees by its end."""
    share = index / LAP
    drift = torch.eye(4)
    drift[:3, :3] = torch.from_numpy(Rotation.from_rotvec([0, np.radians(1.5) * share, 0]).as_matrix()).float()
    drift[:3, 3] = torch.tensor([0.06, 0.02, -0.05]) * share
    return drift


@pytest.fixture(scope="module")
def closed():
    scene = build_scene("room", seed=0)
    truth = torch.tensor(camera_path(scene, LAP, seed=0, path="loop"), dtype=torch.float32)
    multimap = MultiMap(lambda bound: TriPlaneHashEncoder(bound, n_levels=2, base_resolution=4, resolution_factor=2.0))
    for anchor in (0, 300):
        multimap.add_submap(torch.tensor([[-1.0, -1.0, -1.0], [1.0, 1.0, 1.0]]), anchor=anchor)
    state = SimpleNamespace(trajectory=Trajectory(), keyframes=KeyframeStore(), places=PlaceIndex(),
                            scene=SimpleNamespace(multimap=multimap), loop_edges=[])
    closer, describe = LoopCloser(LoopClosureConfig()), PlaceDescriber()
    drifted = {}
    for index in KEYFRAMES:
        rgb, depth = render_frame(scene, truth[index], CAMERA, SensorModel(), torch.Generator().manual_seed(index))
        frame = Frame(index, rgb, depth, CAMERA, truth[index])
        state.trajectory.record(frame, _drift(index) @ truth[index])
        between = Frame(index + 2, rgb, depth, CAMERA, truth[index + 2])  # a non-keyframe (its images unused)
        state.trajectory.record(between, _drift(index + 2) @ truth[index + 2])
        drifted.update({i: state.trajectory.pose(i).clone() for i in (index, index + 2)})
        state.keyframes.add(frame, 8192, torch.Generator().manual_seed(index))
        state.places.add(describe(frame))
        edges = closer.detect(state, frame)
        state.loop_edges.extend(edges)
        if edges and closer.due(edges[-1]):
            closer.close(state, state.loop_edges)
    return SimpleNamespace(state=state, truth=truth, drifted=drifted, closer=closer)


def _error(pose: torch.Tensor, truth: torch.Tensor) -> float:
    return pose_gap(pose, truth)[0]


def test_the_revisit_of_the_start_is_found_and_its_relative_pose_is_right(closed):
    edges = closed.state.loop_edges
    assert edges, "no loop found"
    assert all(e.keyframe >= 400 and e.match <= 30 for e in edges), [(e.keyframe, e.match) for e in edges]
    for e in edges:
        truth = torch.linalg.inv(closed.truth[e.match]) @ closed.truth[e.keyframe]
        translation, rotation = pose_gap(e.measured, truth)
        assert translation < 0.01 and rotation < 0.5, (e.keyframe, e.match, translation, rotation)
        assert e.inliers >= 50


def test_the_pose_graph_takes_most_of_the_drift_out(closed):
    state, truth = closed.state, closed.truth
    last = KEYFRAMES[-1]
    assert _error(closed.drifted[last], truth[last]) > 0.07
    assert _error(state.trajectory.pose(last), truth[last]) < 0.02
    before = max(_error(closed.drifted[k], truth[k]) for k in KEYFRAMES)
    after = max(_error(state.trajectory.pose(k), truth[k]) for k in KEYFRAMES)
    assert after < 0.5 * before, (before, after)
    assert len(closed.closer.closures) == 0  # record() is the SLAM loop's; close() alone records nothing


def test_frames_between_keyframes_and_submaps_follow_their_keyframe(closed):
    state = closed.state
    for key in (300, 450):
        correction = state.trajectory.pose(key).double() @ torch.linalg.inv(closed.drifted[key].double())
        follower = correction @ closed.drifted[key + 2].double()
        torch.testing.assert_close(state.trajectory.pose(key + 2).double(), follower, atol=1e-5, rtol=0)
    first, second = state.scene.multimap.submaps
    assert not first.moved  # anchored to the fixed first keyframe
    correction = state.trajectory.pose(300).double() @ torch.linalg.inv(closed.drifted[300].double())
    torch.testing.assert_close(second.pose.double(), correction, atol=1e-5, rtol=0)



class _Closures(SLAMHooks):
    def __init__(self) -> None:
        self.closed = []

    def on_loop_closed(self, frame, result):
        self.closed.append((frame.index, result))


def test_the_slam_loop_closes_a_loop_settles_the_map_reports_and_checkpoints_it(tmp_path):
    system = MuteSLAM(
        tracking=TrackingConfig(iters=2, first_iters=5, rays=64),
        mapping=MappingConfig(every=2, iters=2, rays=128, first_iters=2),
        bundle_adjustment=BundleAdjustmentConfig(every=4, min_keyframes=2, keyframes=4, iters=1, rays=64),
        loop_closure=LoopClosureConfig(settle_iters=3),
        submaps=SubmapAllocation(threshold=0.99, expand=2.0), keyframes=Keyframing(every=2, pixels=256))
    data = SyntheticDataset(frames=7, width=64, height=48, root=tmp_path)
    for index in range(7):
        system.step(data[index])
    state, loop = system.state, system.slam_loop
    assert state.loop_edges == [] and loop.loop_closer.closures == []  # 7 frames: nothing 100 frames apart
    # A loop from keyframe 6 to keyframe 0 that says keyframe 6 is 5 cm further along x than estimated.
    offset = torch.eye(4)
    offset[0, 3] = 0.05
    measured = torch.linalg.inv(state.trajectory.pose(0)) @ state.trajectory.pose(6) @ offset
    edge = LoopEdge(6, 0, measured, inliers=80, icp_rmse=0.004, translation_gap=0.05, rotation_gap=0.0)
    before = {i: state.trajectory.pose(i).clone() for i in range(7)}
    state.loop_edges.append(edge)
    hooks = _Closures()
    loop.pending_loop = (state, system.map_optimiser, data[6], edge, hooks)
    with pytest.warns(DataWarning, match="loop closed against keyframe 0"):
        loop.close_pending_loop()
    assert loop.pending_loop is None
    [(frame_index, result)] = hooks.closed
    assert frame_index == 6 and result.edge is edge and result.iterations == 3 and len(result.losses) == 3
    assert 0.02 < result.max_translation < 0.05  # the 5 cm spread over the three keyframe edges and the loop
    torch.testing.assert_close(state.trajectory.pose(0), before[0], atol=0, rtol=0)  # the fixed gauge
    moved = pose_gap(before[6], state.trajectory.pose(6))[0]
    assert abs(moved - result.max_translation) < 1e-6
    assert pose_gap(before[5], state.trajectory.pose(5))[0] > 0.01  # a frame between keyframes follows them
    [record] = loop.loop_closer.closures
    assert record["frame"] == 6 and record["match"] == 0 and record["seconds"] >= record["graph_seconds"] > 0
    checkpoint = {}
    system.on_save_checkpoint(checkpoint)
    restored = MuteSLAM(loop_closure=LoopClosureConfig(settle_iters=3))
    restored.on_load_checkpoint(checkpoint)
    [again] = restored.state.loop_edges
    assert (again.keyframe, again.match, again.inliers) == (6, 0, 80)
    torch.testing.assert_close(again.measured, measured)
    assert restored.slam_loop.loop_closer.closures == loop.loop_closer.closures


def test_a_loop_is_confirmed_only_by_two_consecutive_keyframes_that_agree():
    # Registrations biased by the data (7-Scenes: colour and depth unregistered) imply a different correction
    # at every keyframe; a true revisit implies the same one twice in a row.
    state = SimpleNamespace(trajectory=Trajectory(), keyframes=KeyframeStore(), loop_edges=[])
    frames = {}
    for index in range(0, 40, 5):
        frames[index] = Frame(index, torch.zeros(4, 4, 3), torch.ones(4, 4), DEFAULT_CAMERA.scaled(4, 4))
        state.trajectory.record(frames[index], torch.eye(4))
        state.keyframes.keyframes.append(SimpleNamespace(index=index))
    shifts = {20: 0.05, 25: 0.10, 30: 0.104, 35: 0.11}  # where each keyframe's registration puts it (x, m)
    closer = LoopCloser(LoopClosureConfig())

    def verify(state, frame):
        if frame.index not in shifts:
            return None
        measured = torch.eye(4)
        measured[0, 3] = shifts[frame.index]
        return LoopEdge(frame.index, 0, measured, 80, 0.005, shifts[frame.index], 0.0)

    closer.verify = verify
    confirmed = {}
    for index in sorted(frames):
        edges = closer.detect(state, frames[index])
        confirmed[index] = [e.keyframe for e in edges]
        state.loop_edges.extend(edges)
    assert confirmed[20] == [] and confirmed[25] == []  # 5 cm apart: neither is confirmed
    assert confirmed[30] == [25, 30]  # 4 mm apart: both are
    assert confirmed[35] == [35]  # 6 mm from 30's: confirmed, and 30's is not returned twice
    assert [e.keyframe for e in state.loop_edges] == [25, 30, 35]


class _Order(SLAMHooks):
    def __init__(self) -> None:
        self.events = []

    def on_tracking_start(self, frame):
        self.events.append(("tracking", frame.index, threading.current_thread() is threading.main_thread()))

    def on_loop_closed(self, frame, result):
        self.events.append(("loop_closed", frame.index, threading.current_thread() is threading.main_thread()))


def test_with_concurrency_a_loop_found_on_the_worker_is_closed_on_the_tracking_thread(tmp_path):
    system = MuteSLAM(
        tracking=TrackingConfig(iters=2, first_iters=5, rays=64),
        mapping=MappingConfig(every=2, iters=2, rays=128, first_iters=2),
        bundle_adjustment=BundleAdjustmentConfig(every=4, min_keyframes=2, keyframes=4, iters=1, rays=64),
        concurrency=ConcurrencyConfig(enabled=True, max_lag=2), loop_closure=LoopClosureConfig(settle_iters=2),
        submaps=SubmapAllocation(threshold=0.99, expand=2.0), keyframes=Keyframing(every=2, pixels=256))
    closer = system.slam_loop.loop_closer

    def detect(state, frame):  # keyframe 4 "sees" keyframe 0, 5 cm from where the estimate has it
        if frame.index != 4:
            return []
        measured = torch.linalg.inv(state.trajectory.pose(0)) @ state.trajectory.pose(4)
        measured[0, 3] += 0.05
        return [LoopEdge(4, 0, measured, 80, 0.004, 0.05, 0.0)]

    closer.detect = detect
    data = SyntheticDataset(frames=7, width=64, height=48, root=tmp_path)
    hooks = _Order()
    with pytest.warns(DataWarning, match="loop closed"):
        for index in range(7):
            system.step(data[index], hooks)
        system.slam_loop.close()
    # Once, on the tracking (main) thread, between two frames or at close(): never while a frame is tracked.
    closed = [e for e in hooks.events if e[0] == "loop_closed"]
    assert closed == [("loop_closed", 4, True)]
    assert all(main for _, _, main in hooks.events)
    assert len(closer.closures) == 1 and system.slam_loop.pending_loop is None
