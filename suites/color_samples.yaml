# Colour queried only at samples with compositing weight >= 1e-4 (renderer.color_min_weight 1e-4, shipped in
# configs/synthetic.yaml, configs/7scenes.yaml and configs/tum.yaml) against colour at every sample in the pass it
# shares with the TSDF (0, the renderer's default), on the demo room (all 200 frames), the TUM fr1/xyz sample (four
# seeds) and the 7-Scenes frames in ../shared/data, two seeds, one thread per run.
#   mute-slam benchmark suites/color_samples.yaml --out bench/color_samples
name: color_samples
description: >-
  Colour at every sample (color_min_weight 0) against colour only where a sample has weight (1e-4).
threads: 1
seeds: [0, 1]
eval: {samples: 50000, depth_views: 20}
configs:
  - name: colour everywhere
    args: {model.renderer.init_args.color_min_weight: 0.0}
  - name: colour where weight >= 1e-4
    args: {model.renderer.init_args.color_min_weight: 1.0e-4}
rows:
  - name: room
    config: ../configs/synthetic.yaml
  - name: TUM fr1/xyz 37
    config: ../configs/tum.yaml
    root: ../../shared/data/tum_fr1_xyz_37
    seeds: [0, 1, 2, 3]
  - name: 7-Scenes redkitchen 600-999
    config: ../configs/7scenes.yaml
    root: ../../shared/data/7scenes_redkitchen_600_999
