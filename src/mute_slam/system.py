"""The SLAM system as a LightningModule: configures the state and the loop, hands frames to the loop,
checkpoints. It is glue; the algorithm lives in :mod:`mute_slam.loops`, the state in :mod:`mute_slam.state`."""

from __future__ import annotations

from typing import Callable

import lightning as L
import torch
from typing_extensions import override

from mute_slam.callbacks.slam_callback import CallbackHooks
from mute_slam.components import (ColorDecoder, Decoder, DepthLoss, Encoder, FreeSpaceLoss, Loss, Renderer, RGBLoss,
                                  TriPlaneHashEncoder, TSDFDecoder, TSDFLoss, TSDFRenderer)
from mute_slam.data.datamodule import FrameDataModule
from mute_slam.hooks import SLAMHooks
from mute_slam.keyframing import Keyframing
from mute_slam.loops import (BundleAdjustmentConfig, ConcurrencyConfig, LoopClosureConfig, MappingConfig,
                             RelocalisationConfig, SLAMLoop, TrackingConfig)
from mute_slam.map.allocation import SubmapAllocation
from mute_slam.map.optimiser import MapOptimiser
from mute_slam.map.scene import Scene
from mute_slam.objective import Objective
from mute_slam.run_outputs import run_folder, write_run_outputs
from mute_slam.state import SLAMState
from mute_slam.structures import Frame, LoopEdge


def default_tracking_losses() -> list[Loss]:
    """The reference code's tracking weights."""
    return [RGBLoss(5.0), DepthLoss(1.0), FreeSpaceLoss(10.0), TSDFLoss(200.0, 50.0)]


def default_mapping_losses() -> list[Loss]:
    """The reference code's mapping weights."""
    return [RGBLoss(5.0), DepthLoss(0.1), FreeSpaceLoss(5.0), TSDFLoss(200.0, 10.0)]


