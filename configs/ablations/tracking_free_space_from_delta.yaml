# 7-Scenes' tracking terms (depth, free space and TSDF at the reference code's weights) with the free-space set
# starting 1 truncation in front of the measured depth, as the paper and configs/7scenes.yaml until 2026-12-21
# (it starts 2 there since; suites/real_tracking_weights.yaml).
# mute-slam fit --config configs/7scenes.yaml --config configs/ablations/tracking_free_space_from_delta.yaml
model:
  tracking_losses:
    - class_path: mute_slam.components.DepthLoss
      init_args: {weight: 1.0}
    - class_path: mute_slam.components.FreeSpaceLoss
      init_args: {weight: 10.0, margin: 1.0}
    - class_path: mute_slam.components.TSDFLoss
      init_args: {mid_weight: 200.0, tail_weight: 50.0}
