"""A smooth, hand-held-like camera path through a scene, with its ground-truth poses.

The camera moves at constant speed along a Catmull-Rom spline through the scene's control points (about
2 cm per frame at 30 Hz), at eye height, looking slightly down; low-frequency wobble in position and angle
imitates a hand. Poses are camera-to-world with OpenCV camera axes (x right, y down, z forward).
The ``loop`` path is the scene's closed tour instead, always looking along it; :func:`lap_frames` frames
bring the camera back to its start.
"""

from __future__ import annotations

import numpy as np

from mute_slam.errors import DataError
from mute_slam.synthetic.scene import Scene

STEP = 0.02  # metres per frame
EYE_HEIGHT = 1.4
PATHS = ("default", "loop")


def _catmull_rom(points: np.ndarray, closed: bool, samples_per_segment: int = 200) -> np.ndarray:
    """Dense samples (M, 2) of the uniform Catmull-Rom spline through ``points`` (K, 2)."""
    if closed:
        ext = np.concatenate([points[-1:], points, points[:2]])
    else:
        ext = np.concatenate([2 * points[:1] - points[1:2], points, 2 * points[-1:] - points[-2:-1]])
    s = np.linspace(0, 1, samples_per_segment, endpoint=False)[:, None]
    out = []
    for k in range(len(ext) - 3):
        p0, p1, p2, p3 = ext[k : k + 4]
        out.append(
            0.5 * (2 * p1 + (p2 - p0) * s + (2 * p0 - 5 * p1 + 4 * p2 - p3) * s**2 + (3 * p1 - p0 - 3 * p2 + p3) * s**3)
        )
    out.append(ext[-2:-1])
    return np.concatenate(out)


def _resample(curve: np.ndarray, step: float, count: int, closed: bool, first: int = 0) -> np.ndarray:
    """``count`` points at arc-length spacing ``step`` along ``curve`` from point ``first`` (looping when
    closed, where ``first`` may be negative)."""
    seg = np.linalg.norm(np.diff(curve, axis=0), axis=1)
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    s = (np.arange(count) + first) * step
    if closed:
        s = np.mod(s, arc[-1])
    elif s[-1] > arc[-1]:
        raise DataError(f"the {count}-frame path needs {s[-1]:.1f} m but the scene's path is {arc[-1]:.1f} m long")
    return np.stack([np.interp(s, arc, curve[:, d]) for d in range(2)], axis=1)


def look_at(position: np.ndarray, yaw: float, pitch: float, roll: float) -> np.ndarray:
    """Camera-to-world 4x4 at ``position`` looking along ``yaw`` (from +x, about +z), pitched and rolled."""
    forward = np.array([np.cos(yaw) * np.cos(pitch), np.sin(yaw) * np.cos(pitch), np.sin(pitch)])
    right = np.cross(forward, [0.0, 0.0, 1.0])
    right /= np.linalg.norm(right)
    down = np.cross(forward, right)
    c, s = np.cos(roll), np.sin(roll)
    right, down = c * right + s * down, -s * right + c * down
    pose = np.eye(4)
    pose[:3, :3] = np.stack([right, down, forward], axis=1)
    pose[:3, 3] = position
    return pose


def _control(scene: Scene, path: str) -> tuple[np.ndarray, bool, str]:
    """Control points, closedness and look of the ``path`` (one of :data:`PATHS`)."""
    if path == "default":
        return scene.path, scene.closed, scene.look
    if path == "loop" and scene.loop is not None:
        return scene.loop, True, "along"
    raise DataError(f"unknown camera path {path!r} for the {scene.name} scene; choose one of {', '.join(PATHS)}")


def lap_frames(scene: Scene, path: str = "loop") -> int:
    """Frames of one lap of a closed path: the last frame is within a step of the first."""
    points, closed, _ = _control(scene, path)
    if not closed:
        raise DataError(f"the {scene.name} scene's {path} path is not closed")
    return int(round(np.linalg.norm(np.diff(_catmull_rom(points, True), axis=0), axis=1).sum() / STEP))


def camera_path(scene: Scene, frames: int, seed: int = 0, path: str = "default") -> np.ndarray:
    """(frames, 4, 4) float64 camera-to-world poses along the scene's ``path``."""
    if frames < 1:
        raise DataError(f"frames must be >= 1, got {frames}")
    points, closed, look = _control(scene, path)
    rng = np.random.default_rng(seed + 7919)
    curve = _catmull_rom(points, closed)
    xy = _resample(curve, STEP, frames + 1, closed)
    t = np.arange(frames) / 30.0

    def wobble(amplitude: float) -> np.ndarray:
        freqs, phases = rng.uniform(0.2, 0.9, 3), rng.uniform(0, 2 * np.pi, 3)
        return amplitude * sum(np.sin(2 * np.pi * f * t + p) for f, p in zip(freqs, phases)) / 3

    heading = np.unwrap(np.arctan2(*(xy[1:] - xy[:-1]).T[::-1]))
    if look == "sweep":
        start = np.arctan2(*(xy[0] - np.mean(points, axis=0))[::-1])
        yaw = start + np.radians(0.9) * np.arange(frames)  # a steady turn, about 0.9 degrees per frame
    else:
        kernel = np.ones(61) / 61  # smooth the heading so corners turn over about two seconds
        if closed:  # the heading before the start and after the end is the lap's own
            around = _resample(curve, STEP, frames + 61, closed, first=-30)
            padded = np.unwrap(np.arctan2(*(around[1:] - around[:-1]).T[::-1]))
            padded += np.round((heading[0] - padded[30]) / (2 * np.pi)) * 2 * np.pi
        else:
            padded = np.pad(heading, 30, mode="edge")
        yaw = np.convolve(padded, kernel, mode="valid") + np.radians(25) * np.sin(2 * np.pi * 0.12 * t)
    yaw = yaw + np.radians(1.0) * wobble(1.0)
    pitch = np.radians(-10.0) + np.radians(3.0) * wobble(1.0)
    roll = np.radians(1.0) * wobble(1.0)
    position = np.concatenate([xy[:-1], np.full((frames, 1), EYE_HEIGHT)], axis=1)
    position += np.stack([wobble(0.02), wobble(0.02), wobble(0.03)], axis=1)
    return np.stack([look_at(position[i], yaw[i], pitch[i], roll[i]) for i in range(frames)])
