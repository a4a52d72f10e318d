"""Watch a run in TensorBoard: per-frame scalars keyed by frame index, image panels, trajectory, final mesh.

Scalars are written straight to the TensorBoard writer with the frame index as step: ``self.log`` would
repeat stale values for phases that run on a cadence (mapping, BA) and keep one value per step.
"""

from __future__ import annotations

import warnings

import numpy as np
import torch
from typing_extensions import override

from mute_slam.callbacks.rendered_view import as_uint8, render_view
from mute_slam.callbacks.slam_callback import SLAMCallback
from mute_slam.hooks import LoopClosureResult, PhaseResult, TrackingResult
from mute_slam.metrics import TooFewPairs
from mute_slam.metrics.trajectory_report import trajectory_ate
from mute_slam.trajectory import Trajectory


def colorize(values: np.ndarray, high: float) -> np.ndarray:
    """(H, W, 3) uint8 RGB of a map (depth, error; 0 = black), 0..``high`` on OpenCV's TURBO colour map."""
    import cv2

    scaled = np.clip(values / max(high, 1e-6) * 255, 0, 255).astype(np.uint8)
    rgb = cv2.cvtColor(cv2.applyColorMap(scaled, cv2.COLORMAP_TURBO), cv2.COLOR_BGR2RGB)
    rgb[values <= 0] = 0
    return rgb


LABEL_HEIGHT = 14
RGB_ERROR_HIGH = 0.2  # colour-map ends of the error tiles: mean |RGB error| and |depth error| in metres
DEPTH_ERROR_HIGH_M = 0.1


def _text(image: np.ndarray, text: str, x: int, y: int) -> None:
    import cv2

    cv2.putText(image, text, (x, y), cv2.FONT_HERSHEY_SIMPLEX, 0.33, (255, 255, 255), 1, cv2.LINE_AA)


