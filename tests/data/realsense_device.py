"""A librealsense software device that plays frames of ours as a RealSense camera would deliver them."""

from __future__ import annotations

import collections
import threading
import time

import numpy as np

from mute_slam.structures import Frame


class SoftwareCamera:
    """Depth (z16 at ``depth_units`` metres per unit) and colour (rgb8) sensors at one mode, with the frames'
    intrinsics for both and identity extrinsics, so aligned depth should equal the injected depth."""

    def __init__(self, rs, frames: list[Frame], fps: int = 30, depth_units: float = 0.00025) -> None:
        self.rs, self.frames, self.fps, self.depth_units = rs, frames, fps, depth_units
        camera = frames[0].camera
        self.device = rs.software_device()
        self.device.register_info(rs.camera_info.name, "mute-slam software camera")
        self.device.register_info(rs.camera_info.serial_number, "0000")
        self.depth_sensor, self.color_sensor = self.device.add_sensor("Depth"), self.device.add_sensor("Color")
        self.depth_profile = self._stream(self.depth_sensor, rs.stream.depth, rs.format.z16, 2, 0, camera)
        self.color_profile = self._stream(self.color_sensor, rs.stream.color, rs.format.rgb8, 3, 1, camera)
        self.depth_sensor.add_read_only_option(rs.option.depth_units, depth_units)
        identity = rs.extrinsics()
        identity.rotation, identity.translation = [1, 0, 0, 0, 1, 0, 0, 0, 1], [0, 0, 0]
        self.depth_profile.register_extrinsics_to(self.color_profile, identity)
        self.device.create_matcher(rs.matchers.default)
        self.sent = 0
        self._alive = collections.deque(maxlen=256)  # librealsense may read injected pixels after inject returns

    def _stream(self, sensor, kind, fmt, bpp, uid, camera):
        rs = self.rs
        k = rs.intrinsics()
        k.width, k.height, k.fx, k.fy, k.ppx, k.ppy = camera.width, camera.height, camera.fx, camera.fy, camera.cx, camera.cy
        k.model, k.coeffs = rs.distortion.none, [0.0] * 5
        stream = rs.video_stream()
        stream.type, stream.index, stream.uid, stream.fmt, stream.bpp = kind, 0, uid, fmt, bpp
        stream.width, stream.height, stream.fps, stream.intrinsics = camera.width, camera.height, self.fps, k
        return sensor.add_video_stream(stream)

    def raw(self, frame: Frame) -> tuple[np.ndarray, np.ndarray]:
        """The frame as the camera's bytes: rgb8 and z16 depth units."""
        rgb = np.round(frame.rgb.numpy() * 255).astype(np.uint8)
        depth = np.round(frame.depth.numpy() / self.depth_units).astype(np.uint16)
        return rgb, depth

    def inject(self, frame: Frame) -> None:
        rs = self.rs
        rgb, depth = self.raw(frame)
        self._alive.append((rgb, depth))
        stamp = self.sent * 1000.0 / self.fps
        for sensor, profile, pixels, bpp in ((self.depth_sensor, self.depth_profile, depth, 2),
                                             (self.color_sensor, self.color_profile, rgb, 3)):
            out = rs.software_video_frame()
            out.pixels, out.bpp, out.stride = pixels, bpp, bpp * pixels.shape[1]
            out.timestamp, out.domain, out.frame_number = stamp, rs.timestamp_domain.hardware_clock, self.sent
            out.profile = profile.as_video_stream_profile()
            if bpp == 2:
                out.depth_units = self.depth_units
            sensor.on_video_frame(out)
        self.sent += 1

    def play(self, until) -> threading.Thread:
        """Inject the frames at ``fps`` on a thread (over and over) until ``until()`` is true."""
        def run():
            while not until():
                self.inject(self.frames[self.sent % len(self.frames)])
                time.sleep(1.0 / self.fps)

        thread = threading.Thread(target=run, name="software-camera", daemon=True)
        thread.start()
        return thread
