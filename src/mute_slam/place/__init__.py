"""Place recognition on keyframes and RGB-D registration against them (relocalisation; loop closure's
building blocks). Beyond the paper, which has neither."""

from mute_slam.place.features import PlaceDescriber, PlaceFeatures
from mute_slam.place.index import PlaceIndex
from mute_slam.place.registration import Registration, refine_point_to_plane, register

__all__ = ["PlaceDescriber", "PlaceFeatures", "PlaceIndex", "Registration", "refine_point_to_plane", "register"]
