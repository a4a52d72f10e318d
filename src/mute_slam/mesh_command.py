"""``mute-slam mesh --ckpt PATH --voxel 0.02 --out FILE.ply``: the mesh of a checkpointed map."""

from __future__ import annotations

import argparse
from pathlib import Path


def load_system(ckpt: Path, config: Path | None = None):
    """A :class:`mute_slam.system.MuteSLAM` rebuilt from a run's ``config.yaml`` (next to ``checkpoints/`` by
    default) with the checkpoint's sub-maps, decoders, poses and keyframes."""
    from mute_slam.checkpoint import read_checkpoint, restore_system
    from mute_slam.run_config import read_run_config

    checkpoint = read_checkpoint(ckpt)
    return restore_system(read_run_config(config or ckpt.resolve().parent.parent / "config.yaml"), checkpoint)


def main(argv: list[str]) -> int:
    from mute_slam.mesh import extract_mesh, write_mesh

    p = argparse.ArgumentParser(prog="mute-slam mesh", description=__doc__)
    p.add_argument("--ckpt", type=Path, required=True, help="checkpoint (e.g. RUN/checkpoints/last.ckpt)")
    p.add_argument("--voxel", type=float, default=0.02, help="marching-cubes voxel in metres (default 0.02)")
    p.add_argument("--out", type=Path, required=True, help="PLY file to write")
    p.add_argument("--config", type=Path, help="the run's config.yaml (default: next to checkpoints/)")
    p.add_argument("--per-submap", action="store_true", help="also write OUT_submap_K.ply per sub-map")
    p.add_argument("--ghosts", choices=("drop", "keep"), default="keep",
                   help="faces facing away from the cameras that saw the surface: keep (default) or drop")
    args = p.parse_args(argv)
    mesh = extract_mesh(load_system(args.ckpt, args.config).state, args.voxel, ghosts=args.ghosts)
    write_mesh(mesh.merged, args.out)
    if args.per_submap:
        for k, part in mesh.submaps.items():
            write_mesh(part, args.out.with_name(f"{args.out.stem}_submap_{k}.ply"))
    print(f"{args.out}: {len(mesh.merged.vertices)} vertices, {len(mesh.merged.faces)} faces, "
          f"{len(mesh.submaps)} sub-map(s)")
    return 0
