"""TSDF-based volume rendering (paper, TSDF-based Volume Rendering; after ESLAM and StyleSDF)."""

from __future__ import annotations

from typing import Callable

import torch
from torch import nn

from mute_slam.components.base import Field, Renderer
from mute_slam.errors import DataError
from mute_slam.structures import RenderOutput


class TSDFRenderer(Renderer):
    """Depth-guided sampling and compositing with density sigma = beta * sigmoid(-beta * s).

    Along each ray, ``n_stratified`` (N_g) samples cover [near, far_factor * d] and ``n_surface`` (N_d)
    more cover the band [d - surface_band * delta, d + surface_band * delta] around the measured depth d.
    Weights are w_n = exp(-sum_{k<n} sigma_k) * (1 - exp(-sigma_n)), so they sum to at most 1.

    Args:
        n_stratified: N_g, samples over the whole ray (paper: 32).
        n_surface: N_d, samples near the surface (paper: 8 Replica/TUM, 12 ScanNet/Apartment).
        truncation: delta, the TSDF truncation in metres (paper: 0.06).
        surface_band: half-width of the near-surface band in units of delta (paper 1, reference code 1.5).
        near: start of the stratified range in metres.
        far_factor: the stratified range ends at far_factor * d (reference code 1.2).
        beta: initial sharpness beta.
        learnable_beta: optimise beta with the decoders (paper: yes; reference TUM config: no).
        perturb: jitter samples uniformly inside their strata (training); off gives strata centres.
        color_min_weight: > 0 queries colour only at samples whose compositing weight is at least this (the
            rest add at most this much each to a rendered colour; with 1e-4, 12-13 % of the samples on the
            synthetic room) when the field can query colour alone (:class:`~mute_slam.components.base.Field`);
            the first frame's mapping still queries colour everywhere (:meth:`Scene.color_everywhere`;
            ``mapping.first_color_iters`` limits that to its first iterations). A
            trade-off measured in the README (Benchmarks, Frame time); 0, the default, queries colour
            everywhere, in the one pass it shares with the TSDF.
    """

    def __init__(
        self,
        n_stratified: int = 32,
        n_surface: int = 8,
        truncation: float = 0.06,
        surface_band: float = 1.0,
        near: float = 0.0,
        far_factor: float = 1.2,
        beta: float = 10.0,
        learnable_beta: bool = True,
        perturb: bool = True,
        color_min_weight: float = 0.0,
    ) -> None:
        if n_stratified < 1 or n_surface < 0:
            raise DataError(f"need n_stratified >= 1 and n_surface >= 0, got {n_stratified}, {n_surface}")
        bad_floor = not 0 <= color_min_weight < 1
        if truncation <= 0 or surface_band <= 0 or far_factor <= 1 or near < 0 or beta <= 0 or bad_floor:
            raise DataError(
                f"invalid renderer options: truncation={truncation}, surface_band={surface_band}, "
                f"near={near}, far_factor={far_factor}, beta={beta}, color_min_weight={color_min_weight}"
            )
        super().__init__(truncation, far_factor)
        self.n_stratified, self.n_surface, self.surface_band = n_stratified, n_surface, surface_band
        self.near, self.perturb, self.color_min_weight = near, perturb, float(color_min_weight)
        beta_tensor = torch.tensor(float(beta))
        if learnable_beta:
            self.beta = nn.Parameter(beta_tensor)
        else:
            self.register_buffer("beta", beta_tensor)

    def _strata(self, start: torch.Tensor, end: torch.Tensor, count: int) -> torch.Tensor:
        """``count`` samples per ray in [start, end]: one per stratum, jittered or at its centre."""
        offset = torch.rand(start.shape[0], count, device=start.device) if self.perturb and self.training else 0.5
        fraction = (torch.arange(count, device=start.device) + offset) / count
        return start[:, None] + (end - start)[:, None] * fraction

    def sample_depths(self, depth: torch.Tensor) -> torch.Tensor:
        """Sorted sample depths (R, N_g + N_d) for measured depths (R,)."""
        near = torch.full_like(depth, self.near)
        z = self._strata(near, depth * self.far_factor, self.n_stratified)
        if self.n_surface:
            band = self.surface_band * self.truncation
            surface = self._strata(depth - band, depth + band, self.n_surface).clamp_min(self.near)
            z = torch.cat([z, surface], dim=-1)
        return torch.sort(z, dim=-1).values

    def weights(self, tsdf: torch.Tensor) -> torch.Tensor:
        """Compositing weights (R, N) of TSDF samples (R, N)."""
        sigma = self.beta * torch.sigmoid(-self.beta * tsdf)
        transmittance = torch.exp(-(torch.cumsum(sigma, dim=-1) - sigma))
        return transmittance * (1 - torch.exp(-sigma))

    def composite(self, tsdf: torch.Tensor, rgb: torch.Tensor, z: torch.Tensor) -> RenderOutput:
        """Weights, colour and depth from TSDF (R, N), colour (R, N, 3) and sample depths (R, N)."""
        weights = self.weights(tsdf)
        return self._output(weights, (weights[..., None] * rgb).sum(dim=1), z, tsdf)

    def _output(self, weights: torch.Tensor, rgb: torch.Tensor, z: torch.Tensor, tsdf: torch.Tensor) -> RenderOutput:
        return RenderOutput(rgb=rgb, depth=(weights * z).sum(dim=1), weights=weights, z=z, tsdf=tsdf,
                            truncation=self.truncation)

    def forward(
        self, origins: torch.Tensor, directions: torch.Tensor, depth: torch.Tensor, field: Field | Callable
    ) -> RenderOutput:
        z = self.sample_depths(depth)
        points = (origins[:, None, :] + z[..., None] * directions[:, None, :]).reshape(-1, 3)
        rays, samples = z.shape
        if self.color_min_weight <= 0 or not isinstance(field, Field):
            tsdf, rgb = field(points)
            return self.composite(tsdf.reshape(rays, samples), rgb.reshape(rays, samples, 3), z)
        tsdf = field.tsdf(points).reshape(rays, samples)
        weights = self.weights(tsdf)
        keep = (weights.detach() >= self.color_min_weight).reshape(-1).nonzero().squeeze(1)
        weighted = weights.reshape(-1).index_select(0, keep)[:, None] * field.color(points.index_select(0, keep))
        rgb = weighted.new_zeros(rays, 3).index_add(0, torch.div(keep, samples, rounding_mode="floor"), weighted)
        return self._output(weights, rgb, z, tsdf)
