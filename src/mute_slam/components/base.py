"""Base classes of the swappable components. They are plain ``nn.Module``s and know nothing of Lightning.

YAML picks an implementation by ``class_path``/``init_args``; a user's own component is a subclass in their
own package (see the README, "Plug in an encoder").
"""

from __future__ import annotations

import torch
from torch import nn

from mute_slam.errors import DataError
from mute_slam.structures import RenderOutput


class Encoder(nn.Module):
    """Encodes world points inside one sub-map's box into feature vectors.

    Each sub-map builds its own encoders, so the system takes an encoder *factory*: the class with its
    hyper-parameters bound, called with the box. Subclasses keep ``bound`` as their first argument.

    Args:
        bound: (2, 3) axis-aligned box in world metres, ``[min; max]``.
    """

    # Set by the multi-map (``mapping.sparse_tables``): an encoder whose parameters are tables may then give
    # row-sparse gradients (the rows a batch touched, as nn.Embedding's ``sparse``); the map optimiser's lazy
    # Adam takes sparse and dense gradients alike, so an encoder that ignores it stays correct.
    sparse_grad: bool = False

    def __init__(self, bound: torch.Tensor) -> None:
        super().__init__()
        bound = torch.as_tensor(bound, dtype=torch.float32)
        if bound.shape != (2, 3) or not bool(torch.isfinite(bound).all()) or not bool((bound[1] > bound[0]).all()):
            raise ValueError(f"encoder bound must be a finite (2, 3) [min; max] box with max > min, got {bound.tolist()}")
        self.register_buffer("bound", bound.clone())

    @property
    def out_dim(self) -> int:
        """Length of the feature vector."""
        raise NotImplementedError

    def normalise(self, x: torch.Tensor) -> torch.Tensor:
        """World points (N, 3) to box coordinates in [0, 1]^3 (outside the box: outside [0, 1])."""
        return (x - self.bound[0]) / (self.bound[1] - self.bound[0])

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """Features (N, out_dim) of world points ``x`` (N, 3); points outside the box get zeros."""
        raise NotImplementedError


class Decoder(nn.Module):
    """Decodes a feature vector into a field value (TSDF or colour).

    Args:
        in_dim: length of the input feature vector (the encoder's ``out_dim``).
    """

    def __init__(self, in_dim: int) -> None:
        super().__init__()
        if in_dim < 1:
            raise DataError(f"decoder in_dim must be >= 1, got {in_dim}")
        self.in_dim = in_dim

    @property
    def out_dim(self) -> int:
        raise NotImplementedError

    def forward(self, features: torch.Tensor) -> torch.Tensor:
        """(N, in_dim) features to (N, out_dim) values."""
        raise NotImplementedError


class Field:
    """What a renderer queries: TSDF (M,) and colour (M, 3) at world points (M, 3).

    Calling it gives both in one pass; :meth:`tsdf` and :meth:`color` give one of them, so a renderer can
    ask for colour only where a sample has compositing weight (colour is half the encoding and decoding
    work). A plain callable ``points -> (tsdf, rgb)`` works as a field too; it is always queried whole.
    """

    def __call__(self, x: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        return self.tsdf(x), self.color(x)

    def tsdf(self, x: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError

    def color(self, x: torch.Tensor) -> torch.Tensor:
        raise NotImplementedError


class Renderer(nn.Module):
    """Samples depths along rays, queries a field and composites colour and depth.

    Args:
        truncation: the TSDF truncation delta in metres; the mesher keeps voxels within half of it of a
            keyframe's depth (the TSDF is unconstrained further behind a surface).
        far_factor: rays are rendered up to ``far_factor`` times their measured depth; the objective keeps a
            ray only when that far point lies inside a sub-map.
    """

    def __init__(self, truncation: float, far_factor: float) -> None:
        super().__init__()
        if truncation <= 0 or far_factor < 1:
            raise DataError(f"renderer needs truncation > 0 and far_factor >= 1, got {truncation}, {far_factor}")
        self.truncation, self.far_factor = float(truncation), float(far_factor)

    def forward(
        self, origins: torch.Tensor, directions: torch.Tensor, depth: torch.Tensor, field
    ) -> RenderOutput:
        """Render R rays.

        Args:
            origins: (R, 3) ray origins (camera centres) in world metres.
            directions: (R, 3) world directions scaled so that the camera-z component is 1: the point at
                parameter z is at depth z along the optical axis.
            depth: (R,) measured depth guiding the samples (metres, > 0).
            field: a :class:`Field`, or any callable mapping world points (M, 3) to ``(tsdf (M,), rgb (M, 3))``.
        """
        raise NotImplementedError


class Loss(nn.Module):
    """One weighted term of the objective; the SLAM objective is the sum of its terms.

    ``reads_color``: whether the term reads the rendered colour. An objective none of whose terms does
    renders without colour (half the encoding and decoding work); a term that does not say is taken to.
    ``watched``: whether tracking's lost-camera watch counts the term (:class:`mute_slam.loops.tracking_watch.
    TrackingWatch`); a term that does not say is counted.
    """

    reads_color = True
    watched = True

    def forward(self, output: RenderOutput, rgb: torch.Tensor, depth: torch.Tensor) -> torch.Tensor:
        """Scalar loss, already multiplied by its weight.

        Args:
            output: the renderer's output for R rays.
            rgb: (R, 3) observed colour in [0, 1].
            depth: (R,) observed depth in metres (> 0).
        """
        raise NotImplementedError
