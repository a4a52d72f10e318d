"""Frame-to-frame depth odometry for tracking's initial pose: point-to-plane ICP of the previous frame's depth
onto this frame's, started from the motion model's guess.

Why: tracking takes a few small Adam steps from its initial pose, and in a view that one wall fills it hardly moves
along the direction the wall leaves free (a sideways shift with the matching yaw). The constant-velocity guess
extrapolates the last two poses, errors included, so an error along that direction carries on into every later
frame and grows. A measured frame-to-frame motion carries none of the earlier frames' error.
"""

from __future__ import annotations

import math

import torch

from mute_slam.geometry import backproject
from mute_slam.place.registration import refine_point_to_plane
from mute_slam.structures import Camera, Frame

POINTS = 5000  # about this many of the previous frame's depth pixels, on a regular grid
WIDTH = 320  # the current frame's depth is read at about this width (every k-th pixel): 4x less work at 640x480
TOLERANCE = 1e-5  # ICP stops once a step moves less than 10 micrometres (or microradians)
MIN_PAIRS = 0.25  # of those, at least this fraction must find a partner, else the guess stands
MAX_CORRECTION = (0.1, math.radians(10.0))  # metres, radians: ICP moving the guess further has slipped


class DepthOdometry:
    """Keeps the last tracked frame's depth points; :meth:`motion` registers the next frame's depth to them.

    Reads the frames it is given; writes nothing else.
    """

    def __init__(self) -> None:
        self.previous: torch.Tensor | None = None  # (N, 3) camera-frame points of the last frame's depth

    def remember(self, frame: Frame) -> None:
        depth, camera = frame.depth, frame.camera
        stride = max(1, round(math.sqrt(depth.numel() / POINTS)))
        v, u = torch.meshgrid(torch.arange(0, camera.height, stride), torch.arange(0, camera.width, stride),
                              indexing="ij")
        z = depth[v, u]
        valid = z > 0
        uv = torch.stack([u[valid], v[valid]], dim=-1).float()
        self.previous = backproject(uv, z[valid], camera, torch.eye(4))

    def forget(self) -> None:
        self.previous = None

    def motion(self, frame: Frame, guess: torch.Tensor) -> torch.Tensor | None:
        """The pose (4, 4) of ``frame``'s camera in the last frame's camera, refined from ``guess``; None without
        a last frame, when too few points pair up, or when ICP moved the guess implausibly far."""
        if self.previous is None or self.previous.shape[0] < 6:
            return None
        depth, camera = _every(frame.depth, frame.camera, max(1, frame.camera.width // WIDTH))
        current_from_previous, _, pairs = refine_point_to_plane(
            self.previous, torch.linalg.inv(guess.double()), depth, camera, tolerance=TOLERANCE)
        if pairs < MIN_PAIRS * self.previous.shape[0] or not bool(torch.isfinite(current_from_previous).all()):
            return None
        motion = torch.linalg.inv(current_from_previous).to(guess.dtype)
        correction = torch.linalg.inv(guess) @ motion
        angle = math.acos(max(-1.0, min(1.0, (float(correction[:3, :3].trace()) - 1) / 2)))
        if float(correction[:3, 3].norm()) > MAX_CORRECTION[0] or angle > MAX_CORRECTION[1]:
            return None
        return motion

    def state_dict(self) -> dict:
        return {"previous": self.previous}

    def load_state_dict(self, state: dict) -> None:
        self.previous = state.get("previous")


def _every(depth: torch.Tensor, camera: Camera, k: int) -> tuple[torch.Tensor, Camera]:
    """Every ``k``-th pixel of ``depth`` in both directions, with the camera that images it (measured depths
    kept, none blended across an edge)."""
    if k == 1:
        return depth, camera
    kept = depth[::k, ::k]
    return kept, Camera(kept.shape[1], kept.shape[0], camera.fx / k, camera.fy / k, camera.cx / k, camera.cy / k)
