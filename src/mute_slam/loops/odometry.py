"""Depth odometry for tracking's initial pose: point-to-plane ICP of the last keyframe's depth onto this frame's
(optionally with a colour term), started from the motion model's guess, placed at the keyframe's current pose.

Why: tracking takes a few small Adam steps from its initial pose, and in a view that one wall fills it hardly moves
along the direction the wall leaves free (a sideways shift with the matching yaw). The constant-velocity guess
extrapolates the last two poses, errors included, so an error along that direction carries on into every later
frame and grows. A motion measured from the last keyframe carries none of it, and the keyframe's pose is the one
mapping and BA keep refining, so frame-to-frame errors do not add up between keyframes either.
"""

from __future__ import annotations

import math

import cv2
import torch

from mute_slam.geometry import backproject, pose_gap
from mute_slam.place.registration import Photometric, intensity, refine_point_to_plane
from mute_slam.structures import Camera, Frame
from mute_slam.trajectory import Trajectory

POINTS = 5000  # about this many of the keyframe's depth pixels, on a regular grid
WIDTH = 320  # the current frame's depth is read at about this width (every k-th pixel): 4x less work at 640x480
TOLERANCE = 1e-5  # ICP stops once a step moves less than 10 micrometres (or microradians)
MIN_PAIRS = 0.25  # of the keyframe's points, at least this fraction must find a partner, else the guess stands
MAX_CORRECTION = (0.1, 10.0)  # metres, degrees: ICP moving the guess further has slipped


class DepthOdometry:
    """Keeps the last keyframe's depth points; :meth:`pose` registers a frame's depth to them.

    Reads the frames it is given and the keyframe's pose in the trajectory; writes nothing else. With concurrency
    the mapping thread calls :meth:`remember` while tracking calls :meth:`pose`: the keyframe is swapped as one tuple.
    """

    def __init__(self, colour: float = 0.0) -> None:
        if not 0.0 <= colour < 1.0:
            raise ValueError(f"tracking.odometry_colour must be in [0, 1), got {colour}")
        self.colour = colour  # the colour term's share of the ICP's residuals (0: depth alone)
        # keyframe index, (N, 3) camera-frame depth points, (N,) their intensities (None: not recorded)
        self.reference: tuple[int, torch.Tensor, torch.Tensor | None] | None = None

    def remember(self, frame: Frame) -> None:
        """``frame`` became a keyframe: later frames are registered to its depth (and colour)."""
        depth, camera = frame.depth, frame.camera
        stride = max(1, round(math.sqrt(depth.numel() / POINTS)))
        v, u = torch.meshgrid(torch.arange(0, camera.height, stride), torch.arange(0, camera.width, stride),
                              indexing="ij")
        z = depth[v, u]
        valid = z > 0
        uv = torch.stack([u[valid], v[valid]], dim=-1).float()
        shade = intensity(frame.rgb)[v[valid], u[valid]]
        self.reference = frame.index, backproject(uv, z[valid], camera, torch.eye(4)), shade

    def pose(self, frame: Frame, guess: torch.Tensor, trajectory: Trajectory) -> torch.Tensor | None:
        """``frame``'s camera-to-world pose (4, 4) refined from ``guess``; None without a keyframe, when too few
        points pair up, or when ICP moved the guess implausibly far."""
        if self.reference is None or self.reference[1].shape[0] < 6:
            return None
        keyframe, points, shade = self.reference
        keyframe_pose = trajectory.pose(keyframe)
        k = max(1, frame.camera.width // WIDTH)
        depth, camera = _every(frame.depth, frame.camera, k)
        photometric = None
        if self.colour > 0 and shade is not None:
            image = intensity(frame.rgb)
            if k > 1:  # averaged over each k x k block: the depth keeps every k-th pixel
                image = torch.from_numpy(cv2.resize(image.numpy(), (camera.width, camera.height),
                                                    interpolation=cv2.INTER_AREA))
            photometric = Photometric(shade, image, self.colour)
        current_from_keyframe, _, pairs = refine_point_to_plane(
            points, (torch.linalg.inv(guess) @ keyframe_pose).double(), depth, camera, tolerance=TOLERANCE,
            photometric=photometric)
        if pairs < MIN_PAIRS * points.shape[0] or not bool(torch.isfinite(current_from_keyframe).all()):
            return None
        pose = keyframe_pose @ torch.linalg.inv(current_from_keyframe).to(guess.dtype)
        metres, degrees = pose_gap(guess, pose)
        return None if metres > MAX_CORRECTION[0] or degrees > MAX_CORRECTION[1] else pose

    def state_dict(self) -> dict:
        return {"reference": self.reference}

    def load_state_dict(self, state: dict) -> None:
        reference = state.get("reference")
        if reference is not None and len(reference) == 2:  # a checkpoint from before the colour term
            reference = (*reference, None)
        self.reference = reference


def _every(depth: torch.Tensor, camera: Camera, k: int) -> tuple[torch.Tensor, Camera]:
    """Every ``k``-th pixel of ``depth`` in both directions, with the camera that images it (measured depths
    kept, none blended across an edge)."""
    if k == 1:
        return depth, camera
    kept = depth[::k, ::k]
    return kept, Camera(kept.shape[1], kept.shape[0], camera.fx / k, camera.fy / k, camera.cx / k, camera.cy / k)
