"""Per-frame tracking error on a map built from ground-truth poses, for tracker variants side by side.

Each frame is tracked from the constant-velocity guess of the ground-truth poses (about 0.5 mm off on the
room), the error of the tracked pose is recorded, and the ground-truth pose is used instead, so the map (and
every later frame) is the same for every variant. This isolates what the tracker adds per frame; drift over a
sequence is about this error accumulated, and its mean in the camera frame (x right, y down, z forward) is the
bias that does accumulate. Mapping pose refinement and BA are off. Run:
``OMP_NUM_THREADS=1 python benchmarks/tracking_oracle.py --frames 130``.
"""

from __future__ import annotations

import argparse
import statistics

import torch

import mute_slam  # noqa: F401 - CPU set-up
from mute_slam.components import FreeSpaceLoss, TSDFRenderer
from mute_slam.data import SyntheticDataset
from mute_slam.hooks import TrackingResult
from mute_slam.loops import BundleAdjustmentConfig, MappingConfig, TrackingConfig
from mute_slam.loops.tracking_loop import TrackingLoop
from mute_slam.system import MuteSLAM, default_mapping_losses, default_tracking_losses


def _margin(margin: float, losses=default_mapping_losses) -> list:
    """Tracking's losses (mapping's weights by default), with the free-space set starting ``margin`` truncations
    in front of the measured depth."""
    return [FreeSpaceLoss(loss.weight, loss.region, margin) if isinstance(loss, FreeSpaceLoss) else loss
            for loss in losses()]


VARIANTS = {  # name: (lr_translation, lr_rotation, renderer options, system options)
    "reference rates 2e-3 / 1e-3": (2e-3, 1e-3, {}, {}),
    "large rates 1e-2 / 5e-3": (1e-2, 5e-3, {}, {}),
    "colour where weighted": (2e-3, 1e-3, {"color_min_weight": 1e-4}, {}),  # the reference rates, colour at w >= 1e-4
    "mapping's weights": (2e-3, 1e-3, {"color_min_weight": 1e-4}, {"tracking_losses": default_mapping_losses()}),
    "free space from 1.5 delta": (2e-3, 1e-3, {"color_min_weight": 1e-4}, {"tracking_losses": _margin(1.5)}),
    "free space from 2 delta": (2e-3, 1e-3, {"color_min_weight": 1e-4}, {"tracking_losses": _margin(2.0)}),
    "reference, free space from 2 delta": (2e-3, 1e-3, {"color_min_weight": 1e-4},
                                           {"tracking_losses": _margin(2.0, default_tracking_losses)}),
}


class OracleTracking(TrackingLoop):
    """Tracks as usual, records the error of the result, and hands back the ground-truth pose."""

    def __init__(self, config: TrackingConfig) -> None:
        super().__init__(config)
        self.errors: list[torch.Tensor] = []

    def on_run_end(self) -> TrackingResult:
        tracked = super().on_run_end()
        truth = self.frame.pose
        self.errors.append(truth[:3, :3].T @ (tracked.pose[:3, 3] - truth[:3, 3]))
        tracked.pose = truth.clone()
        return tracked


def run(data: SyntheticDataset, tracking: TrackingConfig, mapping_iters: int, renderer: dict,
        options: dict) -> torch.Tensor:
    """(frames, 3) camera-frame errors of the tracked positions (m)."""
    torch.manual_seed(0)
    system = MuteSLAM(
        renderer=TSDFRenderer(n_stratified=32, n_surface=8, beta=25.0, **renderer),
        tracking=tracking,
        mapping=MappingConfig(every=5, iters=mapping_iters, rays=2000, first_iters=100, optimise_poses=False),
        bundle_adjustment=BundleAdjustmentConfig(enabled=False),
        **options,
    )
    oracle = OracleTracking(tracking)
    system.slam_loop.tracking = oracle
    for index in range(len(data)):
        system.step(data[index])
    return torch.stack(oracle.errors)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=60, help="frames of the room (default 60)")
    parser.add_argument("--mapping-iters", type=int, default=20, help="mapping iterations every 5 frames")
    parser.add_argument("--noise", choices=("on", "off"), default="on", help="the room's sensor model")
    parser.add_argument("--variants", nargs="+", default=list(VARIANTS), choices=list(VARIANTS))
    args = parser.parse_args()
    data = SyntheticDataset("room", frames=200, width=320, height=240, noise=args.noise == "on",
                            max_frames=args.frames)
    print(f"room 320x240, noise {args.noise}, {args.frames} frames, tracking 10 x 1000 rays, mapping "
          f"{args.mapping_iters} x 2000 every 5 frames, threads {torch.get_num_threads()}")
    print(f"{'variant':32s} {'mean cm':>8s} {'median cm':>10s} {'max cm':>7s}  {'mean error x, y, z (mm)':>24s}")
    for name in args.variants:
        lr_t, lr_r, renderer, options = VARIANTS[name]
        errors = run(data, TrackingConfig(lr_translation=lr_t, lr_rotation=lr_r), args.mapping_iters, renderer,
                     options)
        cm = (100 * errors.norm(dim=1)).tolist()
        bias = ", ".join(f"{1000 * float(e):+.2f}" for e in errors.mean(dim=0))
        print(f"{name:32s} {statistics.mean(cm):8.2f} {statistics.median(cm):10.2f} {max(cm):7.2f}  {bias:>24s}")


if __name__ == "__main__":
    main()
