"""``mute-slam synth``: write a synthetic RGB-D sequence in the Replica layout."""

from __future__ import annotations

import argparse
import sys
import time

from mute_slam.synthetic.scene import SCENES
from mute_slam.synthetic.sequence import SequenceSpec, write_sequence
from mute_slam.synthetic.trajectory import PATHS


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="mute-slam synth",
        description="Render a procedural indoor scene with exact ground truth and write it in the Replica "
        "(NICE-SLAM) layout: results/frame*.jpg, results/depth*.png (scale 6553.5), traj.txt, mesh.ply, "
        "cam_params.json.",
    )
    p.add_argument("--scene", choices=SCENES, default="room", help="scene to render (default: room)")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--path", choices=PATHS, default="default",
                   help="camera path: the scene's default one, or 'loop', a tour that crosses itself and returns "
                   "to its start (a lap: room about 450 frames, apartment 1192)")
    p.add_argument("--frames", type=int, default=300, help="number of frames (default: 300)")
    p.add_argument("--width", type=int, default=640, help="image width (default: 640)")
    p.add_argument("--height", type=int, default=480, help="image height (default: 480)")
    p.add_argument("--seed", type=int, default=0, help="scene, trajectory and noise seed (default: 0)")
    p.add_argument("--noise", choices=("on", "off"), default="on", help="sensor model (default: on)")
    p.add_argument("--overwrite", action="store_true", help="replace a non-empty output folder")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    for name in ("frames", "width", "height"):
        if getattr(args, name) < 1:
            print(f"mute-slam synth: --{name} must be >= 1, got {getattr(args, name)}", file=sys.stderr)
            return 2
    spec = SequenceSpec(args.scene, args.frames, args.width, args.height, args.seed, args.noise == "on", args.path)
    start = time.perf_counter()
    try:
        out = write_sequence(spec, args.out, overwrite=args.overwrite)
    except (FileExistsError, ValueError) as error:
        print(f"mute-slam synth: {error}", file=sys.stderr)
        return 2
    print(f"wrote {spec.frames} frames of '{spec.scene}' ({spec.width}x{spec.height}) to {out} "
          f"in {time.perf_counter() - start:.1f} s")
    return 0
