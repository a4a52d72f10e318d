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


def write_rosbag(path: Path, frames, storage: str = "ros1", depth: str = "16UC1", color: str = "rgb8",
                 ground_truth: str | None = "pose", camera_info: bool = True, t0: float = 1305031102.0) -> Path:
    """A bag with the TUM bags' topics: ``storage`` ros1 (``.bag``), sqlite3 or mcap (ROS 2 folders); colour
    ``rgb8`` / ``bgr8`` Images or ``png`` CompressedImages (another name labels RGB bytes with it); depth ``16UC1`` (mm) or ``32FC1`` (m); ground truth
    as a ``pose`` topic (``/groundtruth``), as ``tf`` (``/world`` -> ``/kinect`` moving, ``/kinect`` ->
    ``/optical`` static, composing to the frame's pose) or none. Depth stamps trail colour by 11 ms."""
    import torch
    from rosbags.rosbag1 import Writer as Writer1
    from rosbags.rosbag2 import StoragePlugin, Writer as Writer2
    from rosbags.typesys import Stores, get_typestore

    ros1 = storage == "ros1"
    store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    if ros1:  # ROS 1 bags carry tf2_msgs/TFMessage too; the noetic store lacks it
        from rosbags.typesys import get_types_from_msg

        store.register(get_types_from_msg("geometry_msgs/TransformStamped[] transforms", "tf2_msgs/msg/TFMessage"))
    types = store.types
    serialize = store.serialize_ros1 if ros1 else store.serialize_cdr

    def header(stamp: float, frame: str):
        time = types["builtin_interfaces/msg/Time"](sec=int(stamp), nanosec=int(round((stamp % 1) * 1e9)))
        extra = {"seq": 0} if ros1 else {}
        return types["std_msgs/msg/Header"](**extra, stamp=time, frame_id=frame)

    def image(stamp, array, encoding):
        height, width = array.shape[:2]
        data = np.ascontiguousarray(array).view(np.uint8).reshape(-1)
        return types["sensor_msgs/msg/Image"](header=header(stamp, "optical"), height=height, width=width,
                                              encoding=encoding, is_bigendian=0, step=data.size // height, data=data)

    def transform(stamp, parent, child, pose):
        from mute_slam.geometry import matrix_to_quaternion

        w, x, y, z = matrix_to_quaternion(torch.as_tensor(pose[None, :3, :3]))[0].tolist()
        vec = types["geometry_msgs/msg/Vector3"](x=pose[0, 3], y=pose[1, 3], z=pose[2, 3])
        rot = types["geometry_msgs/msg/Quaternion"](x=x, y=y, z=z, w=w)
        return types["geometry_msgs/msg/TransformStamped"](
            header=header(stamp, parent), child_frame_id=child,
            transform=types["geometry_msgs/msg/Transform"](translation=vec, rotation=rot))

    messages = []  # (topic, type, stamp, message)
    c = frames[0].camera
    if camera_info:
        k = np.array([c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1], dtype=np.float64)
        fields = ({"D": np.zeros(5), "K": k, "R": np.eye(3).ravel(), "P": np.zeros(12)} if ros1 else
                  {"d": np.zeros(5), "k": k, "r": np.eye(3).ravel(), "p": np.zeros(12)})
        roi = types["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
        info = types["sensor_msgs/msg/CameraInfo"](header=header(t0, "optical"), height=c.height, width=c.width,
                                                   distortion_model="plumb_bob", binning_x=0, binning_y=0, roi=roi,
                                                   **fields)
        messages.append(("/camera/rgb/camera_info", "sensor_msgs/msg/CameraInfo", t0, info))
    optical = np.eye(4)
    optical[:3, 3] = [0.1, -0.05, 0.02]  # a static mount offset the tf chain must compose
    if ground_truth == "tf":
        static = types["tf2_msgs/msg/TFMessage"](transforms=[transform(t0, "/kinect", "/optical", optical)])
        messages.append(("/tf_static", "tf2_msgs/msg/TFMessage", t0, static))
    for f in frames:
        t = t0 + f.index / 30.0
        rgb = np.round(f.rgb.numpy() * 255).astype(np.uint8)
        if color == "png":
            ok, png = cv2.imencode(".png", cv2.cvtColor(rgb, cv2.COLOR_RGB2BGR))
            msg = types["sensor_msgs/msg/CompressedImage"](header=header(t, "optical"), format="png",
                                                           data=png.reshape(-1))
            messages.append(("/camera/rgb/image_color", "sensor_msgs/msg/CompressedImage", t, msg))
        else:  # rgb8, bgr8, or any other label on RGB bytes (an encoding a reader must reject)
            array = rgb[..., ::-1] if color == "bgr8" else rgb
            messages.append(("/camera/rgb/image_color", "sensor_msgs/msg/Image", t, image(t, array, color)))
        metres = as_raw_depth(f, 1000.0).astype(np.float32) / 1000.0
        array = as_raw_depth(f, 1000.0) if depth == "16UC1" else np.where(metres > 0, metres, np.nan)
        messages.append(("/camera/depth/image", "sensor_msgs/msg/Image", t + 0.011, image(t + 0.011, array, depth)))
        pose = pose_of(f)
        if ground_truth == "pose":
            tf = transform(t - 0.003, "world", "camera", pose)
            msg = types["geometry_msgs/msg/PoseStamped"](header=tf.header, pose=types["geometry_msgs/msg/Pose"](
                position=types["geometry_msgs/msg/Point"](x=pose[0, 3], y=pose[1, 3], z=pose[2, 3]),
                orientation=tf.transform.rotation))
            messages.append(("/groundtruth", "geometry_msgs/msg/PoseStamped", t - 0.003, msg))
        elif ground_truth == "tf":
            body = pose @ np.linalg.inv(optical)  # world -> kinect, so that kinect -> optical gives the pose
            msg = types["tf2_msgs/msg/TFMessage"](transforms=[transform(t - 0.003, "/world", "/kinect", body)])
            messages.append(("/tf", "tf2_msgs/msg/TFMessage", t - 0.003, msg))
    messages.sort(key=lambda m: m[2])
    if ros1:
        writer = Writer1(path)
    else:
        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        writer = Writer2(path, version=9, storage_plugin=plugin)
    with writer:
        connections = {}
        for topic, msgtype, stamp, msg in messages:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=store)
            writer.write(connections[topic], int(round(stamp * 1e9)), serialize(msg, msgtype))
    return path
