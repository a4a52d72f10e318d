"""Rendering of synthetic RGB-D frames by analytic ray casting (vectorised over all pixels)."""

from __future__ import annotations

import torch

from mute_slam.structures import Camera
from mute_slam.synthetic.scene import Scene
from mute_slam.synthetic.sensor import SensorModel
from mute_slam.synthetic.texture import shade

# Kinect-class 640x480 intrinsics (as TUM's default), scaled for lower resolutions.
DEFAULT_CAMERA = Camera(640, 480, 525.0, 525.0, 319.5, 239.5)


def render_frame(
    scene: Scene,
    pose: torch.Tensor,
    camera: Camera,
    sensor: SensorModel | None = None,
    generator: torch.Generator | None = None,
    backend: str = "auto",
) -> tuple[torch.Tensor, torch.Tensor]:
    """Colour (H, W, 3) in [0, 1] and depth (H, W) in metres seen from camera-to-world ``pose`` (4, 4).

    Without a sensor model the depth is exact: the distance along the optical axis to the first surface
    (0 where a ray hits nothing). ``backend`` picks the ray caster (``auto``, ``cpp`` or ``torch``).
    """
    pose = torch.as_tensor(pose, dtype=torch.float32)
    hits, directions = scene.cast_camera(pose, camera, backend)  # directions have camera-z 1, so t is depth
    origins = pose[:3, 3].expand_as(directions)
    hit = torch.isfinite(hits.t)
    t = torch.where(hit, hits.t, torch.zeros_like(hits.t))
    points = origins + t[:, None] * directions
    rgb = shade(points, hits.normal, scene.material_table, hits.index)
    depth = t.reshape(camera.height, camera.width)
    rgb = rgb.reshape(camera.height, camera.width, 3)
    if sensor is not None:
        cos = (torch.nn.functional.normalize(directions, dim=-1) * hits.normal).sum(-1)
        rgb, depth = sensor.apply(rgb, depth, cos.reshape(depth.shape), generator or torch.Generator())
    return rgb, depth
