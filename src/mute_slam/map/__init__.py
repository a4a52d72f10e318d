"""Scene representation: sub-maps and the multi-map that routes points to them."""

from mute_slam.map.multi_map import MultiMap
from mute_slam.map.submap import EncoderFactory, SubMap

__all__ = ["EncoderFactory", "MultiMap", "SubMap"]
