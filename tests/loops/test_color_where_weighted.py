"""Colour only where weighted (renderer.color_min_weight) everywhere but in the first frame's mapping."""

from __future__ import annotations

from mute_slam.components import TSDFRenderer
from mute_slam.data import SyntheticDataset
from mute_slam.hooks import SLAMHooks
from mute_slam.loops.config import BundleAdjustmentConfig, MappingConfig, TrackingConfig
from mute_slam.system import MuteSLAM


def test_the_first_frame_maps_with_colour_everywhere_and_later_phases_where_weighted(tmp_path):
    data = SyntheticDataset("room", 3, 48, 36, root=tmp_path)
    model = MuteSLAM(renderer=TSDFRenderer(color_min_weight=1e-4), tracking=TrackingConfig(iters=2, rays=100),
                     mapping=MappingConfig(every=1, first_iters=2, iters=2, rays=200),
                     bundle_adjustment=BundleAdjustmentConfig(every=2, min_keyframes=1, iters=1, rays=200))
    phase, seen = ["none"], []

    class Phases(SLAMHooks):
        def on_tracking_start(self, frame):
            phase[0] = f"tracking {frame.index}"

        def on_mapping_start(self, frame):
            phase[0] = f"mapping {frame.index}"

        def on_bundle_adjustment_start(self, frame):
            phase[0] = f"bundle adjustment {frame.index}"

    renderer, forward = model.scene.renderer, model.scene.renderer.forward

    def recording(*args, **kwargs):
        seen.append((phase[0], renderer.color_min_weight))
        return forward(*args, **kwargs)

    renderer.forward = recording
    for i in range(3):
        model.step(data[i], Phases())
    floors = {}
    for name, floor in seen:
        floors.setdefault(name, set()).add(floor)
    assert floors.pop("mapping 0") == {0.0}
    assert {"tracking 1", "mapping 1", "mapping 2", "bundle adjustment 2"} <= set(floors)
    assert all(f == {1e-4} for f in floors.values()), floors
    assert renderer.color_min_weight == 1e-4
