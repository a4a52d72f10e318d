"""``mute-slam eval RUN_FOLDER``: ATE and (with a ground-truth mesh) reconstruction metrics into eval.json."""

from __future__ import annotations

import argparse
from pathlib import Path


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="mute-slam eval", description=__doc__)
    p.add_argument("run", type=Path, help="run folder written by mute-slam fit")
    p.add_argument("--gt-mesh", type=Path, help="ground-truth mesh (default: the data set's, if it has one)")
    p.add_argument("--mesh", type=Path, help="mesh to evaluate (default: RUN/mesh/final.ply)")
    p.add_argument("--samples", type=int, default=200_000, help="surface samples per mesh (default 200000)")
    p.add_argument("--seed", type=int, default=0, help="seed of surface samples and virtual views")
    p.add_argument("--depth-views", type=int, default=100, help="virtual views for Depth L1 (peers: 1000)")
    p.add_argument("--cull-every", type=int, default=10, help="use every N-th ground-truth frame for culling")
    p.add_argument("--no-cull", action="store_true", help="evaluate the meshes without culling")
    p.add_argument("--align", choices=("none", "icp"), default="none",
                   help="move the mesh onto the ground truth by rigid ICP first, as the peers' eval_recon does "
                        "(default: none, the stricter figure)")
    p.add_argument("--max-difference", type=float, default=0.02, help="time-stamp pairing tolerance in s")
    return p


def main(argv: list[str]) -> int:
    from mute_slam.evaluation import evaluate_run, summary

    args = parser().parse_args(argv)
    results = evaluate_run(args.run, args.gt_mesh, args.mesh, args.samples, args.seed, args.depth_views,
                           args.cull_every, not args.no_cull, args.max_difference, args.align)
    print(summary(results))
    print(f"written: {args.run / 'eval.json'}")
    return 0
