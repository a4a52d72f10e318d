"""Meshes of the learned map: marching cubes over the sub-maps, restricted to the observed volume."""

from mute_slam.mesh.extraction import MapMesh, extract_mesh
from mute_slam.mesh.observed import observed_volume
from mute_slam.mesh.ply import write_mesh

__all__ = ["MapMesh", "extract_mesh", "observed_volume", "write_mesh"]
