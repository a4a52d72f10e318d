"""What a keyframe keeps to recognise its place again: a small blurred thumbnail as the global descriptor
(cheap to compare against every keyframe, as PTAM's relocaliser does) and ORB key points with their 3-D
points from depth, to verify a candidate and measure the relative pose."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import torch

from mute_slam.geometry import backproject
from mute_slam.structures import Frame

THUMBNAIL = (40, 30)  # width, height of the global descriptor


@dataclass
class PlaceFeatures:
    """Args:
        index: frame index.
        thumbnail: (40 * 30,) float32 grey thumbnail, zero mean and unit norm (a dot product is the NCC).
        uv: (K, 2) float32 pixel coordinates of the key points that have depth.
        descriptors: (K, 32) uint8 ORB descriptors.
        points: (K, 3) float32 camera-frame points of the key points (metres).
    """

    index: int
    thumbnail: torch.Tensor
    uv: torch.Tensor
    descriptors: torch.Tensor
    points: torch.Tensor

    def state(self) -> dict:
        return dict(self.__dict__)

    @classmethod
    def from_state(cls, state: dict) -> PlaceFeatures:
        return cls(**state)


class PlaceDescriber:
    """Computes :class:`PlaceFeatures` of a frame.

    Args:
        features: ORB key points per frame.
        fast_threshold: FAST corner threshold (OpenCV's default, 20, finds fewer than 100 corners in a
            320x240 view of the synthetic room's soft textures; 7 finds about 1,000).
    """

    def __init__(self, features: int = 1000, fast_threshold: int = 7) -> None:
        self.orb = cv2.ORB_create(nfeatures=features, fastThreshold=fast_threshold)

    def __call__(self, frame: Frame) -> PlaceFeatures:
        grey = (frame.rgb.numpy() @ np.array([0.299, 0.587, 0.114], dtype=np.float32) * 255).clip(0, 255)
        grey = grey.astype(np.uint8)
        small = cv2.GaussianBlur(cv2.resize(grey, THUMBNAIL, interpolation=cv2.INTER_AREA), (5, 5), 1.0)
        thumbnail = torch.from_numpy(small.astype(np.float32).reshape(-1))
        thumbnail -= thumbnail.mean()
        thumbnail /= thumbnail.norm().clamp_min(1e-6)
        keypoints, descriptors = self.orb.detectAndCompute(grey, None)
        uv = np.array([k.pt for k in keypoints], dtype=np.float32).reshape(-1, 2)
        descriptors = np.zeros((0, 32), np.uint8) if descriptors is None else descriptors
        c = frame.camera
        pixel = np.round(uv).astype(np.int64)
        z = frame.depth.numpy()[pixel[:, 1].clip(0, c.height - 1), pixel[:, 0].clip(0, c.width - 1)]
        keep = z > 0
        uv, z = torch.from_numpy(uv[keep]), torch.from_numpy(z[keep])
        return PlaceFeatures(frame.index, thumbnail, uv, torch.from_numpy(descriptors[keep]),
                             backproject(uv, z, c, torch.eye(4)))
