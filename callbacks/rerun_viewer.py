"""Watch the map grow in the Rerun viewer (``rerun-sdk``, the ``viewer`` extra): live, or from a saved ``.rrd``."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation
from typing_extensions import override

from mute_slam.callbacks.rendered_view import as_uint8, render_view
from mute_slam.callbacks.slam_callback import SLAMCallback
from mute_slam.errors import DataError
from mute_slam.mesh import extract_mesh
from mute_slam.run_outputs import run_folder

VIEWER_PORT = 9876


def submap_boxes(submaps):
    """The sub-maps' boxes in the world, turned as loop closure left them."""
    import rerun as rr

    centres, halves, rotations = [], [], []
    for submap in submaps:
        lo, hi = submap.bound.double().numpy()
        pose = submap.pose.double().numpy()
        centres.append(pose[:3, :3] @ ((lo + hi) / 2) + pose[:3, 3])
        halves.append((hi - lo) / 2)
        rotations.append(Rotation.from_matrix(pose[:3, :3]).as_quat())  # x, y, z, w as Rerun reads it
    empty = np.zeros((0, 3))
    return rr.Boxes3D(centers=centres or empty, half_sizes=halves or empty, quaternions=rotations or np.zeros((0, 4)),
                      labels=[f"sub-map {k}" for k in range(len(submaps))])


def loop_edges(state):
    """One segment per loop closure, between the two keyframes' estimated camera centres."""
    import rerun as rr

    segments = [[state.trajectory.pose(e.keyframe)[:3, 3].numpy(), state.trajectory.pose(e.match)[:3, 3].numpy()]
                for e in state.loop_edges]
    return rr.LineStrips3D(segments, colors=[[220, 40, 220]])


class RerunViewer(SLAMCallback):
    """Streams, per frame (timeline ``frame``): the camera (``world/camera``: pose, pinhole frustum, its RGB and
    input depth), the map's rendering of the frame (``rendered/rgb``, ``rendered/depth``), the estimated and
    ground-truth trajectories (``world/trajectory/*``), the sub-map boxes (``world/submaps``), loop-closure
    edges between the two keyframes (``world/loops``), and every
    ``mesh_every`` frames and at the end the mesh (``world/mesh``). World coordinates are the run's (OpenCV
    camera axes: x right, y down, z forward).

    Args:
        save: ``.rrd`` file to write (relative: in the run folder); None = none.
        spawn: start a Rerun viewer on this machine and stream to it.
        connect: stream to a running viewer at this gRPC URL (``rerun+http://HOST:9876/proxy``).
        image_width: width of the logged images (height follows the aspect ratio).
        mesh_every: frames between meshes (0 = only the final one); ``mesh_voxel`` is their grid in metres.
    """

    def __init__(self, save: str | None = "viewer.rrd", spawn: bool = False, connect: str | None = None,
                 image_width: int = 160, mesh_every: int = 20, mesh_voxel: float = 0.05) -> None:
        if image_width < 8 or mesh_every < 0 or mesh_voxel <= 0:
            raise DataError(f"RerunViewer needs image_width >= 8, mesh_every >= 0 and mesh_voxel > 0, got "
                            f"{image_width}, {mesh_every}, {mesh_voxel}")
        if save is None and not spawn and connect is None:
            raise DataError("RerunViewer: set save, spawn or connect (otherwise nothing would see the stream)")
        self.save, self.spawn, self.connect = save, spawn, connect
        self.image_width, self.mesh_every, self.mesh_voxel = image_width, mesh_every, mesh_voxel
        self.recording = None

    # ------------------------------------------------------------------------------------ the stream
    @override
    def on_fit_start(self, trainer, pl_module) -> None:
        try:
            import rerun as rr
        except ImportError:
            raise DataError("RerunViewer needs rerun-sdk: pip install 'mute-slam[viewer]'") from None
        folder = run_folder(trainer)
        self.recording = rr.RecordingStream("mute-slam", recording_id=str(folder or "mute-slam"))
        sinks = []
        if self.save is not None:
            path = Path(self.save)
            path = path if path.is_absolute() or folder is None else folder / path
            path.parent.mkdir(parents=True, exist_ok=True)
            sinks.append(rr.FileSink(str(path)))
        if self.spawn:
            self.recording.spawn(port=VIEWER_PORT, connect=False)
            sinks.append(rr.GrpcSink(f"rerun+http://127.0.0.1:{VIEWER_PORT}/proxy"))
        if self.connect is not None:
            sinks.append(rr.GrpcSink(self.connect))
        self.recording.set_sinks(*sinks)
        self.recording.log("world", rr.ViewCoordinates.RDF, static=True)

    def close(self) -> None:
        if self.recording is not None:
            self.recording.flush()
            self.recording.disconnect()
            self.recording = None

    @override
    def on_fit_end(self, trainer, pl_module) -> None:
        self.close()  # after every callback's on_train_end: the final mesh is in

    @override
    def on_exception(self, trainer, pl_module, exception: BaseException) -> None:
        self.close()  # what was streamed stays readable

    # ------------------------------------------------------------------------------------ per frame
    @override
    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        import rerun as rr

        if self.recording is None:
            return
        rec, state = self.recording, pl_module.state
        rec.set_time("frame", sequence=batch.index)
        pose = state.trajectory.pose(batch.index).double().numpy()
        view = render_view(state, batch, self.image_width)
        rec.log("world/camera", rr.Transform3D(translation=pose[:3, 3], mat3x3=pose[:3, :3]))
        rec.log("world/camera/image", rr.Pinhole(image_from_camera=view.camera.matrix(),
                                                 resolution=[view.camera.width, view.camera.height]))
        rec.log("world/camera/image/rgb", rr.Image(as_uint8(view.rgb)))
        rec.log("world/camera/image/depth", rr.DepthImage(view.depth, meter=1.0))
        rec.log("rendered/rgb", rr.Image(as_uint8(view.rendered_rgb)))
        rec.log("rendered/depth", rr.DepthImage(view.rendered_depth, meter=1.0))
        _, _, estimated, ground_truth = state.trajectory.arrays()
        rec.log("world/trajectory/estimated", rr.LineStrips3D([estimated[:, :3, 3].numpy()], colors=[[255, 140, 0]]))
        known = state.trajectory.known().numpy()
        if known.any():
            rec.log("world/trajectory/ground_truth",
                    rr.LineStrips3D([ground_truth[known, :3, 3].numpy()], colors=[[60, 200, 60]]))
        rec.log("world/submaps", submap_boxes(state.scene.multimap.submaps))
        rec.log("world/loops", loop_edges(state))
        if self.mesh_every and (batch.index + 1) % self.mesh_every == 0 and len(state.scene.multimap):
            pl_module.slam_loop.synchronise()
            self._log_mesh(extract_mesh(state, self.mesh_voxel).merged)

    @override
    def on_mesh_extracted(self, trainer, pl_module, mesh, frame_index: int, final: bool) -> None:
        if self.recording is not None and final:
            self.recording.set_time("frame", sequence=frame_index)
            self._log_mesh(mesh.merged)

    def _log_mesh(self, mesh) -> None:
        import rerun as rr

        if len(mesh.faces):
            colours = np.asarray(mesh.visual.vertex_colors)[:, :3]
            self.recording.log("world/mesh", rr.Mesh3D(vertex_positions=mesh.vertices, triangle_indices=mesh.faces,
                                                       vertex_colors=colours))