class MuteSLAM(L.LightningModule):
    """MUTE-SLAM: multi-map tri-plane hash encoding, TSDF rendering, tracking, mapping and global BA.

    One Lightning batch is one RGB-D :class:`Frame`; ``training_step`` hands it to the :class:`SLAMLoop`.
    Without a Trainer, call :meth:`step` per frame.

    Args:
        encoder: encoder factory: a class (with its ``init_args``) called with each sub-map's box.
        tsdf_decoder: TSDF decoder factory, called with the feature length.
        color_decoder: colour decoder factory, called with the feature length.
        renderer: the volume renderer (default :class:`TSDFRenderer` with the paper's settings).
        tracking_losses: objective terms of tracking (default: the reference code's weights).
        mapping_losses: objective terms of mapping and BA (default: the reference code's weights).
        tracking: tracking hyper-parameters.
        mapping: mapping hyper-parameters.
        bundle_adjustment: global BA hyper-parameters.
        concurrency: tracking beside mapping on a worker thread (off: sequential, bit-reproducible).
        relocalisation: place recognition and RGB-D registration against keyframes for lost frames.
        loop_closure: loops between keyframes far apart in time, closed by a pose graph over keyframes that
            moves the sub-maps rigidly with their anchor keyframes.
        submaps: the sub-map allocation policy (the CLI's ``submaps:`` section).
        keyframes: the keyframing policy (the CLI's ``keyframes:`` section).
        seed: seed of the ray sampling.
    """

    def __init__(
        self,
        encoder: Callable[[torch.Tensor], Encoder] = TriPlaneHashEncoder,
        tsdf_decoder: Callable[[int], Decoder] = TSDFDecoder,
        color_decoder: Callable[[int], Decoder] = ColorDecoder,
        renderer: Renderer | None = None,
        tracking_losses: list[Loss] | None = None,
        mapping_losses: list[Loss] | None = None,
        tracking: TrackingConfig = TrackingConfig(),
        mapping: MappingConfig = MappingConfig(),
        bundle_adjustment: BundleAdjustmentConfig = BundleAdjustmentConfig(),
        concurrency: ConcurrencyConfig = ConcurrencyConfig(),
        relocalisation: RelocalisationConfig = RelocalisationConfig(),
        loop_closure: LoopClosureConfig = LoopClosureConfig(),
        submaps: SubmapAllocation | None = None,
        keyframes: Keyframing | None = None,
        seed: int = 0,
    ) -> None:
        super().__init__()
        self.automatic_optimization = False
        self.scene = Scene(encoder, tsdf_decoder, color_decoder, renderer if renderer is not None else TSDFRenderer())
        self.scene.multimap.sparse_grad = mapping.sparse_tables
        self.scene.check_stratified_samples(tracking.n_stratified, "tracking.n_stratified")
        self.scene.check_stratified_samples(mapping.n_stratified, "mapping.n_stratified")
        self.tracking_objective = Objective(tracking_losses or default_tracking_losses(), tracking.outlier_factor)
        self.mapping_objective = Objective(mapping_losses or default_mapping_losses(), ray_end=mapping.ray_end)
        self.state = SLAMState(self.scene, generator=torch.Generator().manual_seed(seed),
                               tracking_generator=torch.Generator().manual_seed(seed + 1))
        self.map_optimiser = MapOptimiser(self.scene, mapping.lr_decoder, mapping.lr_tables)
        self.slam_loop = SLAMLoop(tracking, mapping, bundle_adjustment, self.tracking_objective,
                                  self.mapping_objective, submaps or SubmapAllocation(), keyframes or Keyframing(),
                                  concurrency, relocalisation, loop_closure)
        self.run_metrics: dict = {}  # metrics.json of the finished fit

    def step(self, frame: Frame, hooks: SLAMHooks | None = None) -> None:
        """Process one frame (usable without a Trainer)."""
        self.slam_loop.step(self.state, self.map_optimiser, frame, hooks)

    # ------------------------------------------------------------------------------------ Lightning
    @override
    def configure_optimizers(self):
        return self.map_optimiser.optimizer

    @override
    def on_fit_start(self) -> None:
        # Build (or load) the compiled hash-grid kernel before the first frame's clock starts: a first build
        # takes about 30 s, which would otherwise count as frame 0 (and drop a realtime replay's frames).
        from mute_slam.encoding import cpp_kernel

        cpp_kernel.load()

    @override
    def on_train_start(self) -> None:
        # Lightning's manual optimisation counts optimiser steps (global_step) in its own wrapper. Its wrapper
        # belongs to the training step, so a mapping worker thread steps Adam directly (global_step then
        # counts no map steps).
        if not self.slam_loop.concurrency.enabled:
            self.map_optimiser.route_through(self.manual_backward, lambda: self.optimizers().step())

    @override
    def training_step(self, batch: Frame, batch_idx: int) -> None:
        # Nothing goes through self.log: TensorBoardMonitor writes every scalar keyed by frame index.
        self.step(batch, CallbackHooks(self.trainer, self))

    @override
    def on_train_epoch_end(self) -> None:
        # Before any callback's on_train_end: the trajectory is written before meshes and checkpoints,
        # which are larger and fail first on a full disk.
        self.finish("stopped" if getattr(self.trainer.datamodule, "stopped", False) else "finished")

    @override
    def on_train_end(self) -> None:
        self.map_optimiser.route_through(torch.Tensor.backward, self.map_optimiser.optimizer.step)

    def finish(self, status: str = "finished") -> dict:
        """Stop the loop and write the run's outputs (trajectory first), once; a failed or interrupted fit
        calls it too, with its ``status``, to save the frames done so far. Returns the metrics."""
        if self.run_metrics:
            return self.run_metrics
        self.slam_loop.close()
        folder = run_folder(self.trainer)
        if folder is not None and self.slam_loop.frames_done:
            data = self.trainer.datamodule
            gt_mesh, replay = None, {}
            if isinstance(data, FrameDataModule):
                gt_mesh = data.gt_mesh_path
                replay = {"realtime": True, "dropped_frames": data.dropped} if data.realtime else {}
            self.run_metrics = write_run_outputs(folder, self.state, self.slam_loop, gt_mesh, status, replay)
        return self.run_metrics

    # ------------------------------------------------------------------------------------ checkpoints
    @override
    def on_save_checkpoint(self, checkpoint: dict) -> None:
        checkpoint["mute_slam"] = {
            "bounds": [s.bound.clone() for s in self.scene.multimap.submaps],
            "keyframes": self.state.keyframes.state_dict(),
            "places": self.state.places.state_dict(),
            "loop_edges": [e.state() for e in self.state.loop_edges],
            "trajectory": self.state.trajectory.state_dict(),
            "loop": self.slam_loop.state_dict(),
            "generator": self.state.generator.get_state(),
            "tracking_generator": self.state.tracking_generator.get_state(),
            "torch_rng": torch.get_rng_state(),  # the renderer's sample jitter
        }

    @override
    def on_load_checkpoint(self, checkpoint: dict) -> None:
        state = checkpoint["mute_slam"]
        # Sub-maps first: the module's state dict and the optimiser groups refer to them.
        for bound in state["bounds"][len(self.scene.multimap):]:
            self.scene.multimap.add_submap(bound)
            self.map_optimiser.add_submap(len(self.scene.multimap) - 1)
        self.state.keyframes.load_state_dict(state["keyframes"])
        self.state.places.load_state_dict(state.get("places", {"places": []}))  # checkpoints before relocalisation
        self.state.loop_edges = [LoopEdge.from_state(e) for e in state.get("loop_edges", [])]  # ... loop closure
        self.state.trajectory.load_state_dict(state["trajectory"])
        self.slam_loop.load_state_dict(state["loop"])
        self.state.generator.set_state(state["generator"])
        self.state.tracking_generator.set_state(state["tracking_generator"])
        torch.set_rng_state(state["torch_rng"])
