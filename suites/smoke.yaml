# The synthetic suite shrunk to 8 tiny frames per run (suites/tiny.yaml): 10 runs, a minute or two on two
# cores. Tests and CI use it; it checks the sweep, not MUTE-SLAM's accuracy.
#   mute-slam benchmark suites/smoke.yaml --out bench/smoke [--backend ray]
name: smoke
description: The synthetic suite on 8 frames of 80x60 with tiny budgets (a check of the machinery).
threads: 1
seeds: [0, 1]
eval: {samples: 20000, depth_views: 10}
configs:
  - name: MUTE-SLAM
  - name: w/o global BA
    config: ../configs/ablations/no_ba.yaml
  - name: w/o tri-plane
    config: ../configs/ablations/no_triplane.yaml
  - name: w/o multi-map
    config: ../configs/ablations/single_map.yaml
rows:
  - name: room
    config: [../configs/synthetic.yaml, tiny.yaml]
  - name: apartment
    config: [../configs/synthetic_apartment.yaml, tiny.yaml]
    configs: [MUTE-SLAM]
