"""The scene a reader beside the mapper uses (the concurrent tracker, the image callbacks): shared tables,
decoders and renderer of its own."""

from __future__ import annotations

import threading

import torch

from mute_slam.components import ColorDecoder, TriPlaneHashEncoder, TSDFDecoder, TSDFRenderer
from mute_slam.map.scene import Scene


class LockedFactory:
    """An encoder factory that cannot be deep-copied, as the CLI's (a jsonargparse partial holding a lock)."""

    def __init__(self) -> None:
        self.lock = threading.RLock()

    def __call__(self, bound: torch.Tensor) -> TriPlaneHashEncoder:
        return TriPlaneHashEncoder(bound, n_levels=4)


def test_view_shares_the_tables_and_copies_decoders_and_renderer():
    scene = Scene(LockedFactory(), TSDFDecoder, ColorDecoder, TSDFRenderer())
    scene.multimap.add_submap(torch.tensor([[0.0, 0.0, 0.0], [2.0, 2.0, 2.0]]))
    view = scene.tracking_view()

    assert view.multimap.encoder_factory is scene.multimap.encoder_factory
    table, view_table = scene.multimap.submaps[0].tsdf_encoder.table, view.multimap.submaps[0].tsdf_encoder.table
    assert view_table.data_ptr() == table.data_ptr() and not view_table.requires_grad
    with torch.no_grad():
        table.add_(1.0)  # the mapper's step reaches the view as it happens
    assert torch.equal(view_table, table.detach())

    decoder, view_decoder = scene.tsdf_decoder.net[0].weight, view.tsdf_decoder.net[0].weight
    assert view_decoder.data_ptr() != decoder.data_ptr() and torch.equal(view_decoder, decoder.detach())
    with view.deterministic_rendering():  # the view's renderer options stay the view's
        assert not view.renderer.training and scene.renderer.training
    assert all(not p.requires_grad for p in view.parameters())
