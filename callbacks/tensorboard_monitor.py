"""Watch a run in TensorBoard: per-frame scalars keyed by frame index, image panels, trajectory, final mesh.

Scalars are written straight to the TensorBoard writer with the frame index as step: ``self.log`` would
repeat stale values for phases that run on a cadence (mapping, BA) and keep one value per step.
"""

from __future__ import annotations

import warnings

import numpy as np
import torch

from mute_slam.callbacks.slam_callback import SLAMCallback
from mute_slam.geometry import pixel_rays
from mute_slam.metrics import absolute_trajectory_error
from mute_slam.run_outputs import run_folder


def colorize(depth: np.ndarray, high: float) -> np.ndarray:
    """(H, W, 3) uint8 RGB of a depth map (0 = black), 0..``high`` metres on OpenCV's TURBO colour map."""
    import cv2

    scaled = np.clip(depth / max(high, 1e-6) * 255, 0, 255).astype(np.uint8)
    rgb = cv2.cvtColor(cv2.applyColorMap(scaled, cv2.COLORMAP_TURBO), cv2.COLOR_BGR2RGB)
    rgb[depth <= 0] = 0
    return rgb


def _loss_scalars(prefix: str, losses: list[float]) -> dict[str, float]:
    if not losses:
        return {}
    return {f"{prefix}/loss_first": losses[0], f"{prefix}/loss_last": losses[-1], f"{prefix}/loss_min": min(losses),
            f"{prefix}/iterations": float(len(losses))}


