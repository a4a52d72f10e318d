"""Open3D's classical dense RGB-D SLAM (frame-to-model point-to-plane ICP against a ray-cast TSDF of voxel blocks)
on the frames a mute-slam config reads: the baseline the speed and accuracy targets are set against, timed and
scored here the way ``frame_time.py`` times and scores mute-slam (seconds per ``step``, data loading excluded;
ATE RMSE with the same pairing and alignment), so the two run one after the other on the same machine.

Open3D is not a mute-slam dependency (a 380 MB wheel with a web-viewer stack): ``pip install open3d`` beside it.
Where the system has no libusb-1.0 (Open3D's RealSense support links it), the library of the ``libusb`` wheel
(the ``realsense`` extra's) is preloaded. Run, e.g.::

    python benchmarks/open3d_dense_slam.py --config configs/tum.yaml --root ../shared/data/tum_fr1_xyz_37
    python benchmarks/open3d_dense_slam.py --config configs/7scenes.yaml \
        --root ../shared/data/7scenes_redkitchen_600_999 --threads 2

The last line is ``seconds per frame: <x>``.
"""

from __future__ import annotations

import argparse
import ctypes
import os
import statistics
import time
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def import_open3d():
    """Open3D, with libusb preloaded from the ``libusb`` wheel where the system lacks it."""
    try:
        import open3d
    except ImportError as error:
        if "libusb" not in str(error):
            raise SystemExit(f"open3d is not installed ({error}); pip install open3d") from None
        try:
            import libusb  # the realsense extra's wheel bundles the library
        except ImportError:
            raise SystemExit(f"open3d needs libusb-1.0 ({error}): install it, or the libusb wheel") from None
        bundled = sorted(Path(libusb.__file__).parent.glob("_platform/_linux/x64/libusb-1.0.so"))
        if not bundled:
            raise SystemExit(f"open3d needs libusb-1.0 ({error}) and the libusb wheel has no Linux x64 copy") from None
        ctypes.CDLL(str(bundled[0]), mode=ctypes.RTLD_GLOBAL)
        import open3d
    return open3d


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--config", type=Path, default=REPO / "configs" / "tum.yaml", help="the data section is read")
    parser.add_argument("--root", help="--data.root for the config")
    parser.add_argument("--frames", type=int, help="frames to run (default: all)")
    parser.add_argument("--threads", type=int, default=2, help="OpenMP threads (default 2)")
    parser.add_argument("--voxel", type=float, default=0.02, help="TSDF voxel in metres (default 0.02)")
    parser.add_argument("--depth-max", type=float, default=3.0, help="depth beyond this is dropped (default 3 m)")
    parser.add_argument("--trunc", type=float, default=8.0, help="truncation in voxels (default 8)")
    args = parser.parse_args()
    os.environ["OMP_NUM_THREADS"] = str(args.threads)  # read when Open3D's OpenMP starts
    o3d = import_open3d()
    o3d.utility.set_verbosity_level(o3d.utility.VerbosityLevel.Error)

    import torch
    from frame_time import read_config  # imports torch: after OMP_NUM_THREADS is set

    from mute_slam.metrics.trajectory_report import trajectory_ate
    from mute_slam.run_config import instantiate_data
    from mute_slam.trajectory import Trajectory

    dataset = instantiate_data(read_config(args.config, args.root, args.frames)).dataset
    first = dataset[0]
    camera = first.camera
    intrinsic = o3d.core.Tensor([[camera.fx, 0, camera.cx], [0, camera.fy, camera.cy], [0, 0, 1]],
                                o3d.core.Dtype.Float64)
    device = o3d.core.Device("CPU:0")
    start_pose = first.pose.double().numpy() if first.pose is not None else np.eye(4)
    pose = o3d.core.Tensor(start_pose)
    model = o3d.t.pipelines.slam.Model(args.voxel, 16, 40000, pose, device)
    current = o3d.t.pipelines.slam.Frame(camera.height, camera.width, intrinsic, device)
    raycast = o3d.t.pipelines.slam.Frame(camera.height, camera.width, intrinsic, device)
    trajectory, seconds, lost = Trajectory(), [], 0
    for index in range(len(dataset)):
        frame = dataset[index]
        step = time.perf_counter()
        current.set_data_from_image("depth", o3d.t.geometry.Image(o3d.core.Tensor(frame.depth.numpy())))
        current.set_data_from_image("color", o3d.t.geometry.Image(o3d.core.Tensor(frame.rgb.numpy())))  # integrated
        if index > 0:
            result = model.track_frame_to_model(current, raycast, 1.0, args.depth_max)
            if result.fitness > 0:
                pose = pose @ result.transformation
            else:
                lost += 1  # no overlap with the model: the last pose stands
        model.update_frame_pose(index, pose)
        model.integrate(current, 1.0, args.depth_max, args.trunc)
        model.synthesize_model_frame(raycast, 1.0, 0.1, args.depth_max, args.trunc, False)
        seconds.append(time.perf_counter() - step)
        trajectory.record(frame, torch.from_numpy(pose.numpy()).float())
    ate = trajectory_ate(trajectory).rmse
    print(f"{args.config.name}, {len(seconds)} frames, Open3D {o3d.__version__} dense SLAM, {args.threads} threads, "
          f"{args.voxel * 100:g} cm voxels, depth <= {args.depth_max:g} m")
    print(f"ATE RMSE: {ate * 100:.2f} cm; frames without a fit: {lost}")
    print(f"median s/frame: {statistics.median(seconds):.4f}")
    print(f"seconds per frame: {sum(seconds) / len(seconds):.4f}")


if __name__ == "__main__":
    main()
