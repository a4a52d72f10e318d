# 7-Scenes' tracking terms (depth, free space and TSDF, no colour) at mapping's weights: depth 0.1, free space 5,
# TSDF 200 / 10 against the reference's 1, 10, 200 / 50 (suites/real_tracking_weights.yaml).
# mute-slam fit --config configs/7scenes.yaml --config configs/ablations/tracking_geometry_mapping_weights.yaml
model:
  tracking_losses:
    - class_path: mute_slam.components.DepthLoss
      init_args: {weight: 0.1}
    - class_path: mute_slam.components.FreeSpaceLoss
      init_args: {weight: 5.0}
    - class_path: mute_slam.components.TSDFLoss
      init_args: {mid_weight: 200.0, tail_weight: 10.0}
