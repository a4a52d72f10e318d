# TSDF and free-space targets as distances from the measured surface's tangent plane (normals from the depth
# image) instead of depth gaps along the ray, in tracking, mapping and BA (mute_slam.incidence).
# mute-slam fit --config configs/synthetic.yaml --config configs/ablations/normal_targets.yaml
model:
  normal_targets: true
