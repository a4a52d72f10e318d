"""An Intel RealSense camera as a live RGB-D source (``pyrealsense2``, the ``realsense`` extra).

The camera's depth and colour sensors are opened directly and paired by librealsense's syncer, then depth
is aligned to colour; intrinsics are the colour stream's and the depth scale is the device's. A software
device (librealsense's own, frames injected by a test) goes through the same code after the device.
"""

from __future__ import annotations

import ctypes
import importlib.util
import platform
import time
from pathlib import Path

import numpy as np
import torch

from mute_slam.errors import DataError
from mute_slam.structures import Camera, Frame


def import_pyrealsense2():
    """``pyrealsense2``; where the system has no libusb-1.0 (containers, CI), the copy that the ``libusb``
    package ships (the ``realsense`` extra installs it) is loaded first, which satisfies the wheel's link."""
    try:
        import pyrealsense2
        return pyrealsense2
    except ImportError as error:
        if "libusb" not in str(error):
            raise DataError("the RealSense source needs pyrealsense2: pip install 'mute-slam[realsense]' "
                            f"({error})") from None
    spec = importlib.util.find_spec("libusb")
    machine = {"x86_64": "x*64", "AMD64": "x*64", "arm64": "aarch64"}.get(platform.machine(), platform.machine())
    bundled = [] if spec is None or spec.origin is None else sorted(
        Path(spec.origin).parent.glob(f"_platform/*linux/{machine}/libusb-1.0.so"))
    for library in bundled:
        try:
            ctypes.CDLL(str(library), mode=ctypes.RTLD_GLOBAL)
            import pyrealsense2
            return pyrealsense2
        except (OSError, ImportError):
            continue
    raise DataError("pyrealsense2 needs libusb-1.0: install it (apt install libusb-1.0-0) or the 'realsense' "
                    "extra's bundled copy (pip install 'mute-slam[realsense]')")


class RealSenseCamera:
    """Colour (rgb8) and depth (z16) streams of one device at one resolution and rate, depth aligned to colour.

    Args:
        width, height, fps: the stream mode, for both streams (the device must offer it).
        serial: which device (default: the first one found).
        device: an ``rs.device`` to use instead of looking one up (a software device in tests).
        timeout: seconds to wait for a frame pair.
    """

    def __init__(self, width: int = 640, height: int = 480, fps: int = 30, serial: str | None = None,
                 device=None, timeout: float = 5.0) -> None:
        self.rs = import_pyrealsense2()
        self.width, self.height, self.fps, self.timeout = width, height, fps, timeout
        self.device = device if device is not None else self._find(serial)
        self.sensors, self.camera, self.depth_scale = [], None, 1.0

    def _find(self, serial: str | None):
        devices = list(self.rs.context().query_devices())
        for device in devices:
            if serial is None or device.get_info(self.rs.camera_info.serial_number) == serial:
                return device
        found = ", ".join(d.get_info(self.rs.camera_info.serial_number) for d in devices) or "none"
        raise DataError(f"--data.serial {serial}: no such RealSense camera (connected: {found})" if serial else
                        "no RealSense camera connected (check the USB 3 cable and `rs-enumerate-devices`)")

    def _profile(self, stream, fmt):
        """The sensor and stream profile of ``stream`` in ``fmt`` at this mode."""
        rs = self.rs
        for sensor in self.device.query_sensors():
            for profile in sensor.get_stream_profiles():
                video = profile.as_video_stream_profile()
                if (profile.stream_type() == stream and profile.format() == fmt and profile.fps() == self.fps
                        and (video.width(), video.height()) == (self.width, self.height)):
                    return sensor, profile
        raise DataError(f"--data.width {self.width} --data.height {self.height} --data.fps {self.fps}: the camera "
                        f"has no {stream} stream in {fmt} at that mode (`rs-enumerate-devices` lists its modes)")

    def start(self) -> Camera:
        """Open both streams; returns the colour intrinsics (those of the aligned depth too)."""
        rs = self.rs
        depth_sensor, depth = self._profile(rs.stream.depth, rs.format.z16)
        color_sensor, color = self._profile(rs.stream.color, rs.format.rgb8)
        self.depth_scale = float(depth_sensor.as_depth_sensor().get_depth_scale())
        self.syncer, self.align = rs.syncer(), rs.align(rs.stream.color)
        for sensor, profile in ((depth_sensor, depth), (color_sensor, color)):
            sensor.open(profile)
            sensor.start(self.syncer)
            self.sensors.append(sensor)
        k = color.as_video_stream_profile().get_intrinsics()
        self.camera = Camera(width=k.width, height=k.height, fx=k.fx, fy=k.fy, cx=k.ppx, cy=k.ppy)
        return self.camera

    def read(self, index: int) -> Frame:
        """The next colour/depth pair (blocks until the camera delivers one)."""
        deadline = time.monotonic() + self.timeout
        while True:
            left = max(1, int(1000 * (deadline - time.monotonic())))
            try:
                frames = self.syncer.wait_for_frames(left)
            except RuntimeError:
                raise DataError(f"the RealSense camera delivered no frame for {self.timeout:.0f} s") from None
            if frames.get_depth_frame() and frames.get_color_frame():
                break
        frames = self.align.process(frames)
        depth, color = frames.get_depth_frame(), frames.get_color_frame()
        metres = np.asanyarray(depth.get_data()).astype(np.float32) * self.depth_scale
        rgb = np.asanyarray(color.get_data()).astype(np.float32) / 255.0
        return Frame(index=index, rgb=torch.from_numpy(rgb), depth=torch.from_numpy(metres), camera=self.camera,
                     timestamp=color.get_timestamp() / 1000.0, source=f"RealSense frame {color.get_frame_number()}")

    def stop(self) -> None:
        for sensor in self.sensors:
            try:
                sensor.stop()
                sensor.close()
            except RuntimeError:
                pass  # already stopped (the device was unplugged)
        self.sensors = []
