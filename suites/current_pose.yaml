# Mapping with and without refining the current frame's pose (mapping.optimise_current; Co-SLAM's optim_cur), on
# the demo room with and without sensor noise, and the room written in the Replica layout (noise-free, 640x480,
# configs/replica.yaml; made by `mute-slam synth --scene room --frames 200 --out DATA/replica_room`, otherwise the row
# reports no data); one thread per run, two at a time (about 4-7 minutes a run, the Replica layout about 10).
# Meshes are evaluated at `mute-slam eval`'s defaults (200k samples, 100 Depth L1 views). Tracking draws rays from
# every pixel in each config (observed_voxel 0), so the option is measured alone; suites/observed_rays.yaml adds it.
#   mute-slam benchmark suites/current_pose.yaml --out bench/current_pose --data-dir DATA
name: current_pose
description: >-
  Mapping refines the window's poses with the current frame's, or with the current frame at its tracked pose.
threads: 1
seeds: [0, 1, 2, 3]
configs:
  - name: current frame refined
    args: {model.tracking.observed_voxel: 0.0, model.mapping.optimise_current: true}
  - name: current frame at its tracked pose
    args: {model.tracking.observed_voxel: 0.0, model.mapping.optimise_current: false}
  - name: tracked pose, 60 iterations on a new sub-map
    args: {model.tracking.observed_voxel: 0.0, model.mapping.optimise_current: false, model.mapping.new_submap_iters: 60}
rows:
  - name: room
    config: ../configs/synthetic.yaml
  - name: room, noise off
    config: ../configs/synthetic.yaml
    args: {data.init_args.noise: false}
  - name: room, Replica layout
    config: ../configs/replica.yaml
    root: replica_room
    seeds: [0, 1]