def tile(image: np.ndarray, title: str, scale: tuple[str, str] | None = None) -> np.ndarray:
    """``image`` with its title above and, for a colour-mapped one, the colour bar below with its range
    (``scale`` = the texts of its low and high end); images without a scale get an empty strip, so tiles
    line up."""
    import cv2

    width = image.shape[1]
    header = np.zeros((LABEL_HEIGHT, width, 3), np.uint8)
    _text(header, title, 2, LABEL_HEIGHT - 4)
    footer = np.zeros((2 * LABEL_HEIGHT, width, 3), np.uint8)
    if scale is not None:
        ramp = np.linspace(1e-3, 1.0, width, dtype=np.float32)[None].repeat(LABEL_HEIGHT // 2, 0)
        footer[2: 2 + LABEL_HEIGHT // 2] = colorize(ramp, 1.0)
        _text(footer, scale[0], 2, 2 * LABEL_HEIGHT - 3)
        size = cv2.getTextSize(scale[1], cv2.FONT_HERSHEY_SIMPLEX, 0.33, 1)[0][0]
        _text(footer, scale[1], width - size - 2, 2 * LABEL_HEIGHT - 3)
    return np.concatenate([header, image, footer], 0)


def _phase_scalars(prefix: str, result: PhaseResult) -> dict[str, float]:
    values = {f"{prefix}/iterations": float(result.iterations), f"{prefix}/seconds": result.seconds}
    if result.losses:
        values.update({f"{prefix}/loss_first": result.losses[0], f"{prefix}/loss_last": result.losses[-1],
                       f"{prefix}/loss_min": min(result.losses)})
    return values


def ate_so_far(trajectory: Trajectory) -> float | None:
    """ATE RMSE of the frames tracked so far (the same pairing and alignment as ``eval.json``)."""
    try:
        return trajectory_ate(trajectory).rmse
    except TooFewPairs:
        return None


class TensorBoardMonitor(SLAMCallback):
    """Per frame: tracking loss (first, last, min over its iterations), iterations and seconds, the same for
    mapping and BA when they run, sub-map, keyframe and parameter counts, seconds per frame (in a realtime
    replay the frames dropped so far) and, with ground truth, the frame's translation error and the ATE so
    far; per loop closure its gap, correction, inliers and seconds (``loop_closure/*``, and a line of text).
    Every ``image_every`` frames: the labelled panel of input, rendered and error images with colour
    bars (``images/frame``), and the trajectory from above with the loop edges in magenta
    (``images/trajectory``). At the end: the final mesh that :class:`MeshCheckpoint` extracted
    (TensorBoard mesh plugin, ``mesh/final``).

    Args:
        image_every: frames between image panels (0 = none).
        render_width: width of the rendered panel images (height follows the aspect ratio).
    """

    def __init__(self, image_every: int = 20, render_width: int = 128) -> None:
        self.image_every, self.render_width = image_every, render_width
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

    # SLAM hooks
    @override
    def on_tracking_end(self, trainer, pl_module, frame, result: TrackingResult) -> None:
        self._scalars(trainer, _phase_scalars("tracking", result), frame.index)

    @override
    def on_mapping_end(self, trainer, pl_module, frame, result: PhaseResult) -> None:
        self._scalars(trainer, _phase_scalars("mapping", result), frame.index)

    @override
    def on_bundle_adjustment_end(self, trainer, pl_module, frame, result: PhaseResult) -> None:
        self._scalars(trainer, _phase_scalars("ba", result), frame.index)

    @override
    def on_loop_closed(self, trainer, pl_module, frame, result: LoopClosureResult) -> None:
        edge = result.edge
        values = _phase_scalars("loop_closure", result)
        values.update({"loop_closure/translation_gap_m": edge.translation_gap,
                       "loop_closure/rotation_gap_deg": edge.rotation_gap, "loop_closure/inliers": float(edge.inliers),
                       "loop_closure/max_correction_m": result.max_translation,
                       "loop_closure/graph_seconds": result.graph_seconds})
        self._scalars(trainer, values, frame.index)
        writer = self.writer(trainer)
        if writer is not None:
            writer.add_text("loop_closure", f"frame {frame.index} -> keyframe {edge.match}: {edge.inliers} inliers, "
                            f"gap {edge.translation_gap * 100:.1f} cm / {edge.rotation_gap:.2f} deg, sub-maps moved "
                            f"{result.submaps_moved}, {result.seconds:.1f} s", global_step=frame.index)

    @override
    def on_mesh_extracted(self, trainer, pl_module, mesh, frame_index: int, final: bool) -> None:
        writer = self.writer(trainer)
        if writer is None or not final or not len(mesh.merged.faces):
            return
        merged = mesh.merged
        colours = np.asarray(merged.visual.vertex_colors)[:, :3]
        writer.add_mesh("mesh/final", vertices=torch.as_tensor(merged.vertices[None], dtype=torch.float32),
                        faces=torch.as_tensor(merged.faces[None], dtype=torch.int32),
                        colors=torch.as_tensor(colours[None], dtype=torch.uint8), global_step=frame_index)
        writer.flush()

    # Lightning hooks
    @override
    def on_train_batch_end(self, trainer, pl_module, outputs, batch, batch_idx) -> None:
        writer = self.writer(trainer)
        if writer is None:
            return
        index, state = batch.index, pl_module.state
        values = {"map/submaps": float(len(state.scene.multimap)), "map/keyframes": float(len(state.keyframes)),
                  "map/parameters": float(state.scene.parameter_count()),
                  "time/seconds_per_frame": pl_module.slam_loop.frame_seconds[-1]}
        if getattr(trainer.datamodule, "realtime", False):
            values["time/dropped_frames"] = float(trainer.datamodule.dropped)
        if batch.pose is not None:
            estimate = state.trajectory.pose(index)
            values["error/translation_m"] = float((estimate[:3, 3] - batch.pose[:3, 3].to(estimate)).norm())
            ate = ate_so_far(state.trajectory)
            if ate is not None:
                values["error/ate_rmse_m"] = ate
        self._scalars(trainer, values, index)
        if self.image_every and index % self.image_every == 0:
            writer.add_image("images/frame", self.panel(state, batch), global_step=index, dataformats="HWC")
            figure = self.trajectory_figure(state)
            if figure is not None:
                writer.add_figure("images/trajectory", figure, global_step=index)

    @override
    def on_train_end(self, trainer, pl_module) -> None:
        writer = self.writer(trainer)
        trajectory = pl_module.state.trajectory
        figure = None if writer is None else self.trajectory_figure(pl_module.state)
        if figure is not None:
            writer.add_figure("images/trajectory", figure, global_step=len(trajectory) - 1)
            writer.flush()

    # pieces
    def panel(self, state, frame) -> np.ndarray:
        """uint8 image of six labelled tiles: input RGB | rendered RGB | |RGB error| over input depth |
        rendered depth | |depth error|, each colour-mapped one with its colour bar and range."""
        view = render_view(state, frame, self.render_width)
        rgb, depth, rendered_rgb, rendered_depth = view.rgb, view.depth, view.rendered_rgb, view.rendered_depth
        high = float(depth.max()) if depth.max() > 0 else 1.0
        valid = depth > 0
        depth_error = np.where(valid, np.abs(rendered_depth - depth), 0.0)
        rgb_error = np.where(valid[..., None], np.abs(rendered_rgb - rgb), 0.0).mean(-1)
        metres = ("0 m", f"{high:.1f} m")
        top = [tile(as_uint8(rgb), "input RGB"), tile(as_uint8(rendered_rgb), "rendered RGB"),
               tile(colorize(rgb_error, RGB_ERROR_HIGH), "|RGB error|", ("0", f"{RGB_ERROR_HIGH:g}"))]
        bottom = [tile(colorize(depth, high), "input depth", metres),
                  tile(colorize(rendered_depth, high), "rendered depth", metres),
                  tile(colorize(depth_error, DEPTH_ERROR_HIGH_M), "|depth error|",
                       ("0 cm", f"{DEPTH_ERROR_HIGH_M * 100:g} cm"))]
        return np.concatenate([np.concatenate(top, 1), np.concatenate(bottom, 1)], 0)

    @staticmethod
    def trajectory_figure(state):
        """Estimated (and ground-truth) camera positions from above, with the loop edges, as a matplotlib figure."""
        from mute_slam.metrics.plotting import trajectory_figure

        indices, _, estimated, ground_truth = state.trajectory.arrays()
        if len(indices) < 2:
            return None
        loops = [(state.trajectory.pose(e.keyframe)[:3, 3].numpy(), state.trajectory.pose(e.match)[:3, 3].numpy())
                 for e in state.loop_edges]
        return trajectory_figure(estimated[:, :3, 3].numpy(), ground_truth[:, :3, 3].numpy(), size=4.0, loops=loops)
