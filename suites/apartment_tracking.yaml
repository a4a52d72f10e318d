# The synthetic apartment (650 frames, a path without loops, 5 sub-maps) as shipped against the tracking options the
# room's configs take: depth odometry for the initial pose, tracking's rays from observed space (5 cm cells) and
# the current frame kept at its tracked pose in mapping. One thread per run, two at a time (about 20 minutes a run);
# meshes at `mute-slam eval`'s defaults.
#   mute-slam benchmark suites/apartment_tracking.yaml --out bench/apartment_tracking
name: apartment_tracking
description: >-
  The apartment tracked from the paper's guess over every pixel, or from depth odometry over observed space with the
  current frame kept at its tracked pose.
threads: 1
seeds: [0, 1]
configs:
  - name: as shipped
    args: {model.tracking.odometry: false, model.tracking.observed_voxel: 0.0, model.mapping.optimise_current: true}
  - name: odometry, observed rays, tracked pose kept
    args: {model.tracking.odometry: true, model.tracking.observed_voxel: 0.05, model.mapping.optimise_current: false}
rows:
  - name: apartment
    config: ../configs/synthetic_apartment.yaml
