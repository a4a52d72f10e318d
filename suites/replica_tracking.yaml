# configs/replica.yaml as shipped (the paper's tracking: constant-velocity guess, rays from every pixel, mapping
# refines the current frame) against the tracking options configs/synthetic.yaml ships (depth odometry, rays from
# observed space, the current frame kept at its tracked pose), on the synthetic room written in the Replica layout
# at 640x480, with sensor noise and without (the Replica renders have none); about 7 minutes a run, one thread,
# two at a time. Write the data first:
#   mute-slam synth --scene room --frames 200 --out DATA/replica_room
#   mute-slam synth --scene room --frames 200 --noise off --out DATA/replica_room_exact
#   mute-slam benchmark suites/replica_tracking.yaml --out bench/replica_tracking --data-dir DATA
name: replica_tracking
description: >-
  configs/replica.yaml with the paper's tracking, or with the synthetic config's tracking options.
threads: 1
seeds: [0, 1]
configs:
  - name: paper tracking
    args: {model.tracking.odometry: false, model.tracking.observed_voxel: 0.0, model.mapping.optimise_current: true}
  - name: odometry, observed rays, tracked pose kept
    args: {model.tracking.odometry: true, model.tracking.observed_voxel: 0.05, model.mapping.optimise_current: false}
rows:
  - name: Replica-layout room
    config: ../configs/replica.yaml
    root: replica_room
  - name: Replica-layout room, noise off
    config: ../configs/replica.yaml
    root: replica_room_exact
