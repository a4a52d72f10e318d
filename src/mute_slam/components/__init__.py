"""Swappable components. Every built-in is imported here so that YAML can name it by its short class name."""

from mute_slam.components.base import Decoder, Encoder, Field, Loss, Renderer
from mute_slam.components.decoders import ColorDecoder, MLPDecoder, TSDFDecoder
from mute_slam.components.grid_hash_encoder import GridHashEncoder
from mute_slam.components.hash_encoder import HashGridEncoder
from mute_slam.components.losses import DepthLoss, FreeSpaceLoss, RGBLoss, TSDFLoss
from mute_slam.components.triplane_hash_encoder import TriPlaneHashEncoder
from mute_slam.components.tsdf_renderer import TSDFRenderer

__all__ = [
    "ColorDecoder", "Decoder", "DepthLoss", "Encoder", "Field", "FreeSpaceLoss", "GridHashEncoder", "HashGridEncoder",
    "Loss", "MLPDecoder", "RGBLoss", "Renderer", "TSDFDecoder", "TSDFLoss", "TSDFRenderer", "TriPlaneHashEncoder",
]
