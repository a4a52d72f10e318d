"""Colour only where weighted (renderer.color_min_weight) everywhere but in the first frame's mapping."""

from __future__ import annotations

from conftest import renderer_per_phase

from mute_slam.components import TSDFRenderer
from mute_slam.data import SyntheticDataset
from mute_slam.loops.config import BundleAdjustmentConfig, MappingConfig, TrackingConfig
from mute_slam.system import MuteSLAM


def test_the_first_frame_maps_with_colour_everywhere_and_later_phases_where_weighted(tmp_path):
    data = SyntheticDataset("room", 3, 48, 36, root=tmp_path)
    model = MuteSLAM(renderer=TSDFRenderer(color_min_weight=1e-4), tracking=TrackingConfig(iters=2, rays=100),
                     mapping=MappingConfig(every=1, first_iters=2, iters=2, rays=200),
                     bundle_adjustment=BundleAdjustmentConfig(every=2, min_keyframes=1, iters=1, rays=200))
    seen = renderer_per_phase(model, [data[i] for i in range(3)], lambda renderer: renderer.color_min_weight)
    floors = {}
    for name, index, floor in seen:
        floors.setdefault(f"{name} {index}", set()).add(floor)
    assert floors.pop("mapping 0") == {0.0}
    assert {"tracking 1", "mapping 1", "mapping 2", "bundle adjustment 2"} <= set(floors)
    assert all(f == {1e-4} for f in floors.values()), floors
    assert model.scene.renderer.color_min_weight == 1e-4


def test_first_color_iters_limits_colour_everywhere_to_the_first_iterations(tmp_path):
    data = SyntheticDataset("room", 2, 48, 36, root=tmp_path)
    model = MuteSLAM(renderer=TSDFRenderer(color_min_weight=1e-4), tracking=TrackingConfig(iters=2, rays=100),
                     mapping=MappingConfig(every=1, first_iters=5, first_color_iters=2, iters=3, rays=200),
                     bundle_adjustment=BundleAdjustmentConfig(enabled=False))
    seen = renderer_per_phase(model, [data[i] for i in range(2)], lambda renderer: renderer.color_min_weight)
    first = [floor for name, index, floor in seen if (name, index) == ("mapping", 0)]
    assert first == [0.0, 0.0, 1e-4, 1e-4, 1e-4]
    assert [floor for name, index, floor in seen if (name, index) == ("mapping", 1)] == [1e-4] * 3
