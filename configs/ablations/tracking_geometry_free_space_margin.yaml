# 7-Scenes' tracking terms at the reference weights, with the free-space set starting 2 truncations in front of
# the measured depth instead of 1 (FreeSpaceLoss.margin): on a map from ground-truth poses (room, exact depth,
# benchmarks/tracking_oracle.py) it halves the pose bias of the reference weights (suites/real_tracking_weights.yaml).
# mute-slam fit --config configs/7scenes.yaml --config configs/ablations/tracking_geometry_free_space_margin.yaml
model:
  tracking_losses:
    - class_path: mute_slam.components.DepthLoss
      init_args: {weight: 1.0}
    - class_path: mute_slam.components.FreeSpaceLoss
      init_args: {weight: 10.0, margin: 2.0}
    - class_path: mute_slam.components.TSDFLoss
      init_args: {mid_weight: 200.0, tail_weight: 50.0}
