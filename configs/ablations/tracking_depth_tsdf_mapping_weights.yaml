# TUM's tracking terms (depth and TSDF, no colour or free space) at mapping's proportions: depth 0.1 against the
# reference's 1, the TSDF tail 10 against 50 (suites/real_tracking_weights.yaml).
# mute-slam fit --config configs/tum.yaml --config configs/ablations/tracking_depth_tsdf_mapping_weights.yaml
model:
  tracking_losses:
    - class_path: mute_slam.components.DepthLoss
      init_args: {weight: 0.1}
    - class_path: mute_slam.components.TSDFLoss
      init_args: {mid_weight: 200.0, tail_weight: 10.0}