class TensorBoardMonitor(SLAMCallback):
    """Per frame: tracking loss (first, last, min over its iterations), mapping and BA losses when they run,
    sub-map, keyframe and parameter counts, seconds per frame and, with ground truth, the frame's translation
    error and the ATE so far. Every ``image_every`` frames: input RGB and depth beside rendered RGB and depth
    and the depth error (``images/frame``), and the trajectory from above (``images/trajectory``). At the end:
    the final mesh (TensorBoard mesh plugin, ``mesh/final``).

    Args:
        image_every: frames between image panels (0 = none).
        render_width: width of the rendered panel images (height follows the aspect ratio).
        mesh_voxel: marching-cubes voxel of the final mesh when no ``mesh/final.ply`` was written.
    """

    def __init__(self, image_every: int = 20, render_width: int = 128, mesh_voxel: float = 0.04) -> None:
        self.image_every, self.render_width, self.mesh_voxel = image_every, render_width, mesh_voxel
        self._warned = False

    def writer(self, trainer):
        from lightning.pytorch.loggers import TensorBoardLogger

        for logger in trainer.loggers:
            if isinstance(logger, TensorBoardLogger) and trainer.is_global_zero:
                return logger.experiment
        if not self._warned:
            warnings.warn("TensorBoardMonitor needs a TensorBoardLogger; nothing is written", stacklevel=2)
            self._warned = True
        return None

    def _scalars(self, trainer, values: dict[str, float], step: int) -> None:
        writer = self.writer(trainer)
        if writer is not None:
            for tag, value in values.items():
                writer.add_scalar(tag, value, global_step=step)

    # SLAM phase hooks
    def on_tracking_end(self, trainer, pl_module, frame) -> None:
        self._scalars(trainer, _loss_scalars("tracking", pl_module.slam_loop.tracking.losses), frame.index)

    def on_mapping_end(self, trainer, pl_module, frame) -> None:
        self._scalars(trainer, _loss_scalars("mapping", pl_module.slam_loop.mapping.losses), frame.index)

    def on_bundle_adjustment_end(self, trainer, pl_module, frame) -> None:
        self._scalars(trainer, _loss_scalars("ba", pl_module.slam_loop.bundle_adjustment.losses), frame.index)

    # Lightning hooks
    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        writer = self.writer(trainer)
        if writer is None:
            return
        index = batch.index
        values = {"map/submaps": float(len(pl_module.multimap)), "map/keyframes": float(len(pl_module.keyframes)),
                  "map/parameters": float(pl_module.parameter_count())}
        if pl_module.frame_seconds:
            values["time/seconds_per_frame"] = pl_module.frame_seconds[-1]
        if batch.pose is not None:
            estimate = pl_module.trajectory.pose(index)
            values["error/translation_m"] = float((estimate[:3, 3] - batch.pose[:3, 3].to(estimate)).norm())
            ate = self._ate_so_far(pl_module)
            if ate is not None:
                values["error/ate_rmse_m"] = ate
        self._scalars(trainer, values, index)
        if self.image_every and index % self.image_every == 0:
            writer.add_image("images/frame", self.panel(pl_module, batch), global_step=index, dataformats="HWC")
            figure = self.trajectory_figure(pl_module)
            if figure is not None:
                writer.add_figure("images/trajectory", figure, global_step=index)

    def on_train_end(self, trainer, pl_module) -> None:
        writer = self.writer(trainer)
        if writer is None or not len(pl_module.multimap):
            return
        mesh = self.final_mesh(trainer, pl_module)
        if mesh is not None and len(mesh.faces):
            colours = np.asarray(mesh.visual.vertex_colors)[:, :3]
            writer.add_mesh("mesh/final", vertices=torch.as_tensor(mesh.vertices[None], dtype=torch.float32),
                            faces=torch.as_tensor(mesh.faces[None], dtype=torch.int32),
                            colors=torch.as_tensor(colours[None], dtype=torch.uint8),
                            global_step=len(pl_module.trajectory) - 1)
        figure = self.trajectory_figure(pl_module)
        if figure is not None:
            writer.add_figure("images/trajectory", figure, global_step=len(pl_module.trajectory) - 1)
        writer.flush()

    # pieces
    @staticmethod
    def _ate_so_far(pl_module) -> float | None:
        _, _, estimated, ground_truth = pl_module.trajectory.arrays()
        known = pl_module.trajectory.known()
        if known.sum() < 3:
            return None
        return absolute_trajectory_error(estimated[known, :3, 3].numpy(), ground_truth[known, :3, 3].numpy()).rmse

    @torch.no_grad()
    def panel(self, pl_module, frame) -> np.ndarray:
        """(2H, 3W, 3) uint8: input RGB | input depth | blank, rendered RGB | rendered depth | |depth error|."""
        import cv2

        camera = frame.camera
        height = max(1, round(self.render_width * camera.height / camera.width))
        small = camera.scaled(self.render_width, height)
        rgb = cv2.resize(frame.rgb.cpu().numpy(), (small.width, small.height), interpolation=cv2.INTER_AREA)
        depth = cv2.resize(frame.depth.cpu().numpy(), (small.width, small.height), interpolation=cv2.INTER_NEAREST)
        v, u = np.nonzero(depth > 0)
        rendered_rgb = np.zeros_like(rgb)
        rendered_depth = np.zeros_like(depth)
        if len(u) and len(pl_module.multimap):
            uv = torch.from_numpy(np.stack([u, v], 1))
            origins, directions = pixel_rays(uv, small, pl_module.trajectory.pose(frame.index).cpu())
            was_training = pl_module.training
            pl_module.eval()
            try:
                output = pl_module.render(origins, directions, torch.from_numpy(depth[v, u]))
            finally:
                pl_module.train(was_training)
            rendered_rgb[v, u] = output.rgb.clamp(0, 1).numpy()
            rendered_depth[v, u] = output.depth.numpy()
        high = float(depth.max()) if depth.max() > 0 else 1.0
        error = np.where(depth > 0, np.abs(rendered_depth - depth), 0.0)
        error_image = colorize(error, 0.1)  # 0-10 cm
        top = np.concatenate([np.round(rgb * 255).astype(np.uint8), colorize(depth, high), np.zeros_like(error_image)], 1)
        bottom = np.concatenate([np.round(rendered_rgb * 255).astype(np.uint8), colorize(rendered_depth, high),
                                 error_image], 1)
        return np.concatenate([top, bottom], 0)

    @staticmethod
    def trajectory_figure(pl_module):
        """Estimated (and ground-truth) camera positions from above, as a matplotlib figure."""
        from mute_slam.metrics.plotting import trajectory_figure

        indices, _, estimated, ground_truth = pl_module.trajectory.arrays()
        if len(indices) < 2:
            return None
        return trajectory_figure(estimated[:, :3, 3].numpy(), ground_truth[:, :3, 3].numpy(), size=4.0)

    def final_mesh(self, trainer, pl_module):
        import trimesh

        run = run_folder(trainer)
        written = None if run is None else run / "mesh" / "final.ply"
        if written is not None and written.is_file():
            return trimesh.load(written, process=False, force="mesh")
        from mute_slam.mesh import extract_mesh

        return extract_mesh(pl_module, self.mesh_voxel).merged
