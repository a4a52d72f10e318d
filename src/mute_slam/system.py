"""The SLAM system: a LightningModule with manual optimisation that owns the whole MUTE-SLAM state."""

from __future__ import annotations

import contextlib
import time
from typing import Callable

import lightning as L
import torch

from mute_slam.callbacks.keyframing import Keyframing
from mute_slam.callbacks.slam_callback import SLAMCallback
from mute_slam.callbacks.submap_allocation import SubmapAllocation
from mute_slam.components import (ColorDecoder, Decoder, DepthLoss, Encoder, FreeSpaceLoss, Loss, Renderer, RGBLoss,
                                  TriPlaneHashEncoder, TSDFDecoder, TSDFLoss, TSDFRenderer)
from mute_slam.keyframes import KeyframeStore
from mute_slam.loops import BundleAdjustmentConfig, MappingConfig, SLAMLoop, TrackingConfig
from mute_slam.map import MultiMap
from mute_slam.runtime import make_adam
from mute_slam.structures import Frame, RenderOutput
from mute_slam.trajectory import Trajectory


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
        seed: int = 0,
    ) -> None:
        super().__init__()
        self.automatic_optimization = False
        self.multimap = MultiMap(encoder)
        probe = encoder(torch.tensor([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]))
        if not isinstance(probe, Encoder):
            raise TypeError(f"model.encoder must build an Encoder, got {type(probe).__name__}")
        self.tsdf_decoder = tsdf_decoder(probe.out_dim)
        self.color_decoder = color_decoder(probe.out_dim)
        self.renderer = renderer if renderer is not None else TSDFRenderer()
        self.tracking_losses = torch.nn.ModuleList(tracking_losses or default_tracking_losses())
        self.mapping_losses = torch.nn.ModuleList(mapping_losses or default_mapping_losses())
        self.mapping_config = mapping
        self.slam_loop = SLAMLoop(tracking, mapping, bundle_adjustment)
        self.keyframes = KeyframeStore()
        self.trajectory = Trajectory()
        self.seed = seed
        self.generator = torch.Generator().manual_seed(seed)
        self._map_optimizer: torch.optim.Optimizer | None = None
        self._default_allocation, self._default_keyframing = SubmapAllocation(), Keyframing()
        self.frame_seconds: list[float] = []

    # ----------------------------------------------------------------------------- scene representation
    def field(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """TSDF (N,) and colour (N, 3) of world points (N, 3); points outside every sub-map are free space."""
        tsdf_features, color_features, owner = self.multimap.encode(x)
        tsdf = self.tsdf_decoder(tsdf_features).squeeze(-1)
        rgb = self.color_decoder(color_features)
        inside = owner >= 0
        return torch.where(inside, tsdf, torch.ones_like(tsdf)), rgb * inside[:, None]

    def render(self, origins: torch.Tensor, directions: torch.Tensor, depth: torch.Tensor) -> RenderOutput:
        return self.renderer(origins, directions, depth, self.field)

    def objective(self, losses, origins, directions, rgb, depth, outlier_factor: float = 0.0) -> torch.Tensor | None:
        """Sum of ``losses`` over the rays whose far bound lies inside a sub-map (None if no ray does).

        With ``outlier_factor`` > 0, rays whose rendered depth misses the measured one by that many times the
        median miss are left out (the reference tracker's rule, 20x): rays into space the map has not learned
        yet, or onto moving or badly measured surfaces, would otherwise drag the pose.
        """
        far = origins + (depth * getattr(self.renderer, "far_factor", 1.0))[:, None] * directions
        keep = self.multimap.route(far) >= 0
        if not bool(keep.any()):
            return None
        origins, directions, rgb, depth = origins[keep], directions[keep], rgb[keep], depth[keep]
        output = self.render(origins, directions, depth)
        if outlier_factor > 0:
            miss = (output.depth.detach() - depth).abs()
            inlier = miss < outlier_factor * miss.median()
            if bool(inlier.any()):
                output, rgb, depth = output.select(inlier), rgb[inlier], depth[inlier]
        return sum(loss(output, rgb, depth) for loss in losses)

    def map_parameters(self) -> list[torch.nn.Parameter]:
        return [*self.multimap.parameters(), *self.tsdf_decoder.parameters(), *self.color_decoder.parameters(),
                *self.renderer.parameters()]

    @contextlib.contextmanager
    def frozen_map(self):
        """Map, decoders and renderer without gradients (tracking optimises the pose only)."""
        params = [p for p in self.map_parameters() if p.requires_grad]
        for p in params:
            p.requires_grad_(False)
        try:
            yield
        finally:
            for p in params:
                p.requires_grad_(True)

    @contextlib.contextmanager
    def deterministic_rendering(self):
        """Renderer in eval mode (strata centres instead of jittered samples)."""
        was_training = self.renderer.training
        self.renderer.eval()
        try:
            yield
        finally:
            self.renderer.train(was_training)

    # ------------------------------------------------------------------------------------ optimisation
    def _submap_group(self, index: int) -> dict:
        return {"params": list(self.multimap.submaps[index].parameters()), "lr": self.mapping_config.lr_tables,
                "name": f"submap{index}"}

    def configure_optimizers(self):
        decoders = [*self.tsdf_decoder.parameters(), *self.color_decoder.parameters(), *self.renderer.parameters()]
        groups = [{"params": decoders, "lr": self.mapping_config.lr_decoder, "name": "decoders"}]
        groups += [self._submap_group(k) for k in range(len(self.multimap))]
        self._map_optimizer = make_adam(groups)
        return self._map_optimizer

    @property
    def map_optimizer(self) -> torch.optim.Optimizer:
        if self._map_optimizer is None:
            self.configure_optimizers()
        return self._map_optimizer

    def add_submap(self, bound: torch.Tensor) -> int:
        """Create a sub-map; its tables join the map optimiser at once. Returns its index."""
        self.multimap.add_submap(bound)
        index = len(self.multimap) - 1
        if self._map_optimizer is not None:
            self._map_optimizer.add_param_group(self._submap_group(index))
        self.dispatch("on_submap_added", index)
        return index

    def scale_map_lr(self, factor: float) -> None:
        for group in self.map_optimizer.param_groups:
            group["lr"] *= factor

    def zero_map_grad(self) -> None:
        self.map_optimizer.zero_grad(set_to_none=True)

    def backward_loss(self, loss: torch.Tensor) -> None:
        if self.trainer_or_none is not None:
            self.manual_backward(loss)
        else:
            loss.backward()

    def map_step(self) -> None:
        """One step of the map optimiser (through Lightning's wrapper when a Trainer runs us)."""
        if self.trainer_or_none is not None:
            self.optimizers().step()
        else:
            self.map_optimizer.step()

    # ------------------------------------------------------------------------------ loop and callbacks
    @property
    def trainer_or_none(self):
        return self._trainer

    def _callbacks(self) -> list:
        trainer = self.trainer_or_none
        return list(trainer.callbacks) if trainer is not None else []

    @property
    def allocation(self) -> SubmapAllocation:
        found = [c for c in self._callbacks() if isinstance(c, SubmapAllocation)]
        return found[0] if found else self._default_allocation

    @property
    def keyframing(self) -> Keyframing:
        found = [c for c in self._callbacks() if isinstance(c, Keyframing)]
        return found[0] if found else self._default_keyframing

    def dispatch(self, hook: str, *args) -> None:
        """Call SLAM hook ``hook`` on every SLAMCallback of the Trainer (no-op without a Trainer)."""
        for callback in self._callbacks():
            if isinstance(callback, SLAMCallback):
                getattr(callback, hook)(self.trainer_or_none, self, *args)

    def step(self, frame: Frame) -> None:
        """Process one frame (usable without a Trainer)."""
        start = time.perf_counter()
        self.slam_loop.step(self, frame)
        self.frame_seconds.append(time.perf_counter() - start)

    def training_step(self, batch: Frame, batch_idx: int) -> None:
        self.step(batch)
        self.log("submaps", float(len(self.multimap)), prog_bar=True, batch_size=1)

    def on_train_end(self) -> None:
        from mute_slam.run_outputs import run_folder, write_run_outputs

        folder = run_folder(self.trainer)
        if folder is not None:
            dataset = getattr(self.trainer.datamodule, "dataset", None)
            self.run_metrics = write_run_outputs(folder, self, getattr(dataset, "gt_mesh_path", None))


    # ------------------------------------------------------------------------------------ checkpoints
    def on_save_checkpoint(self, checkpoint: dict) -> None:
        checkpoint["mute_slam"] = {
            "bounds": [s.bound.clone() for s in self.multimap.submaps],
            "keyframes": self.keyframes.state_dict(),
            "trajectory": self.trajectory.state_dict(),
            "loop": self.slam_loop.state_dict(),
            "generator": self.generator.get_state(),
            "torch_rng": torch.get_rng_state(),  # the renderer's sample jitter
            "frame_seconds": list(self.frame_seconds),
        }

    def on_load_checkpoint(self, checkpoint: dict) -> None:
        state = checkpoint["mute_slam"]
        # Sub-maps first: the module's state dict and the optimiser groups refer to them.
        for bound in state["bounds"][len(self.multimap):]:
            self.multimap.add_submap(bound)
        self.keyframes.load_state_dict(state["keyframes"])
        self.trajectory.load_state_dict(state["trajectory"])
        self.slam_loop.load_state_dict(state["loop"])
        self.generator.set_state(state["generator"])
        if "torch_rng" in state:
            torch.set_rng_state(state["torch_rng"])
        self.frame_seconds = list(state["frame_seconds"])

    def parameter_count(self) -> int:
        return sum(p.numel() for p in self.parameters())
