"""Loop closure: find a verified loop at a new keyframe, and correct poses and sub-maps by a pose graph."""

from __future__ import annotations

import bisect

import numpy as np
import torch

from mute_slam import pose_graph
from mute_slam.geometry import pose_gap
from mute_slam.loops.config import LoopClosureConfig
from mute_slam.place import register
from mute_slam.state import SLAMState
from mute_slam.structures import Frame, LoopEdge


class LoopCloser:
    """Looks for a loop at each new keyframe and closes it.

    Detection: the keyframes at least ``min_gap`` frames older whose thumbnails correlate best with the new
    keyframe's, and those whose estimated pose is nearest to its, are registered against it (ORB + PnP
    RANSAC + point-to-plane ICP, as in relocalisation); a registration with enough inliers, a small ICP
    residual, enough of the keyframe's depth points associated in the last ICP step (its overlap) and a
    plausible gap to the estimate is a candidate edge. It is confirmed
    when the keyframe before had one too and both imply the same correction of the estimate (within
    ``consistency``): a wrong registration (on 7-Scenes, views 50 degrees apart) rarely agrees with the next
    keyframe's, a true revisit does.

    Closing: a pose graph over all keyframes (odometry edges between consecutive keyframes from their current
    estimates, every loop edge found so far; the first keyframe fixed) gives corrected keyframe poses; every
    other frame keeps its pose relative to the keyframe before it, and each sub-map moves rigidly with its
    anchor keyframe (the frame that created it). The map's tables are not retrained; the caller settles the
    seams with a short BA. Reads and writes the trajectory and the sub-map poses.
    """

    def __init__(self, config: LoopClosureConfig) -> None:
        self.config = config
        self.closures: list[dict] = []  # one record per closed loop (metrics.json)
        # The last keyframe's verified edge and the correction of the estimate it implies.
        self.candidate: tuple[LoopEdge, torch.Tensor] | None = None

    def detect(self, state: SLAMState, frame: Frame) -> list[LoopEdge]:
        """The loop edges keyframe ``frame`` (just described into ``state.places``) confirms: none; its own
        when it agrees with the previous keyframe's; and the previous keyframe's first when that one was not
        confirmed yet."""
        edge = self.verify(state, frame)
        previous, self.candidate = self.candidate, None
        if edge is None:
            return []
        correction = self.implied_correction(state, edge)
        self.candidate = (edge, correction)
        if previous is None or previous[0].keyframe != self.keyframe_before(state, frame.index):
            return []
        translation, rotation = pose_gap(previous[1], correction)
        if translation > self.config.consistency or rotation > self.config.consistency_angle:
            return []
        confirmed = any(e.keyframe == previous[0].keyframe for e in state.loop_edges)  # one edge per keyframe
        return [edge] if confirmed else [previous[0], edge]

    @staticmethod
    def keyframe_before(state: SLAMState, index: int) -> int | None:
        earlier = [k for k in state.keyframes.indices if k < index]
        return earlier[-1] if earlier else None

    @staticmethod
    def implied_correction(state: SLAMState, edge: LoopEdge) -> torch.Tensor:
        """The world-frame correction that would put the keyframe where the loop says it is."""
        where = state.trajectory.pose(edge.match).double() @ edge.measured.double()
        return where @ torch.linalg.inv(state.trajectory.pose(edge.keyframe).double())

    def verify(self, state: SLAMState, frame: Frame) -> LoopEdge | None:
        """The best verified registration of keyframe ``frame`` against an old keyframe, or None."""
        c = self.config
        if not c.enabled or not len(state.places) or state.places.places[-1].index != frame.index:
            return None
        query = state.places.places[-1]
        keyframes = {k.index: k for k in state.keyframes}
        pose = state.trajectory.pose(frame.index)
        before = frame.index - c.min_gap + 1
        similar = [p for p, similarity in state.places.candidates(query, c.candidates, before)
                   if similarity >= c.min_similarity]
        best, surfaces = None, {}
        for place in similar + [p for p in self.nearby(state, pose, before) if p not in similar]:
            if place.index not in keyframes:
                continue
            points = keyframes[place.index].points()
            registration = register(query, frame, place, points, c.min_inliers, surfaces)
            if (registration is None or not registration.icp_rmse <= c.max_icp_rmse
                    or registration.icp_points < c.min_overlap * len(points)):
                continue
            estimated = torch.linalg.inv(state.trajectory.pose(place.index)) @ pose
            translation_gap, rotation_gap = pose_gap(registration.pose, estimated)
            if translation_gap > c.max_translation_gap or rotation_gap > c.max_rotation_gap:
                continue
            edge = LoopEdge(frame.index, place.index, registration.pose, registration.inliers, registration.icp_rmse,
                            translation_gap, rotation_gap)
            if best is None or edge.inliers > best.inliers:
                best = edge
        return best

    def nearby(self, state: SLAMState, pose: torch.Tensor, before: int) -> list:
        """The ``nearby`` places older than ``before`` whose estimated camera is closest to ``pose`` (within
        ``nearby_distance`` metres and ``nearby_angle`` degrees of rotation): drift is bounded, so a
        revisit lies near its estimate even when the thumbnails differ (another heading, other lighting)."""
        c = self.config
        scored = []
        for place in list(state.places.places):
            if place.index >= before:
                break
            distance, angle = pose_gap(state.trajectory.pose(place.index), pose)
            if distance <= c.nearby_distance and angle <= c.nearby_angle:
                scored.append((distance / c.nearby_distance + angle / c.nearby_angle, place))
        return [place for _, place in sorted(scored, key=lambda pair: pair[0])[: c.nearby]]

    def due(self, edge: LoopEdge) -> bool:
        """Whether ``edge`` reveals enough drift to move anything."""
        return edge.translation_gap > self.config.close_above

    def close(self, state: SLAMState, edges: list[LoopEdge]) -> tuple[float, float, list[int]]:
        """Correct keyframe poses, the other frames and the sub-maps so that they agree with the loop ``edges``.
        Returns the largest keyframe correction (m, degrees) and the sub-maps moved."""
        indices = sorted(state.keyframes.indices)
        node = {index: n for n, index in enumerate(indices)}
        before = {index: state.trajectory.pose(index).clone() for index in indices}
        poses = np.stack([before[index].double().numpy() for index in indices])
        graph = [pose_graph.Edge(n, n + 1, np.linalg.inv(poses[n]) @ poses[n + 1]) for n in range(len(indices) - 1)]
        graph += [pose_graph.Edge(node[e.match], node[e.keyframe], e.measured.double().numpy())
                  for e in edges if e.match in node and e.keyframe in node]
        corrected = pose_graph.optimise(poses, graph, fixed=0)
        largest = (0.0, 0.0)
        for index, pose in zip(indices[1:], corrected[1:]):  # the first keyframe is the fixed gauge
            new = torch.from_numpy(pose).float()
            gap = pose_gap(before[index], new)
            largest = (max(largest[0], gap[0]), max(largest[1], gap[1]))
            state.trajectory.update(index, new)
        state.trajectory.propagate_keyframe_corrections(before, indices)
        moved = []
        for k, submap in enumerate(state.scene.multimap.submaps):
            anchor = int(submap.anchor)
            at = bisect.bisect_right(indices, anchor) - 1
            if anchor < 0 or at < 0:
                continue
            key = indices[at]
            if not torch.equal(state.trajectory.pose(key), before[key]):
                submap.move((state.trajectory.pose(key).double() @ torch.linalg.inv(before[key].double())).float())
                moved.append(k)
        return largest[0], largest[1], moved

    def record(self, frame: Frame, edge: LoopEdge, seconds: float, graph_seconds: float,
               largest: tuple[float, float]) -> None:
        self.closures.append({"frame": frame.index, "match": edge.match, "translation_gap_m": edge.translation_gap,
                              "rotation_gap_deg": edge.rotation_gap, "inliers": edge.inliers,
                              "max_correction_m": largest[0], "max_correction_deg": largest[1],
                              "seconds": seconds, "graph_seconds": graph_seconds})

    def state_dict(self) -> dict:
        candidate = None if self.candidate is None else {"edge": self.candidate[0].state(),
                                                         "correction": self.candidate[1]}
        return {"closures": list(self.closures), "candidate": candidate}

    def load_state_dict(self, state: dict) -> None:
        self.closures = list(state["closures"])
        candidate = state.get("candidate")
        self.candidate = None if candidate is None else (LoopEdge.from_state(candidate["edge"]),
                                                         candidate["correction"])
