# Tracking's loss weights: the reference code's against mapping's (configs/synthetic.yaml's since 2026-12-21), on
# the demo room with and without sensor noise (about 4-7 minutes a run), its loop path (about 15) and the apartment
# (about 25), one thread per run, two at a time.
#   mute-slam benchmark suites/tracking_weights.yaml --out bench/tracking_weights
name: tracking_weights
description: >-
  Tracking at the reference code's weights and at mapping's weights.
threads: 1
seeds: [0, 1, 2, 3]
eval: {samples: 50000, depth_views: 20}
configs:
  - name: reference weights
    config: ../configs/ablations/tracking_reference_weights.yaml
  - name: mapping's weights
    config: ../configs/ablations/tracking_mapping_weights.yaml
rows:
  - name: room
    config: ../configs/synthetic.yaml
  - name: room, noise off
    config: ../configs/synthetic.yaml
    args: {data.init_args.noise: false}
  - name: apartment
    config: ../configs/synthetic_apartment.yaml
    seeds: [0]
  - name: room, loop path
    config: ../configs/synthetic_loop.yaml
    seeds: [0]
