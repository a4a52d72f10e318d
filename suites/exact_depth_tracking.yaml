# The demo room with exact depth (the Replica regime) under tracking and pose-refinement variants, two seeds;
# one thread per run.
#   mute-slam benchmark suites/exact_depth_tracking.yaml --out bench/exact_depth_tracking
name: exact_depth_tracking
description: >-
  Synthetic room, noise off: the shipped config against more tracking iterations, more tracking rays, no
  early stop and no pose refinement in mapping.
threads: 1
seeds: [0, 1]
eval: {samples: 50000, depth_views: 20}
configs:
  - name: shipped
  - name: tracking 20 iterations
    args: {model.tracking.iters: 20}
  - name: tracking 2000 rays
    args: {model.tracking.rays: 2000}
  - name: no early stop
    args: {model.tracking.stop_below: 0}
  - name: no pose refinement in mapping
    args: {model.mapping.optimise_poses: false}
rows:
  - name: room, noise off
    config: ../configs/synthetic.yaml
    args: {data.init_args.noise: false}
