# Colour queried only at samples with compositing weight >= 1e-4 (renderer.color_min_weight 1e-4) against
# colour at every sample in the pass it shares with the TSDF (0, the default), on the demo room (all 200
# frames) and the TUM fr1/xyz sample in ../shared/data, two seeds, one thread per run.
#   mute-slam benchmark suites/color_samples.yaml --out bench/color_samples
name: color_samples
description: >-
  Colour at every sample (color_min_weight 0, the default) against colour only where a sample has weight (1e-4).
threads: 1
seeds: [0, 1]
eval: {samples: 50000, depth_views: 20}
configs:
  - name: colour everywhere
  - name: colour where weight >= 1e-4
    args: {model.renderer.init_args.color_min_weight: 1.0e-4}
rows:
  - name: room
    config: ../configs/synthetic.yaml
  - name: TUM fr1/xyz 37
    config: ../configs/tum.yaml
    root: ../../shared/data/tum_fr1_xyz_37
