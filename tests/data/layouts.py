"""Writers of small fixtures in each data set's on-disk layout, from frames with known ground truth."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np

from mute_slam.trajectory_io import write_tum


def as_bgr(frame) -> np.ndarray:
    return cv2.cvtColor(np.round(frame.rgb.numpy() * 255).astype(np.uint8), cv2.COLOR_RGB2BGR)


def as_raw_depth(frame, scale: float) -> np.ndarray:
    return np.round(frame.depth.numpy() * scale).astype(np.uint16)


def pose_of(frame) -> np.ndarray:
    return frame.pose.double().numpy()


def k_text(camera, size: int = 4) -> str:
    k = np.eye(size)
    k[:3, :3] = camera.matrix()
    return "\n".join(" ".join(f"{v:.6f}" for v in row) for row in k)


def write_scannet(root: Path, frames, frames_level: bool = False) -> Path:
    base = root / "frames" if frames_level else root
    for sub in ("color", "depth", "pose", "intrinsic"):
        (base / sub).mkdir(parents=True)
    for f in frames:  # unpadded integer names, colour at twice the depth size as the exporter writes it
        big = cv2.resize(as_bgr(f), (2 * f.camera.width, 2 * f.camera.height), interpolation=cv2.INTER_CUBIC)
        cv2.imwrite(str(base / "color" / f"{f.index}.jpg"), big, [cv2.IMWRITE_JPEG_QUALITY, 98])
        cv2.imwrite(str(base / "depth" / f"{f.index}.png"), as_raw_depth(f, 1000.0))
        np.savetxt(base / "pose" / f"{f.index}.txt", pose_of(f))
    (base / "intrinsic" / "intrinsic_depth.txt").write_text(k_text(frames[0].camera))
    return root


def write_tum_sequence(root: Path, frames, t0: float = 1305031102.0) -> Path:
    (root / "rgb").mkdir(parents=True)
    (root / "depth").mkdir()
    rgb_lines, depth_lines, stamps, poses = ["# color images"], ["# depth maps"], [], []
    for f in frames:
        t = t0 + f.index / 30.0
        cv2.imwrite(str(root / "rgb" / f"{t:.6f}.png"), as_bgr(f))
        cv2.imwrite(str(root / "depth" / f"{t + 0.011:.6f}.png"), as_raw_depth(f, 5000.0))
        rgb_lines.append(f"{t:.6f} rgb/{t:.6f}.png")
        depth_lines.append(f"{t + 0.011:.6f} depth/{t + 0.011:.6f}.png")
        decoy = pose_of(f).copy()
        decoy[:3, 3] += 1.0  # a mocap sample further away in time, with a wrong pose
        stamps += [t - 0.003, t + 0.013]
        poses += [pose_of(f), decoy]
    (root / "rgb.txt").write_text("\n".join(rgb_lines) + "\n")
    (root / "depth.txt").write_text("\n".join(depth_lines) + "\n")
    order = np.argsort(stamps)
    write_tum(root / "groundtruth.txt", np.asarray(stamps)[order], np.asarray(poses)[order])
    return root


def write_apartment(root: Path, frames) -> Path:
    (root / "color").mkdir(parents=True)
    (root / "depth").mkdir()
    (root / "scene").mkdir()
    blocks = []
    for f in frames:
        cv2.imwrite(str(root / "color" / f"{f.index:05d}.jpg"), as_bgr(f), [cv2.IMWRITE_JPEG_QUALITY, 98])
        cv2.imwrite(str(root / "depth" / f"{f.index:05d}.png"), as_raw_depth(f, 1000.0))
        rows = "\n".join(" ".join(f"{v:.9f}" for v in row) for row in pose_of(f))
        blocks.append(f"{f.index} {f.index} {f.index + 1}\n{rows}")
    (root / "scene" / "trajectory.log").write_text("\n".join(blocks) + "\n")
    return root


def write_seven_scenes(root: Path, frames, invalid_patch: bool = True) -> Path:
    root.mkdir(parents=True)
    for f in frames:
        stem = root / f"frame-{f.index:06d}"
        cv2.imwrite(f"{stem}.color.png", as_bgr(f))
        raw = as_raw_depth(f, 1000.0)
        if invalid_patch:
            raw[:4, :4] = 65535  # the data set's "no measurement" value
        cv2.imwrite(f"{stem}.depth.png", raw)
        np.savetxt(f"{stem}.pose.txt", pose_of(f))
    (root / "camera-intrinsics.txt").write_text(k_text(frames[0].camera, 3))
    return root


def write_folder(root: Path, frames, depth_scale: float = 1000.0, poses: bool = True) -> Path:
    (root / "color").mkdir(parents=True)
    (root / "depth").mkdir()
    for f in frames:
        cv2.imwrite(str(root / "color" / f"{f.index:06d}.png"), as_bgr(f))
        cv2.imwrite(str(root / "depth" / f"{f.index:06d}.png"), as_raw_depth(f, depth_scale))
    c = frames[0].camera
    intrinsics = {"width": c.width, "height": c.height, "fx": c.fx, "fy": c.fy, "cx": c.cx, "cy": c.cy,
                  "depth_scale": depth_scale}
    (root / "intrinsics.json").write_text(json.dumps(intrinsics))
    if poses:
        (root / "poses.txt").write_text("\n".join(" ".join(f"{v:.9f}" for v in pose_of(f).ravel()) for f in frames))
    return root
