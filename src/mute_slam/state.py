"""The SLAM state: what a run builds frame by frame, what the loops read and write, what a checkpoint saves."""

from __future__ import annotations

from dataclasses import dataclass, field

import torch

from mute_slam.keyframes import KeyframeStore
from mute_slam.map.scene import Scene
from mute_slam.place import PlaceIndex
from mute_slam.structures import LoopEdge
from mute_slam.trajectory import Trajectory


@dataclass
class SLAMState:
    """Args:
        scene: the learned map (sub-maps, decoders, renderer); tracking reads it, mapping and BA write it.
        trajectory: estimated poses; tracking appends, mapping and BA refine.
        keyframes: the keyframe database; keyframing appends, mapping and BA sample it.
        places: the keyframes' place features (relocalisation and loop closure query them; empty when both
            are off).
        loop_edges: verified loops between keyframes, in the order found (loop closure's pose graph).
        generator: the random stream of ray, pixel and keyframe sampling (checkpointed, so a resumed run
            draws what an uninterrupted one would).
        tracking_generator: tracking's own stream when it runs beside mapping (two threads must not share
            one stream).
    """

    scene: Scene
    trajectory: Trajectory = field(default_factory=Trajectory)
    keyframes: KeyframeStore = field(default_factory=KeyframeStore)
    places: PlaceIndex = field(default_factory=PlaceIndex)
    loop_edges: list[LoopEdge] = field(default_factory=list)
    generator: torch.Generator = field(default_factory=torch.Generator)
    tracking_generator: torch.Generator = field(default_factory=torch.Generator)
