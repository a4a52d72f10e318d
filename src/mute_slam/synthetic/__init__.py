"""Procedural RGB-D scenes with exact ground truth: the embedded default data of mute-slam."""

from mute_slam.synthetic.scene import SCENES, Scene, build_scene
from mute_slam.synthetic.sequence import SequenceSpec, write_sequence

__all__ = ["SCENES", "Scene", "SequenceSpec", "build_scene", "write_sequence"]
