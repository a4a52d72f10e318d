# Tracking on the four terms at mapping's weights (RGB 5, depth 0.1, free space 5, TSDF 200 / 10) instead of the
# reference code's tracking weights (depth 1, free space 10, TSDF tail 50): the pose then asks of the field what
# mapping fitted it to (docs/measurements.md, "Tracking at mapping's weights"). configs/synthetic.yaml,
# synthetic_loop.yaml and replica.yaml track so; the overlay is for the others.
# mute-slam fit --config configs/synthetic_apartment.yaml --config configs/ablations/tracking_mapping_weights.yaml
model:
  tracking_losses:
    - class_path: mute_slam.components.RGBLoss
      init_args: {weight: 5.0}
    - class_path: mute_slam.components.DepthLoss
      init_args: {weight: 0.1}
    - class_path: mute_slam.components.FreeSpaceLoss
      init_args: {weight: 5.0}
    - class_path: mute_slam.components.TSDFLoss
      init_args: {mid_weight: 200.0, tail_weight: 10.0}
