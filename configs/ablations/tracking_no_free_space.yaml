# Tracking on colour, depth and TSDF, without the free-space term (mapping keeps all four): the pose bias the
# term adds on a learned map, traded against what it holds (docs/measurements.md, "Why the room's trajectory
# drifts up"). Room 200 frames, seeds 0 / 1, one thread per run: ATE 1.89 / 1.95 -> 1.19 / 2.01 cm, exact depth
# 2.44 / 1.19 -> 2.06 / 1.54 cm; apartment 650 frames, seed 0: 2.41 -> 2.53 cm. No config uses it.
# mute-slam fit --config configs/synthetic.yaml --config configs/ablations/tracking_no_free_space.yaml
model:
  tracking_losses:
    - class_path: mute_slam.components.RGBLoss
      init_args: {weight: 5.0}
    - class_path: mute_slam.components.DepthLoss
      init_args: {weight: 1.0}
    - class_path: mute_slam.components.TSDFLoss
      init_args: {mid_weight: 200.0, tail_weight: 50.0}
