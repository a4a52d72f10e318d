"""Relocalisation: candidate poses for a frame that tracking lost, from the keyframes that look like it."""

from __future__ import annotations

from dataclasses import dataclass

import torch

from mute_slam.loops.config import RelocalisationConfig
from mute_slam.place import PlaceDescriber, Registration, register
from mute_slam.state import SLAMState
from mute_slam.structures import Frame


@dataclass
class Candidate:
    """A verified guess: ``pose`` (world) from ``registration`` against keyframe ``keyframe``."""

    pose: torch.Tensor
    keyframe: int
    registration: Registration


class Relocaliser:
    """Describes every keyframe as it is added (into ``state.places``) and, for a lost frame, registers it
    against the ``candidates`` keyframes whose thumbnails are most like it (ORB + PnP RANSAC + point-to-plane
    ICP on the keyframe's stored depth pixels). Reads keyframes, places and poses; writes only ``places``.
    """

    def __init__(self, config: RelocalisationConfig, keep_places: bool = False) -> None:
        self.config = config
        # Keyframes are described when relocalisation or (``keep_places``) loop closure needs their places.
        self.describe = PlaceDescriber(config.features) if config.enabled or keep_places else None
        self.relocalised: list[int] = []  # frames whose pose came from relocalisation

    def add_keyframe(self, state: SLAMState, frame: Frame) -> None:
        if self.describe is not None:
            state.places.add(self.describe(frame))

    def propose(self, state: SLAMState, frame: Frame) -> list[Candidate]:
        """Verified candidate poses of ``frame``, most inliers first."""
        if not self.config.enabled:
            return []
        query = self.describe(frame)
        keyframes = {k.index: k for k in state.keyframes}
        found, surfaces = [], {}
        for place, _ in state.places.candidates(query, self.config.candidates):
            keyframe = keyframes.get(place.index)
            if keyframe is None:
                continue
            registration = register(query, frame, place, keyframe.points(), self.config.min_inliers, surfaces)
            if registration is not None:
                found.append(Candidate(state.trajectory.pose(place.index) @ registration.pose, place.index,
                                       registration))
        return sorted(found, key=lambda c: -c.registration.inliers)

    def state_dict(self) -> dict:
        return {"relocalised": list(self.relocalised)}

    def load_state_dict(self, state: dict) -> None:
        self.relocalised = list(state["relocalised"])
