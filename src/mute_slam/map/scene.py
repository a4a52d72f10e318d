"""The learned scene: the multi-map, the two shared decoders and the renderer that turns them into images."""

from __future__ import annotations

import contextlib
import copy
from typing import Callable

import torch
from torch import nn

from mute_slam.components.base import Decoder, Encoder, Field, Renderer
from mute_slam.errors import DataError
from mute_slam.map.multi_map import MultiMap
from mute_slam.map.submap import EncoderFactory
from mute_slam.structures import RenderOutput

DecoderFactory = Callable[[int], Decoder]


class Scene(nn.Module):
    """Everything the map optimiser trains: sub-maps (tri-plane tables), TSDF and colour decoders, and the
    renderer's parameters (beta).

    Args:
        encoder: encoder factory, called with each sub-map's box (see :class:`MultiMap`).
        tsdf_decoder: TSDF decoder factory, called with the feature length.
        color_decoder: colour decoder factory, called with the feature length.
        renderer: the volume renderer.
    """

    def __init__(self, encoder: EncoderFactory, tsdf_decoder: DecoderFactory, color_decoder: DecoderFactory,
                 renderer: Renderer) -> None:
        super().__init__()
        if not isinstance(renderer, Renderer):
            raise TypeError(f"model.renderer must be a Renderer, got {type(renderer).__name__}")
        self.multimap = MultiMap(encoder)
        # The decoders are built before the first sub-map exists, so one probe encoder tells their input size.
        probe = encoder(torch.tensor([[0.0, 0.0, 0.0], [1.0, 1.0, 1.0]]))
        if not isinstance(probe, Encoder):
            raise TypeError(f"model.encoder must build an Encoder, got {type(probe).__name__}")
        self.tsdf_decoder = tsdf_decoder(probe.out_dim)
        self.color_decoder = color_decoder(probe.out_dim)
        self.renderer = renderer

    def field(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """TSDF (N,) and colour (N, 3) of world points (N, 3); points outside every sub-map are free space."""
        tsdf_features, color_features, owner = self.multimap.encode(x)
        return self._tsdf(tsdf_features, owner), self._color(color_features, owner)

    def tsdf(self, x: torch.Tensor) -> torch.Tensor:
        """The TSDF alone (:meth:`field`'s first half)."""
        return self._tsdf(*self.multimap.encode(x, ("tsdf",)))

    def color(self, x: torch.Tensor) -> torch.Tensor:
        """The colour alone (:meth:`field`'s second half)."""
        return self._color(*self.multimap.encode(x, ("color",)))

    def _tsdf(self, features: torch.Tensor, owner: torch.Tensor) -> torch.Tensor:
        tsdf = self.tsdf_decoder(features).squeeze(-1)
        return torch.where(owner >= 0, tsdf, torch.ones_like(tsdf))

    def _color(self, features: torch.Tensor, owner: torch.Tensor) -> torch.Tensor:
        return self.color_decoder(features) * (owner >= 0)[:, None]

    def render(self, origins: torch.Tensor, directions: torch.Tensor, depth: torch.Tensor,
               color: bool = True) -> RenderOutput:
        """Render rays; with ``color`` False the field returns zero colour without encoding or decoding it
        (an objective with no colour term)."""
        return self.renderer(origins, directions, depth, SceneField(self) if color else GeometryField(self))

    def decoder_parameters(self) -> list[nn.Parameter]:
        """Decoders and renderer: the parameters every sub-map shares."""
        return [*self.tsdf_decoder.parameters(), *self.color_decoder.parameters(), *self.renderer.parameters()]

    def map_parameters(self) -> list[nn.Parameter]:
        return [*self.multimap.parameters(), *self.decoder_parameters()]

    @contextlib.contextmanager
    def frozen(self):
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

    def check_stratified_samples(self, count: int | None, option: str) -> None:
        """Fail at start-up, not at the first frame, on a sample count (the config ``option``) the renderer
        cannot take (None: the renderer's own count)."""
        if count is None:
            return
        if not hasattr(self.renderer, "n_stratified"):
            raise DataError(f"{option} needs a renderer with n_stratified, not {type(self.renderer).__name__}")
        if count < 1:
            raise DataError(f"{option} must be >= 1, got {count}")

    def color_everywhere(self, enabled: bool = True) -> contextlib.AbstractContextManager:
        """The renderer queries colour at every sample (``color_min_weight`` 0) while ``enabled``: the first
        frame's mapping starts from an untrained, saturated TSDF, where the colour loss's pull on it through
        the low-weight samples is not small."""
        if not enabled or not getattr(self.renderer, "color_min_weight", 0.0):
            return contextlib.nullcontext()
        return self._renderer_option("color_min_weight", 0.0)

    def stratified_samples(self, count: int | None) -> contextlib.AbstractContextManager:
        """The renderer with ``count`` free-space samples per ray (None: as configured; see
        :meth:`check_stratified_samples`)."""
        return contextlib.nullcontext() if count is None else self._renderer_option("n_stratified", count)

    @contextlib.contextmanager
    def _renderer_option(self, name: str, value):
        """The renderer's attribute ``name`` set to ``value`` for the block, restored afterwards."""
        configured = getattr(self.renderer, name)
        setattr(self.renderer, name, value)
        try:
            yield
        finally:
            setattr(self.renderer, name, configured)

    def tracking_view(self) -> Scene:
        """The scene for a tracker (or a callback's render) that runs beside the mapper: the hash tables are
        shared (large; the mapper's updates reach the tracker as they happen, as in the paper's mapping thread),
        the decoders and the renderer are copied (small; the mapper's in-place steps must not change them
        between the tracker's forward and backward pass, and the reader's renderer options must not reach the
        mapper's renderer). Nothing in it requires gradients."""
        shared = {id(p): p.detach() for p in self.multimap.parameters()}
        # The encoder factory is shared too: the CLI's (a jsonargparse partial) holds a lock, which cannot be copied.
        shared[id(self.multimap.encoder_factory)] = self.multimap.encoder_factory
        view = copy.deepcopy(self, memo=shared)
        for p in view.parameters():
            p.requires_grad_(False)
        return view

    def parameter_count(self) -> int:
        return sum(p.numel() for p in self.parameters())


class SceneField(Field):
    """A scene as the renderer's :class:`Field`."""

    def __init__(self, scene: Scene) -> None:
        self.scene = scene

    def __call__(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.scene.field(x)

    def tsdf(self, x: torch.Tensor) -> torch.Tensor:
        return self.scene.tsdf(x)

    def color(self, x: torch.Tensor) -> torch.Tensor:
        return self.scene.color(x)


class GeometryField(SceneField):
    """A scene's TSDF with zero colour: for renders whose colour nobody reads."""

    def __call__(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.scene.tsdf(x), self.color(x)

    def color(self, x: torch.Tensor) -> torch.Tensor:
        return x.new_zeros(len(x), 3)
