# Tracking's rays from every pixel (the paper) against only the pixels whose measured surface point lies in space a
# keyframe observed (tracking.observed_voxel, 5 cm cells; beyond the paper), with mapping refining the current
# frame's pose (the paper) or keeping it at its tracked pose (mapping.optimise_current false), on the demo room with
# and without sensor noise (about 4 minutes a run), the TUM sample (about 2), the 7-Scenes frames (about 8) and the
# room's loop path (about 15); one thread per run, two at a time. Meshes are evaluated at `mute-slam eval`'s
# defaults. Each config names both options, so the rows mean the same whatever the configs ship (since
# 2026-12-24 the synthetic, Replica and TUM configs ship the last, configs/7scenes.yaml the second).
#   mute-slam benchmark suites/observed_rays.yaml --out bench/observed_rays
name: observed_rays
description: >-
  Tracking draws its rays from every pixel, or from the pixels that look into space a keyframe observed.
threads: 1
seeds: [0, 1, 2, 3]
configs:
  - name: every pixel, current frame refined
    args: {model.tracking.observed_voxel: 0.0, model.mapping.optimise_current: true}
  - name: observed rays
    args: {model.tracking.observed_voxel: 0.05, model.mapping.optimise_current: true}
  - name: observed rays, tracked pose kept
    args: {model.tracking.observed_voxel: 0.05, model.mapping.optimise_current: false}
rows:
  - name: room
    config: ../configs/synthetic.yaml
  - name: room, noise off
    config: ../configs/synthetic.yaml
    args: {data.init_args.noise: false}
  - name: TUM fr1/xyz 37
    config: ../configs/tum.yaml
    root: ../../shared/data/tum_fr1_xyz_37
  - name: 7-Scenes redkitchen 600-999
    config: ../configs/7scenes.yaml
    root: ../../shared/data/7scenes_redkitchen_600_999
  - name: room, loop path
    config: ../configs/synthetic_loop.yaml
    seeds: [0]
