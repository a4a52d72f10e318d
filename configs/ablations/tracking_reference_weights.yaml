# Tracking on the four terms at the reference code's tracking weights (RGB 5, depth 1, free space 10, TSDF 200 / 50;
# the default of a config that names no tracking losses), for configs that track at mapping's weights.
# mute-slam fit --config configs/synthetic.yaml --config configs/ablations/tracking_reference_weights.yaml
model:
  tracking_losses:
    - class_path: mute_slam.components.RGBLoss
      init_args: {weight: 5.0}
    - class_path: mute_slam.components.DepthLoss
      init_args: {weight: 1.0}
    - class_path: mute_slam.components.FreeSpaceLoss
      init_args: {weight: 10.0}
    - class_path: mute_slam.components.TSDFLoss
      init_args: {mid_weight: 200.0, tail_weight: 50.0}
