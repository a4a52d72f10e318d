# Tracking's loss weights: the reference code's (every config) against mapping's, and SDF targets along the normal;
# the demo room with and without sensor noise, one thread per run (about 4 minutes each, two at a time).
#   mute-slam benchmark suites/tracking_weights.yaml --out bench/tracking_weights
name: tracking_weights
description: >-
  Tracking at the reference code's weights, at mapping's weights, and with normal SDF targets.
threads: 1
seeds: [0, 1]
eval: {samples: 50000, depth_views: 20}
configs:
  - name: reference weights
  - name: mapping's weights
    config: ../configs/ablations/tracking_mapping_weights.yaml
  - name: normal targets
    config: ../configs/ablations/normal_targets.yaml
rows:
  - name: room
    config: ../configs/synthetic.yaml
  - name: room, noise off
    config: ../configs/synthetic.yaml
    args: {data.init_args.noise: false}
