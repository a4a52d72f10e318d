# The real samples' tracking terms at their configs' weights against mapping's proportions, and on 7-Scenes the
# free-space set from 1 truncation in front (the paper; configs/7scenes.yaml starts it at 2 since 2026-12-21); one
# thread per run, two at a time (TUM about 2 minutes a run, 7-Scenes about 5-10).
#   mute-slam benchmark suites/real_tracking_weights.yaml --out bench/real_tracking_weights
name: real_tracking_weights
description: >-
  Tracking on the real samples' own terms: as shipped, at mapping's weights, and on 7-Scenes with free space from
  1 truncation.
threads: 1
seeds: [0, 1, 2, 3]
configs:
  - name: as shipped
  - name: mapping's weights (depth, TSDF)
    config: ../configs/ablations/tracking_depth_tsdf_mapping_weights.yaml
  - name: mapping's weights (depth, free space, TSDF)
    config: ../configs/ablations/tracking_geometry_mapping_weights.yaml
  - name: free space from 1 truncation
    config: ../configs/ablations/tracking_free_space_from_delta.yaml
rows:
  - name: TUM fr1/xyz 37
    config: ../configs/tum.yaml
    root: ../../shared/data/tum_fr1_xyz_37
    configs: [as shipped, "mapping's weights (depth, TSDF)"]
  - name: 7-Scenes redkitchen 600-999
    config: ../configs/7scenes.yaml
    root: ../../shared/data/7scenes_redkitchen_600_999
    configs: [as shipped, "mapping's weights (depth, free space, TSDF)", free space from 1 truncation]
