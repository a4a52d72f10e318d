"""The multi-map scene representation: sub-maps added at run time, each point encoded by the oldest one."""

from __future__ import annotations

import torch
from torch import nn

from mute_slam.components.hash_encoder import HashGridEncoder
from mute_slam.encoding import cpp_kernel
from mute_slam.map.submap import EncoderFactory, SubMap


class MultiMap(nn.Module):
    """An ordered set of sub-maps with "oldest map wins" routing in overlaps (paper, Mapping).

    The reference code lets the newest claimant win inside runs of overlapping maps; here a point is
    encoded by the first sub-map, in creation order, whose box contains it, and nowhere else.

    Args:
        encoder_factory: builds an encoder for a box; every sub-map uses it for TSDF and colour.
        sparse_grad: every sub-map's encoders may give row-sparse table gradients (:attr:`Encoder.sparse_grad`).
    """

    # True encodes a batch over several hash-grid sub-maps in one kernel pass (HashGridEncoder.encode_owned) where
    # the encoders allow it; False, the default, sorts the points by owner and encodes each sub-map's run on its
    # own. The values are the same to the bit; one pass measured no faster on 2 cores
    # (``benchmarks/multimap_encode.py``: medians 5-14 % slower over 80,000 points in three sub-maps), so it is off.
    one_pass = False

    def __init__(self, encoder_factory: EncoderFactory, sparse_grad: bool = False) -> None:
        super().__init__()
        self.encoder_factory = encoder_factory
        self.sparse_grad = sparse_grad
        self.submaps = nn.ModuleList()

    def __len__(self) -> int:
        return len(self.submaps)

    @property
    def feature_dim(self) -> int:
        """Feature length of every sub-map's encoders (raises before the first sub-map exists)."""
        if not len(self.submaps):
            raise RuntimeError("the multi-map has no sub-map yet")
        return self.submaps[0].tsdf_encoder.out_dim

    def add_submap(self, bound: torch.Tensor, anchor: int = -1) -> SubMap:
        """Create a sub-map for the world box ``bound`` (2, 3) on this map's device and append it (it is the
        newest); ``anchor``: the frame that created it, whose keyframe pose it follows in loop closure."""
        submap = SubMap(bound, self.encoder_factory, anchor)
        submap.tsdf_encoder.sparse_grad = submap.color_encoder.sparse_grad = self.sparse_grad
        if len(self.submaps) and submap.tsdf_encoder.out_dim != self.feature_dim:
            raise ValueError("all sub-maps must produce features of the same length")
        device = next((b.device for b in self.buffers()), torch.device("cpu"))
        self.submaps.append(submap.to(device))
        return submap

    def route(self, x: torch.Tensor) -> torch.Tensor:
        """(N,) int64 index of the oldest sub-map containing each point of ``x`` (N, 3); -1 outside all."""
        if len(self.submaps) and x.device.type == "cpu" and x.dtype == torch.float32 and cpp_kernel.available():
            # One pass over the points for all boxes (the comparisons below take five per sub-map: 5 ms at 80,000
            # points in five sub-maps); the same owners, moved sub-maps' points transformed as below.
            x = x.detach().contiguous()
            bounds = torch.stack([submap.bound for submap in self.submaps]).float()
            return cpp_kernel.route([submap.to_local(x) for submap in self.submaps], bounds)
        owner = torch.full(x.shape[:1], -1, dtype=torch.long, device=x.device)
        for k in range(len(self.submaps) - 1, -1, -1):
            owner = torch.where(self.submaps[k].contains(x), k, owner)
        return owner

    def encode(self, x: torch.Tensor, parts: tuple[str, ...] = ("tsdf", "color")) -> tuple[torch.Tensor, ...]:
        """Features (N, F) of world points ``x`` (N, 3), one tensor per entry of ``parts`` (``"tsdf"``,
        ``"color"``: both by default), then the owner (N,).

        Points outside every sub-map get zero features and owner -1.
        """
        owner = self.route(x)
        counts = torch.bincount(owner + 1, minlength=len(self.submaps) + 1).tolist()  # bin 0: outside all
        owned = counts[1:]
        if x.shape[0] and max(owned, default=0) == x.shape[0]:  # one sub-map owns every point: no reordering
            return (*self.submaps[owned.index(x.shape[0])].encode(x, parts), owner)
        if self.one_pass and x.shape[0]:
            groups = [submap.shared_encoders(parts) for submap in self.submaps]
            if all(groups):
                features = HashGridEncoder.encode_owned(groups, self.to_local(x, owner), owner, owned)
                if features is not None:
                    return (*features, owner)
        # Otherwise points sorted by owner (stably, so each sub-map sees them in their original order), each
        # sub-map's run encoded as one slice and written straight to its rows of the output: one copy of the features
        # forward and one gather backward, however many sub-maps (a concatenation gathered back costs more full
        # copies: 263 against 255 ms for 80,000 points over three sub-maps, one thread; benchmarks/multimap_encode.py).
        order = torch.argsort(owner, stable=True)
        x_sorted = x.index_select(0, order)
        rows: list[torch.Tensor] = []
        features: list[list[torch.Tensor]] = [[] for _ in parts]
        start = counts[0]
        for k, count in enumerate(owned):
            if count:
                rows.append(order[start:start + count])
                for block, part in zip(features, self.submaps[k].encode(x_sorted[start:start + count], parts)):
                    block.append(part)
                start += count
        if not rows:  # every point lies outside all sub-maps
            return (*(x.new_zeros(x.shape[0], self.feature_dim) for _ in parts), owner)
        return (*(_RowScatter.apply(x.shape[0], rows, *block) for block in features), owner)

    def to_local(self, x: torch.Tensor, owner: torch.Tensor) -> torch.Tensor:
        """World points (N, 3) in their owners' frames (differentiable in ``x``; unowned points as they are)."""
        for k, submap in enumerate(self.submaps):
            if submap.moved:
                x = torch.where((owner == k)[:, None], submap.to_local(x), x)
        return x

    def observed(self, x: torch.Tensor) -> list[int]:
        """Indices of the sub-maps that encode at least one of the points ``x`` (N, 3)."""
        return sorted(set(self.route(x).unique().tolist()) - {-1})


class _RowScatter(torch.autograd.Function):
    """Blocks of features (n_k, F) written to disjoint ``rows`` (n_k,) of an (N, F) tensor of zeros; the backward
    pass gathers each block's gradient from its rows (autograd's index_put would copy the whole output per block)."""

    @staticmethod
    def forward(ctx, n: int, rows: list[torch.Tensor], *blocks: torch.Tensor) -> torch.Tensor:
        ctx.rows = rows
        out = blocks[0].new_zeros(n, blocks[0].shape[1])
        for index, block in zip(rows, blocks):
            out.index_copy_(0, index, block)
        return out

    @staticmethod
    def backward(ctx, grad: torch.Tensor):
        return (None, None, *(grad.index_select(0, index) for index in ctx.rows))
